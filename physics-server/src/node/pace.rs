//! When each tick starts and how long the server waits for its answers: in lockstep at once and
//! up to the scenario's deadline; in real time at k * 10 ms of wall-clock time and never past the
//! tick's end, with the lateness of each start kept for the summary's jitter figures.

use std::time::{Duration, Instant};

/// The clock of a run.
pub(super) struct Pace {
    realtime: bool,
    started: Instant,
    deadline: Duration,
    /// How late each tick started, ms (real time only).
    lateness: Vec<f64>,
}

/// One tick, 10 ms.
const TICK_LENGTH: Duration = Duration::from_millis(10);

impl Pace {
    /// Starts the clock: real time or lockstep with answers awaited up to `deadline`.
    pub fn new(realtime: bool, deadline: Duration) -> Pace {
        Pace {
            realtime,
            started: Instant::now(),
            deadline,
            lateness: Vec::new(),
        }
    }

    /// Waits for tick `k`'s start (real time only); returns until when its answers are awaited.
    pub fn start(&mut self, k: u64) -> Instant {
        if !self.realtime {
            return Instant::now() + self.deadline;
        }
        let due = self.started + TICK_LENGTH * (k as u32);
        let now = Instant::now();
        if now < due {
            std::thread::sleep(due - now);
        }
        let late = Instant::now().saturating_duration_since(due);
        self.lateness.push(late.as_secs_f64() * 1e3);
        due + TICK_LENGTH
    }

    /// Wall-clock seconds since the start.
    pub fn elapsed(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// The median and 99th percentile of the ticks' lateness, ms (real time only).
    pub fn jitter(&mut self) -> Option<(f64, f64)> {
        if self.lateness.is_empty() {
            return None;
        }
        let lateness = &mut self.lateness;
        lateness.sort_by(f64::total_cmp);
        let at = |q: f64| lateness[((lateness.len() - 1) as f64 * q).round() as usize];
        Some((at(0.5), at(0.99)))
    }
}
