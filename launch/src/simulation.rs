//! The in-process runner: the lockstep tick protocol in one process.
//!
//! Tick k (DESIGN.md "Time"):
//! 1. the physics server's state at t_k is recorded (root pose, joint angles);
//! 2. every module handles tick k with the messages delivered at k and answers with its setpoint;
//!    the master handles tick k and answers with the parameter messages it sends;
//! 3. the setpoints are applied and 10 ms of physics are stepped.
//!
//! Messages sent during tick k are delivered at tick k + 1. The multi-process run follows the same
//! steps with the same library code, over iceoryx2 instead of [`CpgNetwork`]'s in-memory queues.

use crate::telemetry::TelemetryRow;
use master_node::{Master, ParameterChange};
use module_node::CpgNetwork;
use physics_server::{BuildError, RobotWorld, WorldConfig};
use protocol::Robot;
use protocol::message::{ParameterMessage, Tick};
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
}

/// A robot, its firmware and its world, advancing one tick at a time.
pub struct Simulation {
    robot: Robot,
    world: RobotWorld,
    cpg: CpgNetwork,
    master: Master,
    tick: Tick,
    sent: Vec<ParameterMessage>,
}

impl Simulation {
    /// Builds the world and the firmware of every module at tick 0.
    pub fn new(robot: Robot, config: &SimConfig) -> Result<Simulation, BuildError> {
        let world = RobotWorld::build(&robot, &config.world)?;
        Ok(Simulation {
            cpg: CpgNetwork::new(&robot, config.seed),
            master: Master::new(config.changes.clone()),
            world,
            robot,
            tick: 0,
            sent: Vec::new(),
        })
    }

    /// The robot being simulated.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The physics world.
    pub fn world(&self) -> &RobotWorld {
        &self.world
    }

    /// The module firmwares.
    pub fn cpg(&self) -> &CpgNetwork {
        &self.cpg
    }

    /// The next tick to run.
    pub fn tick(&self) -> Tick {
        self.tick
    }

    /// Simulated time at the start of the next tick, s.
    pub fn time(&self) -> f64 {
        self.tick as f64 * TICK
    }

    /// Runs one tick and fills `row` with its record: the state at the tick's start and the
    /// commands issued during it.
    pub fn step(&mut self, row: &mut TelemetryRow) {
        let tick = self.tick;
        row.tick = tick;
        row.time = tick as f64 * TICK;
        row.root = self.world.root_pose();
        self.world.joint_angles(&mut row.angles);
        let outbound = self.cpg.step();
        for (i, out) in outbound.iter().enumerate() {
            let sp = out.setpoint;
            self.world.set_setpoint(i, sp.target, sp.rate);
            row.targets[i] = sp.target;
            row.x[i] = sp.x;
            row.v[i] = sp.v;
        }
        self.sent.clear();
        self.master.on_tick(tick, &mut self.sent);
        for &p in &self.sent {
            self.cpg.send_parameters(p);
        }
        self.world.step_tick();
        self.tick += 1;
    }
}
