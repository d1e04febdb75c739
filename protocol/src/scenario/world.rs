//! The `[world]` section of a scenario: the physical parameters of the simulated world, and
//! changes to them during the run (docs/model.md, "The world and the servo").
//!
//! ```toml
//! [world]
//! engine = "rapier"           # or "mujoco", "ode" (a binary built with that cargo feature)
//! friction = 1.0              # Coulomb coefficient, modules on the ground and on each other
//! gravity = 9.81              # m/s^2
//! body_mass_fraction = 0.7    # the body part's share of the module's 0.25 kg (the lever: rest)
//! contact_hz = 120.0          # natural frequency of the ground contacts, Hz (contact softness)
//! solver = "paper"            # or "fast": fewer solver iterations, for smoke tests only
//! [world.servo]
//! stall_torque = 0.73         # N m
//! no_load_speed = 6.545       # rad/s
//! stiffness = 5.0             # PD gain, N m/rad
//! damping = 0.15              # PD gain, N m s/rad
//! [world.mujoco]             # the MuJoCo engine's numerics: see `mujoco.rs`
//! step = 0.002                # s
//! [world.terrain]            # the ground: see `terrain.rs` (flat and level by default)
//! kind = "rough"
//! slope = 5.0                 # degrees
//! [[world.change]]
//! time = 1200.0               # s of simulated time
//! friction = 0.5
//! terrain = { slope = 10.0 }  # only the slope (and its direction) can change during a run
//! ```
//!
//! (No field is skipped when serialised: the section also travels in postcard checkpoints, which
//! are not self-describing; TOML leaves `None` out by itself.)
//!
//! Every field is optional; an absent field keeps the hardware-faithful default (the values of
//! `physics_server::WorldConfig::default`, documented there). [`WorldSection::validate`] checks
//! each against the range [`WORLD_RANGES`] states, with the reason for the range.

use super::mujoco::MujocoSection;
use super::range::{Range, WorldSectionError};
use super::terrain::{RELIEF_CHANGE_REFUSED, TerrainSection};
use crate::message::Tick;
use crate::units::TICK;
use serde::{Deserialize, Serialize};

/// The physics engine that steps the world (docs/model.md, "The engines").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EngineKind {
    /// rapier3d (the default: every result so far is rapier's).
    #[default]
    Rapier,
    /// MuJoCo (a binary built with the cargo feature `mujoco`).
    Mujoco,
    /// ODE, the paper's engine (a binary built with the cargo feature `ode`).
    Ode,
}

impl EngineKind {
    /// Every engine, the default first.
    pub const ALL: [EngineKind; 3] = [EngineKind::Rapier, EngineKind::Mujoco, EngineKind::Ode];

    /// Its name in files and on the command line: `rapier`, `mujoco`, `ode`.
    pub fn name(self) -> &'static str {
        match self {
            EngineKind::Rapier => "rapier",
            EngineKind::Mujoco => "mujoco",
            EngineKind::Ode => "ode",
        }
    }
}

impl std::fmt::Display for EngineKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for EngineKind {
    type Err = String;

    fn from_str(name: &str) -> Result<EngineKind, String> {
        EngineKind::ALL
            .into_iter()
            .find(|e| e.name() == name)
            .ok_or_else(|| format!("`{name}` is not an engine: rapier, mujoco or ode"))
    }
}

/// Which solver settings the physics uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolverProfile {
    /// The accurate settings every result is computed with (10 substeps of 6 sweeps per tick).
    #[default]
    Paper,
    /// 4 substeps of 2 sweeps per tick: about 3x faster and a few percent off on a snake's crawl
    /// (`yamor bench --accuracy`). For smoke tests and quick looks, never for results.
    Fast,
}

/// The servo of every module.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServoSection {
    /// Stall torque, N m (the drive's torque limit).
    #[serde(default)]
    pub stall_torque: Option<f64>,
    /// No-load speed at full drive, rad/s.
    #[serde(default)]
    pub no_load_speed: Option<f64>,
    /// Proportional gain, N m/rad.
    #[serde(default)]
    pub stiffness: Option<f64>,
    /// Derivative gain, N m s/rad.
    #[serde(default)]
    pub damping: Option<f64>,
}

