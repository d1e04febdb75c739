//! What reaches one module, through its emulated links: the one delivery rule both runners use.
//!
//! A message sent during tick k on a link whose [`Link`] draws delay d is delivered at tick
//! k + 1 + d (d = 0 on the plain bus); a lost message never is. The receiver draws each message's
//! fate when it takes the message in, in the order the link carries them (one sender per link, so
//! the order is the same whether the message came through [`crate::CpgNetwork`]'s in-memory bus
//! or iceoryx2). At tick k the messages due are released in a fixed order (by due tick, then sent
//! tick, then arrival on their link), so `yamor sim` and `yamor run` hand the firmware the same
//! inbox, bit for bit.
//!
//! Master messages carry a sequence number: the module applies a vector only if it is newer than
//! the last one applied (a duplicate, a resend or an overtaken vector is dropped) and reports the
//! newest sequence applied in its setpoint ([`SetpointMessage::master_seq`]), which is the
//! master's acknowledgement.
//!
//! [`SetpointMessage::master_seq`]: protocol::message::SetpointMessage::master_seq

use crate::firmware::{Firmware, Inbound, Outbound};
use protocol::fault::FailedSet;
use protocol::link::{Endpoint, Fate, Link, LinkPlan};
use protocol::message::{FitnessMessage, MasterBroadcast, ParameterMessage, StateMessage, Tick};
use protocol::{ModuleIndex, Robot};

/// A message on its way, due at a tick.
#[derive(Debug, Clone)]
struct InFlight<T> {
    due: Tick,
    sent: Tick,
    order: u64,
    message: T,
}

/// Counts of one link's messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LinkCounts {
    /// Messages taken in.
    pub sent: u64,
    /// Of those, lost.
    pub lost: u64,
    /// Extra copies delivered.
    pub duplicated: u64,
}

/// One directed link's messages in flight to the receiver.
#[derive(Debug, Clone)]
pub struct LinkedQueue<T> {
    link: Link,
    pending: Vec<InFlight<T>>,
    order: u64,
    counts: LinkCounts,
}

impl<T: Clone> LinkedQueue<T> {
    /// An empty queue behind `link`.
    pub fn new(link: Link) -> LinkedQueue<T> {
        LinkedQueue {
            link,
            pending: Vec::new(),
            order: 0,
            counts: LinkCounts::default(),
        }
    }

    /// Takes in a message sent during tick `sent`: draws its fate and keeps it (and its
    /// duplicate) until due.
    pub fn push(&mut self, sent: Tick, message: T) {
        self.counts.sent += 1;
        match self.link.transmit() {
            Fate::Lost => self.counts.lost += 1,
            Fate::Delivered { delay, duplicate } => {
                if let Some(extra) = duplicate {
                    self.counts.duplicated += 1;
                    self.hold(sent, sent + 1 + extra, message.clone());
                }
                self.hold(sent, sent + 1 + delay, message);
            }
        }
    }

    fn hold(&mut self, sent: Tick, due: Tick, message: T) {
        self.pending.push(InFlight {
            due,
            sent,
            order: self.order,
            message,
        });
        self.order += 1;
    }

    /// Moves every message due at or before `tick` into `out`, in delivery order.
    pub fn release(&mut self, tick: Tick, out: &mut Vec<T>) {
        if !self.pending.iter().any(|m| m.due <= tick) {
            return;
        }
        let mut due: Vec<InFlight<T>> = Vec::new();
        let mut i = 0;
        while i < self.pending.len() {
            if self.pending[i].due <= tick {
                due.push(self.pending.swap_remove(i));
            } else {
                i += 1;
            }
        }
        due.sort_by_key(|m| (m.due, m.sent, m.order));
        out.extend(due.into_iter().map(|m| m.message));
    }

    /// Messages still in flight.
    pub fn in_flight(&self) -> usize {
        self.pending.len()
    }

    /// What happened to the messages so far.
    pub fn counts(&self) -> LinkCounts {
        self.counts
    }
}

