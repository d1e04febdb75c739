//! What the physics server records about faults: `faults.csv` in the run directory, one row per
//! event (a module's death detected, a module rejoining, the master gone or back), with its tick.
//! The file is created at the first event and flushed at every row.

use protocol::bus::{BusDomain, ListedNode, NodeLiveness, list_nodes};
use protocol::message::Tick;
use protocol::names::{ProcessName, Sender};
use protocol::run_files::RunFile;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// How a death was noticed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Detection {
    /// iceoryx2 reported the process's node dead (its resources were removed).
    DeadNode,
    /// The process's node is gone from the domain: another process removed the dead node first.
    NodeRemoved,
    /// A new process of the participant said hello: the one waited for is gone.
    Replaced,
    /// It missed [`crate::node::MAX_MISSES`] deadlines in a row.
    MissedDeadlines,
    /// The scenario scheduled it (the in-process runner, which has no processes).
    Scheduled,
}

impl Detection {
    fn name(self) -> &'static str {
        match self {
            Detection::DeadNode => "dead node",
            Detection::NodeRemoved => "node removed",
            Detection::Replaced => "new process",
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
            path: RunFile::Faults.path(dir),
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

/// The participant (a module or the master) a node name stands for.
fn sender_of(name: &str) -> Option<Sender> {
    match ProcessName::parse(name)? {
        ProcessName::PhysicsServer => None,
        process => Some(process.sender()),
    }
}

/// Which of the `awaited` participants (senders that have not answered the tick yet) are dead,
/// given the domain's node listing, and how that shows:
///
/// - a node of theirs is listed dead ([`Detection::DeadNode`]; whoever removes it afterwards);
/// - no node of theirs is listed at all ([`Detection::NodeRemoved`]): their process died and
///   another process removed its node first. Every participant has a node while it is waited
///   for (it said hello before, and a restarted one is waited for only after its hello), so a
///   missing node is a death. Not concluded while the listing holds a node it cannot name.
///
/// Both rules together make the detection independent of who cleans up dead nodes.
pub fn dead_among(nodes: &[ListedNode], awaited: &[Sender]) -> Vec<(Sender, Detection)> {
    let named = |s: Sender, liveness: NodeLiveness| {
        nodes
            .iter()
            .any(|n| n.liveness == liveness && n.name.as_deref().and_then(sender_of) == Some(s))
    };
    let all_named = nodes
        .iter()
        .all(|n| n.name.is_some() && n.liveness != NodeLiveness::Unknown);
    let mut dead = Vec::new();
    for &s in awaited {
        if named(s, NodeLiveness::Dead) {
            dead.push((s, Detection::DeadNode));
        } else if all_named && !named(s, NodeLiveness::Alive) {
            dead.push((s, Detection::NodeRemoved));
        }
    }
    dead
}

/// [`dead_among`] the nodes of `domain`, after removing the stale resources of the dead ones
/// (the physics server is the only process that removes them; `protocol::bus::Bus::open`).
pub fn dead_participants(domain: &BusDomain, awaited: &[Sender]) -> Vec<(Sender, Detection)> {
    match list_nodes(domain, true) {
        Ok(nodes) => dead_among(&nodes, awaited),
        Err(e) => {
            tracing::warn!("cannot look for dead nodes: {e}");
            Vec::new()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(name: &str, liveness: NodeLiveness) -> ListedNode {
        ListedNode {
            name: Some(name.into()),
            liveness,
        }
    }

    #[test]
    fn a_participant_whose_dead_node_another_process_removed_is_dead_all_the_same() {
        // module-3 died and a restarted process of module-5 removed its node before the server
        // looked: the listing no longer has it.
        let nodes = [
            node("physics-server", NodeLiveness::Alive),
            node("master", NodeLiveness::Alive),
            node("module-5", NodeLiveness::Alive),
        ];
        assert_eq!(
            dead_among(&nodes, &[Sender::Module(3), Sender::Module(5)]),
            vec![(Sender::Module(3), Detection::NodeRemoved)]
        );
    }

    #[test]
    fn a_dead_node_is_dead_and_an_unreadable_listing_concludes_nothing_from_absence() {
        let mut nodes = vec![
            node("master", NodeLiveness::Dead),
            node("module-1", NodeLiveness::Alive),
        ];
        assert_eq!(
            dead_among(
                &nodes,
                &[Sender::Master, Sender::Module(1), Sender::Module(2)]
            ),
            vec![
                (Sender::Master, Detection::DeadNode),
                (Sender::Module(2), Detection::NodeRemoved)
            ]
        );
        nodes.push(ListedNode {
            name: None,
            liveness: NodeLiveness::Unknown,
        });
        assert_eq!(
            dead_among(&nodes, &[Sender::Master, Sender::Module(2)]),
            vec![(Sender::Master, Detection::DeadNode)]
        );
    }
}
