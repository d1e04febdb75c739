//! Physical and numerical constants of the simulated world, each with its source or reason.
//!
//! Units: SI throughout (m, kg, s, rad, N m).

use crate::error::BuildError;

/// The RC servo of a YaMoR module, as a DC motor with a saturating PD drive.
///
/// The drive computes `u = stiffness * e + damping * de/dt + b * rate`, where `e` is the target
/// angle minus the joint angle and `rate` the target rate (the `b * rate` term is the back-EMF
/// feed-forward a speed-aware drive applies), and clamps `u` to `+-max_torque` (the supply
/// voltage limit). The motor then delivers `u - b * omega` with the back-EMF damping
/// `b = max_torque / max_speed` ([`ServoConfig::back_emf_damping`]), which reproduces a DC motor's
/// torque-speed line: stall torque `max_torque` at rest, no-load speed `max_speed` at full drive.
/// Unsaturated, the servo is a plain PD law on `e` with damping `damping + b` that follows a
/// moving target without lag; saturated, its speed cannot exceed `max_speed`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoConfig {
    /// Largest drive torque, N m (paper Section II: 0.73 N m).
    pub max_torque: f64,
    /// No-load speed at full drive, rad/s (paper Section II: 60 degrees / 0.16 s = 6.545 rad/s).
    pub max_speed: f64,
    /// Proportional gain, N m/rad. 5 N m/rad reaches full torque at 8.4 degrees of error, which
    /// puts the end of a 1 rad step in a linear (exponential) approach of time constant
    /// `(damping + b) / stiffness` = 52 ms: 90 % of a 1 rad step takes about 0.165 s (0.17 s measured
    /// at tick resolution), close to the rated 0.16 s per 60 degrees. Under a 0.25 N m load (one module held out horizontally at
    /// 0.1 m) it sags 0.05 rad.
    pub stiffness: f64,
    /// Derivative gain on the error rate, N m s/rad, in addition to the back-EMF damping `b`.
    /// 0.15 N m s/rad makes a limb carrying 0.01 kg m^2 (four modules) about half critically
    /// damped: zeta = (damping + b) / (2 sqrt(stiffness I)) = 0.59.
    pub damping: f64,
}

impl ServoConfig {
    /// Back-EMF damping `b = max_torque / max_speed`, N m s/rad (0.1115 for YaMoR): the slope of
    /// the DC motor's torque-speed line. It acts outside the torque clamp.
    pub fn back_emf_damping(&self) -> f64 {
        self.max_torque / self.max_speed
    }

    fn validate(&self) -> Result<(), BuildError> {
        positive("servo.max_torque", self.max_torque)?;
        positive("servo.max_speed", self.max_speed)?;
        positive("servo.stiffness", self.stiffness)?;
        non_negative("servo.damping", self.damping)
    }
}

impl Default for ServoConfig {
    fn default() -> Self {
        ServoConfig {
            max_torque: 0.73,
            max_speed: 60f64.to_radians() / 0.16,
            stiffness: 5.0,
            damping: 0.15,
        }
    }
}

