//! The `[faults]` section of a scenario and the schedule of deaths and restarts it makes.
//!
//! ```toml
//! [faults]
//! policy = "hold"                  # a dead module's servo: "hold" its angle (the paper's
//!                                  # "set rigid") or go "limp"
//! [[faults.kill]]
//! time = 20.0                      # the module's process dies (SIGKILL) at this simulated time
//! module = "shoulder"
//! restart = 40.0                   # optional: a new process takes its place at this time
//! [faults.chaos]                   # optional: kill a random live module every `every` s
//! every = 15.0
//! seed = 3
//! restart = 5.0                    # optional: each victim rejoins 5 s after its death
//! ```
//!
//! `kill_master = [30.0]` kills the master at those times (at least 2 ticks apart); the
//! supervisor starts it again and it resumes from its checkpoint, every time.

use crate::message::Tick;
use crate::quote::{name, value};
use crate::robot::{ModuleIndex, Robot};
use crate::units::TICK;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

/// What a dead module's servo does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DeadServo {
    /// Holds the joint where it was when the module died, locked as if the module were rigid
    /// (the paper's "set rigid").
    #[default]
    Hold,
    /// Exerts no torque: the joint swings freely.
    Limp,
}

/// One module death.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KillSpec {
    /// Simulated time of the death, s.
    pub time: f64,
    /// The module's id.
    pub module: String,
    /// Simulated time at which a new process of the module rejoins, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub restart: Option<f64>,
}

/// Random deaths.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChaosSpec {
    /// A random live module (never the root) dies every this many simulated seconds.
    pub every: f64,
    /// Seed of the choice (default: the scenario's seed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// A new process of each victim rejoins this many simulated seconds after its death
    /// (default: never). Each module still dies at most once.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub restart: Option<f64>,
}

/// The `[faults]` section.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultsSpec {
    /// What a dead module's servo does.
    #[serde(default)]
    pub policy: DeadServo,
    /// Scripted deaths.
    #[serde(default, rename = "kill", skip_serializing_if = "Vec::is_empty")]
    pub kills: Vec<KillSpec>,
    /// Simulated times at which the master process dies, s.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub kill_master: Vec<f64>,
    /// Random deaths.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chaos: Option<ChaosSpec>,
}

/// When each module dies and comes back, in ticks. Each module dies at most once.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FaultSchedule {
    /// The dead servo's policy.
    pub policy: DeadServo,
    /// (tick of death, tick of the restart) per module index.
    pub modules: Vec<Option<(Tick, Option<Tick>)>>,
    /// Ticks at which the master dies.
    pub master: Vec<Tick>,
}

fn ticks(seconds: f64) -> Tick {
    (seconds / TICK).round() as Tick
}

