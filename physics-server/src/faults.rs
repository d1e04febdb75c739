//! What the physics server records about faults: `faults.csv` in the run directory, one row per
//! event (a module's death detected, a module rejoining, the master gone or back), with its tick.
//! The file is created at the first event and flushed at every row.

use protocol::bus::{BusDomain, SENDER_MASTER, remove_dead_nodes};
use protocol::message::Tick;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// How a death was noticed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Detection {
    /// iceoryx2 reported the process's node dead (its resources were removed).
    DeadNode,
    /// It missed [`crate::node::MAX_MISSES`] deadlines in a row.
    MissedDeadlines,
    /// The scenario scheduled it (the in-process runner, which has no processes).
    Scheduled,
}

impl Detection {
    fn name(self) -> &'static str {
        match self {
            Detection::DeadNode => "dead node",
            Detection::MissedDeadlines => "missed deadlines",
            Detection::Scheduled => "scheduled",
        }
    }
}

/// One fault event.
#[derive(Debug, Clone, PartialEq)]
pub enum FaultEvent {
    /// A module was found dead and removed from the barrier.
    ModuleFailed { module: usize, how: Detection },
    /// A module answers again: a new process took its place.
    ModuleRejoined { module: usize },
    /// The master is gone (it is started again and resumes).
    MasterGone { how: Detection },
    /// The master answers again.
    MasterBack,
}

/// The server's fault records.
pub struct FaultLog {
    path: PathBuf,
    file: Option<File>,
    /// Every event so far, with its tick.
    pub events: Vec<(Tick, FaultEvent)>,
}

impl FaultLog {
    /// Records into `dir/faults.csv`.
    pub fn new(dir: &Path) -> FaultLog {
        FaultLog {
            path: dir.join("faults.csv"),
            file: None,
            events: Vec::new(),
        }
    }

    /// Records `event` at tick `tick`; `names` gives the module ids.
    pub fn record(
        &mut self,
        tick: Tick,
        event: FaultEvent,
        names: &[String],
    ) -> Result<(), std::io::Error> {
        let name = |m: usize| names.get(m).cloned().unwrap_or_else(|| m.to_string());
        let (what, who, how) = match &event {
            FaultEvent::ModuleFailed { module, how } => ("failed", name(*module), how.name()),
            FaultEvent::ModuleRejoined { module } => ("rejoined", name(*module), ""),
            FaultEvent::MasterGone { how } => ("failed", "master".to_string(), how.name()),
            FaultEvent::MasterBack => ("rejoined", "master".to_string(), ""),
        };
        tracing::warn!(tick, who, what, how, "fault event");
        if self.file.is_none() {
            let mut file = File::create(&self.path)?;
            writeln!(file, "tick,time_s,event,module,detected_by")?;
            self.file = Some(file);
        }
        if let Some(file) = self.file.as_mut() {
            writeln!(
                file,
                "{tick},{},{what},{who},{how}",
                tick as f64 * protocol::units::TICK
            )?;
            file.flush()?;
        }
        self.events.push((tick, event));
        Ok(())
    }

    /// The file written to.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// The participants whose processes died, by their senders (module index or
/// [`SENDER_MASTER`]), after removing their stale iceoryx2 resources.
pub fn dead_participants(domain: &BusDomain) -> Vec<u32> {
    match remove_dead_nodes(domain) {
        Ok(names) => names
            .iter()
            .filter_map(|name| match name.as_str() {
                "master" => Some(SENDER_MASTER),
                other => other.strip_prefix("module-")?.parse().ok(),
            })
            .collect(),
        Err(e) => {
            tracing::warn!("cannot look for dead nodes: {e}");
            Vec::new()
        }
    }
}
