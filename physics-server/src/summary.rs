//! The summary of a run, as written to `summary.toml` by `yamor sim` and the physics server.

use protocol::rejections::Rejections;
use protocol::run_files::{RecordError, RunFile};
use protocol::units::TICK;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What a run measured, as written to `summary.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Summary {
    /// The robot's name.
    pub robot: String,
    /// Seed of the oscillators' initial states.
    pub seed: u64,
    /// Ticks run.
    pub ticks: u64,
    /// Simulated time, s.
    pub duration: f64,
    /// Root displacement along the world x axis (the robot's initial heading) over the run,
    /// divided by its duration, m/s.
    pub mean_forward_speed: f64,
    /// The same over the second half of the run, after the CPG has locked, m/s.
    pub settled_forward_speed: f64,
    /// Distance between the root's start and end points in the ground plane over the duration,
    /// m/s (the paper's fitness measure, over the whole run).
    pub ground_speed: f64,
    /// Root position in the ground plane at the start, m.
    pub start: [f64; 2],
    /// Root position in the ground plane at the end, m.
    pub end: [f64; 2],
    /// Wall-clock time of the run, s.
    pub wall_seconds: f64,
    /// Simulated seconds per wall-clock second.
    pub speed_up: f64,
    /// Answers that missed their tick's deadline (multi-process runs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub late_answers: Option<u64>,
    /// Messages rejected by every process of the run: a wrong protocol version, run id or
    /// sender, a malformed payload, a parameter out of range, a non-finite state (the sum of
    /// [`Summary::rejected`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rejected_messages: Option<u64>,
    /// Lockstep participants that stopped answering and were no longer waited for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dropped_participants: Option<Vec<String>>,
    /// Real-time mode: median lateness of tick starts against the wall clock, ms.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tick_jitter_p50_ms: Option<f64>,
    /// Real-time mode: 99th percentile of tick start lateness, ms.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tick_jitter_p99_ms: Option<f64>,
    /// The `[rejected]` table: messages rejected per process (`physics-server`, `master`,
    /// `module-<n>`), as each reported it (`protocol::rejections`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rejected: Option<Rejections>,
}

/// Where the root was during a run, for [`Summary::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Track {
    /// Root position at the start, m.
    pub start: [f64; 3],
    /// Root position at the start of the second half, m.
    pub half: [f64; 3],
    /// Root position at the end, m.
    pub end: [f64; 3],
}

/// The root's position at the start of every tick, kept to make the [`Track`] of a run however
/// long it turns out to be (an optimisation may end the run early).
#[derive(Debug, Clone, Default)]
pub struct TrackRecorder {
    positions: Vec<[f64; 3]>,
}

impl TrackRecorder {
    /// Records the root's position at the start of the next tick, m.
    pub fn push(&mut self, position: [f64; 3]) {
        self.positions.push(position);
    }

    /// The track of the ticks recorded, ending at `end` (the position after the last tick), m:
    /// the second half starts at tick `ticks / 2`.
    pub fn track(&self, end: [f64; 3]) -> Track {
        let start = self.positions.first().copied().unwrap_or(end);
        let half = self
            .positions
            .get(self.positions.len() / 2)
            .copied()
            .unwrap_or(end);
        Track { start, half, end }
    }
}

impl Summary {
    /// The summary of `ticks` ticks of `robot` with `seed` that took `wall_seconds`.
    pub fn new(robot: &str, seed: u64, ticks: u64, track: Track, wall_seconds: f64) -> Summary {
        let Track { start, half, end } = track;
        let simulated = ticks as f64 * TICK;
        let second_half = (simulated - (ticks / 2) as f64 * TICK).max(TICK);
        // A run stopped before its first tick moved nowhere.
        let per = |d: f64, t: f64| if t > 0.0 { d / t } else { 0.0 };
        Summary {
            robot: robot.to_string(),
            seed,
            ticks,
            duration: simulated,
            mean_forward_speed: per(end[0] - start[0], simulated),
            settled_forward_speed: per(end[0] - half[0], second_half),
            ground_speed: per((end[0] - start[0]).hypot(end[1] - start[1]), simulated),
            start: [start[0], start[1]],
            end: [end[0], end[1]],
            wall_seconds,
            speed_up: per(simulated, wall_seconds),
            late_answers: None,
            rejected_messages: None,
            dropped_participants: None,
            tick_jitter_p50_ms: None,
            tick_jitter_p99_ms: None,
            rejected: None,
        }
    }

    /// The summary with every process's rejected messages: the `[rejected]` table, and
    /// `rejected_messages` their sum.
    pub fn with_rejections(mut self, rejected: Rejections) -> Summary {
        self.rejected_messages = Some(rejected.values().sum());
        self.rejected = Some(rejected);
        self
    }

    /// Writes `summary.toml` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), RecordError> {
        RunFile::Summary.write_toml(dir, self).map(|_| ())
    }

    /// Reads `summary.toml` from `dir`.
    pub fn read(dir: &Path) -> Result<Summary, RecordError> {
        RunFile::Summary.read_toml(dir)
    }
}
