//! The CPG of a whole robot on an in-memory bus: every module's [`Firmware`] behind its
//! [`ModuleInbox`], and the delivery rule of the lockstep protocol (a message sent during tick k
//! arrives at tick k + 1, plus the emulated link's delay, if it is not lost).
//!
//! The in-process runner drives this with the physics world; the multi-process run replaces it by
//! one `Firmware` and `ModuleInbox` per process, fed over iceoryx2.

use crate::firmware::{Firmware, FirmwareConfig, Outbound};
use crate::inbox::{MasterMessage, ModuleInbox};
use protocol::link::LinkPlan;
use protocol::message::{ParameterMessage, Tick};
use protocol::{ModuleIndex, Robot};

/// Every module's firmware and the messages in flight to them.
#[derive(Debug, Clone)]
pub struct CpgNetwork {
    firmwares: Vec<Firmware>,
    children: Vec<Vec<ModuleIndex>>,
    inboxes: Vec<ModuleInbox>,
    outbound: Vec<Outbound>,
    next_tick: Tick,
    last_seq: u64,
}

impl CpgNetwork {
    /// The firmware of every module of `robot`, with random initial states from `seed`, on the
    /// plain bus.
    pub fn new(robot: &Robot, seed: u64) -> CpgNetwork {
        CpgNetwork::with_links(robot, seed, &LinkPlan::plain(seed))
    }

    /// The same with every link emulated as `links` says.
    pub fn with_links(robot: &Robot, seed: u64, links: &LinkPlan) -> CpgNetwork {
        let firmwares: Vec<Firmware> = (0..robot.len())
            .filter_map(|i| FirmwareConfig::from_robot(robot, i, seed))
            .map(Firmware::new)
            .collect();
        CpgNetwork {
            children: (0..robot.len())
                .map(|i| robot.children(i).collect())
                .collect(),
            inboxes: (0..firmwares.len())
                .map(|i| ModuleInbox::new(robot, i, links))
                .collect(),
            outbound: Vec::with_capacity(firmwares.len()),
            firmwares,
            next_tick: 0,
            last_seq: 0,
        }
    }

    /// The firmwares, by module index.
    pub fn firmwares(&self) -> &[Firmware] {
        &self.firmwares
    }

    /// The inboxes (and their links' counts), by module index.
    pub fn inboxes(&self) -> &[ModuleInbox] {
        &self.inboxes
    }

    /// The next tick [`CpgNetwork::step`] will handle.
    pub fn next_tick(&self) -> Tick {
        self.next_tick
    }

    /// Broadcasts the master's parameter vector number `seq`, sent during tick `sent`: every
    /// module takes in its entries through its own master link.
    pub fn send_vector(&mut self, sent: Tick, seq: u64, vector: &[ParameterMessage]) {
        self.last_seq = self.last_seq.max(seq);
        for (i, inbox) in self.inboxes.iter_mut().enumerate() {
            inbox.master(
                sent,
                MasterMessage {
                    seq,
                    parameters: vector
                        .iter()
                        .filter(|p| p.module_index() == i)
                        .copied()
                        .collect(),
                },
            );
        }
    }

    /// Sends one module new parameters as a master message of its own (the next sequence
    /// number), during the tick last run: it arrives at the next tick on the plain bus.
    pub fn send_parameters(&mut self, p: ParameterMessage) {
        let seq = self.last_seq + 1;
        self.last_seq = seq;
        let sent = self.next_tick.saturating_sub(1);
        if let Some(inbox) = self.inboxes.get_mut(p.module_index()) {
            inbox.master(
                sent,
                MasterMessage {
                    seq,
                    parameters: vec![p],
                },
            );
        }
    }

    /// Runs tick `next_tick` on every module with what is due, and returns every module's
    /// output, by module index. States go to the children's inboxes.
    pub fn step(&mut self) -> &[Outbound] {
        let tick = self.next_tick;
        self.outbound.clear();
        for (fw, inbox) in self.firmwares.iter_mut().zip(&mut self.inboxes) {
            self.outbound.push(inbox.step(fw, tick));
        }
        for (i, out) in self.outbound.iter().enumerate() {
            if let Some(state) = out.state {
                for &c in &self.children[i] {
                    self.inboxes[c].state(tick, state);
                }
            }
        }
        self.next_tick += 1;
        &self.outbound
    }
}
