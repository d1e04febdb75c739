//! What wakes the supervisor: a child's exit (SIGCHLD), an interrupt (SIGINT, SIGTERM or a
//! [`StopHandle`]), or a deadline. It never spins: between wake-ups it sleeps in the runtime.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;
use tokio::signal::unix::{Signal, SignalKind, signal};
use tokio::sync::Notify;
use tokio::time::{Instant, sleep_until};

/// Longest sleep without looking at the children (SIGCHLD is the real wake-up; this only bounds
/// the harm of a lost one).
const POLL: Duration = Duration::from_millis(500);

/// Interrupts a running [`super::supervise_with`] from another thread, like a Ctrl-C: the first
/// call asks the Clock to end the run, a second one hurries the stop ladder to SIGKILL.
#[derive(Debug, Clone, Default)]
pub struct StopHandle(Arc<StopInner>);

#[derive(Debug, Default)]
struct StopInner {
    count: AtomicU64,
    notify: Notify,
}

impl StopHandle {
    pub fn new() -> StopHandle {
        StopHandle::default()
    }

    /// Interrupts the run (once per call).
    pub fn stop(&self) {
        self.0.count.fetch_add(1, Ordering::SeqCst);
        self.0.notify.notify_one();
    }
}

/// Why the supervisor woke.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Wake {
    /// A child may have exited (or nothing happened): look again.
    Child,
    /// An interrupt: `Some(signal)` from the OS, `None` from a [`StopHandle`].
    Interrupt(Option<i32>),
    /// The deadline (or the poll interval) passed.
    Deadline,
}

pub(super) struct Wakers {
    chld: Signal,
    int: Signal,
    term: Signal,
    stop: StopHandle,
    seen: u64,
    pending: u64,
}

impl Wakers {
    /// Listens from now on; must be made before the first spawn. Installs the process-wide
    /// SIGINT and SIGTERM handlers (they stay installed after the run, as with any tokio signal).
    pub fn new(stop: StopHandle) -> std::io::Result<Wakers> {
        Ok(Wakers {
            chld: signal(SignalKind::child())?,
            int: signal(SignalKind::interrupt())?,
            term: signal(SignalKind::terminate())?,
            stop,
            seen: 0,
            pending: 0,
        })
    }

    /// Sleeps until something happens or `deadline` (at most [`POLL`]).
    pub async fn next(&mut self, deadline: Instant) -> Wake {
        self.take_stops();
        if self.pending > 0 {
            self.pending -= 1;
            return Wake::Interrupt(None);
        }
        let until = deadline.min(Instant::now() + POLL);
        tokio::select! {
            biased;
            Some(()) = self.int.recv() => Wake::Interrupt(Some(libc::SIGINT)),
            Some(()) = self.term.recv() => Wake::Interrupt(Some(libc::SIGTERM)),
            () = self.stop.0.notify.notified() => {
                // The permit of a stop already counted above wakes for nothing: look again.
                self.take_stops();
                if self.pending > 0 {
                    self.pending -= 1;
                    Wake::Interrupt(None)
                } else {
                    Wake::Child
                }
            }
            Some(()) = self.chld.recv() => Wake::Child,
            () = sleep_until(until) => Wake::Deadline,
        }
    }

    fn take_stops(&mut self) {
        let count = self.stop.0.count.load(Ordering::SeqCst);
        self.pending += count.saturating_sub(self.seen);
        self.seen = count;
    }
}
