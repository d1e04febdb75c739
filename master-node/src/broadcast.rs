//! The master's parameter broadcast with acknowledgements and resends, shared by the master
//! process and the in-process runner (so both send the same vectors at the same ticks).
//!
//! The master always sends the whole vector (every module's E and phi). Each new vector gets a
//! sequence number: the tick it was first sent in, plus one (so numbers only grow, also across a
//! master restart, and 0 means "none"). Every module reports the newest number it has applied in
//! its setpoint; the physics server relays those reports in the next tick message, so at tick k
//! the master sees what the modules had applied by tick k - 1. The report itself travels the
//! emulated link module -> master (it may be lost or delayed; a module reports every tick).
//!
//! A vector not acknowledged by every live module within its timeout is sent again with the same
//! number; each resend is drawn afresh by every receiving link. The timeout of module i is the
//! round trip the plain bus needs (3 ticks) plus the links' latency and three times their
//! jitter, both ways, plus 6 ticks when a link reorders. With no loss no vector is ever resent.

use protocol::link::{Endpoint, Fate, Link, LinkPlan};
use protocol::message::{FitnessMessage, MasterBroadcast, ParameterMessage, Tick};
use protocol::run_files::{RecordError, RunFile};
use protocol::units::TICK;
use protocol::{ModuleIndex, Robot};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The master's side of the parameter broadcast.
#[derive(Debug, Clone)]
pub struct Broadcast {
    vector: Vec<ParameterMessage>,
    /// The latest fitness (`learner = "distributed"`), sent with the vector.
    fitness: Option<FitnessMessage>,
    seq: u64,
    initial: bool,
    last_sent: Tick,
    acked: Vec<u64>,
    up: Vec<Link>,
    in_flight: Vec<(Tick, ModuleIndex, u64)>,
    timeout: Vec<Tick>,
    live: Vec<bool>,
    report: BroadcastReport,
}

/// What the broadcast did, as written to `broadcast.toml`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BroadcastReport {
    /// New vectors sent.
    pub vectors: u64,
    /// Vectors sent again because a module had not acknowledged them in time.
    pub resends: u64,
    /// Sequence number of the last vector (0: none).
    pub last_seq: u64,
    /// Whether every live module had acknowledged the last vector at the end.
    pub acknowledged: bool,
    /// The newest sequence number each module acknowledged, by module index.
    pub acks: Vec<u64>,
}

/// Ticks that `ms` milliseconds span, rounded up.
fn ticks(ms: f64) -> Tick {
    (ms / (TICK * 1e3)).ceil().max(0.0) as Tick
}

impl Broadcast {
    /// The broadcast of `robot`'s vector (its file's parameters), sent at the first tick; the
    /// links from `plan`.
    pub fn new(robot: &Robot, plan: &LinkPlan) -> Broadcast {
        let n = robot.len();
        let vector = robot
            .modules
            .iter()
            .enumerate()
            .map(|(i, m)| ParameterMessage {
                module: i as u32,
                energy: m.energy,
                phase: m.phase,
            })
            .collect();
        let timeout = (0..n)
            .map(|i| {
                let down = plan.spec(Endpoint::Master, Endpoint::Module(i));
                let up = plan.spec(Endpoint::Module(i), Endpoint::Master);
                let reorder = if down.reorder > 0.0 || up.reorder > 0.0 {
                    6
                } else {
                    0
                };
                3 + ticks(down.latency + 3.0 * down.jitter)
                    + ticks(up.latency + 3.0 * up.jitter)
                    + reorder
            })
            .collect();
        Broadcast {
            vector,
            fitness: None,
            seq: 0,
            initial: true,
            last_sent: 0,
            acked: vec![0; n],
            up: (0..n)
                .map(|i| plan.link(Endpoint::Module(i), Endpoint::Master))
                .collect(),
            in_flight: Vec::new(),
            timeout,
            live: vec![true; n],
            report: BroadcastReport::default(),
        }
    }

    /// A broadcast that does not send the robot file's vector first (a resumed master sends the
    /// gait in force instead).
    pub fn resumed(robot: &Robot, plan: &LinkPlan) -> Broadcast {
        Broadcast {
            initial: false,
            ..Broadcast::new(robot, plan)
        }
    }

    /// Marks module `module` live or failed: a failed module's acknowledgement is not waited for.
    pub fn set_live(&mut self, module: ModuleIndex, live: bool) {
        if let Some(l) = self.live.get_mut(module) {
            *l = live;
        }
    }

