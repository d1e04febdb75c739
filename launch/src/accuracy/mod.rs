//! `yamor bench --accuracy`: how far a physics configuration's answers lie from a fine reference,
//! for every engine built in, each against its own engine's reference and the other's.
//!
//! The firmware does not read the physics (the CPG runs open loop: DESIGN of the model in
//! docs/model.md), so every gait's servo setpoints are recorded once, from the in-process sim,
//! and replayed on each configuration: the configurations differ in nothing but the physics.
//!
//! Figures, each measured on the configuration under test and on the reference:
//! - the root's 20 s ground-plane displacement (m) under the four library robots' gaits and three
//!   seeded random gaits of the 11-DOF robot;
//! - a single module's servo, body held in space, no gravity: the time to 90 % of a 1 rad step
//!   (s, at the physics step's resolution) and the peak overshoot (rad);
//! - the same servo tracking the CPG's sinusoid (0.5 rad, 2 s period, rate fed forward): the RMS
//!   tracking error over 4 s after a 1 s settle (rad).
//!
//! Every engine has its fine reference ([`reference`]: today's world under far finer numerics),
//! its today (the engine's default world, [`today`]) and today's [`twins`]: today's physics with
//! the friction or gravity 0.1 % off, changes no experiment could tell apart. The error of a
//! figure is its distance from a reference's. Most 20 s displacements are chaotic, and a twin
//! lands as far from the reference as a different solver does, so today's error of such a figure
//! is a spread, not one number; an engine's budget of a figure ([`AccuracyReport::budget`]) is the
//! largest error of its today and its twins against its own reference, at least a floor
//! ([`ERROR_FLOOR`], below which differences are noise of the solver rather than accuracy). A
//! configuration is accepted when none of its errors against its own engine's reference exceeds
//! that engine's budget. Against the other engine's reference each engine's errors say how far
//! the two engines' physics lie apart, beside the twins' spread (docs/model.md says why the
//! budgets come from the own reference).

mod physics_arg;
mod report;

pub use physics_arg::{PhysicsArgError, parse_physics};
pub use report::{AccuracyReport, EngineAccuracy};

use in_process::{SimConfig, Simulation};
use physics_server::{BuildError, EngineKind, RobotWorld, WorldConfig};
use protocol::Robot;
use protocol::robot::Role;
use protocol::units::TICK;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{PI, TAU};
use std::path::Path;

/// Simulated time of every displacement measurement of `yamor bench --accuracy`, s.
pub const DISPLACEMENT_TIME: f64 = 20.0;

/// Seeds of the random gaits.
pub const RANDOM_GAIT_SEEDS: [u64; 3] = [1, 2, 3];

/// Errors below these are not told apart from zero: 2 mm of displacement, 1 ms of rise time,
/// 1 mrad of overshoot or tracking error.
pub const ERROR_FLOOR: [f64; 3] = [2e-3, 1e-3, 1e-3];

/// The fine reference of `engine` (`physics_server::fine_reference`; rapier's: 8 Gauss-Seidel
/// sweeps of 0.125 ms substeps, 40 per 5 ms step).
pub fn reference(engine: EngineKind) -> WorldConfig {
    physics_server::fine_reference(engine)
}

/// The default world of `engine`: what every command runs when the scenario names the engine.
pub fn today(engine: EngineKind) -> WorldConfig {
    WorldConfig {
        engine,
        ..WorldConfig::default()
    }
}

/// Today's physics nudged by 0.1 % where nobody knows it better: the friction coefficient and
/// gravity, each up and down. Their errors, with today's, are the budget's spread.
pub fn twins(today: &WorldConfig) -> Vec<(String, WorldConfig)> {
    let mut twins = Vec::new();
    for (sign, factor) in [("+", 1.001), ("-", 0.999)] {
        twins.push((
            format!("mu{sign}0.1%"),
            WorldConfig {
                friction: today.friction * factor,
                ..*today
            },
        ));
        twins.push((
            format!("g{sign}0.1%"),
            WorldConfig {
                gravity: today.gravity * factor,
                ..*today
            },
        ));
    }
    twins
}

/// One gait whose displacement is measured.
#[derive(Debug, Clone)]
pub struct Gait {
    /// What it is (`snake`, `eleven random 2`, ...).
    pub name: String,
    /// The robot with its gait.
    pub robot: Robot,
}

/// The gaits of the harness: `robots/{snake,crawler,quadruped,eleven}.toml` under `robots` and
/// three seeded random gaits of eleven (every oscillator's E uniform in [0.05, pi/4] rad^2 and
/// phi uniform in [0, 2 pi)).
pub fn gaits(robots: &Path) -> Result<Vec<Gait>, protocol::RobotError> {
    let mut gaits = Vec::new();
    for name in ["snake", "crawler", "quadruped", "eleven"] {
        let robot = Robot::load(&robots.join(format!("{name}.toml")))?;
        gaits.push(Gait {
            name: name.into(),
            robot,
        });
    }
    let eleven = gaits[3].robot.clone();
    for seed in RANDOM_GAIT_SEEDS {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut robot = eleven.clone();
        for module in &mut robot.modules {
            if module.has_oscillator() {
                module.energy = rng.random_range(0.05..=PI / 4.0);
                if module.dock.is_some() && module.role == Role::Oscillating {
                    module.phase = rng.random_range(0.0..TAU);
                }
            }
        }
        gaits.push(Gait {
            name: format!("eleven random {seed}"),
            robot,
        });
    }
    Ok(gaits)
}

