//! The CPG of a whole robot on an in-memory bus: every module's [`Firmware`] behind its
//! [`ModuleInbox`], and the delivery rule of the lockstep protocol (a message sent during tick k
//! arrives at tick k + 1, plus the emulated link's delay, if it is not lost).
//!
//! The in-process runner drives this with the physics world; the multi-process run replaces it by
//! one `Firmware` and `ModuleInbox` per process, fed over iceoryx2. Module deaths are emulated the
//! way a process dies: a dead module's firmware stops and sends nothing; a restarted one starts
//! afresh at its restart tick, with fresh links, and gets what a new process gets from the bus's
//! history: the master's latest vector and topology. Each module's states go to the modules whose
//! delivery parent it is now ([`ModuleInbox::state_source`]), as each module process subscribes
//! to its delivery parent only.

use crate::firmware::{Firmware, Outbound};
use crate::history::BusHistory;
use crate::inbox::{MasterMessage, ModuleInbox};
use crate::learner::DistributedSetup;
use protocol::clock::FirmwareTiming;
use protocol::fault::FailedSet;
use protocol::link::LinkPlan;
use protocol::message::{MasterBroadcast, ParameterMessage, SetpointMessage, Tick};
use protocol::{ModuleIndex, Robot};
use std::sync::Arc;

/// Every module's firmware and the messages in flight to them.
#[derive(Debug, Clone)]
pub struct CpgNetwork {
    robot: Arc<Robot>,
    seed: u64,
    links: LinkPlan,
    timing: FirmwareTiming,
    firmwares: Vec<Firmware>,
    /// Whether each module's process is dead.
    dead: Vec<bool>,
    /// Messages rejected by each module's earlier firmwares (processes before a restart).
    retired_rejected: Vec<u64>,
    inboxes: Vec<ModuleInbox>,
    outbound: Vec<Outbound>,
    next_tick: Tick,
    last_seq: u64,
    /// What the bus keeps for a new listener: the master's latest vector and topology, with the
    /// ticks they were sent in.
    latest_vector: Option<(Tick, MasterBroadcast)>,
    /// How every module's own learner is set up (`learner = "distributed"`).
    learners: Option<DistributedSetup>,
    latest_topology: Option<(Tick, FailedSet)>,
}

/// What a dead module "sends": nothing the server applies.
const SILENT: Outbound = Outbound {
    setpoint: SetpointMessage::IDLE,
    state: None,
};

impl CpgNetwork {
    /// The firmware of every module of `robot`, with random initial states from `seed`, on the
    /// plain bus, with the default policy (`hold`) and ideal clocks.
    pub fn new(robot: &Robot, seed: u64) -> CpgNetwork {
        CpgNetwork::with_links(robot, seed, &LinkPlan::plain(seed))
    }

    /// The same with every link emulated as `links` says.
    pub fn with_links(robot: &Robot, seed: u64, links: &LinkPlan) -> CpgNetwork {
        CpgNetwork::with_timing(robot, seed, links, &FirmwareTiming::default())
    }

