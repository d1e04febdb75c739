//! Every file of a run directory, named once, and the writers of its small TOML records.
//!
//! A run directory (README, "A run directory holds ...") is written by several processes: the
//! launcher writes what was run, the physics server the telemetry, the master the optimisation.
//! Each file's name lives here only; every reader and writer asks [`RunFile::path`].

use crate::atomic::write_whole;
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};

/// One file of a run directory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RunFile {
    /// `run.toml`: what was run, the run id and bus domain, and how the run ended.
    Run,
    /// `scenario.toml`: the resolved scenario every process loads.
    Scenario,
    /// `robot.toml`: the robot file as loaded.
    Robot,
    /// `world.toml`: every physical parameter in force.
    World,
    /// `world.csv`: each change of the world, at its tick.
    WorldChanges,
    /// `clocks.toml`: every module's clock as drawn (rate error, start offset).
    Clocks,
    /// `telemetry.csv`: one row per 10 ms tick.
    Telemetry,
    /// `poses.csv`: every part's world pose at the scenario's pose rate.
    Poses,
    /// `summary.toml`: speeds, timing, late answers, rejected messages.
    Summary,
    /// `faults.csv`: every fault event the physics server saw, with its tick.
    Faults,
    /// `faults.toml`: the fault report (speed before, at and after a failure).
    FaultReport,
    /// `topology.csv`: every topology the master broadcast.
    Topology,
    /// `broadcast.toml`: the master's vectors, resends and acknowledgements.
    Broadcast,
    /// `evaluations.csv`: every fitness evaluation of the optimiser.
    Evaluations,
    /// `iterations.csv`: every Powell iteration.
    Iterations,
    /// `optimization.toml`: the optimisation's outcome.
    Optimization,
    /// `best-robot.toml`: the best gait as a robot file.
    BestRobot,
    /// `master.checkpoint`: the master's state, to resume from after its death.
    MasterCheckpoint,
    /// `master.deaths`: the scheduled master deaths already done.
    MasterDeaths,
    /// `checkpoints/`: each module's learner state (`learner = "distributed"`),
    /// `module-<n>.checkpoint`, to resume from after its death.
    ModuleCheckpoints,
    /// `logs/`: one log per process, and the supervisor's.
    Logs,
    /// `rejected/`: each process's count of the messages it rejected, `<process>.toml`, summed
    /// into `summary.toml` at the end of a run ([`crate::rejections`]).
    Rejected,
}

impl RunFile {
    /// The file's name in the run directory.
    pub const fn name(self) -> &'static str {
        match self {
            RunFile::Run => "run.toml",
            RunFile::Scenario => "scenario.toml",
            RunFile::Robot => "robot.toml",
            RunFile::World => "world.toml",
            RunFile::WorldChanges => "world.csv",
            RunFile::Clocks => "clocks.toml",
            RunFile::Telemetry => "telemetry.csv",
            RunFile::Poses => "poses.csv",
            RunFile::Summary => "summary.toml",
            RunFile::Faults => "faults.csv",
            RunFile::FaultReport => "faults.toml",
            RunFile::Topology => "topology.csv",
            RunFile::Broadcast => "broadcast.toml",
            RunFile::Evaluations => "evaluations.csv",
            RunFile::Iterations => "iterations.csv",
            RunFile::Optimization => "optimization.toml",
            RunFile::BestRobot => "best-robot.toml",
            RunFile::MasterCheckpoint => "master.checkpoint",
            RunFile::MasterDeaths => "master.deaths",
            RunFile::ModuleCheckpoints => "checkpoints",
            RunFile::Logs => "logs",
            RunFile::Rejected => "rejected",
        }
    }

    /// The file in the run directory `dir`.
    pub fn path(self, dir: &Path) -> PathBuf {
        dir.join(self.name())
    }

    /// Writes `value` as this TOML record of `dir`, whole (`atomic::write_whole`).
    pub fn write_toml<T: Serialize + ?Sized>(
        self,
        dir: &Path,
        value: &T,
    ) -> Result<PathBuf, RecordError> {
        let path = self.path(dir);
        let text = toml::to_string_pretty(value).map_err(|source| RecordError::Encode {
            path: path.clone(),
            source,
        })?;
        write_whole(&path, text.as_bytes()).map_err(|source| RecordError::Write {
            path: path.clone(),
            source,
        })?;
        Ok(path)
    }

    /// Reads this TOML record of `dir`.
    pub fn read_toml<T: DeserializeOwned>(self, dir: &Path) -> Result<T, RecordError> {
        let path = self.path(dir);
        let text = std::fs::read_to_string(&path).map_err(|source| RecordError::Read {
            path: path.clone(),
            source,
        })?;
        toml::from_str(&text).map_err(|source| RecordError::Decode { path, source })
    }
}

/// Writing or reading a record of a run directory failed; names the file.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("cannot write {}: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot read {}: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot encode {}: {source}", path.display())]
    Encode {
        path: PathBuf,
        #[source]
        source: toml::ser::Error,
    },
    #[error("{}: {source}", path.display())]
    Decode {
        path: PathBuf,
        #[source]
        source: toml::de::Error,
    },
}

impl RecordError {
    /// The file concerned.
    pub fn path(&self) -> &Path {
        match self {
            RecordError::Write { path, .. }
            | RecordError::Read { path, .. }
            | RecordError::Encode { path, .. }
            | RecordError::Decode { path, .. } => path,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
    struct Record {
        speed: f64,
    }

    #[test]
    fn a_record_written_reads_back_and_a_missing_or_bad_one_names_its_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        let written = RunFile::Summary
            .write_toml(dir.path(), &Record { speed: 0.25 })
            .expect("written");
        assert_eq!(written, dir.path().join("summary.toml"));
        let back: Record = RunFile::Summary.read_toml(dir.path()).expect("read");
        assert_eq!(back, Record { speed: 0.25 });
        let missing = RunFile::Broadcast.read_toml::<Record>(dir.path());
        let e = missing.expect_err("no such file");
        assert!(e.to_string().contains("broadcast.toml"), "{e}");
        std::fs::write(RunFile::Run.path(dir.path()), "speed = 'fast'").expect("written");
        let e = RunFile::Run
            .read_toml::<Record>(dir.path())
            .expect_err("not a number");
        assert!(e.to_string().contains("run.toml"), "{e}");
        assert_eq!(e.path(), dir.path().join("run.toml"));
    }
}
