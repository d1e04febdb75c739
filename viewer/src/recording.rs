//! A run's recorded motion: the robot's parts (from `robot.toml`) and their poses over time (from
//! `poses.csv`, see `physics_server::poses`) and the ground (`world.toml`, `world.csv`, see
//! [`crate::ground`]), read back for rendering and export.

use crate::error::ViewerError;
use crate::ground::Ground;
use protocol::Robot;
use protocol::geometry::{self, Part};
use protocol::pose::Pose;
use protocol::run_files::RunFile;
use std::path::Path;

/// One drawable part: a box of a module's body or lever.
#[derive(Debug, Clone, PartialEq)]
pub struct PartBox {
    /// Index of the module in the robot.
    pub module: usize,
    /// The module's id.
    pub id: String,
    /// Body or lever.
    pub part: Part,
    /// Half extents of the box along its own axes, m.
    pub half_extents: [f64; 3],
    /// Whether the module is rigid (joint held, no oscillation): drawn dark; oscillating modules
    /// are drawn light.
    pub rigid: bool,
}

/// The poses of every part at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Simulated time, s.
    pub time: f64,
    /// World pose of each part's box centre, in [`Recording::parts`] order.
    pub poses: Vec<Pose>,
}

/// A robot's recorded motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The robot's name.
    pub robot: String,
    /// Every part, two per module (body, lever) in module order; part 0 is the root's body.
    pub parts: Vec<PartBox>,
    /// The recorded frames, in time order.
    pub frames: Vec<Frame>,
    /// The ground (from `world.toml` and `world.csv`; flat and level without them).
    pub ground: Ground,
}

/// The parts of `robot`, two per module, as `poses.csv` lists them.
pub fn parts_of(robot: &Robot) -> Vec<PartBox> {
    let mut parts = Vec::with_capacity(2 * robot.len());
    for (i, m) in robot.modules.iter().enumerate() {
        for part in [Part::Body, Part::Lever] {
            let h = geometry::part_half_extents(part);
            parts.push(PartBox {
                module: i,
                id: m.id.clone(),
                part,
                half_extents: [h.x, h.y, h.z],
                rigid: m.role == protocol::Role::Rigid,
            });
        }
    }
    parts
}

/// The name of a part in file headers.
pub fn part_name(part: Part) -> &'static str {
    match part {
        Part::Body => "body",
        Part::Lever => "lever",
    }
}

impl Recording {
    /// Reads `robot.toml` and `poses.csv` of a run directory.
    pub fn load(run_dir: &Path) -> Result<Recording, ViewerError> {
        let robot_path = RunFile::Robot.path(run_dir);
        let robot = Robot::load(&robot_path).map_err(|e| ViewerError::File {
            path: robot_path.clone(),
            problem: e.to_string(),
        })?;
        let path = RunFile::Poses.path(run_dir);
        let text = std::fs::read_to_string(&path).map_err(|e| ViewerError::File {
            path: path.clone(),
            problem: format!("{e} (runs record poses since the pose_rate scenario field)"),
        })?;
        let mut recording = Recording::from_csv(&robot, &text, &path)?;
        let ground = Ground::load(run_dir, |t| recording.root(recording.frame_at(t)))?;
        recording.ground = ground;
        Ok(recording)
    }

    /// Parses `poses.csv` text for `robot`; `path` names the file in errors.
    pub fn from_csv(robot: &Robot, text: &str, path: &Path) -> Result<Recording, ViewerError> {
        let parts = parts_of(robot);
        let bad = |line: usize, problem: String| ViewerError::Line {
            path: path.to_path_buf(),
            line,
            problem,
        };
        let mut lines = text.lines();
        let header = lines.next().ok_or_else(|| bad(1, "empty file".into()))?;
        let mut expected = vec!["t".to_string()];
        for p in &parts {
            for field in ["x", "y", "z", "qx", "qy", "qz", "qw"] {
                expected.push(format!("{}.{}.{field}", p.id, part_name(p.part)));
            }
        }
        let columns: Vec<&str> = header.split(',').collect();
        if columns.len() != expected.len() {
            return Err(bad(
                1,
                format!(
                    "{} columns, the robot's {} parts need {}",
                    columns.len(),
                    parts.len(),
                    expected.len()
                ),
            ));
        }
        for (have, want) in columns.iter().zip(&expected) {
            if have != want {
                return Err(bad(1, format!("column '{have}' where '{want}' belongs")));
            }
        }
        let mut frames = Vec::new();
        for (n, line) in lines.enumerate() {
            let number = n + 2;
            if line.trim().is_empty() {
                continue;
            }
            let mut values = Vec::with_capacity(expected.len());
            for (k, field) in line.split(',').enumerate() {
                let v: f64 = field.trim().parse().map_err(|_| {
                    let column = expected.get(k).map_or("(extra)", String::as_str);
                    bad(
                        number,
                        format!("column '{column}': '{field}' is not a number"),
                    )
                })?;
                if !v.is_finite() {
                    return Err(bad(number, format!("column '{}': not finite", expected[k])));
                }
                values.push(v);
            }
            if values.len() != expected.len() {
                return Err(bad(
                    number,
                    format!("{} values, expected {}", values.len(), expected.len()),
                ));
            }
            let poses = values[1..]
                .chunks_exact(7)
                .map(|c| Pose {
                    position: [c[0], c[1], c[2]],
                    orientation: [c[3], c[4], c[5], c[6]],
                })
                .collect();
            frames.push(Frame {
                time: values[0],
                poses,
            });
        }
        if frames.is_empty() {
            return Err(bad(2, "no pose rows".into()));
        }
        Ok(Recording {
            robot: robot.name.clone(),
            parts,
            frames,
            ground: Ground::flat(),
        })
    }

    /// Time of the first and the last frame, s.
    pub fn span(&self) -> (f64, f64) {
        let first = self.frames.first().map_or(0.0, |f| f.time);
        let last = self.frames.last().map_or(0.0, |f| f.time);
        (first, last)
    }

    /// Index of the frame shown at time `t`, s: the last one recorded at or before `t` (the first
    /// one before the recording starts).
    pub fn frame_at(&self, t: f64) -> usize {
        // A small tolerance so that t = k / rate lands on frame k despite rounding.
        let after = self.frames.partition_point(|f| f.time <= t + 1e-9);
        after.saturating_sub(1)
    }

    /// Position of the root's body box centre in a frame, m.
    pub fn root(&self, frame: usize) -> [f64; 3] {
        self.frames
            .get(frame)
            .and_then(|f| f.poses.first())
            .map_or([0.0; 3], |p| p.position)
    }

    /// Ground-plane speed of the root at a frame, m/s: the distance its body box centre moved in
    /// the ground plane over the preceding `window` s (or since the start), divided by that time.
    pub fn root_speed(&self, frame: usize, window: f64) -> f64 {
        let Some(now) = self.frames.get(frame) else {
            return 0.0;
        };
        let start = self.frame_at(now.time - window);
        let then = &self.frames[start];
        let dt = now.time - then.time;
        if dt <= 0.0 {
            return 0.0;
        }
        let (a, b) = (self.root(start), self.root(frame));
        (b[0] - a[0]).hypot(b[1] - a[1]) / dt
    }
}
