//! The CPG of a whole robot on an in-memory bus: every module's [`Firmware`], and the delivery rule
//! of the lockstep protocol (a message sent during tick k arrives at tick k + 1).
//!
//! The in-process runner drives this with the physics world; the multi-process run replaces it by
//! one `Firmware` per process and the same rule over iceoryx2. Module deaths are emulated the way
//! a process dies: a dead module's firmware stops and sends nothing; a restarted one starts afresh
//! at its restart tick and gets the master's latest parameters and topology at once, as a new
//! process gets them from the bus's history.

use crate::firmware::{Firmware, Inbound, Outbound};
use protocol::fault::FailedSet;
use protocol::message::{ParameterMessage, SetpointMessage, StateMessage, Tick};
use protocol::{ModuleIndex, Robot};
use std::sync::Arc;

/// Every module's firmware and the messages in flight between them.
#[derive(Debug, Clone)]
pub struct CpgNetwork {
    robot: Arc<Robot>,
    seed: u64,
    firmwares: Vec<Firmware>,
    /// Whether each module's process is dead.
    dead: Vec<bool>,
    /// Messages to deliver at the next tick, per module.
    inboxes: Vec<Vec<Inbound>>,
    outbound: Vec<Outbound>,
    /// The master's latest parameters per module and latest topology (what the bus keeps).
    latest_parameters: Vec<Option<ParameterMessage>>,
    latest_topology: Option<FailedSet>,
    /// The latest state each module sent (what its state service keeps for a new listener).
    latest_state: Vec<Option<StateMessage>>,
    /// Who hears each module's states: every descendant (each module listens to all its
    /// ancestors, so that re-routing around a dead one needs no new connection).
    descendants: Vec<Vec<ModuleIndex>>,
    next_tick: Tick,
}

/// What a dead module "sends": nothing the server applies.
const SILENT: Outbound = Outbound {
    setpoint: SetpointMessage {
        target: 0.0,
        rate: 0.0,
        x: 0.0,
        v: 0.0,
        parent_age: u32::MAX,
    },
    state: None,
};

/// The ancestors of `module` in the docking tree, nearest first.
pub fn ancestors(robot: &Robot, module: ModuleIndex) -> Vec<ModuleIndex> {
    let mut out = Vec::new();
    let mut at = robot.modules.get(module).and_then(|m| m.parent());
    while let Some(a) = at {
        out.push(a);
        at = robot.modules[a].parent();
    }
    out
}

impl CpgNetwork {
    /// The firmware of every module of `robot`, with random initial states from `seed`.
    pub fn new(robot: &Robot, seed: u64) -> CpgNetwork {
        let robot = Arc::new(robot.clone());
        let firmwares: Vec<Firmware> = (0..robot.len())
            .filter_map(|i| Firmware::for_robot(&robot, i, seed))
            .collect();
        let n = firmwares.len();
        let descendants = (0..n)
            .map(|i| {
                (0..n)
                    .filter(|&c| ancestors(&robot, c).contains(&i))
                    .collect()
            })
            .collect();
        CpgNetwork {
            robot,
            seed,
            dead: vec![false; n],
            inboxes: vec![Vec::new(); n],
            outbound: Vec::with_capacity(n),
            latest_parameters: vec![None; n],
            latest_topology: None,
            latest_state: vec![None; n],
            descendants,
            firmwares,
            next_tick: 0,
        }
    }

    /// The firmwares, by module index.
    pub fn firmwares(&self) -> &[Firmware] {
        &self.firmwares
    }

    /// Whether module `module`'s process is dead.
    pub fn is_dead(&self, module: ModuleIndex) -> bool {
        self.dead.get(module).copied().unwrap_or(false)
    }

    /// The next tick [`CpgNetwork::step`] will handle.
    pub fn next_tick(&self) -> Tick {
        self.next_tick
    }

    /// Queues parameters from the master: sent during the current tick, delivered at the next.
    pub fn send_parameters(&mut self, p: ParameterMessage) {
        if let Some(latest) = self.latest_parameters.get_mut(p.module_index()) {
            *latest = Some(p);
        }
        if let Some(inbox) = self.inboxes.get_mut(p.module_index()) {
            inbox.push(Inbound::Parameters(p));
        }
    }

    /// Queues the master's topology for every module, delivered at the next tick.
    pub fn send_topology(&mut self, failed: FailedSet) {
        self.latest_topology = Some(failed);
        for inbox in &mut self.inboxes {
            inbox.push(Inbound::Topology(failed));
        }
    }

    /// Module `module`'s process dies before tick `next_tick`: it answers and sends nothing more.
    pub fn kill(&mut self, module: ModuleIndex) {
        if let Some(dead) = self.dead.get_mut(module) {
            *dead = true;
        }
    }

    /// A new process of module `module` starts at tick `next_tick`, from its initial state, with
    /// the master's latest parameters and topology.
    pub fn restart(&mut self, module: ModuleIndex) {
        let Some(fw) = Firmware::for_robot(&self.robot, module, self.seed) else {
            return;
        };
        self.firmwares[module] = fw.starting_at(self.next_tick);
        self.dead[module] = false;
        let inbox = &mut self.inboxes[module];
        inbox.clear();
        if let Some(t) = self.latest_topology {
            inbox.push(Inbound::Topology(t));
        }
        if let Some(p) = self.latest_parameters[module] {
            inbox.push(Inbound::Parameters(p));
        }
        // A new process listens to its ancestors and gets their latest states.
        for a in ancestors(&self.robot, module) {
            if let Some(state) = self.latest_state[a] {
                inbox.push(Inbound::State(state));
            }
        }
    }

    /// Runs tick `next_tick` on every live module: delivers what was sent during the previous
    /// tick and returns every module's output, by module index (nothing for dead modules). States
    /// go to the modules that listen to their sender, for next tick.
    pub fn step(&mut self) -> &[Outbound] {
        let tick = self.next_tick;
        self.outbound.clear();
        let mut delivered = std::mem::take(&mut self.inboxes);
        for (i, fw) in self.firmwares.iter_mut().enumerate() {
            self.outbound.push(if self.dead[i] {
                SILENT
            } else {
                fw.step(tick, &delivered[i])
            });
        }
        for inbox in &mut delivered {
            inbox.clear();
        }
        self.inboxes = delivered;
        for (i, out) in self.outbound.iter().enumerate() {
            let Some(state) = out.state else { continue };
            self.latest_state[i] = Some(state);
            for &c in &self.descendants[i] {
                if !self.dead[c] {
                    self.inboxes[c].push(Inbound::State(state));
                }
            }
        }
        self.next_tick += 1;
        &self.outbound
    }
}
