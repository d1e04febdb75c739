//! `[world.mujoco]`: the MuJoCo engine's numerics (docs/model.md, "The MuJoCo engine"). The
//! rapier engine ignores the section.
//!
//! ```toml
//! [world.mujoco]
//! step = 0.002              # s: 5 steps per 10 ms tick
//! integrator = "implicitfast" # or "euler", "rk4", "implicit"
//! contact_time = 0.004      # s: the contacts' time constant (solref), at least two steps
//! ```
//!
//! Every field is optional; an absent one keeps [`MujocoSettings::default`].

use super::range::WorldSectionError;
use serde::{Deserialize, Serialize};

/// MuJoCo's integrator (the MJCF `option/@integrator`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Implicit in the velocity terms (joint damping, the actuators' rate bias), without their
    /// Coriolis part: the default, stable at 2 ms with the stiff bare lever.
    #[default]
    Implicitfast,
    /// Semi-implicit Euler (joint damping implicit, the actuators' rate bias explicit).
    Euler,
    /// Fourth-order Runge-Kutta, explicit.
    Rk4,
    /// Implicit in every velocity term, Coriolis included.
    Implicit,
}

impl Integrator {
    /// Every integrator, the default first.
    pub const ALL: [Integrator; 4] = [
        Integrator::Implicitfast,
        Integrator::Euler,
        Integrator::Rk4,
        Integrator::Implicit,
    ];

    /// Its name in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Implicitfast => "implicitfast",
            Integrator::Euler => "euler",
            Integrator::Rk4 => "rk4",
            Integrator::Implicit => "implicit",
        }
    }

    /// Its name in MJCF.
    pub fn mjcf_name(self) -> &'static str {
        match self {
            Integrator::Implicitfast => "implicitfast",
            Integrator::Euler => "Euler",
            Integrator::Rk4 => "RK4",
            Integrator::Implicit => "implicit",
        }
    }
}

impl std::fmt::Display for Integrator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Integrator {
    type Err = String;

    fn from_str(name: &str) -> Result<Integrator, String> {
        Integrator::ALL
            .into_iter()
            .find(|i| i.name() == name.to_ascii_lowercase())
            .ok_or_else(|| {
                format!("`{name}` is not an integrator: implicitfast, euler, rk4 or implicit")
            })
    }
}

/// The `[world.mujoco]` section as written.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MujocoSection {
    /// Length of one MuJoCo step, s.
    #[serde(default)]
    pub step: Option<f64>,
    /// The integrator.
    #[serde(default)]
    pub integrator: Option<Integrator>,
    /// Time constant of the contacts (MuJoCo's `solref` time constant, damping ratio 1), s.
    #[serde(default)]
    pub contact_time: Option<f64>,
}

impl MujocoSection {
    /// The settings this section gives, over the defaults.
    pub fn settings(&self) -> MujocoSettings {
        let d = MujocoSettings::default();
        MujocoSettings {
            step: self.step.unwrap_or(d.step),
            integrator: self.integrator.unwrap_or(d.integrator),
            contact_time: self.contact_time.unwrap_or(d.contact_time),
        }
    }
}

/// MuJoCo's numerics in force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MujocoSettings {
    /// Length of one step, s (default 2 ms: five per 10 ms tick).
    pub step: f64,
    /// The integrator (default implicitfast).
    pub integrator: Integrator,
    /// Time constant of the contacts, s (default 4 ms, twice the step: MuJoCo's own 20 ms let a
    /// crawling snake sink more than 1 mm, docs/model.md).
    pub contact_time: f64,
}

impl Default for MujocoSettings {
    fn default() -> Self {
        MujocoSettings {
            step: DEFAULT_STEP,
            integrator: Integrator::Implicitfast,
            contact_time: DEFAULT_CONTACT_TIME,
        }
    }
}

/// The default MuJoCo step, s.
pub const DEFAULT_STEP: f64 = 0.002;
/// The default contact time constant, s.
pub const DEFAULT_CONTACT_TIME: f64 = 0.004;
/// The shortest step allowed, s: 0.05 ms, 200 per tick, five times finer than the fine reference.
pub const MIN_STEP: f64 = 5e-5;
/// The longest contact time constant allowed, s: softer contacts let a module sink centimetres.
pub const MAX_CONTACT_TIME: f64 = 0.1;

