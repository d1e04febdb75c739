//! The MuJoCo engine (cargo feature `mujoco`; docs/model.md, "The MuJoCo engine"): MuJoCo 3.17
//! through `mujoco-rs`, compiled from the MJCF of [`crate::mjcf`], by default 5 steps of 2 ms per
//! tick with the implicitfast integrator (`[world.mujoco]`), each servo a general actuator
//! ([`drive`]).
//!
//! MuJoCo runs single-threaded here and is deterministic: the same model, setpoints and changes
//! give bit-identical trajectories, in one process or another.

mod drive;
#[cfg(test)]
mod tests;

use super::{AnyEngine, Engine, ServoState, to_pose};
use crate::config::WorldConfig;
use crate::error::BuildError;
use crate::layout::Layout;
use crate::mjcf;
use drive::{Mode, actuator, servo_control};
use mujoco_rs::prelude::{MjData, MjModel, MjtObjBase};
use protocol::pose::Pose;
use rapier3d::na::{Isometry3, Quaternion, Translation3, UnitQuaternion};

/// One module's hinge: where MuJoCo keeps it.
#[derive(Debug, Clone, Copy)]
struct Hinge {
    /// Address of its angle in `qpos`.
    qpos: usize,
    /// Address of its rate in `qvel`.
    dof: usize,
    /// Its actuator.
    actuator: usize,
    /// The law the actuator applies now.
    mode: Mode,
    /// The MuJoCo body carrying the module's body part, and the module frame in that body.
    carrier: usize,
    frame_in_carrier: Isometry3<f64>,
}

/// One part's collision box.
#[derive(Debug, Clone, Copy)]
struct Box_ {
    geom: usize,
    body: usize,
    /// Half extents, m.
    half: [f64; 3],
}

/// A YaMoR robot in a MuJoCo model on its ground.
pub(crate) struct MujocoEngine {
    data: MjData<Box<MjModel>>,
    steps_per_tick: u32,
    root: usize,
    hinges: Vec<Hinge>,
    boxes: Vec<Box_>,
}

/// MuJoCo's fine reference (`crate::engine::fine_reference`): the default world in 0.25 ms
/// steps, eight per default step, with the default integrator and contact time constant.
pub(crate) fn fine_reference() -> WorldConfig {
    let today = WorldConfig::default().mujoco;
    WorldConfig {
        engine: protocol::scenario::EngineKind::Mujoco,
        mujoco: protocol::scenario::MujocoSettings {
            step: today.step / 8.0,
            ..today
        },
        ..WorldConfig::default()
    }
}

/// Builds the MuJoCo engine on `layout`.
pub(crate) fn build(layout: &Layout, config: &WorldConfig) -> Result<AnyEngine, BuildError> {
    Ok(Box::new(MujocoEngine::build(layout, config)?))
}

impl MujocoEngine {
    /// Compiles the MJCF of `layout` under `config` and finds every hinge, actuator and box.
    fn build(layout: &Layout, config: &WorldConfig) -> Result<MujocoEngine, BuildError> {
        route_messages();
        let names: Vec<String> = (0..layout.module_frames.len())
            .map(|i| format!("m{i}"))
            .collect();
        let xml = mjcf::write(layout, config, "yamor", &names);
        let model = MjModel::from_xml_string(&xml).map_err(|e| BuildError::Config {
            field: "engine",
            reason: format!("MuJoCo refused the model: {e}"),
        })?;
        let find = |kind: MjtObjBase, name: &str| {
            model
                .name_to_id(kind, name)
                .ok_or_else(|| BuildError::Config {
                    field: "engine",
                    reason: format!("the MuJoCo model has no {name}"),
                })
        };
        let root = find(MjtObjBase::mjOBJ_BODY, &mjcf::body_name(&names, 0))?;
        let mut hinges = Vec::with_capacity(names.len());
        for (i, name) in names.iter().enumerate() {
            let joint = find(MjtObjBase::mjOBJ_JOINT, name)?;
            let carrier_rb = layout.body_of[i];
            hinges.push(Hinge {
                qpos: model.jnt_qposadr()[joint] as usize,
                dof: model.jnt_dofadr()[joint] as usize,
                actuator: find(MjtObjBase::mjOBJ_ACTUATOR, name)?,
                mode: Mode::Servo,
                carrier: find(MjtObjBase::mjOBJ_BODY, &mjcf::body_name(&names, carrier_rb))?,
                frame_in_carrier: layout.rigid_bodies[carrier_rb].inverse()
                    * layout.module_frames[i],
            });
        }
        let mut boxes = Vec::with_capacity(layout.parts.len());
        for part in &layout.parts {
            let geom = find(
                MjtObjBase::mjOBJ_GEOM,
                &mjcf::geom_name(&names, part.module, part.part),
            )?;
            let body = model.geom_bodyid()[geom] as usize;
            let h = part.half_extents;
            boxes.push(Box_ {
                geom,
                body,
                half: [h.x, h.y, h.z],
            });
        }
        let mut data = MjData::new(Box::new(model));
        data.forward();
        Ok(MujocoEngine {
            data,
            steps_per_tick: mjcf::steps_per_tick(config),
            root,
            hinges,
            boxes,
        })
    }
}

/// Sends MuJoCo's warnings to the log (once per process, before the first model), instead of
/// MuJoCo's own printing.
fn route_messages() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // SAFETY: the first call runs before this process uses MuJoCo anywhere (every model is
        // built after this), and the handler is thread-safe.
        unsafe { mujoco_rs::prelude::set_log_handler(log_message) };
    });
}