/// The setpoints (target angle, rad, and rate, rad/s) of every module for every tick of
/// `seconds`, from the in-process sim with seed 0.
pub(crate) fn record_setpoints(
    robot: &Robot,
    seconds: f64,
) -> Result<Vec<Vec<(f64, f64)>>, BuildError> {
    let ticks = (seconds / TICK).round().max(1.0) as usize;
    let mut sim = Simulation::new(robot.clone(), &SimConfig::default())?;
    let targets: Vec<Vec<f64>> = (0..=ticks).map(|_| sim.step().targets.clone()).collect();
    Ok(with_rates(&targets, ticks))
}

/// The first `ticks` ticks of `targets` (per tick, every module's target angle, rad) as
/// setpoints: each tick's rate (rad/s) leads to the next tick's target, 0 after the last.
pub(crate) fn with_rates(targets: &[Vec<f64>], ticks: usize) -> Vec<Vec<(f64, f64)>> {
    (0..ticks.min(targets.len()))
        .map(|k| {
            targets[k]
                .iter()
                .enumerate()
                .map(|(i, &t)| {
                    let rate = targets.get(k + 1).map_or(0.0, |next| (next[i] - t) / TICK);
                    (t, rate)
                })
                .collect()
        })
        .collect()
}

/// Steps `world` through `setpoints`, one tick each.
pub(crate) fn replay(world: &mut RobotWorld, setpoints: &[Vec<(f64, f64)>]) {
    for tick in setpoints {
        for (i, &(target, rate)) in tick.iter().enumerate() {
            world.set_setpoint(i, target, rate);
        }
        world.step_tick();
    }
}

/// The root's ground-plane displacement (x, y), m, when `setpoints` are replayed under `config`.
fn displacement(
    robot: &Robot,
    setpoints: &[Vec<(f64, f64)>],
    config: &WorldConfig,
) -> Result<[f64; 2], BuildError> {
    let mut world = RobotWorld::build(robot, config)?;
    let start = world.root_pose().position;
    replay(&mut world, setpoints);
    let end = world.root_pose().position;
    Ok([end[0] - start[0], end[1] - start[1]])
}

/// A single module, body held in space, no gravity, no ground.
fn servo_bench(config: &WorldConfig) -> WorldConfig {
    WorldConfig {
        fixed_root: true,
        gravity: 0.0,
        ground: false,
        ..*config
    }
}

/// One module, for the servo figures.
fn single_module() -> Robot {
    Robot::from_toml(
        "name = \"single\"\n[[module]]\nid = \"root\"\nenergy = 0.3\n",
        None,
    )
    .expect("the single-module robot is valid")
}

/// Time to 90 % of a 1 rad step, s (the angle is read after every physics step and the crossing
/// interpolated linearly), and the peak overshoot, rad.
pub fn servo_step(config: &WorldConfig) -> Result<(f64, f64), BuildError> {
    let mut config = servo_bench(config);
    // Keep the solver step and read the angle every physics step: one step per "tick".
    let dt = match config.engine {
        EngineKind::Mujoco => config.mujoco.step,
        _ => config.dt(),
    };
    config.tick = dt;
    config.steps_per_tick = 1;
    let mut world = RobotWorld::build(&single_module(), &config)?;
    let mut t90 = f64::NAN;
    let mut peak = 0.0f64;
    let mut previous = 0.0;
    let steps = (0.6 / dt).round() as usize;
    for k in 0..steps {
        world.set_setpoint(0, 1.0, 0.0);
        world.step_tick();
        let angle = world.joint_angle(0);
        if t90.is_nan() && angle >= 0.9 {
            // Linear interpolation between the last two samples.
            let fraction = (0.9 - previous) / (angle - previous);
            t90 = (k as f64 + fraction) * dt;
        }
        previous = angle;
        peak = peak.max(angle);
    }
    Ok((t90, (peak - 1.0).max(0.0)))
}

/// RMS error, rad, of the servo following `0.5 sin(pi t)` (rate fed forward) over 4 s after 1 s.
pub fn servo_tracking(config: &WorldConfig) -> Result<f64, BuildError> {
    let config = servo_bench(config);
    let mut world = RobotWorld::build(&single_module(), &config)?;
    let target = |t: f64| 0.5 * (PI * t).sin();
    let ticks = (5.0 / config.tick).round() as usize;
    let settle = (1.0 / config.tick).round() as usize;
    let (mut sum, mut n) = (0.0, 0usize);
    for k in 0..ticks {
        let t = k as f64 * config.tick;
        world.set_setpoint(
            0,
            target(t),
            (target(t + config.tick) - target(t)) / config.tick,
        );
        world.step_tick();
        if k >= settle {
            let e = world.joint_angle(0) - target(t + config.tick);
            sum += e * e;
            n += 1;
        }
    }
    Ok((sum / n.max(1) as f64).sqrt())
}

