//! The CPG of a whole robot on an in-memory bus: every module's [`Firmware`], and the delivery rule
//! of the lockstep protocol (a message sent during tick k arrives at tick k + 1).
//!
//! The in-process runner drives this with the physics world; the multi-process run replaces it by
//! one `Firmware` per process and the same rule over iceoryx2.

use crate::firmware::{Firmware, FirmwareConfig, Inbound, Outbound};
use protocol::message::{ParameterMessage, Tick};
use protocol::{ModuleIndex, Robot};

/// Every module's firmware and the messages in flight between them.
#[derive(Debug, Clone)]
pub struct CpgNetwork {
    firmwares: Vec<Firmware>,
    children: Vec<Vec<ModuleIndex>>,
    /// Messages to deliver at the next tick, per module.
    inboxes: Vec<Vec<Inbound>>,
    outbound: Vec<Outbound>,
    next_tick: Tick,
}

impl CpgNetwork {
    /// The firmware of every module of `robot`, with random initial states from `seed`.
    pub fn new(robot: &Robot, seed: u64) -> CpgNetwork {
        let firmwares: Vec<Firmware> = (0..robot.len())
            .filter_map(|i| FirmwareConfig::from_robot(robot, i, seed))
            .map(Firmware::new)
            .collect();
        CpgNetwork {
            children: (0..robot.len())
                .map(|i| robot.children(i).collect())
                .collect(),
            inboxes: vec![Vec::new(); firmwares.len()],
            outbound: Vec::with_capacity(firmwares.len()),
            firmwares,
            next_tick: 0,
        }
    }

    /// The firmwares, by module index.
    pub fn firmwares(&self) -> &[Firmware] {
        &self.firmwares
    }

    /// The next tick [`CpgNetwork::step`] will handle.
    pub fn next_tick(&self) -> Tick {
        self.next_tick
    }

    /// Queues parameters from the master: sent during the current tick, delivered at the next.
    pub fn send_parameters(&mut self, p: ParameterMessage) {
        if let Some(inbox) = self.inboxes.get_mut(p.module_index()) {
            inbox.push(Inbound::Parameters(p));
        }
    }

    /// Runs tick `next_tick` on every module: delivers what was sent during the previous tick and
    /// returns every module's output, by module index. States go to the children, for next tick.
    pub fn step(&mut self) -> &[Outbound] {
        let tick = self.next_tick;
        self.outbound.clear();
        let mut delivered = std::mem::take(&mut self.inboxes);
        for (i, fw) in self.firmwares.iter_mut().enumerate() {
            self.outbound.push(fw.step(tick, &delivered[i]));
        }
        for inbox in &mut delivered {
            inbox.clear();
        }
        self.inboxes = delivered;
        for (i, out) in self.outbound.iter().enumerate() {
            if let Some(state) = out.state {
                for &c in &self.children[i] {
                    self.inboxes[c].push(Inbound::State(state));
                }
            }
        }
        self.next_tick += 1;
        &self.outbound
    }
}
