//! The master's side of module failures: it learns from the physics server which modules are
//! failed (every tick message carries the set), and when the set changes it broadcasts it as the
//! topology that every module re-routes by (orphaned children couple to their nearest live
//! ancestor), records the change, and lets the optimiser adapt.

use protocol::Robot;
use protocol::fault::{FailedSet, coupling_source};
use protocol::message::Tick;
use protocol::run_files::RunFile;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The failed modules as last broadcast.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FailureWatch {
    known: FailedSet,
}

impl FailureWatch {
    /// The server reports `failed`: returns the new topology to broadcast if it changed.
    pub fn update(&mut self, failed: FailedSet) -> Option<FailedSet> {
        (failed != self.known).then(|| {
            self.known = failed;
            failed
        })
    }

    /// The topology as last broadcast.
    pub fn known(&self) -> FailedSet {
        self.known
    }
}

/// `topology.csv` in the run directory: one row per re-routing, with the modules whose coupling
/// changed.
pub struct TopologyLog {
    path: PathBuf,
    file: Option<std::fs::File>,
    before: FailedSet,
}

impl TopologyLog {
    /// Records into `dir/topology.csv` (created at the first change, appended to if it exists).
    pub fn new(dir: &Path) -> TopologyLog {
        TopologyLog {
            path: RunFile::Topology.path(dir),
            file: None,
            before: FailedSet::NONE,
        }
    }

    /// The topology became `failed` at tick `tick`.
    pub fn record(&mut self, tick: Tick, failed: FailedSet, robot: &Robot) -> std::io::Result<()> {
        let name = |m: Option<usize>| m.map_or("none".to_string(), |m| robot.modules[m].id.clone());
        let failed_ids: Vec<String> = failed.iter().map(|m| name(Some(m))).collect();
        let rerouted: Vec<String> = (0..robot.len())
            .filter(|&m| !failed.contains(m))
            .filter_map(|m| {
                let (old, new) = (
                    coupling_source(robot, m, self.before),
                    coupling_source(robot, m, failed),
                );
                (old != new).then(|| format!("{}->{}", robot.modules[m].id, name(new)))
            })
            .collect();
        tracing::warn!(tick, failed = ?failed_ids, rerouted = ?rerouted, "topology sent");
        if self.file.is_none() {
            // Appended to: a restarted master goes on with its predecessor's file.
            let mut file = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(&self.path)?;
            if file.metadata()?.len() == 0 {
                writeln!(file, "tick,time_s,failed,rerouted")?;
            }
            self.file = Some(file);
        }
        if let Some(file) = self.file.as_mut() {
            let row = format!(
                "{tick},{},{},{}",
                tick as f64 * protocol::units::TICK,
                failed_ids.join(" "),
                rerouted.join(" ")
            );
            protocol::atomic::append_row(file, &row)?;
        }
        self.before = failed;
        Ok(())
    }
}
