//! The per-tick telemetry record and its CSV file.

use crate::csv_rows::{CsvRows, CutBack};
use protocol::Robot;
use protocol::message::Tick;
use protocol::pose::Pose;
use std::io;

/// One tick's record. Angles and targets per module, oscillator states for modules that run one.
#[derive(Debug, Clone, PartialEq)]
pub struct TelemetryRow {
    /// The tick.
    pub tick: Tick,
    /// Simulated time at the tick's start, s.
    pub time: f64,
    /// Root module pose at the tick's start.
    pub root: Pose,
    /// Servo target of each module during the tick, rad.
    pub targets: Vec<f64>,
    /// Joint angle of each module at the tick's start, rad.
    pub angles: Vec<f64>,
    /// Oscillator x of each module at the tick's start, rad (0 for rigid relays).
    pub x: Vec<f64>,
    /// Oscillator v of each module at the tick's start, rad (0 for rigid relays).
    pub v: Vec<f64>,
    /// World pose of every part's box centre at the tick's start, two per module (body, lever);
    /// see [`crate::RobotWorld::part_poses`].
    pub parts: Vec<Pose>,
    /// Age of the parent state each module used this tick, ticks (u32::MAX: none yet, or no
    /// parent).
    pub parent_age: Vec<u32>,
    /// The world changes applied at this tick's start (not a telemetry column: they go to
    /// `world.csv`, see [`crate::records::TickRecords`]).
    pub world_changes: Vec<protocol::scenario::WorldChange>,
}

impl TelemetryRow {
    /// An empty row sized for `robot`.
    pub fn new(robot: &Robot) -> TelemetryRow {
        let n = robot.len();
        TelemetryRow {
            tick: 0,
            time: 0.0,
            root: Pose::default(),
            targets: vec![0.0; n],
            angles: vec![0.0; n],
            x: vec![0.0; n],
            v: vec![0.0; n],
            parts: vec![Pose::default(); 2 * n],
            parent_age: vec![u32::MAX; n],
            world_changes: Vec::new(),
        }
    }
}

/// Flush the file every this many rows (0.1 s of simulated time), so a killed run keeps its record.
const FLUSH_EVERY: u64 = 10;

/// Writes telemetry rows as CSV: `t`, the root position and orientation, then per module
/// `<id>.target` and `<id>.angle`, then per oscillating module `<id>.x` and `<id>.v`, then per
/// module with a parent `<id>.parent_age`: the age of the parent state it used, in ticks (empty
/// until it has received one).
/// Numbers are written in Rust's shortest round-trip form, so equal files mean bit-equal runs.
pub struct TelemetryWriter<W: CutBack> {
    csv: CsvRows<W>,
    oscillators: Vec<usize>,
    children: Vec<usize>,
}

impl<W: CutBack> TelemetryWriter<W> {
    /// Writes the header for `robot`.
    pub fn new(out: W, robot: &Robot) -> io::Result<Self> {
        let oscillators: Vec<usize> = (0..robot.len())
            .filter(|&i| robot.modules[i].has_oscillator())
            .collect();
        let mut header = String::from("t,root_x,root_y,root_z,root_qx,root_qy,root_qz,root_qw");
        for m in &robot.modules {
            header.push_str(&format!(",{id}.target,{id}.angle", id = m.id));
        }
        for &i in &oscillators {
            header.push_str(&format!(",{id}.x,{id}.v", id = robot.modules[i].id));
        }
        let children: Vec<usize> = (0..robot.len())
            .filter(|&i| robot.modules[i].parent().is_some())
            .collect();
        for &i in &children {
            header.push_str(&format!(",{}.parent_age", robot.modules[i].id));
        }
        Ok(TelemetryWriter {
            csv: CsvRows::new(out, &header, FLUSH_EVERY)?,
            oscillators,
            children,
        })
    }

    /// Appends one row.
    pub fn write(&mut self, row: &TelemetryRow) -> io::Result<()> {
        use std::fmt::Write as _;
        let line = self.csv.start();
        let p = row.root.position;
        let q = row.root.orientation;
        let _ = write!(
            line,
            "{},{},{},{},{},{},{},{}",
            row.time, p[0], p[1], p[2], q[0], q[1], q[2], q[3]
        );
        for (t, a) in row.targets.iter().zip(&row.angles) {
            let _ = write!(line, ",{t},{a}");
        }
        for &i in &self.oscillators {
            let _ = write!(line, ",{},{}", row.x[i], row.v[i]);
        }
        for &i in &self.children {
            match row.parent_age[i] {
                u32::MAX => line.push(','),
                age => {
                    let _ = write!(line, ",{age}");
                }
            }
        }
        self.csv.end()
    }

    /// Flushes and returns the writer.
    pub fn finish(self) -> io::Result<W> {
        self.csv.finish()
    }
}
