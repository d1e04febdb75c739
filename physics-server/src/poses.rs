//! The pose record of a run: `poses.csv`, the world pose of every module part at a fixed rate.
//!
//! ```text
//! t,<id>.body.x,<id>.body.y,<id>.body.z,<id>.body.qx,<id>.body.qy,<id>.body.qz,<id>.body.qw,
//!   <id>.lever.x,...,<id>.lever.qw, (then the next module)
//! ```
//!
//! One row every `interval` ticks (the scenario's `pose_rate`, default 25 Hz: every 4th tick),
//! starting with tick 0. `t` is the tick's start, s; each part's position is the centre of its
//! box, m, in the world frame (`z` up, ground at `z = 0`); its orientation the unit quaternion
//! `[x, y, z, w]` that turns the part's frame into the world frame. The box of a part is
//! `protocol::geometry::part_half_extents(part)` about that centre, its `x` along the module (the
//! body from its back face to the hinge, the lever from the hinge to its front face), `y` the
//! hinge axis. Numbers are the physics engine's f32 values in Rust's shortest round-trip form, so
//! equal files mean bit-equal runs.

use crate::csv_rows::{CsvRows, CutBack};
use crate::telemetry::TelemetryRow;
use protocol::Robot;
use protocol::message::Tick;
use std::io;

/// The name of a part in the `poses.csv` header.
pub const PART_NAMES: [&str; 2] = ["body", "lever"];

/// The seven columns of one part after its `<id>.<part>.` prefix.
pub const POSE_FIELDS: [&str; 7] = ["x", "y", "z", "qx", "qy", "qz", "qw"];

/// Flush the file every this many rows, so a killed run keeps its record.
const FLUSH_EVERY: u64 = 5;

/// Writes `poses.csv`: every `interval`-th tick's part poses.
pub struct PoseWriter<W: CutBack> {
    csv: CsvRows<W>,
    interval: Tick,
}

impl<W: CutBack> PoseWriter<W> {
    /// Writes the header for `robot`; rows will be written every `interval` ticks (at least 1).
    pub fn new(out: W, robot: &Robot, interval: Tick) -> io::Result<Self> {
        let mut header = String::from("t");
        for m in &robot.modules {
            for part in PART_NAMES {
                for field in POSE_FIELDS {
                    header.push_str(&format!(",{}.{part}.{field}", m.id));
                }
            }
        }
        Ok(PoseWriter {
            csv: CsvRows::new(out, &header, FLUSH_EVERY)?,
            interval: interval.max(1),
        })
    }

    /// Appends the row's part poses if its tick is a recorded one.
    pub fn write(&mut self, row: &TelemetryRow) -> io::Result<()> {
        use std::fmt::Write as _;
        if !row.tick.is_multiple_of(self.interval) {
            return Ok(());
        }
        let line = self.csv.start();
        let _ = write!(line, "{}", row.time);
        for pose in &row.parts {
            // The engine works in f32: its values print shorter and exactly as f32.
            for v in pose.position.iter().chain(&pose.orientation) {
                let _ = write!(line, ",{}", *v as f32);
            }
        }
        self.csv.end()
    }

    /// Flushes and returns the writer.
    pub fn finish(self) -> io::Result<W> {
        self.csv.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ServerCore, WorldConfig};

    const BENT: &str = "name = \"bent\"\n[[module]]\nid = \"a\"\nenergy = 0.2\n[[module]]\nid = \"b\"\n\
                        parent = \"a\"\nface = \"lever_front\"\nangle = 0.6\nenergy = 0.2\nphase = 0.0\n";

    #[test]
    fn each_part_is_recorded_where_its_box_is_its_module_frame_composed_with_the_part_offset() {
        let robot = Robot::from_toml(BENT, None).expect("valid");
        let mut core = ServerCore::new(&robot, &WorldConfig::default()).expect("builds");
        let row = core.begin_tick().clone();
        let half = protocol::geometry::BODY_LENGTH / 2.0;
        for m in 0..robot.len() {
            let frame = core.world().module_pose(m).expect("module");
            let body = frame.rotate([-half, 0.0, 0.0]);
            let angle = robot.modules[m].angle;
            // The lever box centre: half a lever length along the lever's x, turned by the joint.
            let lever = frame.rotate([half * angle.cos(), 0.0, -half * angle.sin()]);
            for (pose, offset) in [(row.parts[2 * m], body), (row.parts[2 * m + 1], lever)] {
                for ((got, at), off) in pose.position.iter().zip(frame.position).zip(offset) {
                    assert!((got - (at + off)).abs() < 1e-5, "module {m}: {pose:?}");
                }
            }
        }
        // The body box of b turns with a's lever: a's lever and b's body share one orientation.
        let (lever_a, body_b) = (row.parts[1].orientation, row.parts[2].orientation);
        let same = (0..4).map(|k| lever_a[k] * body_b[k]).sum::<f64>().abs();
        assert!((same - 1.0).abs() < 1e-5, "{lever_a:?} {body_b:?}");
    }

    #[test]
    fn poses_are_written_on_every_interval_th_tick_from_tick_0() {
        let robot = Robot::from_toml(BENT, None).expect("valid");
        let mut core = ServerCore::new(&robot, &WorldConfig::default()).expect("builds");
        let mut writer = PoseWriter::new(Vec::new(), &robot, 4).expect("header");
        for _ in 0..10 {
            core.begin_tick();
            writer.write(core.row()).expect("in memory");
            core.finish_tick();
        }
        let text = String::from_utf8(writer.finish().expect("flush")).expect("utf-8");
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 1 + 3, "ticks 0, 4 and 8");
        assert!(lines[0].starts_with("t,a.body.x,a.body.y,a.body.z,a.body.qx"));
        assert_eq!(lines[0].split(',').count(), 1 + 2 * 2 * 7);
        let times: Vec<&str> = lines[1..]
            .iter()
            .map(|l| &l[..l.find(',').unwrap_or(0)])
            .collect();
        assert_eq!(times, ["0", "0.04", "0.08"]);
    }
}
