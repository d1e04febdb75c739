//! One tick of the physics server, shared by the in-process runner and the server process.
//!
//! Tick k: [`ServerCore::begin_tick`] records the state at t_k (time, root pose, joint angles,
//! the pose of every module part);
//! every setpoint that arrived for tick k is applied with [`ServerCore::apply`] (a setpoint that
//! did not arrive leaves the previous one in force, as a lost packet would);
//! [`ServerCore::finish_tick`] steps 10 ms of physics. The telemetry row then holds the tick's
//! complete record.

use crate::barrier::BarrierEvent;
use crate::config::WorldConfig;
use crate::error::BuildError;
use crate::faults::FaultEvent;
use crate::telemetry::TelemetryRow;
use crate::world::RobotWorld;
use protocol::Robot;
use protocol::fault::{DeadServo, FailedSet};
use protocol::message::{SetpointMessage, Tick};
use protocol::names::Sender;
use protocol::scenario::WorldChange;
use protocol::units::TICK;

/// The world plus the record of the tick being run.
pub struct ServerCore {
    world: RobotWorld,
    row: TelemetryRow,
    tick: Tick,
    failed: FailedSet,
    acks: Vec<u64>,
    /// World changes still to come, in tick order.
    world_changes: std::collections::VecDeque<WorldChange>,
}

impl ServerCore {
    /// Builds the robot's world at tick 0.
    pub fn new(robot: &Robot, config: &WorldConfig) -> Result<ServerCore, BuildError> {
        let mut row = TelemetryRow::new(robot);
        for (i, m) in robot.modules.iter().enumerate() {
            row.targets[i] = m.angle;
        }
        Ok(ServerCore {
            world: RobotWorld::build(robot, config)?,
            row,
            tick: 0,
            failed: FailedSet::NONE,
            acks: vec![0; robot.len()],
            world_changes: Default::default(),
        })
    }

    /// Schedules changes of the world (a scenario's `[[world.change]]`), in tick order: each is
    /// applied at the start of its tick, before the state is recorded, and appears in that
    /// tick's row ([`TelemetryRow::world_changes`]).
    pub fn schedule_world_changes(&mut self, mut changes: Vec<WorldChange>) {
        changes.sort_by_key(|c| c.tick);
        self.world_changes = changes.into();
    }

    /// The modules held failed.
    pub fn failed(&self) -> FailedSet {
        self.failed
    }

    /// Module `module` has died: from now on its setpoints are ignored and its joint follows
    /// `policy`: held where it is now (locked, as if the module were rigid), or limp.
    pub fn fail(&mut self, module: usize, policy: DeadServo) {
        if module >= self.row.targets.len() || self.failed.contains(module) {
            return;
        }
        self.failed.insert(module);
        match policy {
            DeadServo::Hold => {
                let angle = self.world.joint_angle(module);
                self.world.set_setpoint(module, angle, 0.0);
                self.world.set_locked(module, Some(angle));
                self.row.targets[module] = angle;
            }
            DeadServo::Limp => self.world.set_limp(module, true),
        }
        self.row.x[module] = 0.0;
        self.row.v[module] = 0.0;
    }

    /// Module `module` is back (a new process took its place): its setpoints count again.
    pub fn revive(&mut self, module: usize) {
        if self.failed.contains(module) {
            self.failed.remove(module);
            self.world.set_limp(module, false);
            self.world.set_locked(module, None);
        }
    }

    /// Carries out a fault event of either runner (the barrier's, or a death or restart the
    /// in-process runner takes from the scenario): a failed module's servo takes the dead-servo
    /// `policy`, a module back is revived. Returns the event to record.
    pub fn carry_out(&mut self, event: BarrierEvent, policy: DeadServo) -> FaultEvent {
        match event {
            BarrierEvent::Failed {
                who: Sender::Module(i),
                how,
            } => {
                self.fail(i, policy);
                FaultEvent::ModuleFailed { module: i, how }
            }
            BarrierEvent::Failed { how, .. } => FaultEvent::MasterGone { how },
            BarrierEvent::Rejoined {
                who: Sender::Module(i),
            } => {
                self.revive(i);
                FaultEvent::ModuleRejoined { module: i }
            }
            BarrierEvent::Rejoined { .. } => FaultEvent::MasterBack,
        }
    }

    /// The tick being run (or next to run).
    pub fn tick(&self) -> Tick {
        self.tick
    }

    /// The world.
    pub fn world(&self) -> &RobotWorld {
        &self.world
    }

    /// The world, for fault handling (limp servos).
    pub fn world_mut(&mut self) -> &mut RobotWorld {
        &mut self.world
    }

    /// The current tick's record.
    pub fn row(&self) -> &TelemetryRow {
        &self.row
    }

    /// Starts the tick: records the state at its start.
    pub fn begin_tick(&mut self) -> &TelemetryRow {
        self.row.world_changes.clear();
        while let Some(change) = self
            .world_changes
            .front()
            .filter(|c| c.tick <= self.tick)
            .copied()
        {
            self.world_changes.pop_front();
            if let Some(friction) = change.friction {
                self.world.set_friction(friction);
            }
            if let Some(gravity) = change.gravity {
                self.world.set_gravity(gravity);
            }
            if change.slope.is_some() || change.slope_direction.is_some() {
                let terrain = self.world.config().terrain;
                self.world.set_slope(
                    change.slope.unwrap_or(terrain.slope),
                    change.slope_direction.unwrap_or(terrain.slope_direction),
                );
            }
            self.row.world_changes.push(change);
        }
        self.row.tick = self.tick;
        self.row.time = self.tick as f64 * TICK;
        self.row.root = self.world.root_pose();
        self.world.joint_angles(&mut self.row.angles);
        self.world.part_poses(&mut self.row.parts);
        &self.row
    }

    /// Applies module `module`'s setpoint for this tick and records it.
    /// A failed module's setpoint is ignored, and so is one with a NaN or infinite number (it
    /// would reach the servo and the records): the previous setpoint stays in force, as for a
    /// lost packet. Returns whether the setpoint was applied.
    pub fn apply(&mut self, module: usize, setpoint: &SetpointMessage) -> bool {
        if module >= self.row.targets.len() || self.failed.contains(module) {
            return false;
        }
        let numbers = [setpoint.target, setpoint.rate, setpoint.x, setpoint.v];
        if !numbers.iter().all(|v| v.is_finite()) {
            tracing::warn!(
                module,
                ?setpoint,
                "setpoint with a non-finite number ignored"
            );
            return false;
        }
        self.world
            .set_setpoint(module, setpoint.target, setpoint.rate);
        self.row.targets[module] = setpoint.target;
        self.row.x[module] = setpoint.x;
        self.row.v[module] = setpoint.v;
        self.row.parent_age[module] = setpoint.parent_age;
        self.acks[module] = setpoint.master_seq;
        true
    }

    /// The newest master sequence number each module reported in the last setpoint applied (0:
    /// none): the acknowledgements the next tick message carries to the master.
    pub fn acks(&self) -> &[u64] {
        &self.acks
    }

    /// Ends the tick: steps 10 ms of physics.
    pub fn finish_tick(&mut self) {
        self.world.step_tick();
        self.tick += 1;
    }
}