/// A change of the world at a time of the run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldChangeSpec {
    /// When, s of simulated time (applied at the tick nearest to it).
    pub time: f64,
    /// New friction coefficient.
    #[serde(default)]
    pub friction: Option<f64>,
    /// New gravitational acceleration, m/s^2.
    #[serde(default)]
    pub gravity: Option<f64>,
    /// New slope of the ground: only `slope` and `slope_direction` may be given (the relief
    /// cannot change, [`RELIEF_CHANGE_REFUSED`]).
    #[serde(default)]
    pub terrain: Option<TerrainSection>,
}

/// A world change due at a tick: what the physics server applies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldChange {
    /// The tick it takes effect at: the state recorded at that tick is already under it.
    pub tick: Tick,
    /// New friction coefficient, if it changes.
    pub friction: Option<f64>,
    /// New gravity, m/s^2, if it changes.
    pub gravity: Option<f64>,
    /// New slope of the ground, degrees, if it changes.
    pub slope: Option<f64>,
    /// New uphill heading, degrees from `+x`, if it changes.
    pub slope_direction: Option<f64>,
}

/// The `[world]` section.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSection {
    /// The physics engine (absent: rapier).
    #[serde(default)]
    pub engine: Option<EngineKind>,
    /// Coulomb friction coefficient between the modules and the ground, and between modules.
    #[serde(default)]
    pub friction: Option<f64>,
    /// Gravitational acceleration, m/s^2 (pointing down).
    #[serde(default)]
    pub gravity: Option<f64>,
    /// The body part's share of a module's mass; the lever carries the rest.
    #[serde(default)]
    pub body_mass_fraction: Option<f64>,
    /// Natural frequency of the ground contact constraints, Hz: lower is softer.
    #[serde(default)]
    pub contact_hz: Option<f64>,
    /// The solver profile.
    #[serde(default)]
    pub solver: Option<SolverProfile>,
    /// The servo.
    #[serde(default)]
    pub servo: Option<ServoSection>,
    /// The ground (absent: flat and level).
    #[serde(default)]
    pub terrain: Option<TerrainSection>,
    /// The MuJoCo engine's numerics (absent: its defaults; rapier ignores them).
    #[serde(default)]
    pub mujoco: Option<MujocoSection>,
    /// Changes during the run, in any order.
    #[serde(default, rename = "change")]
    pub changes: Vec<WorldChangeSpec>,
}

/// The ranges of the `[world]` fields.
pub const WORLD_RANGES: [Range; 8] = [
    Range {
        field: "world.friction",
        min: 0.0,
        min_inclusive: true,
        max: 3.0,
        reason: "0 is ice; rubber on concrete is about 1, and no floor grips much above 2",
    },
    Range {
        field: "world.gravity",
        min: 0.0,
        min_inclusive: true,
        max: 30.0,
        reason: "from weightless to three times the Earth's",
    },
    Range {
        field: "world.body_mass_fraction",
        min: 0.05,
        min_inclusive: true,
        max: 0.95,
        reason: "each part keeps at least 5 % of the mass, so no rigid body is nearly massless",
    },
    Range {
        field: "world.contact_hz",
        min: 10.0,
        min_inclusive: true,
        max: 500.0,
        reason: "below 10 Hz the robot sinks into the ground; the 1 ms solver substep resolves \
                 at most 500 Hz",
    },
    Range {
        field: "world.servo.stall_torque",
        min: 0.0,
        min_inclusive: false,
        max: 20.0,
        reason: "a positive torque; 20 N m is far beyond any hobby servo of the module's size",
    },
    Range {
        field: "world.servo.no_load_speed",
        min: 0.0,
        min_inclusive: false,
        max: 60.0,
        reason: "a positive speed; above 60 rad/s a lever turns more than 0.6 rad in one 10 ms \
                 tick",
    },
    Range {
        field: "world.servo.stiffness",
        min: 0.0,
        min_inclusive: false,
        max: 500.0,
        reason: "a positive gain; above 500 N m/rad the drive is stiffer than the 1 ms solver \
                 substep resolves for a lever",
    },
    Range {
        field: "world.servo.damping",
        min: 0.0,
        min_inclusive: true,
        max: 50.0,
        reason: "no negative damping; 50 N m s/rad would freeze the lever",
    },
];