fn log_message(message: &mujoco_rs::prelude::MjLogMessage) {
    use mujoco_rs::prelude::MjtLogLevel;
    let body = message.body().unwrap_or("");
    match message.level() {
        MjtLogLevel::mjLOG_ERROR | MjtLogLevel::mjLOG_WARNING => {
            tracing::warn!(target: "mujoco", "{} {body}", message.subject());
        }
        _ => tracing::debug!(target: "mujoco", "{} {body}", message.subject()),
    }
}

impl MujocoEngine {
    /// Sets each hinge's actuator for its servo's state at `elapsed` s into the tick.
    fn drive(&mut self, servos: &[ServoState], config: &WorldConfig, elapsed: f64) {
        for (hinge, state) in self.hinges.iter_mut().zip(servos) {
            let (mode, ctrl) = if let Some(angle) = state.locked {
                (Mode::Locked, angle)
            } else if state.limp {
                (Mode::Limp, 0.0)
            } else {
                let s = state.setpoint;
                let target = s.target + s.rate * elapsed;
                (Mode::Servo, servo_control(&config.servo, target, s.rate))
            };
            if mode != hinge.mode {
                let a = actuator(mode, &config.servo);
                // SAFETY: only parameter values change, never a size, an index or an address.
                let model = unsafe { self.data.model_mut() };
                let gains = unsafe { model.actuator_gainprm_mut() };
                gains[hinge.actuator][0] = a.gain;
                let bias = &mut model.actuator_biasprm_mut()[hinge.actuator];
                bias[0] = 0.0;
                bias[1] = a.bias_angle;
                bias[2] = a.bias_rate;
                model.actuator_forcerange_mut()[hinge.actuator] = [-a.force_limit, a.force_limit];
                hinge.mode = mode;
            }
            self.data.ctrl_mut()[hinge.actuator] = ctrl;
        }
    }

    /// World pose of MuJoCo body `body` (after the tick's kinematics).
    fn body_pose(&self, body: usize) -> Isometry3<f64> {
        let p = self.data.xpos()[body];
        let q = self.data.xquat()[body];
        Isometry3::from_parts(
            Translation3::new(p[0], p[1], p[2]),
            UnitQuaternion::new_unchecked(Quaternion::new(q[0], q[1], q[2], q[3])),
        )
    }

    /// World pose of a part's box.
    fn box_pose(&self, b: &Box_) -> Pose {
        let p = self.data.geom_xpos()[b.geom];
        let body = self.data.xquat()[b.body];
        let local = self.data.model().geom_quat()[b.geom];
        let q = Quaternion::new(body[0], body[1], body[2], body[3])
            * Quaternion::new(local[0], local[1], local[2], local[3]);
        Pose {
            position: p,
            orientation: [q.i, q.j, q.k, q.w],
        }
    }
}

impl Engine for MujocoEngine {
    fn step_tick(&mut self, servos: &[ServoState], config: &WorldConfig) {
        let h = self.data.model_opt().timestep;
        for step in 0..self.steps_per_tick {
            self.drive(servos, config, f64::from(step) * h);
            self.data.step();
        }
        // mj_step leaves the body poses of the step's start: bring them to the state after it.
        self.data.kinematics();
    }

    fn set_friction(&mut self, friction: f64) {
        // SAFETY: only parameter values change, never a size, an index or an address (the
        // contacts' dimension is read at each step's collision detection).
        let model = unsafe { self.data.model_mut() };
        for f in model.geom_friction_mut() {
            f[0] = friction;
        }
        let condim = mjcf::contact_dimension(friction);
        for c in unsafe { model.geom_condim_mut() } {
            *c = condim;
        }
    }

    fn set_gravity(&mut self, gravity: [f64; 3]) {
        self.data.model_opt_mut().gravity = gravity;
    }

    fn root_pose(&self) -> Pose {
        to_pose(&self.body_pose(self.root))
    }

    fn joint_angle(&self, module: usize) -> f64 {
        self.hinges
            .get(module)
            .map_or(f64::NAN, |h| self.data.qpos()[h.qpos])
    }

    fn joint_rate(&self, module: usize) -> f64 {
        self.hinges
            .get(module)
            .map_or(f64::NAN, |h| self.data.qvel()[h.dof])
    }

    fn servo_torque(&self, module: usize) -> f64 {
        // The actuator's force of the last step (the clamped drive) plus the back-EMF at the
        // rate it ended with: implicitfast integrates the joint damping implicitly, so the step
        // applied `-b omega` of its end.
        self.hinges.get(module).map_or(f64::NAN, |h| {
            let b = self.data.model().dof_damping()[h.dof];
            self.data.actuator_force()[h.actuator] - b * self.data.qvel()[h.dof]
        })
    }

    fn lowest_point(&self) -> f64 {
        self.boxes
            .iter()
            .map(|b| {
                let z = self.data.geom_xpos()[b.geom][2];
                let m = self.data.geom_xmat()[b.geom];
                // Row 2 of the row-major rotation: the world z of each box axis.
                z - (0..3).map(|k| m[6 + k].abs() * b.half[k]).sum::<f64>()
            })
            .fold(f64::INFINITY, f64::min)
    }

    fn part_poses(&self, out: &mut [Pose]) {
        for (slot, b) in out.iter_mut().zip(&self.boxes) {
            *slot = self.box_pose(b);
        }
    }

    fn module_pose(&self, module: usize) -> Option<Pose> {
        let h = self.hinges.get(module)?;
        Some(to_pose(&(self.body_pose(h.carrier) * h.frame_in_carrier)))
    }
}