    /// The same with every firmware's parent-state policy and clock from `timing`.
    pub fn with_timing(
        robot: &Robot,
        seed: u64,
        links: &LinkPlan,
        timing: &FirmwareTiming,
    ) -> CpgNetwork {
        let robot = Arc::new(robot.clone());
        let firmwares: Vec<Firmware> = (0..robot.len())
            .filter_map(|i| Firmware::for_robot(&robot, i, seed, timing))
            .collect();
        let n = firmwares.len();
        CpgNetwork {
            inboxes: (0..n).map(|i| ModuleInbox::new(&robot, i, links)).collect(),
            outbound: Vec::with_capacity(n),
            dead: vec![false; n],
            retired_rejected: vec![0; n],
            latest_vector: None,
            latest_topology: None,
            learners: None,
            firmwares,
            next_tick: 0,
            last_seq: 0,
            links: links.clone(),
            timing: timing.clone(),
            seed,
            robot,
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

    /// Messages module `module` rejected over the run, by every process of it (as each module
    /// process of `yamor run` reports them: `protocol::rejections`).
    pub fn rejected(&self, module: ModuleIndex) -> u64 {
        self.retired_rejected.get(module).copied().unwrap_or(0)
            + self.firmwares.get(module).map_or(0, Firmware::rejected)
    }

    /// Whether module `module`'s process is dead.
    pub fn is_dead(&self, module: ModuleIndex) -> bool {
        self.dead.get(module).copied().unwrap_or(false)
    }

    /// The next tick [`CpgNetwork::step`] will handle.
    pub fn next_tick(&self) -> Tick {
        self.next_tick
    }

    /// Every oscillating module runs its own learner as `setup` says (`learner =
    /// "distributed"`), from tick 0.
    pub fn with_learners(mut self, setup: Option<DistributedSetup>) -> CpgNetwork {
        for (i, fw) in self.firmwares.iter_mut().enumerate() {
            let learner = setup.and_then(|s| s.learner(&self.robot, i));
            *fw = fw.clone().with_learner(learner);
        }
        self.learners = setup;
        self
    }

    /// Broadcasts the master's `message`, sent during tick `sent`: every live module takes in
    /// its entries through its own master link.
    pub fn send_vector(&mut self, sent: Tick, message: &MasterBroadcast) {
        self.last_seq = self.last_seq.max(message.seq);
        for (i, inbox) in self.inboxes.iter_mut().enumerate() {
            if !self.dead[i] {
                inbox.master(sent, MasterMessage::for_module(i, message));
            }
        }
        self.latest_vector = Some((sent, message.clone()));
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
                    fitness: None,
                },
            );
        }
    }

    /// Queues the master's topology, sent during tick `sent`, for every live module.
    pub fn send_topology(&mut self, sent: Tick, failed: FailedSet) {
        self.latest_topology = Some((sent, failed));
        for (i, inbox) in self.inboxes.iter_mut().enumerate() {
            if !self.dead[i] {
                inbox.topology(sent, failed);
            }
        }
    }

    /// Module `module`'s process dies before tick `next_tick`: it answers and sends nothing more.
    pub fn kill(&mut self, module: ModuleIndex) {
        if let Some(dead) = self.dead.get_mut(module) {
            *dead = true;
        }
    }

    /// A new process of module `module` starts at tick `next_tick`, from its initial state, with
    /// fresh links and what the bus keeps: the latest vector and topology. It hears its delivery
    /// parent's states sent from this tick on.
    pub fn restart(&mut self, module: ModuleIndex) {
        let Some(fw) = Firmware::for_robot(&self.robot, module, self.seed, &self.timing) else {
            return;
        };
        self.retired_rejected[module] += self.firmwares[module].rejected();
        // The learner resumes from its checkpoint: the dead module's learner, as it was saved.
        let fw = match self.firmwares[module].learner() {
            Some(saved) => fw.resuming(saved.clone()),
            None => fw.with_learner(self.learners.and_then(|s| s.learner(&self.robot, module))),
        };
        self.firmwares[module] = fw.starting_at(self.next_tick);
        self.dead[module] = false;
        let mut history = BusHistory::default();
        if let Some((sent, topology)) = self.latest_topology {
            history.keep_topology(sent, topology);
        }
        if let Some((sent, message)) = &self.latest_vector {
            history.keep_vector(*sent, MasterMessage::for_module(module, message));
        }
        self.inboxes[module] = history.fresh_inbox(&self.robot, module, &self.links);
    }

    /// Runs tick `next_tick` on every live module with what is due, and returns every module's
    /// output, by module index (nothing for dead modules). Each state goes to the inbox of every
    /// live module whose state source its sender is.
    pub fn step(&mut self) -> &[Outbound] {
        let tick = self.next_tick;
        self.outbound.clear();
        for (i, (fw, inbox)) in self.firmwares.iter_mut().zip(&mut self.inboxes).enumerate() {
            self.outbound.push(if self.dead[i] {
                SILENT
            } else {
                inbox.step(fw, tick)
            });
        }
        for (c, inbox) in self.inboxes.iter_mut().enumerate() {
            let Some(p) = inbox.state_source() else {
                continue;
            };
            if let Some(state) = self.outbound[p].state.filter(|_| !self.dead[c]) {
                inbox.state(p, tick, state);
            }
        }
        self.next_tick += 1;
        &self.outbound
    }
}