fn range(field: &str) -> &'static Range {
    WORLD_RANGES
        .iter()
        .find(|r| r.field == field)
        .expect("every world field has a range")
}

impl WorldSection {
    /// Checks every value, and that every change lies within a run of `duration` s and changes
    /// something. The error names the first bad field.
    pub fn validate(&self, duration: f64) -> Result<(), WorldSectionError> {
        let check = |field: &str, value: Option<f64>| match value {
            Some(v) => range(field).check(v),
            None => Ok(()),
        };
        check("world.friction", self.friction)?;
        check("world.gravity", self.gravity)?;
        check("world.body_mass_fraction", self.body_mass_fraction)?;
        check("world.contact_hz", self.contact_hz)?;
        if let Some(servo) = &self.servo {
            check("world.servo.stall_torque", servo.stall_torque)?;
            check("world.servo.no_load_speed", servo.no_load_speed)?;
            check("world.servo.stiffness", servo.stiffness)?;
            check("world.servo.damping", servo.damping)?;
        }
        if let Some(terrain) = &self.terrain {
            terrain.validate()?;
        }
        if let Some(mujoco) = &self.mujoco {
            mujoco.settings().validate(TICK)?;
        }
        for (i, change) in self.changes.iter().enumerate() {
            let at = |field: &str, problem: String| WorldSectionError {
                field: field.to_string(),
                problem: format!("change #{}: {problem}", i + 1),
            };
            if !(change.time.is_finite() && change.time >= 0.0 && change.time < duration) {
                return Err(at(
                    "world.change.time",
                    format!(
                        "{} s is not within the run (0 to {} s)",
                        crate::quote::value(change.time),
                        crate::quote::value(duration)
                    ),
                ));
            }
            let slope = change.terrain.unwrap_or_default();
            let relief = [
                ("kind", slope.kind.is_some()),
                ("amplitude", slope.amplitude.is_some()),
                ("wavelength", slope.wavelength.is_some()),
                ("seed", slope.seed.is_some()),
                ("height", slope.height.is_some()),
                ("spacing", slope.spacing.is_some()),
                ("extent", slope.extent.is_some()),
            ];
            if let Some((name, _)) = relief.iter().find(|(_, given)| *given) {
                return Err(at(
                    &format!("world.change.terrain.{name}"),
                    RELIEF_CHANGE_REFUSED.into(),
                ));
            }
            if change.friction.is_none()
                && change.gravity.is_none()
                && slope.slope.is_none()
                && slope.slope_direction.is_none()
            {
                return Err(at(
                    "world.change",
                    "changes nothing: give friction, gravity, terrain.slope or \
                     terrain.slope_direction"
                        .into(),
                ));
            }
            check("world.friction", change.friction)
                .and_then(|()| check("world.gravity", change.gravity))
                .and_then(|()| super::terrain::check("world.terrain.slope", slope.slope))
                .and_then(|()| {
                    super::terrain::check("world.terrain.slope_direction", slope.slope_direction)
                })
                .map_err(|e| at(&e.field.replacen("world.", "world.change.", 1), e.problem))?;
        }
        Ok(())
    }

