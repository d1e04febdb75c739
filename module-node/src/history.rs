//! What the bus keeps for a restarted module: the newest topology, the newest state of each
//! ancestor and the newest vector sent before its start tick, as iceoryx2's history gives them
//! to a process that subscribes then. Both runners hand it to the restarted module's fresh
//! [`ModuleInbox`] through [`BusHistory::fresh_inbox`]: the in-process runner
//! ([`crate::CpgNetwork::restart`]) from the latest messages it saw, the module process from
//! what it received before its start tick.

use crate::inbox::{MasterMessage, ModuleInbox, ancestors};
use protocol::fault::FailedSet;
use protocol::link::LinkPlan;
use protocol::message::{StateMessage, Tick};
use protocol::{ModuleIndex, Robot};

/// The newest message of each source, with the tick it was sent in.
#[derive(Debug, Clone, Default)]
pub struct BusHistory {
    states: Vec<(ModuleIndex, Tick, StateMessage)>,
    vector: Option<(Tick, MasterMessage)>,
    topology: Option<(Tick, FailedSet)>,
}

impl BusHistory {
    /// Keeps `state` of ancestor `from`, sent at `sent`, unless a newer one is kept.
    pub fn keep_state(&mut self, from: ModuleIndex, sent: Tick, state: StateMessage) {
        match self.states.iter_mut().find(|(a, _, _)| *a == from) {
            Some(slot) if slot.1 <= sent => *slot = (from, sent, state),
            Some(_) => {}
            None => self.states.push((from, sent, state)),
        }
    }

    /// Keeps the topology `failed`, sent at `sent`, unless a newer one is kept.
    pub fn keep_topology(&mut self, sent: Tick, failed: FailedSet) {
        if self.topology.is_none_or(|(t, _)| t <= sent) {
            self.topology = Some((sent, failed));
        }
    }

    /// Keeps the vector `message`, sent at `sent`, unless a newer one is kept.
    pub fn keep_vector(&mut self, sent: Tick, message: MasterMessage) {
        if self.vector.as_ref().is_none_or(|(t, _)| *t <= sent) {
            self.vector = Some((sent, message));
        }
    }

    /// The restarted module `module`'s fresh inbox with what was kept, in one order for both
    /// runners: the topology, each live ancestor's state (nearest first; a state of an ancestor
    /// in `failed`, the physics server's failed set at the start tick, vanished from the bus with
    /// its process), the vector.
    pub fn fresh_inbox(
        self,
        robot: &Robot,
        module: ModuleIndex,
        links: &LinkPlan,
        failed: FailedSet,
    ) -> ModuleInbox {
        let mut inbox = ModuleInbox::new(robot, module, links);
        if let Some((sent, topology)) = self.topology {
            inbox.topology(sent, topology);
        }
        for a in ancestors(robot, module) {
            if failed.contains(a) {
                continue;
            }
            if let Some(&(_, sent, state)) = self.states.iter().find(|(s, _, _)| *s == a) {
                inbox.state(a, sent, state);
            }
        }
        if let Some((sent, message)) = self.vector {
            inbox.master(sent, message);
        }
        inbox
    }
}