    /// The vector in force.
    pub fn vector(&self) -> &[ParameterMessage] {
        &self.vector
    }

    /// Handles tick `tick`: `changes` are the master's new entries, `fitness` the fitness to
    /// broadcast (a new message, as a change is), `reported` the sequence numbers the modules
    /// reported (the tick message's acknowledgements, by module index). Returns the message to
    /// send during this tick, if any.
    pub fn on_tick(
        &mut self,
        tick: Tick,
        changes: &[ParameterMessage],
        fitness: Option<FitnessMessage>,
        reported: &[u64],
    ) -> Option<MasterBroadcast> {
        for (i, &seq) in reported.iter().enumerate().take(self.acked.len()) {
            if seq > self.acked[i]
                && let Fate::Delivered { delay, .. } = self.up[i].transmit()
            {
                self.in_flight.push((tick + delay, i, seq));
            }
        }
        let acked = &mut self.acked;
        self.in_flight.retain(|&(due, i, seq)| {
            if due <= tick {
                acked[i] = acked[i].max(seq);
                false
            } else {
                true
            }
        });
        if !changes.is_empty() || fitness.is_some() || std::mem::take(&mut self.initial) {
            for p in changes {
                if let Some(slot) = self.vector.get_mut(p.module_index()) {
                    *slot = *p;
                }
            }
            self.fitness = fitness.or(self.fitness);
            self.seq = tick + 1;
            self.last_sent = tick;
            self.report.vectors += 1;
            return Some(self.message());
        }
        let overdue = (0..self.acked.len()).any(|i| {
            self.live[i] && self.acked[i] < self.seq && tick - self.last_sent >= self.timeout[i]
        });
        if self.seq > 0 && overdue {
            self.last_sent = tick;
            self.report.resends += 1;
            tracing::debug!(tick, seq = self.seq, "parameter vector resent");
            return Some(self.message());
        }
        None
    }

    fn message(&self) -> MasterBroadcast {
        MasterBroadcast {
            seq: self.seq,
            parameters: self.vector.clone(),
            fitness: self.fitness,
        }
    }

    /// Resends so far.
    pub fn resends(&self) -> u64 {
        self.report.resends
    }

    /// What the broadcast did so far.
    pub fn report(&self) -> BroadcastReport {
        BroadcastReport {
            last_seq: self.seq,
            acknowledged: (0..self.acked.len()).all(|i| !self.live[i] || self.acked[i] >= self.seq),
            acks: self.acked.clone(),
            ..self.report.clone()
        }
    }
}

impl BroadcastReport {
    /// Writes `broadcast.toml` into the run directory `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), RecordError> {
        RunFile::Broadcast.write_toml(dir, self).map(|_| ())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use protocol::link::LinkSpec;

    fn robot() -> Robot {
        Robot::from_toml(include_str!("../../robots/snake.toml"), None).expect("library robot")
    }

    #[test]
    fn the_first_tick_sends_the_robot_files_vector_and_no_acknowledged_vector_is_resent() {
        let robot = robot();
        let n = robot.len();
        let mut b = Broadcast::new(&robot, &LinkPlan::plain(1));
        assert_eq!(b.on_tick(0, &[], None, &vec![0; n]).map(|m| m.seq), Some(1));
        assert!(b.on_tick(1, &[], None, &vec![0; n]).is_none());
        // The modules applied it at tick 1; the master sees that at tick 2.
        for k in 2..100 {
            assert!(b.on_tick(k, &[], None, &vec![1; n]).is_none(), "tick {k}");
        }
        assert_eq!(b.resends(), 0);
        assert!(b.report().acknowledged);
    }

    #[test]
    fn a_vector_nobody_acknowledges_is_resent_after_its_timeout() {
        let robot = robot();
        let n = robot.len();
        let plan = LinkPlan::uniform(
            LinkSpec {
                latency: 20.0,
                ..LinkSpec::default()
            },
            1,
        );
        let mut b = Broadcast::new(&robot, &plan);
        b.on_tick(0, &[], None, &vec![0; n]);
        // Timeout 3 + 2 + 2 ticks: resent at 7, 14, 21.
        let resent: Vec<Tick> = (1..22)
            .filter(|&k| b.on_tick(k, &[], None, &vec![0; n]).is_some())
            .collect();
        assert_eq!(resent, [7, 14, 21]);
        assert_eq!(b.resends(), 3);
        assert!(!b.report().acknowledged);
    }
}
