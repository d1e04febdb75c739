//! `yamor bench --processes`: `yamor run` against `yamor sim` on the same scenario, in pairs
//! taking turns, so that the machine's drift during the measurement falls on both alike.

use protocol::units::TICK;
use std::time::Instant;

/// `yamor run` against `yamor sim` on the same scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProcessBenchReport {
    /// Ticks run.
    pub ticks: u64,
    /// Modules, so processes = modules + 2.
    pub modules: usize,
    /// In-process sim, simulated seconds per wall second.
    pub sim: f64,
    /// Multi-process run's tick loop (startup excluded), simulated seconds per wall second.
    pub run: f64,
    /// Multi-process run from `yamor run` to its end, startup and cleanup included, s.
    pub run_total_wall: f64,
}

impl ProcessBenchReport {
    /// Extra wall time per tick of the multi-process run, us: the bus, the barrier and the
    /// process switches.
    pub fn bus_overhead_per_tick_us(&self) -> f64 {
        let tick = |speed: f64| TICK / speed;
        (tick(self.run) - tick(self.sim)) * 1e6
    }
}

impl std::fmt::Display for ProcessBenchReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "yamor run ({} processes, lockstep) against yamor sim, {} ticks:",
            self.modules + 2,
            self.ticks
        )?;
        writeln!(f, "  yamor sim, simulated s per wall s   {:8.1}", self.sim)?;
        writeln!(f, "  yamor run, simulated s per wall s   {:8.1}", self.run)?;
        writeln!(
            f,
            "  ratio run / sim                     {:8.3}",
            self.run / self.sim
        )?;
        writeln!(
            f,
            "  bus overhead per tick               {:8.1} us",
            self.bus_overhead_per_tick_us()
        )?;
        write!(
            f,
            "  yamor run wall time, startup included {:6.2} s",
            self.run_total_wall
        )
    }
}

