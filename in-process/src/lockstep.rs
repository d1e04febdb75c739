//! The in-process runner: the lockstep tick protocol in one process.
//!
//! Tick k (docs/architecture.md, "One tick"):
//! 1. the physics server's state at t_k is recorded (root pose, joint angles);
//! 2. every module handles tick k with the messages delivered at k and answers with its setpoint;
//!    the master handles tick k and answers with the parameter messages it sends;
//! 3. the setpoints are applied and 10 ms of physics are stepped.
//!
//! Messages sent during tick k are delivered at tick k + 1, plus the emulated link's delay (the
//! scenario's `[link]` section; [`module_node::ModuleInbox`]). The master's vectors go out through
//! [`Broadcast`], which sees the acknowledgements the modules gave in the previous tick (as the
//! master process sees them in the tick message) and resends. The multi-process run follows the
//! same steps with the same library code, over iceoryx2 instead of [`CpgNetwork`]'s in-memory
//! queues.

use master_node::broadcast::BroadcastReport;
use master_node::deaths::ScheduledDeaths;
use master_node::session::{MasterInput, MasterSession};
use master_node::{EvaluationRecord, Master, MasterLogic, OptimizingMasterError, ParameterChange};
use module_node::{CpgNetwork, DistributedSetup};
use physics_server::barrier::BarrierEvent;
use physics_server::faults::{Detection, FaultEvent};
use physics_server::telemetry::TelemetryRow;
use physics_server::{BuildError, RobotWorld, ServerCore, WorldConfig};
use protocol::Robot;
use protocol::clock::FirmwareTiming;
use protocol::fault::{FailedSet, FaultSchedule};
use protocol::link::LinkPlan;
use protocol::message::{ParameterMessage, Tick};
use protocol::names::Sender;
use protocol::scenario::{Scenario, WorldChange};
use protocol::units::TICK;

/// What a simulation is run with besides the robot.
#[derive(Debug, Clone, Default)]
pub struct SimConfig {
    /// Seeds the oscillators' random initial states.
    pub seed: u64,
    /// The physical world.
    pub world: WorldConfig,
    /// Parameter changes the master sends, at their ticks.
    pub changes: Vec<ParameterChange>,
    /// Module deaths and restarts, and the master's deaths (emulated only when the caller
    /// restarts the master: [`Simulation::emulate_master_deaths`]).
    pub faults: FaultSchedule,
    /// Every link's Bluetooth emulation (default: the plain bus).
    pub links: LinkPlan,
    /// Changes of the world during the run (the scenario's `[[world.change]]`).
    pub world_changes: Vec<WorldChange>,
    /// Every module's parent-state policy and clock (default: `hold`, ideal clocks).
    pub timing: FirmwareTiming,
    /// Every module's own learner (`learner = "distributed"`; default none).
    pub learners: Option<DistributedSetup>,
}

/// A robot, its firmware and its world, advancing one tick at a time.
pub struct Simulation {
    robot: Robot,
    core: ServerCore,
    cpg: CpgNetwork,
    /// The master, driven as the master process drives it.
    master: MasterSession,
    links: LinkPlan,
    acks: Vec<u64>,
    evaluation: Option<EvaluationRecord>,
    master_error: Option<OptimizingMasterError>,
    faults: FaultSchedule,
    /// Fault events of the last tick.
    events: Vec<(Tick, FaultEvent)>,
    /// The topology the master sent during the last tick.
    topology: Option<FailedSet>,
    /// The master died during the last tick and was not restarted yet.
    master_down: bool,
    /// The master was restarted: it rejoins in the next tick (and resumes, if it was resumed).
    master_rejoins: bool,
}

impl SimConfig {
    /// The configuration a scenario asks for.
    pub fn from_scenario(scenario: &Scenario) -> SimConfig {
        SimConfig {
            seed: scenario.file.seed,
            world: WorldConfig::from_section(&scenario.world()),
            world_changes: scenario.world().changes(),
            changes: master_node::setup::scripted_changes(scenario),
            faults: scenario.faults.clone(),
            links: scenario.links.clone(),
            timing: scenario.timing(),
            learners: DistributedSetup::of(scenario),
        }
    }
}

impl Simulation {
    /// Builds the world and the firmware of every module at tick 0.
    pub fn new(robot: Robot, config: &SimConfig) -> Result<Simulation, BuildError> {
        let master = MasterLogic::Scripted(Master::new(config.changes.clone()));
        Simulation::with_master(robot, config, master)
    }

    /// Builds the world and the firmware, with `master` as the master (`config.changes` unused).
    pub fn with_master(
        robot: Robot,
        config: &SimConfig,
        master: MasterLogic,
    ) -> Result<Simulation, BuildError> {
        let mut core = ServerCore::new(&robot, &config.world)?;
        core.schedule_world_changes(config.world_changes.clone());
        Ok(Simulation {
            core,
            cpg: CpgNetwork::with_timing(&robot, config.seed, &config.links, &config.timing)
                .with_learners(config.learners),
            master: MasterSession::new(
                master,
                &robot,
                &config.links,
                false,
                Vec::new(),
                ScheduledDeaths::default(),
            ),
            links: config.links.clone(),
            acks: vec![0; robot.len()],
            robot,
            evaluation: None,
            master_error: None,
            faults: config.faults.clone(),
            events: Vec::new(),
            topology: None,
            master_down: false,
            master_rejoins: false,
        })
    }