/// A message from the master, as one module receives it: its sequence number, the entries
/// for this module and the fitness, if any. (The sequence numbers are shared by every kind of
/// master message, so a later kind, such as a topology update, can ride on the same
/// acknowledgement.)
#[derive(Debug, Clone, PartialEq)]
pub struct MasterMessage {
    /// Sequence number, > 0, increasing with every new vector (a resend keeps its number).
    pub seq: u64,
    /// The vector's entries addressed to this module.
    pub parameters: Vec<ParameterMessage>,
    /// The latest evaluation's fitness (`learner = "distributed"`).
    pub fitness: Option<FitnessMessage>,
}

impl MasterMessage {
    /// The master's `message` as module `module` takes it in: its own entries only.
    pub fn for_module(module: ModuleIndex, message: &MasterBroadcast) -> MasterMessage {
        MasterMessage {
            seq: message.seq,
            parameters: message
                .parameters
                .iter()
                .filter(|p| p.module_index() == module)
                .copied()
                .collect(),
            fitness: message.fitness,
        }
    }
}

/// The one link a module hears states on: from its delivery parent.
#[derive(Debug, Clone)]
struct ParentLink {
    /// The module at the other end.
    from: ModuleIndex,
    /// The first tick whose states this link carries.
    since: Tick,
    queue: LinkedQueue<StateMessage>,
}

impl ParentLink {
    fn new(from: ModuleIndex, me: ModuleIndex, since: Tick, plan: &LinkPlan) -> ParentLink {
        let link = plan.link(Endpoint::Module(from), Endpoint::Module(me));
        ParentLink {
            from,
            since,
            queue: LinkedQueue::new(link),
        }
    }
}

/// Everything on its way to one module: its delivery parent's states and the master's messages,
/// each behind its emulated link, and the master's topology.
///
/// A module hears one module's states: its delivery parent's (at first its docking parent), so
/// that its bus work and memory do not grow with its depth in the tree. When the master's
/// topology re-routes it around a dead ancestor (the firmware's
/// [`FirmwareConfig::delivery_parent`] changes at tick k), the link is replaced at the end of
/// tick k by a fresh link from the new delivery parent, which carries that parent's states sent
/// from tick k + 1 on; what was in flight on the old link is lost with it. Both runners switch at
/// the same tick by this rule: a module process opens its new subscription at the end of tick
/// k, so it hears every state the new parent sends from tick k + 1 on, whatever the order in which
/// the processes ran tick k (see `node.rs`). The topology is delivered as on the plain bus (the
/// tick after it was sent): it is not emulated, so it always arrives.
///
/// [`FirmwareConfig::delivery_parent`]: crate::FirmwareConfig::delivery_parent
#[derive(Debug, Clone)]
pub struct ModuleInbox {
    me: ModuleIndex,
    plan: LinkPlan,
    parent: Option<ParentLink>,
    master: LinkedQueue<MasterMessage>,
    topology: Vec<(Tick, FailedSet)>,
    applied: u64,
    states_due: Vec<StateMessage>,
    master_due: Vec<MasterMessage>,
    inbox: Vec<Inbound>,
}

impl ModuleInbox {
    /// The inbox of module `me` of `robot`, its links from `plan`: docking parent -> me and
    /// master -> me.
    pub fn new(robot: &Robot, me: ModuleIndex, plan: &LinkPlan) -> ModuleInbox {
        let parent = robot.modules.get(me).and_then(|m| m.parent());
        ModuleInbox {
            me,
            parent: parent.map(|p| ParentLink::new(p, me, 0, plan)),
            plan: plan.clone(),
            master: LinkedQueue::new(plan.link(Endpoint::Master, Endpoint::Module(me))),
            topology: Vec::new(),
            applied: 0,
            states_due: Vec::new(),
            master_due: Vec::new(),
            inbox: Vec::new(),
        }
    }

    /// The module whose states this inbox takes in now: the delivery parent (`None` for the
    /// root). The module process keeps its one state subscription on it.
    pub fn state_source(&self) -> Option<ModuleIndex> {
        self.parent.as_ref().map(|p| p.from)
    }