/// Everything [`crate::RobotWorld::build`] needs besides the robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldConfig {
    /// The physics engine that steps the world (`[world] engine`, default rapier: every result
    /// so far is rapier's). The numerical fields below (`steps_per_tick`, `substeps`,
    /// `solver_sweeps`, `warmstart_joints`, `coulomb_friction`, `ground_contact_hz`) are rapier's.
    pub engine: protocol::scenario::EngineKind,
    /// Length of one tick, s: the bus period (paper Section III.B, [`protocol::units::TICK`]).
    pub tick: f64,
    /// Rapier steps per tick: dt = tick / steps_per_tick = 5 ms. Collision detection and the
    /// servo's saturation switch run once per step.
    pub steps_per_tick: u32,
    /// Solver substeps per rapier step (`IntegrationParameters::num_solver_iterations`): 5 give a
    /// 1 ms solver step, the resolution the dependency notes found stable (1/240 s with 4
    /// substeps); 1/60 s steps sank.
    pub substeps: u32,
    /// Gauss-Seidel sweeps per substep (`IntegrationParameters::num_internal_pgs_iterations`).
    /// Impulse joints meet the servo's motor row and the hinge's lock rows in one Gauss-Seidel
    /// solve, and the lever's centre of mass sits off the hinge axis, so one sweep does not
    /// converge: a limp lever falling under gravity should reach `torque / b`, and reaches 2.4x
    /// that with 1 sweep, 1.14x with 4, 1.034x with 6, 1.008x with 8. A 5-module snake's
    /// travelling wave (A = 0.5 rad, 2 s period, 72 degrees per module) crawls 0.21 m in 10 s
    /// with 1 sweep, 0.268 m with 4, 0.275 m with 6 and 0.276 m with 8 (reference with 8 sweeps
    /// of 0.125 ms substeps: 0.275 m). Cost per tick of an 11-module robot: 220, 290, 340 and
    /// 390 us for 1, 4, 6, 8 sweeps.
    pub solver_sweeps: u32,
    /// Warm-start the joint constraints (rapier's `warmstart_joints`): every substep starts from
    /// the impulses of the previous one instead of from zero, so fewer sweeps converge.
    pub warmstart_joints: bool,
    /// Gravitational acceleration, m/s^2, pointing along `-z` (standard gravity 9.81).
    pub gravity: f64,
    /// Coulomb friction coefficient between the modules and the ground, and between modules.
    /// The paper does not give it; 1.0 is ODE's customary `mu = 1` of robot simulations of the
    /// paper's time and lies in the range of rubber or soft plastic on a floor (0.8-1.0).
    pub friction: f64,
    /// Solve one friction constraint per contact point (rapier's Coulomb model) instead of one per
    /// manifold (Simplified). Locomotion lives on friction, so the exact model is the default.
    pub coulomb_friction: bool,
    /// Mass of a module's body part, kg. Assumption: the servo, the two Li-Ion batteries and the
    /// FPGA board sit in the body, so it carries 70 % of the 0.25 kg module (paper Section II).
    pub body_mass: f64,
    /// Mass of a module's U-shaped lever, kg: the remaining 30 % of the module.
    pub lever_mass: f64,
    /// Every collision box is this much smaller than its part on each side, m. Docked faces of
    /// parts in different rigid bodies then start 2 x 0.25 mm apart instead of touching, so they
    /// never generate jamming contacts at build; 0.25 mm is well below the model's other errors.
    pub collision_shrink: f64,
    /// Natural frequency of the contact constraints against the ground, Hz. Rapier's default is
    /// 60 Hz; the dependency notes measured under 0.2 mm ground penetration at 120-240 Hz.
    pub ground_contact_hz: f64,
    /// Put the ground in the world (servo tests without contacts turn it off).
    pub ground: bool,
    /// The ground: its relief and slope (default flat and level, today's ground). A slope turns
    /// gravity ([`protocol::scenario::Terrain::up`]): every pose is in the ground's frame.
    pub terrain: protocol::scenario::Terrain,
    /// Where the root module's frame starts in the ground plane, m (the origin in every run;
    /// tests place a robot elsewhere on a relief). The robot is lifted onto the ground there.
    pub start: [f64; 2],
    /// The MuJoCo engine's numerics (`[world.mujoco]`; the MuJoCo engine only, `crate::mjcf`):
    /// its step (2 ms, five per tick; a tick takes the whole number of steps nearest to
    /// `tick / step`), integrator (implicitfast) and contact time constant (4 ms).
    pub mujoco: protocol::scenario::MujocoSettings,
    /// Length of one ODE step, s (the ODE engine only; docs/model.md, "The ODE engine"): 2 ms,
    /// five QuickSteps per tick. A tick takes the whole number of steps nearest to
    /// `tick / ode_step`.
    pub ode_step: f64,
    /// QuickStep iterations per ODE step (the ODE engine only): 20.
    pub ode_iterations: u32,
    /// Hold the root module's body fixed in space (servo tests and benchmarks, not locomotion).
    pub fixed_root: bool,
    /// The servo of every module.
    pub servo: ServoConfig,
}

impl Default for WorldConfig {
    fn default() -> Self {
        WorldConfig {
            engine: protocol::scenario::EngineKind::Rapier,
            tick: protocol::units::TICK,
            steps_per_tick: 2,
            substeps: 5,
            solver_sweeps: 6,
            warmstart_joints: false,
            gravity: 9.81,
            friction: 1.0,
            coulomb_friction: true,
            body_mass: 0.7 * protocol::geometry::MODULE_MASS,
            lever_mass: 0.3 * protocol::geometry::MODULE_MASS,
            collision_shrink: 0.25e-3,
            ground_contact_hz: 120.0,
            ground: true,
            terrain: protocol::scenario::Terrain::default(),
            start: [0.0, 0.0],
            mujoco: protocol::scenario::MujocoSettings::default(),
            ode_step: 0.002,
            ode_iterations: 20,
            fixed_root: false,
            servo: ServoConfig::default(),
        }
    }
}

impl WorldConfig {
    /// Today's world with the values a scenario's `[world]` section sets (validated there,
    /// [`protocol::scenario::WorldSection::validate`]); the changes during the run are not part
    /// of it (the physics server applies them at their ticks).
    pub fn from_section(section: &protocol::scenario::WorldSection) -> WorldConfig {
        let mut config = WorldConfig::default();
        if let Some(engine) = section.engine {
            config.engine = engine;
        }
        if let Some(friction) = section.friction {
            config.friction = friction;
        }
        if let Some(gravity) = section.gravity {
            config.gravity = gravity;
        }
        if let Some(fraction) = section.body_mass_fraction {
            config.body_mass = fraction * protocol::geometry::MODULE_MASS;
            config.lever_mass = (1.0 - fraction) * protocol::geometry::MODULE_MASS;
        }
        if let Some(hz) = section.contact_hz {
            config.ground_contact_hz = hz;
        }
        if section.solver == Some(protocol::scenario::SolverProfile::Fast) {
            config.substeps = 2;
            config.solver_sweeps = 2;
        }
        if let Some(servo) = &section.servo {
            let s = &mut config.servo;
            s.max_torque = servo.stall_torque.unwrap_or(s.max_torque);
            s.max_speed = servo.no_load_speed.unwrap_or(s.max_speed);
            s.stiffness = servo.stiffness.unwrap_or(s.stiffness);
            s.damping = servo.damping.unwrap_or(s.damping);
        }
        if let Some(terrain) = &section.terrain {
            config.terrain = terrain.terrain();
        }
        if let Some(mujoco) = &section.mujoco {
            config.mujoco = mujoco.settings();
        }
        config
    }

