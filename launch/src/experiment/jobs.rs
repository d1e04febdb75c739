//! A work queue over `std::thread::scope`: the experiments' runs, in parallel.

use indicatif::ProgressBar;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Calls `run` on every item of `work` on `jobs` threads (at least one, at most one per item),
/// taking items in order from a shared queue; `progress` counts the finished items (its length is
/// the caller's). The results come back in the order of `work`, whatever order they finished in.
pub fn run_parallel<T: Sync, R: Send>(
    work: &[T],
    jobs: usize,
    progress: &ProgressBar,
    run: impl Fn(&T) -> R + Sync,
) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<R>>> = Mutex::new((0..work.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, work.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(item) = work.get(i) else {
                        break;
                    };
                    let result = run(item);
                    if let Ok(mut all) = results.lock() {
                        all[i] = Some(result);
                    }
                    progress.inc(1);
                }
            });
        }
    });
    let all = results.into_inner().unwrap_or_else(|e| e.into_inner());
    all.into_iter().flatten().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_come_back_in_the_order_of_the_work_on_any_number_of_threads() {
        let work: Vec<u64> = (0..37).collect();
        for jobs in [0, 1, 2, 5, 100] {
            let out = run_parallel(&work, jobs, &ProgressBar::hidden(), |&i| i * i);
            assert_eq!(out, work.iter().map(|i| i * i).collect::<Vec<_>>());
        }
    }
}
