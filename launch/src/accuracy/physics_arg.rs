//! `--physics TEXT`: a physics configuration to measure beside today's.
//!
//! - rapier: `STEPS_PER_TICK,SUBSTEPS,SWEEPS[,w]` (`w`: warm-started joints), e.g. `1,10,6`, or
//!   the same after `rapier:`;
//! - MuJoCo: `mujoco:` and any of `step=DURATION`, `contact=DURATION` (the contact time
//!   constant), `integrator=NAME` (implicitfast, euler, rk4, implicit), comma-separated, e.g.
//!   `mujoco:step=1ms` or `mujoco:step=2ms,contact=20ms`; a duration is a number with `ms` or
//!   `s`. A key left out keeps today's value (`[world.mujoco]`'s defaults).

use physics_server::{EngineKind, WorldConfig};
use protocol::scenario::{Integrator, MujocoSettings};

/// The syntax, for the error.
const SYNTAX: &str = "expected STEPS_PER_TICK,SUBSTEPS,SWEEPS[,w] (rapier, e.g. 1,10,6 or \
                      1,5,2,w) or mujoco:[step=DURATION][,contact=DURATION][,integrator=NAME] \
                      (e.g. mujoco:step=1ms,contact=4ms,integrator=implicitfast)";

/// Why a `--physics` configuration was refused.
#[derive(Debug, thiserror::Error)]
#[error("--physics {text}: {reason} ({SYNTAX})")]
pub struct PhysicsArgError {
    /// The text given.
    pub text: String,
    /// What is wrong with it.
    pub reason: String,
}

/// Parses a `--physics` configuration into today's world of its engine with those settings.
pub fn parse_physics(text: &str) -> Result<WorldConfig, PhysicsArgError> {
    let err = |reason: String| PhysicsArgError {
        text: text.into(),
        reason,
    };
    let config = match text.split_once(':') {
        Some(("mujoco", settings)) => parse_mujoco(settings).map_err(err)?,
        Some(("rapier", settings)) => parse_rapier(settings).map_err(err)?,
        Some((engine, _)) => {
            return Err(err(format!(
                "`{engine}` is not an engine of --physics: rapier or mujoco"
            )));
        }
        None => parse_rapier(text).map_err(err)?,
    };
    config.validate().map_err(|e| err(e.to_string()))?;
    Ok(config)
}

/// `STEPS_PER_TICK,SUBSTEPS,SWEEPS[,w]`.
fn parse_rapier(text: &str) -> Result<WorldConfig, String> {
    let (text_numbers, warmstart_joints) = match text.strip_suffix(",w") {
        Some(rest) => (rest, true),
        None => (text, false),
    };
    let numbers: Vec<u32> = text_numbers
        .split(',')
        .map(|n| n.trim().parse::<u32>())
        .collect::<Result<_, _>>()
        .map_err(|e| e.to_string())?;
    let [steps_per_tick, substeps, solver_sweeps] = numbers[..] else {
        return Err(format!("{} numbers, not 3", numbers.len()));
    };
    Ok(WorldConfig {
        steps_per_tick,
        substeps,
        solver_sweeps,
        warmstart_joints,
        ..WorldConfig::default()
    })
}

/// `[step=DURATION][,contact=DURATION][,integrator=NAME]`.
fn parse_mujoco(text: &str) -> Result<WorldConfig, String> {
    let mut settings = MujocoSettings::default();
    let mut seen: Vec<&str> = Vec::new();
    for item in text.split(',').map(str::trim).filter(|i| !i.is_empty()) {
        let Some((key, value)) = item.split_once('=') else {
            return Err(format!("`{item}` is not KEY=VALUE"));
        };
        let (key, value) = (key.trim(), value.trim());
        if seen.contains(&key) {
            return Err(format!("`{key}` is given twice"));
        }
        match key {
            "step" => settings.step = duration(value).map_err(|e| format!("step: {e}"))?,
            "contact" => {
                settings.contact_time = duration(value).map_err(|e| format!("contact: {e}"))?;
            }
            "integrator" => {
                settings.integrator = value
                    .parse::<Integrator>()
                    .map_err(|e| format!("integrator: {e}"))?;
            }
            other => {
                return Err(format!(
                    "`{other}` is not a MuJoCo setting: step, contact or integrator"
                ));
            }
        }
        seen.push(key);
    }
    Ok(WorldConfig {
        engine: EngineKind::Mujoco,
        mujoco: settings,
        ..WorldConfig::default()
    })
}

/// A duration with its unit, `2ms` or `0.002s`, in s.
fn duration(text: &str) -> Result<f64, String> {
    let (number, scale) = if let Some(n) = text.strip_suffix("ms") {
        (n, 1e-3)
    } else if let Some(n) = text.strip_suffix('s') {
        (n, 1.0)
    } else {
        return Err(format!("`{text}` has no unit: give ms or s, e.g. 2ms"));
    };
    let value: f64 = number
        .trim()
        .parse()
        .map_err(|e| format!("`{text}`: {e}"))?;
    if value.is_finite() && value > 0.0 {
        Ok(value * scale)
    } else {
        Err(format!("`{text}` is not a positive duration"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mujoco_candidate_names_its_step_contact_time_and_integrator_and_keeps_todays_for_the_rest()
    {
        let c = parse_physics("mujoco:step=1ms,contact=20ms,integrator=rk4").expect("parses");
        assert_eq!(c.engine, EngineKind::Mujoco);
        assert!((c.mujoco.step - 1e-3).abs() < 1e-15);
        assert!((c.mujoco.contact_time - 0.02).abs() < 1e-15);
        assert_eq!(c.mujoco.integrator, Integrator::Rk4);
        let c = parse_physics("mujoco:step=0.005s,contact=10ms").expect("parses");
        assert!((c.mujoco.step - 5e-3).abs() < 1e-15);
        assert_eq!(c.mujoco.integrator, Integrator::Implicitfast);
        let today = parse_physics("mujoco:").expect("parses");
        assert_eq!(today.mujoco, MujocoSettings::default());
        assert_eq!(
            WorldConfig {
                engine: EngineKind::Rapier,
                ..today
            },
            WorldConfig::default(),
            "nothing else differs from today"
        );
    }

    #[test]
    fn a_rapier_candidate_reads_with_or_without_its_engine() {
        let a = parse_physics("1,10,6").expect("parses");
        let b = parse_physics("rapier:1,10,6").expect("parses");
        assert_eq!(a, b);
        assert_eq!(
            (a.engine, a.steps_per_tick, a.substeps),
            (EngineKind::Rapier, 1, 10)
        );
    }

    #[test]
    fn a_bad_mujoco_candidate_is_refused_with_the_problem_named() {
        for (text, needle) in [
            ("mujoco:step=2", "no unit"),
            ("mujoco:step=-1ms", "not a positive duration"),
            ("mujoco:step=abcms", "step"),
            ("mujoco:step=3ms", "does not divide"),
            ("mujoco:step=5ms", "world.mujoco.contact_time"),
            ("mujoco:contact=1ms", "two steps"),
            ("mujoco:integrator=verlet", "not an integrator"),
            ("mujoco:timestep=2ms", "not a MuJoCo setting"),
            ("mujoco:step=2ms,step=1ms", "twice"),
            ("mujoco:2ms", "KEY=VALUE"),
            ("ode:2ms", "not an engine"),
        ] {
            let err = parse_physics(text).expect_err(text).to_string();
            assert!(err.contains(needle) && err.contains(text), "{text}: {err}");
        }
    }
}