    /// Every value of `[world]` this configuration has, defaults included, with `changes` (what
    /// a run directory's `world.toml` records).
    pub fn to_section(
        &self,
        changes: &[protocol::scenario::WorldChangeSpec],
    ) -> protocol::scenario::WorldSection {
        use protocol::scenario::{ServoSection, SolverProfile, WorldSection};
        let fast = WorldConfig::from_section(&WorldSection {
            solver: Some(SolverProfile::Fast),
            ..WorldSection::default()
        });
        let solver = if (self.substeps, self.solver_sweeps) == (fast.substeps, fast.solver_sweeps) {
            SolverProfile::Fast
        } else {
            SolverProfile::Paper
        };
        WorldSection {
            engine: Some(self.engine),
            friction: Some(self.friction),
            gravity: Some(self.gravity),
            body_mass_fraction: Some(self.body_mass / (self.body_mass + self.lever_mass)),
            contact_hz: Some(self.ground_contact_hz),
            solver: Some(solver),
            servo: Some(ServoSection {
                stall_torque: Some(self.servo.max_torque),
                no_load_speed: Some(self.servo.max_speed),
                stiffness: Some(self.servo.stiffness),
                damping: Some(self.servo.damping),
            }),
            terrain: Some(self.terrain.to_section()),
            // Only a MuJoCo world records MuJoCo's numerics: a rapier run's world.toml stays as
            // it was.
            mujoco: (self.engine == protocol::scenario::EngineKind::Mujoco)
                .then(|| self.mujoco.to_section()),
            changes: changes.to_vec(),
        }
    }

    /// Length of one rapier step, s.
    pub fn dt(&self) -> f64 {
        self.tick / f64::from(self.steps_per_tick)
    }

    /// Length of one solver substep, s.
    pub fn substep_dt(&self) -> f64 {
        self.dt() / f64::from(self.substeps)
    }

    /// Checks every value; the error names the first bad field.
    pub fn validate(&self) -> Result<(), BuildError> {
        positive("tick", self.tick)?;
        if self.steps_per_tick == 0 {
            return Err(BuildError::Config {
                field: "steps_per_tick",
                reason: "must be at least 1".into(),
            });
        }
        if self.substeps == 0 {
            return Err(BuildError::Config {
                field: "substeps",
                reason: "must be at least 1".into(),
            });
        }
        if self.solver_sweeps == 0 {
            return Err(BuildError::Config {
                field: "solver_sweeps",
                reason: "must be at least 1".into(),
            });
        }
        finite("gravity", self.gravity)?;
        non_negative("friction", self.friction)?;
        positive("body_mass", self.body_mass)?;
        positive("lever_mass", self.lever_mass)?;
        non_negative("collision_shrink", self.collision_shrink)?;
        let thinnest = protocol::geometry::HEIGHT.min(protocol::geometry::BODY_LENGTH);
        if self.collision_shrink >= 0.1 * thinnest {
            return Err(BuildError::Config {
                field: "collision_shrink",
                reason: format!(
                    "{} m is not small against the module ({} m)",
                    self.collision_shrink, thinnest
                ),
            });
        }
        positive("ground_contact_hz", self.ground_contact_hz)?;
        if self.engine == protocol::scenario::EngineKind::Mujoco {
            self.mujoco
                .validate(self.tick)
                .map_err(|e| BuildError::Config {
                    field: "mujoco",
                    reason: e.to_string(),
                })?;
        }
        positive("ode_step", self.ode_step)?;
        if self.ode_iterations == 0 {
            return Err(BuildError::Config {
                field: "ode_iterations",
                reason: "must be at least 1".into(),
            });
        }
        finite("terrain.slope", self.terrain.slope)?;
        finite("terrain.slope_direction", self.terrain.slope_direction)?;
        finite("start", self.start[0])?;
        finite("start", self.start[1])?;
        self.servo.validate()
    }
}

fn finite(field: &'static str, value: f64) -> Result<(), BuildError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(BuildError::Config {
            field,
            reason: format!("{value} is not a finite number"),
        })
    }
}

fn positive(field: &'static str, value: f64) -> Result<(), BuildError> {
    finite(field, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(BuildError::Config {
            field,
            reason: format!("{value} must be positive"),
        })
    }
}

fn non_negative(field: &'static str, value: f64) -> Result<(), BuildError> {
    finite(field, value)?;
    if value >= 0.0 {
        Ok(())
    } else {
        Err(BuildError::Config {
            field,
            reason: format!("{value} must not be negative"),
        })
    }
}
