//! What the bus keeps for a restarted module: the newest topology and the newest vector sent
//! before its start tick, as iceoryx2's history gives them to a process that subscribes then.
//! Both runners hand it to the restarted module's fresh [`ModuleInbox`] through
//! [`BusHistory::fresh_inbox`]: the in-process runner ([`crate::CpgNetwork::restart`]) from the
//! latest messages it saw, the module process from what it received before its start tick.
//!
//! States are not kept: a restarted module hears its delivery parent's states sent from its start
//! tick on, through a fresh link, as a re-routed one does (see [`ModuleInbox`]).

use crate::inbox::{MasterMessage, ModuleInbox};
use protocol::fault::FailedSet;
use protocol::link::LinkPlan;
use protocol::message::Tick;
use protocol::{ModuleIndex, Robot};

/// The newest message of each source, with the tick it was sent in.
#[derive(Debug, Clone, Default)]
pub struct BusHistory {
    vector: Option<(Tick, MasterMessage)>,
    topology: Option<(Tick, FailedSet)>,
}

impl BusHistory {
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
    /// runners: the topology, then the vector.
    pub fn fresh_inbox(self, robot: &Robot, module: ModuleIndex, links: &LinkPlan) -> ModuleInbox {
        let mut inbox = ModuleInbox::new(robot, module, links);
        if let Some((sent, topology)) = self.topology {
            inbox.topology(sent, topology);
        }
        if let Some((sent, message)) = self.vector {
            inbox.master(sent, message);
        }
        inbox
    }
}