impl FaultSchedule {
    /// Validates `spec` for `robot` and a run of `duration` s; the error names the field.
    pub fn new(
        spec: &FaultsSpec,
        robot: &Robot,
        duration: f64,
        seed: u64,
    ) -> Result<FaultSchedule, (&'static str, String)> {
        let mut modules = vec![None; robot.len()];
        let within = |t: f64| t.is_finite() && t > 0.0 && t < duration;
        for (i, k) in spec.kills.iter().enumerate() {
            let at = |what: String| format!("kill #{} ({}): {what}", i + 1, name(&k.module));
            let Some(m) = robot.index_of(&k.module) else {
                return Err((
                    "faults.kill.module",
                    at("no such module in the robot".into()),
                ));
            };
            if robot.modules[m].parent().is_none() {
                return Err((
                    "faults.kill.module",
                    at("the root cannot fail (it holds the robot's frame)".into()),
                ));
            }
            if !within(k.time) {
                return Err((
                    "faults.kill.time",
                    at(format!("{} s is not within the run", value(k.time))),
                ));
            }
            if let Some(r) = k.restart {
                if !(within(r) && r > k.time) {
                    return Err((
                        "faults.kill.restart",
                        at(format!(
                            "{} s is not after the death and within the run",
                            value(r)
                        )),
                    ));
                }
                // Times are rounded to 10 ms ticks. A death and a rejoin in one tick have no
                // order (the server may or may not see the old process die before the new one
                // answers), so the two runners could differ: the rejoin must be a later tick.
                if ticks(r) <= ticks(k.time) {
                    return Err((
                        "faults.kill.restart",
                        at(format!(
                            "{} s falls in the same 10 ms tick as the death at {} s; a restart \
                             must be at least one tick ({TICK} s) after its kill",
                            value(r),
                            value(k.time)
                        )),
                    ));
                }
            }
            if modules[m].is_some() {
                return Err(("faults.kill.module", at("killed twice".into())));
            }
            modules[m] = Some((ticks(k.time), k.restart.map(ticks)));
        }
        for &t in &spec.kill_master {
            if !within(t) {
                return Err((
                    "faults.kill_master",
                    format!("{} s is not within the run", value(t)),
                ));
            }
        }
        if let Some(chaos) = spec.chaos {
            if !(chaos.every.is_finite() && chaos.every >= 1.0) {
                return Err((
                    "faults.chaos.every",
                    format!("{} s is not at least 1 s", value(chaos.every)),
                ));
            }
            if let Some(r) = chaos.restart
                && !(r.is_finite() && r >= TICK)
            {
                return Err((
                    "faults.chaos.restart",
                    format!("{} s is not at least one tick ({TICK} s)", value(r)),
                ));
            }
            let mut rng =
                rand_chacha::ChaCha8Rng::seed_from_u64(chaos.seed.unwrap_or(seed) ^ 0xC4A0_5EED);
            let mut t = chaos.every;
            while t < duration {
                let live: Vec<ModuleIndex> = (0..robot.len())
                    .filter(|&m| robot.modules[m].parent().is_some() && modules[m].is_none())
                    .collect();
                if live.is_empty() {
                    break;
                }
                let m = live[rng.random_range(0..live.len())];
                let back = chaos.restart.map(|r| t + r).filter(|&b| b < duration);
                modules[m] = Some((ticks(t), back.map(ticks)));
                t += chaos.every;
            }
        }
        let mut master: Vec<Tick> = spec.kill_master.iter().map(|&t| ticks(t)).collect();
        master.sort_unstable();
        // Each death must be seen, and the master's rejoin too: in lockstep the new process
        // rejoins at the tick after the death, so the next death must come later still.
        if let Some(w) = master.windows(2).find(|w| w[1] < w[0] + 2) {
            return Err((
                "faults.kill_master",
                format!(
                    "deaths at {} s and {} s are less than 2 ticks (0.02 s) apart: the master \
                     rejoins at the tick after a death and must live a tick before the next",
                    w[0] as f64 * TICK,
                    w[1] as f64 * TICK
                ),
            ));
        }
        Ok(FaultSchedule {
            policy: spec.policy,
            modules,
            master,
        })
    }

    /// The tick at which `module` dies, if it does.
    pub fn death(&self, module: ModuleIndex) -> Option<Tick> {
        self.modules.get(module).copied().flatten().map(|(d, _)| d)
    }

    /// The tick at which a new process of `module` rejoins, if it does.
    pub fn restart(&self, module: ModuleIndex) -> Option<Tick> {
        self.modules
            .get(module)
            .copied()
            .flatten()
            .and_then(|(_, r)| r)
    }

    /// Whether `module` is scheduled to be dead at tick `tick`.
    pub fn dead_at(&self, module: ModuleIndex, tick: Tick) -> bool {
        match self.modules.get(module).copied().flatten() {
            Some((death, restart)) => tick >= death && restart.is_none_or(|r| tick < r),
            None => false,
        }
    }

    /// Whether anything is scheduled.
    pub fn is_empty(&self) -> bool {
        self.modules.iter().all(Option::is_none) && self.master.is_empty()
    }
}