/// Every figure of one configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Figures {
    /// Root displacement (x, y), m, per gait, in [`gaits`] order.
    pub displacements: Vec<[f64; 2]>,
    /// Time to 90 % of a 1 rad step, s.
    pub step_t90: f64,
    /// Peak overshoot of that step, rad.
    pub step_overshoot: f64,
    /// RMS tracking error, rad.
    pub tracking_rms: f64,
    /// Wall time of the displacement replays, s (a rough speed figure: not interleaved).
    pub wall: f64,
}

impl Figures {
    /// Measures `config` on `gaits`, whose setpoints are `setpoints`.
    fn measure(
        gaits: &[Gait],
        setpoints: &[Vec<Vec<(f64, f64)>>],
        config: &WorldConfig,
    ) -> Result<Figures, BuildError> {
        let started = std::time::Instant::now();
        let displacements = gaits
            .iter()
            .zip(setpoints)
            .map(|(g, s)| displacement(&g.robot, s, config))
            .collect::<Result<_, _>>()?;
        let wall = started.elapsed().as_secs_f64();
        let (step_t90, step_overshoot) = servo_step(config)?;
        Ok(Figures {
            displacements,
            step_t90,
            step_overshoot,
            tracking_rms: servo_tracking(config)?,
            wall,
        })
    }

    /// Errors against `reference`: per gait the distance between the displacements (m), then the
    /// step's rise time (s), its overshoot (rad) and the tracking error (rad).
    pub fn errors(&self, reference: &Figures) -> Vec<f64> {
        let mut errors: Vec<f64> = self
            .displacements
            .iter()
            .zip(&reference.displacements)
            .map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]))
            .collect();
        errors.push((self.step_t90 - reference.step_t90).abs());
        errors.push((self.step_overshoot - reference.step_overshoot).abs());
        errors.push((self.tracking_rms - reference.tracking_rms).abs());
        errors
    }
}

/// Measures, for every engine of `engines` and of `candidates`, its fine reference, its today
/// and today's [`twins`], and every `(name, config)` of `candidates`, each over `seconds` of
/// every gait ([`DISPLACEMENT_TIME`] for the harness).
pub fn measure(
    robots: &Path,
    engines: &[EngineKind],
    candidates: &[(String, WorldConfig)],
    seconds: f64,
    progress: &dyn Fn(&str),
) -> Result<AccuracyReport, AccuracyError> {
    let gaits = gaits(robots)?;
    let setpoints = gaits
        .iter()
        .map(|g| record_setpoints(&g.robot, seconds))
        .collect::<Result<Vec<_>, _>>()?;
    let mut wanted = engines.to_vec();
    for (_, config) in candidates {
        if !wanted.contains(&config.engine) {
            wanted.push(config.engine);
        }
    }
    let figures = |name: &str, config: &WorldConfig| {
        progress(name);
        Figures::measure(&gaits, &setpoints, config)
    };
    let mut measured = Vec::new();
    for engine in wanted {
        let today = today(engine);
        let reference = figures(&format!("{engine} reference"), &reference(engine))?;
        let today_figures = figures(&format!("{engine} today"), &today)?;
        let mut twin_figures = Vec::new();
        for (name, config) in twins(&today) {
            let name = format!("{engine} {name}");
            twin_figures.push((name.clone(), figures(&name, &config)?));
        }
        measured.push(EngineAccuracy {
            engine,
            reference,
            today: today_figures,
            twins: twin_figures,
        });
    }
    let candidates = candidates
        .iter()
        .map(|(name, config)| Ok((name.clone(), *config, figures(name, config)?)))
        .collect::<Result<_, BuildError>>()?;
    Ok(AccuracyReport {
        gaits: gaits.into_iter().map(|g| g.name).collect(),
        engines: measured,
        candidates,
    })
}

/// Per figure the largest of `errors` (each one figure per entry); as long as the longest.
pub(crate) fn largest<'a>(errors: impl Iterator<Item = &'a [f64]>) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for e in errors {
        if out.len() < e.len() {
            out.resize(e.len(), 0.0);
        }
        for (o, e) in out.iter_mut().zip(e) {
            *o = o.max(*e);
        }
    }
    out
}

/// Why the harness could not measure.
#[derive(Debug, thiserror::Error)]
pub enum AccuracyError {
    /// A library robot did not load.
    #[error(transparent)]
    Robot(#[from] protocol::RobotError),
    /// A world did not build.
    #[error("a world of the accuracy harness did not build: {0}")]
    Build(#[from] BuildError),
}