/// The process benchmark could not run.
#[derive(Debug, thiserror::Error)]
pub enum ProcessBenchError {
    /// The in-process run failed.
    #[error("the in-process run: {0}")]
    Sim(#[from] in_process::SimError),
    /// The multi-process run failed.
    #[error("the multi-process run: {0}")]
    Run(#[from] crate::run::RunError),
}

/// Runs `scenario` once in process and once as processes, in a scratch folder.
pub fn bench_processes(
    scenario: &protocol::scenario::Scenario,
    scenario_file: &std::path::Path,
) -> Result<ProcessBenchReport, ProcessBenchError> {
    let scratch = std::env::temp_dir().join(format!("yamor-bench-{}", crate::run::new_run_id()));
    let hidden = indicatif::ProgressBar::hidden();
    let result = (|| -> Result<ProcessBenchReport, ProcessBenchError> {
        let sim = in_process::run_sim(scenario, None, &scratch.join("sim"), &hidden)?;
        let started = Instant::now();
        let run =
            crate::run::run_processes(scenario, scenario_file, &scratch.join("run"), &hidden)?;
        Ok(ProcessBenchReport {
            ticks: sim.ticks,
            modules: scenario.robot.len(),
            sim: sim.speed_up,
            run: run.summary.speed_up,
            run_total_wall: started.elapsed().as_secs_f64(),
        })
    })();
    let _ = std::fs::remove_dir_all(&scratch);
    result
}

/// Several [`ProcessBenchReport`]s of one scenario, each a sim and a run one after the other:
/// the figures are the median pair's, with the spread beside them (a shared machine's speed
/// changes from minute to minute, and one pair can land on a slow minute).
#[derive(Debug, Clone, PartialEq)]
pub struct ProcessBenchSeries {
    /// Every pair, in the order run.
    pub pairs: Vec<ProcessBenchReport>,
}

/// Median, minimum and maximum of `values` (NaN for none).
pub(super) fn spread(mut values: Vec<f64>) -> (f64, f64, f64) {
    values.sort_by(f64::total_cmp);
    match values.len() {
        0 => (f64::NAN, f64::NAN, f64::NAN),
        n => {
            let median = if n % 2 == 1 {
                values[n / 2]
            } else {
                (values[n / 2 - 1] + values[n / 2]) / 2.0
            };
            (median, values[0], values[n - 1])
        }
    }
}

impl ProcessBenchSeries {
    /// Median, minimum and maximum over the pairs of `figure`.
    pub fn spread(&self, figure: impl Fn(&ProcessBenchReport) -> f64) -> (f64, f64, f64) {
        spread(self.pairs.iter().map(figure).collect())
    }

    /// Processes of the run: the modules, the master and the physics server.
    pub fn processes(&self) -> usize {
        self.pairs.first().map_or(0, |p| p.modules + 2)
    }

    /// The bus's extra wall time per process per tick, us: median, minimum and maximum.
    pub fn per_process_us(&self) -> (f64, f64, f64) {
        let processes = self.processes().max(1) as f64;
        self.spread(|p| p.bus_overhead_per_tick_us() / processes)
    }
}

impl std::fmt::Display for ProcessBenchSeries {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let ticks = self.pairs.first().map_or(0, |p| p.ticks);
        writeln!(
            f,
            "yamor run ({} processes, lockstep) against yamor sim, {} ticks, {} pairs taking \
             turns: median (min-max)",
            self.processes(),
            ticks,
            self.pairs.len()
        )?;
        let line = |f: &mut std::fmt::Formatter<'_>, name: &str, (m, lo, hi): (f64, f64, f64)| {
            writeln!(f, "  {name:<36}{m:8.3}  ({lo:.3}-{hi:.3})")
        };
        line(
            f,
            "yamor sim, simulated s per wall s",
            self.spread(|p| p.sim),
        )?;
        line(
            f,
            "yamor run, simulated s per wall s",
            self.spread(|p| p.run),
        )?;
        line(f, "ratio run / sim", self.spread(|p| p.run / p.sim))?;
        line(
            f,
            "bus overhead per tick, us",
            self.spread(ProcessBenchReport::bus_overhead_per_tick_us),
        )?;
        line(
            f,
            "bus overhead per process per tick, us",
            self.per_process_us(),
        )?;
        let (m, lo, hi) = self.spread(|p| p.run_total_wall);
        write!(
            f,
            "  yamor run wall time, startup included {m:6.2} s  ({lo:.2}-{hi:.2})"
        )
    }
}

/// `pairs` (at least one) of [`bench_processes`], one after the other.
pub fn bench_processes_paired(
    scenario: &protocol::scenario::Scenario,
    scenario_file: &std::path::Path,
    pairs: u32,
) -> Result<ProcessBenchSeries, ProcessBenchError> {
    let pairs = (0..pairs.max(1))
        .map(|_| bench_processes(scenario, scenario_file))
        .collect::<Result<_, _>>()?;
    Ok(ProcessBenchSeries { pairs })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pair(sim: f64, run: f64) -> ProcessBenchReport {
        ProcessBenchReport {
            ticks: 100,
            modules: 13,
            sim,
            run,
            run_total_wall: 1.0,
        }
    }

    #[test]
    fn the_series_reports_the_median_pair_with_its_spread() {
        // One tick is 10 ms: at 50 and 25 simulated s per wall s a tick takes 200 and 400 us.
        let series = ProcessBenchSeries {
            pairs: vec![pair(50.0, 25.0), pair(50.0, 50.0), pair(50.0, 10.0)],
        };
        let (m, lo, hi) = series.spread(ProcessBenchReport::bus_overhead_per_tick_us);
        assert!((m - 200.0).abs() < 1e-9 && lo.abs() < 1e-9 && (hi - 800.0).abs() < 1e-9);
        let (m, ..) = series.per_process_us();
        assert!((m - 200.0 / 15.0).abs() < 1e-9, "{m}");
        assert_eq!(spread(vec![4.0, 1.0, 3.0, 2.0]), (2.5, 1.0, 4.0));
    }
}