    /// The changes as the physics server applies them: at their ticks, in time order (two
    /// changes at one tick apply in file order).
    pub fn changes(&self) -> Vec<WorldChange> {
        let mut changes: Vec<WorldChange> = self
            .changes
            .iter()
            .map(|c| WorldChange {
                tick: (c.time / TICK).round() as Tick,
                friction: c.friction,
                gravity: c.gravity,
                slope: c.terrain.and_then(|t| t.slope),
                slope_direction: c.terrain.and_then(|t| t.slope_direction),
            })
            .collect();
        changes.sort_by_key(|c| c.tick);
        changes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<WorldSection, toml::de::Error> {
        toml::from_str(text)
    }

    #[test]
    fn an_empty_section_keeps_every_default_and_is_valid() {
        let world = parse("").expect("parses");
        assert_eq!(world, WorldSection::default());
        assert!(world.validate(10.0).is_ok());
    }

    #[test]
    fn every_out_of_range_value_is_refused_with_its_field_named() {
        for (text, field) in [
            ("friction = -0.1", "world.friction"),
            ("friction = nan", "world.friction"),
            ("gravity = 100.0", "world.gravity"),
            ("body_mass_fraction = 1.0", "world.body_mass_fraction"),
            ("contact_hz = 5.0", "world.contact_hz"),
            ("[servo]\nstall_torque = 0.0", "world.servo.stall_torque"),
            ("[servo]\nno_load_speed = -1.0", "world.servo.no_load_speed"),
            ("[servo]\nstiffness = 1e9", "world.servo.stiffness"),
            ("[servo]\ndamping = -0.5", "world.servo.damping"),
            (
                "[[change]]\ntime = 20.0\nfriction = 0.5",
                "world.change.time",
            ),
            ("[[change]]\ntime = 1.0", "world.change"),
            (
                "[[change]]\ntime = 1.0\nterrain = { kind = \"rough\" }",
                "world.change.terrain.kind",
            ),
            (
                "[[change]]\ntime = 1.0\nterrain = { slope = 45.0 }",
                "world.change.terrain.slope",
            ),
            ("[terrain]\nslope = 40.0", "world.terrain.slope"),
            ("[mujoco]\nstep = 0.003", "world.mujoco.step"),
            (
                "[mujoco]\ncontact_time = 0.001",
                "world.mujoco.contact_time",
            ),
            (
                "[[change]]\ntime = 1.0\nfriction = 9.0",
                "world.change.friction",
            ),
        ] {
            let err = parse(text).expect(text).validate(10.0).expect_err(text);
            assert_eq!(err.field, field, "{text}: {err}");
        }
    }

    #[test]
    fn the_engine_is_rapier_mujoco_or_ode_and_anything_else_is_refused_with_the_choices() {
        assert_eq!(parse("").expect("parses").engine, None);
        for engine in EngineKind::ALL {
            let text = format!("engine = \"{engine}\"");
            assert_eq!(parse(&text).expect("parses").engine, Some(engine));
            assert_eq!(engine.name().parse::<EngineKind>(), Ok(engine));
        }
        let err = parse("engine = \"bullet\"")
            .expect_err("unknown")
            .to_string();
        assert!(err.contains("bullet") && err.contains("mujoco"), "{err}");
        let err = "bullet".parse::<EngineKind>().expect_err("unknown");
        assert!(err.contains("rapier, mujoco or ode"), "{err}");
        assert_eq!(EngineKind::default(), EngineKind::Rapier);
    }

    #[test]
    fn an_unknown_field_is_refused() {
        let err = parse("frction = 0.5").expect_err("unknown").to_string();
        assert!(err.contains("frction"), "{err}");
        assert!(parse("[servo]\ntorque = 1.0").is_err());
    }

    #[test]
    fn changes_fall_on_the_nearest_tick_in_time_order() {
        let world = parse(
            "[[change]]\ntime = 2.004\nfriction = 0.5\n[[change]]\ntime = 1.0\ngravity = 5.0",
        )
        .expect("parses");
        world.validate(10.0).expect("valid");
        let changes = world.changes();
        assert_eq!(changes[0].tick, 100);
        assert_eq!(changes[0].gravity, Some(5.0));
        assert_eq!(changes[1].tick, 200);
        assert_eq!(changes[1].friction, Some(0.5));
    }

    #[test]
    fn a_slope_change_is_a_change_and_a_relief_change_is_refused_with_the_reason() {
        let world = parse("[[change]]\ntime = 1.0\nterrain = { slope = 5.0 }").expect("parses");
        world.validate(10.0).expect("valid");
        assert_eq!(world.changes()[0].slope, Some(5.0));
        assert_eq!(world.changes()[0].slope_direction, None);
        let err = parse("[[change]]\ntime = 1.0\n[change.terrain]\namplitude = 0.01")
            .expect("parses")
            .validate(10.0)
            .expect_err("a relief change");
        assert_eq!(err.field, "world.change.terrain.amplitude");
        assert!(err.problem.contains("cannot change during a run"), "{err}");
    }
}
