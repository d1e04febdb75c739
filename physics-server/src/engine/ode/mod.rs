//! The ODE engine (cargo feature `ode`; docs/model.md, "The ODE engine"): the Open Dynamics
//! Engine 0.16 (Debian's `libode-dev`, double precision) through our own binding ([`ffi`]), the
//! paper's engine. 5 QuickSteps of 2 ms per tick ([`WorldConfig::ode_step`],
//! [`WorldConfig::ode_iterations`] iterations each), each servo an implicit angular-motor row
//! ([`drive`]) beside its hinge, soft contacts with Coulomb friction.
//!
//! ODE runs single-threaded here and is deterministic: the same model, setpoints and changes
//! give bit-identical trajectories, in one process or another.

mod assemble;
mod drive;
mod ffi;
#[cfg(test)]
mod tests;

use super::{AnyEngine, Engine, ServoState, to_pose};
use crate::config::WorldConfig;
use crate::error::BuildError;
use crate::layout::Layout;
use assemble::{Assembly, Hinge, PartBox, RigidBody, assemble};
use ffi::{OdeWorld, Surface};
use protocol::pose::Pose;
use rapier3d::na::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};

/// Error reduction of the joints per step (ODE's default).
const JOINT_ERP: f64 = 0.2;
/// Constraint mixing of the joints (ODE's double-precision default), m/(N s).
const JOINT_CFM: f64 = 1e-10;

/// ODE's fine reference (`crate::engine::fine_reference`): 0.25 ms steps, eight per default
/// step, of 100 iterations.
pub(crate) fn fine_reference() -> WorldConfig {
    WorldConfig {
        engine: protocol::scenario::EngineKind::Ode,
        ode_step: WorldConfig::default().ode_step / 8.0,
        ode_iterations: 100,
        ..WorldConfig::default()
    }
}

/// Builds the ODE engine on `layout`.
pub(crate) fn build(layout: &Layout, config: &WorldConfig) -> Result<AnyEngine, BuildError> {
    Ok(Box::new(OdeEngine::build(layout, config)?))
}

/// ODE steps per tick under `config`: the whole number nearest `tick / ode_step`, at least 1.
fn steps_per_tick(config: &WorldConfig) -> u32 {
    ((config.tick / config.ode_step).round() as u32).max(1)
}

/// The contacts' softness: a spring-damper per contact point of natural frequency
/// `contact_hz`, critically damped for one module's mass, as ODE's error reduction and
/// constraint mixing for a step of `h` s; friction `mu`.
fn surface(config: &WorldConfig, mu: f64, h: f64) -> Surface {
    let omega = std::f64::consts::TAU * config.ground_contact_hz;
    let m = protocol::geometry::MODULE_MASS;
    let (kp, kd) = (m * omega * omega, 2.0 * m * omega);
    Surface {
        mu,
        erp: h * kp / (h * kp + kd),
        cfm: 1.0 / (h * kp + kd),
    }
}

/// A YaMoR robot in an ODE world on its ground.
pub(crate) struct OdeEngine {
    world: OdeWorld,
    bodies: Vec<RigidBody>,
    hinges: Vec<Hinge>,
    boxes: Vec<PartBox>,
    /// Step length, s, and steps per tick.
    step: f64,
    steps_per_tick: u32,
    /// Contacts of the friction in force.
    surface: Surface,
    /// The contacts' softness is set for this configuration.
    config: WorldConfig,
}

impl OdeEngine {
    fn build(layout: &Layout, config: &WorldConfig) -> Result<OdeEngine, BuildError> {
        ffi::init().map_err(|e| BuildError::Config {
            field: "engine",
            reason: match e {
                ffi::InitError::NotDouble => "the ODE library is not double precision".into(),
                ffi::InitError::Failed => "ODE could not be initialised".into(),
            },
        })?;
        let mut world = OdeWorld::new(
            crate::world::gravity(config),
            config.ode_iterations,
            JOINT_ERP,
            JOINT_CFM,
        );
        let Assembly {
            bodies,
            hinges,
            boxes,
        } = assemble(&mut world, layout, config);
        let steps_per_tick = steps_per_tick(config);
        let step = config.tick / f64::from(steps_per_tick);
        Ok(OdeEngine {
            world,
            bodies,
            hinges,
            boxes,
            step,
            steps_per_tick,
            surface: surface(config, config.friction, step),
            config: *config,
        })
    }

    /// World pose of an ODE body's frame.
    fn body_pose(&self, k: usize) -> Isometry3<f64> {
        let (p, q) = self.world.body_pose(self.bodies[k].body);
        Isometry3::from_parts(
            Translation3::new(p[0], p[1], p[2]),
            UnitQuaternion::new_unchecked(Quaternion::new(q[0], q[1], q[2], q[3])),
        )
    }

    /// World pose of a part's box.
    fn box_pose(&self, b: &PartBox) -> Isometry3<f64> {
        self.body_pose(b.rigid_body) * b.in_body
    }
}

impl Engine for OdeEngine {
    fn step_tick(&mut self, servos: &[ServoState], config: &WorldConfig) {
        // This thread may not have ODE's data yet (the world moved here); init allocates it.
        if ffi::init().is_err() {
            return;
        }
        for step in 0..self.steps_per_tick {
            let elapsed = f64::from(step) * self.step;
            for (hinge, state) in self.hinges.iter().zip(servos) {
                let (angle, omega) = self.world.hinge_state(hinge.joint);
                let r = drive::row(state, &config.servo, elapsed, angle, omega, self.step);
                self.world
                    .set_motor(hinge.motor, r.velocity, r.cfm, r.max_torque);
            }
            self.world.step(self.step, self.surface);
        }
    }

    fn set_friction(&mut self, friction: f64) {
        self.surface = surface(&self.config, friction, self.step);
    }

    fn set_gravity(&mut self, gravity: [f64; 3]) {
        self.world.set_gravity(gravity);
    }

    fn root_pose(&self) -> Pose {
        to_pose(&(self.body_pose(0) * self.bodies[0].frame_in_body))
    }

    fn joint_angle(&self, module: usize) -> f64 {
        self.hinges
            .get(module)
            .map_or(f64::NAN, |h| self.world.hinge_state(h.joint).0)
    }

    fn joint_rate(&self, module: usize) -> f64 {
        self.hinges
            .get(module)
            .map_or(f64::NAN, |h| self.world.hinge_state(h.joint).1)
    }

    /// The motor's constraint torque on the lever (its body 1) along the hinge, of the tick's
    /// last step: the whole servo law, drive and back-EMF.
    fn servo_torque(&self, module: usize) -> f64 {
        self.hinges.get(module).map_or(f64::NAN, |h| {
            let t = Vector3::from(self.world.motor_torque(h.motor));
            let frame = self.body_pose(h.carrier) * h.frame_in_carrier;
            t.dot(&(frame.rotation * Vector3::y()))
        })
    }

    fn lowest_point(&self) -> f64 {
        self.boxes
            .iter()
            .map(|b| crate::layout::lowest_corner(&self.box_pose(b), &b.half))
            .fold(f64::INFINITY, f64::min)
    }

    fn part_poses(&self, out: &mut [Pose]) {
        for (slot, b) in out.iter_mut().zip(&self.boxes) {
            *slot = to_pose(&self.box_pose(b));
        }
    }

    fn module_pose(&self, module: usize) -> Option<Pose> {
        let h = self.hinges.get(module)?;
        Some(to_pose(&(self.body_pose(h.carrier) * h.frame_in_carrier)))
    }
}