    /// Takes in a state that module `from` sent during tick `sent`: only from the state source,
    /// and only what its link carries (sent at or after the link opened).
    pub fn state(&mut self, from: ModuleIndex, sent: Tick, state: StateMessage) {
        if let Some(p) = self
            .parent
            .as_mut()
            .filter(|p| p.from == from && sent >= p.since)
        {
            p.queue.push(sent, state);
        }
    }

    /// Takes in a master message sent during tick `sent`.
    pub fn master(&mut self, sent: Tick, message: MasterMessage) {
        self.master.push(sent, message);
    }

    /// Takes in the master's topology sent during tick `sent`.
    pub fn topology(&mut self, sent: Tick, failed: FailedSet) {
        self.topology.push((sent, failed));
    }

    /// The newest master sequence applied (0: none yet).
    pub fn applied(&self) -> u64 {
        self.applied
    }

    /// The state link's counts since it opened (none for the root).
    pub fn state_counts(&self) -> Option<LinkCounts> {
        self.parent.as_ref().map(|p| p.queue.counts())
    }

    /// The master link's counts.
    pub fn master_counts(&self) -> LinkCounts {
        self.master.counts()
    }

    /// Runs tick `tick` of `firmware` with the messages due: the topology, the states, then the
    /// newest master vectors in order; the setpoint carries the acknowledgement.
    pub fn step(&mut self, firmware: &mut Firmware, tick: Tick) -> Outbound {
        self.inbox.clear();
        let inbox = &mut self.inbox;
        self.topology.retain(|&(sent, failed)| {
            if sent < tick {
                inbox.push(Inbound::Topology(failed));
                false
            } else {
                true
            }
        });
        if let Some(p) = self.parent.as_mut() {
            self.states_due.clear();
            p.queue.release(tick, &mut self.states_due);
            let from = p.from;
            self.inbox.extend(
                self.states_due
                    .iter()
                    .map(|&state| Inbound::State { from, state }),
            );
        }
        self.master_due.clear();
        self.master.release(tick, &mut self.master_due);
        for m in &self.master_due {
            if m.seq > self.applied {
                self.applied = m.seq;
                self.inbox
                    .extend(m.parameters.iter().copied().map(Inbound::Parameters));
                self.inbox.extend(m.fitness.map(Inbound::Fitness));
            }
        }
        let mut out = firmware.step(tick, &self.inbox);
        out.setpoint.master_seq = self.applied;
        let source = firmware.config().delivery_parent;
        if source != self.state_source() {
            self.parent = source.map(|p| ParentLink::new(p, self.me, tick + 1, &self.plan));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use protocol::link::LinkSpec;

    fn queue(spec: LinkSpec) -> LinkedQueue<u64> {
        LinkedQueue::new(Link::new(spec, 11))
    }

    #[test]
    fn on_the_plain_bus_a_message_arrives_one_tick_after_it_was_sent() {
        let mut q = queue(LinkSpec::default());
        q.push(4, 40);
        let mut out = Vec::new();
        q.release(4, &mut out);
        assert!(out.is_empty());
        q.release(5, &mut out);
        assert_eq!(out, [40]);
        assert_eq!(q.in_flight(), 0);
    }

    #[test]
    fn a_fixed_latency_of_thirty_ms_delays_every_message_by_three_ticks() {
        let mut q = queue(LinkSpec {
            latency: 30.0,
            ..LinkSpec::default()
        });
        let mut out = Vec::new();
        for k in 0..20 {
            q.push(k, k);
            q.release(k, &mut out);
        }
        // Sent at k, due at k + 4: by tick 19 the messages of ticks 0..=15 arrived, in order.
        assert_eq!(out, (0..16).collect::<Vec<_>>());
    }

    #[test]
    fn a_link_that_loses_everything_delivers_nothing() {
        let mut q = queue(LinkSpec {
            loss: 1.0,
            ..LinkSpec::default()
        });
        let mut out = Vec::new();
        for k in 0..100 {
            q.push(k, k);
            q.release(k + 1, &mut out);
        }
        assert!(out.is_empty());
        assert_eq!(q.counts().lost, 100);
    }
}