impl MujocoSettings {
    /// Checks the settings for a tick of `tick` s: the step lies in [`MIN_STEP`], `tick`] and
    /// divides the tick, and the contact time constant is at least two steps (MuJoCo would
    /// raise a shorter one to two steps, so a shorter one is not what runs) and at most
    /// [`MAX_CONTACT_TIME`]. The error names the field (`world.mujoco.step`, ...).
    pub fn validate(&self, tick: f64) -> Result<(), WorldSectionError> {
        let err = |field: &str, problem: String| WorldSectionError {
            field: format!("world.mujoco.{field}"),
            problem,
        };
        let ms = |s: f64| crate::quote::value(s * 1e3);
        let step = self.step;
        if !(step.is_finite() && (MIN_STEP..=tick).contains(&step)) {
            return Err(err(
                "step",
                format!(
                    "{} ms is outside [{}, {}] ms: from 200 steps per tick to one",
                    ms(step),
                    ms(MIN_STEP),
                    ms(tick)
                ),
            ));
        }
        let steps = tick / step;
        if (steps - steps.round()).abs() > 1e-6 * steps {
            return Err(err(
                "step",
                format!(
                    "{} ms does not divide the {} ms tick into whole steps",
                    ms(step),
                    ms(tick)
                ),
            ));
        }
        let c = self.contact_time;
        if !(c.is_finite() && c >= 2.0 * step * (1.0 - 1e-9) && c <= MAX_CONTACT_TIME) {
            return Err(err(
                "contact_time",
                format!(
                    "{} ms is outside [{}, {}] ms: at least two steps (MuJoCo raises a shorter \
                     time constant to two steps) and at most {} ms (softer contacts sink)",
                    ms(c),
                    ms(2.0 * step),
                    ms(MAX_CONTACT_TIME),
                    ms(MAX_CONTACT_TIME)
                ),
            ));
        }
        Ok(())
    }

    /// The section that gives exactly these settings.
    pub fn to_section(&self) -> MujocoSection {
        MujocoSection {
            step: Some(self.step),
            integrator: Some(self.integrator),
            contact_time: Some(self.contact_time),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::TICK;

    fn parse(text: &str) -> Result<MujocoSection, toml::de::Error> {
        toml::from_str(text)
    }

    #[test]
    fn an_empty_section_gives_two_ms_implicitfast_steps_and_four_ms_contacts() {
        let s = parse("").expect("parses").settings();
        assert_eq!(s, MujocoSettings::default());
        assert_eq!((s.step, s.contact_time), (0.002, 0.004));
        assert_eq!(s.integrator, Integrator::Implicitfast);
        assert!(s.validate(TICK).is_ok());
    }

    #[test]
    fn every_field_is_read_and_an_unknown_one_is_refused() {
        let s = parse("step = 0.001\nintegrator = \"rk4\"\ncontact_time = 0.02")
            .expect("parses")
            .settings();
        assert_eq!(
            (s.step, s.integrator, s.contact_time),
            (0.001, Integrator::Rk4, 0.02)
        );
        let err = parse("timestep = 0.001").expect_err("unknown").to_string();
        assert!(err.contains("timestep"), "{err}");
        let err = parse("integrator = \"verlet\"")
            .expect_err("unknown")
            .to_string();
        assert!(err.contains("verlet"), "{err}");
    }

    #[test]
    fn a_step_that_does_not_divide_the_tick_or_lies_outside_its_range_is_refused_by_name() {
        for step in [0.003, 0.0, -0.002, 0.02, 1e-6, f64::NAN] {
            let s = MujocoSettings {
                step,
                contact_time: 0.05,
                ..MujocoSettings::default()
            };
            let err = s.validate(TICK).expect_err("refused");
            assert_eq!(err.field, "world.mujoco.step", "{step}: {err}");
        }
        for step in [0.00025, 0.001, 0.0025, 0.005, 0.01] {
            let s = MujocoSettings {
                step,
                contact_time: 0.05,
                ..MujocoSettings::default()
            };
            assert!(s.validate(TICK).is_ok(), "{step}");
        }
    }

    #[test]
    fn a_contact_time_constant_under_two_steps_is_refused_with_the_reason() {
        let s = MujocoSettings {
            step: 0.005,
            contact_time: 0.004,
            ..MujocoSettings::default()
        };
        let err = s.validate(TICK).expect_err("under two steps");
        assert_eq!(err.field, "world.mujoco.contact_time");
        assert!(err.problem.contains("two steps"), "{err}");
        let soft = MujocoSettings {
            contact_time: 0.5,
            ..MujocoSettings::default()
        };
        assert_eq!(
            soft.validate(TICK).expect_err("too soft").field,
            "world.mujoco.contact_time"
        );
    }

    #[test]
    fn integrator_names_read_in_any_case_and_an_unknown_one_lists_the_choices() {
        for i in Integrator::ALL {
            assert_eq!(i.name().parse::<Integrator>(), Ok(i));
            assert_eq!(i.mjcf_name().parse::<Integrator>(), Ok(i));
        }
        let err = "leapfrog".parse::<Integrator>().expect_err("unknown");
        assert!(
            err.contains("implicitfast, euler, rk4 or implicit"),
            "{err}"
        );
    }
}