    /// From now on the master dies at its scheduled ticks (the scenario's `kill_master`), as the
    /// master process does: it does nothing in the tick of its death, and the caller starts a
    /// new one ([`Simulation::restart_master`]) before the next tick, as the physics server
    /// holds the clock for the new process in lockstep.
    pub fn emulate_master_deaths(&mut self) {
        self.master.schedule_deaths(self.faults.master.clone());
    }

    /// Whether the master died during the last tick and waits for [`Simulation::restart_master`].
    pub fn master_restart_due(&self) -> bool {
        self.master_down
    }

    /// A new master takes the dead one's place, as a new master process does: `master` is what
    /// `master_node::setup::master_in` gives (resumed from the checkpoint, or new), with a
    /// broadcast to match and no topology known yet. It rejoins in the next tick.
    pub fn restart_master(&mut self, master: MasterLogic, resumed: bool) {
        self.master = self
            .master
            .successor(master, &self.robot, &self.links, resumed);
        self.master_error = None;
        self.master_down = false;
        self.master_rejoins = true;
    }

    /// The master.
    pub fn master(&self) -> &MasterLogic {
        self.master.logic()
    }

    /// Ends the simulation, keeping the master (its records and optimiser state).
    pub fn into_master(self) -> MasterLogic {
        self.master.into_logic()
    }

    /// The fitness evaluation that ended during the last tick, if any.
    pub fn evaluation(&self) -> Option<&EvaluationRecord> {
        self.evaluation.as_ref()
    }

    /// The fault events of the last tick (deaths, rejoins), with their ticks.
    pub fn fault_events(&self) -> &[(Tick, FaultEvent)] {
        &self.events
    }

    /// The topology the master sent during the last tick, if it sent one.
    pub fn topology(&self) -> Option<FailedSet> {
        self.topology
    }

    /// The master's failure, if it failed (it then sends nothing more).
    pub fn master_error(&self) -> Option<&OptimizingMasterError> {
        self.master_error.as_ref()
    }

    /// The robot being simulated.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// What the master's broadcast did so far (vectors, resends, acknowledgements).
    pub fn broadcast(&self) -> BroadcastReport {
        self.master.broadcast()
    }

    /// The master's parameter vector in force.
    pub fn vector(&self) -> &[ParameterMessage] {
        self.master.vector()
    }

    /// The physics world.
    pub fn world(&self) -> &RobotWorld {
        self.core.world()
    }

    /// The module firmwares.
    pub fn cpg(&self) -> &CpgNetwork {
        &self.cpg
    }

    /// The next tick to run.
    pub fn tick(&self) -> Tick {
        self.core.tick()
    }

    /// Simulated time at the start of the next tick, s.
    pub fn time(&self) -> f64 {
        self.core.tick() as f64 * TICK
    }

    /// Runs one tick and returns its record: the state at the tick's start and the commands
    /// issued during it.
    pub fn step(&mut self) -> &TelemetryRow {
        let tick = self.core.tick();
        self.events.clear();
        self.topology = None;
        // Deaths and restarts due now, as the module processes would do them.
        let n = self.robot.len();
        for i in 0..n {
            if self.faults.death(i) == Some(tick) {
                self.cpg.kill(i);
            }
            if self.faults.restart(i) == Some(tick) {
                self.cpg.restart(i);
            }
        }
        let failed = self.core.failed();
        self.core.begin_tick();
        // What the tick message of this tick carries: the acknowledgements of the last tick.
        self.acks.clear();
        self.acks.extend_from_slice(self.core.acks());
        // What the physics server notices during the tick: the modules dying now never answer
        // it and are failed (failing one touches only its own joint, so it may come before the
        // others' setpoints); a failed module's setpoint is not applied, so the last one it sent
        // stays on record, as in the server.
        for i in 0..n {
            if self.faults.death(i) == Some(tick) {
                let who = Sender::Module(i);
                let how = Detection::Scheduled;
                let event = BarrierEvent::Failed { who, how };
                let event = self.core.carry_out(event, self.faults.policy);
                self.events.push((tick, event));
            }
        }
        for (i, out) in self.cpg.step().iter().enumerate() {
            self.core.apply(i, &out.setpoint);
        }
        // The restarted answer again.
        for i in 0..n {
            if self.faults.restart(i) == Some(tick) {
                let event = BarrierEvent::Rejoined {
                    who: Sender::Module(i),
                };
                let event = self.core.carry_out(event, self.faults.policy);
                self.events.push((tick, event));
            }
        }
        let root = self.core.row().root.position;
        self.evaluation = None;
        if self.master_down {
            self.core.finish_tick();
            return self.core.row();
        }
        if std::mem::take(&mut self.master_rejoins) {
            self.events.push((tick, FaultEvent::MasterBack));
        }
        let out = self.master.on_tick(MasterInput {
            tick,
            failed,
            root: [root[0], root[1]],
            acks: &self.acks,
        });
        if out.dies {
            self.master_down = true;
            let how = Detection::Scheduled;
            self.events.push((tick, FaultEvent::MasterGone { how }));
            self.core.finish_tick();
            return self.core.row();
        }
        if let Some(topology) = out.topology {
            self.cpg.send_topology(tick, topology);
            self.topology = Some(topology);
        }
        if let Some(e) = out.error {
            self.master_error.get_or_insert(e);
        }
        self.evaluation = out.evaluation;
        if let Some(message) = &out.vector {
            self.cpg.send_vector(tick, message);
        }
        self.core.finish_tick();
        self.core.row()
    }
}
