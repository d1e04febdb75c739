//! One master's life in a run, without IO: each tick it resumes an interrupted evaluation (a
//! master started again after a death), dies when the scenario says so, watches the failed set
//! for a new topology, runs its logic (Powell or the script) and hands the broadcast what to
//! send. Both runners drive it: the master process (`node.rs`) moves its output onto the bus,
//! the in-process runner into the module network.

use crate::broadcast::{Broadcast, BroadcastReport};
use crate::deaths::ScheduledDeaths;
use crate::logic::MasterLogic;
use crate::online_master::{EvaluationRecord, OptimizingMasterError};
use crate::topology::FailureWatch;
use protocol::Robot;
use protocol::fault::FailedSet;
use protocol::link::LinkPlan;
use protocol::message::{MasterBroadcast, ParameterMessage, Tick};

/// What a tick asks of the master.
#[derive(Debug, Clone, Copy)]
pub struct MasterInput<'a> {
    /// The tick.
    pub tick: Tick,
    /// The modules the physics server holds failed (the tick message's).
    pub failed: FailedSet,
    /// The root's position in the ground plane at the tick's start, m.
    pub root: [f64; 2],
    /// Each module's newest acknowledged vector sequence (the tick message's).
    pub acks: &'a [u64],
}

/// What the master did in a tick.
#[derive(Debug, Default)]
pub struct MasterOutput {
    /// The scenario kills the master now: it does nothing more (the process dies before it
    /// answers; the in-process runner starts a new master for the next tick).
    pub dies: bool,
    /// The new topology to send (the failed set changed).
    pub topology: Option<FailedSet>,
    /// The fitness evaluation that ended at this tick.
    pub evaluation: Option<EvaluationRecord>,
    /// The message to send: the vector with its sequence number (new, or a resend), and the
    /// latest fitness when the modules learn.
    pub vector: Option<MasterBroadcast>,
    /// The master failed in this tick: it sends nothing more.
    pub error: Option<OptimizingMasterError>,
}

/// A master from its first tick on.
#[derive(Debug, Clone)]
pub struct MasterSession {
    modules: usize,
    logic: MasterLogic,
    broadcast: Broadcast,
    watch: FailureWatch,
    /// Resume the interrupted evaluation at the first tick (a master started from a checkpoint).
    resume: bool,
    /// The scenario's master deaths (`kill_master`, ticks) and how many happened.
    schedule: Vec<Tick>,
    deaths: ScheduledDeaths,
    /// The tick this master began at (its first tick).
    began: Option<Tick>,
    /// It failed: it sends nothing more.
    failed: bool,
    sent: Vec<ParameterMessage>,
}

impl MasterSession {
    /// A master with `logic` for `robot` over `links`; `resumed` when it comes from a checkpoint
    /// (its broadcast then starts a new sequence and its interrupted evaluation starts again at
    /// its first tick). It dies at the ticks of `schedule` not in `deaths` yet.
    pub fn new(
        logic: MasterLogic,
        robot: &Robot,
        links: &LinkPlan,
        resumed: bool,
        schedule: Vec<Tick>,
        deaths: ScheduledDeaths,
    ) -> MasterSession {
        let broadcast = if resumed {
            Broadcast::resumed(robot, links)
        } else {
            Broadcast::new(robot, links)
        };
        MasterSession {
            modules: robot.len(),
            logic,
            broadcast,
            watch: FailureWatch::default(),
            resume: resumed,
            schedule,
            deaths,
            began: None,
            failed: false,
            sent: Vec::new(),
        }
    }

    /// Handles one tick.
    pub fn on_tick(&mut self, input: MasterInput) -> MasterOutput {
        let MasterInput {
            tick,
            failed,
            root,
            acks,
        } = input;
        let mut out = MasterOutput::default();
        self.sent.clear();
        let began = *self.began.get_or_insert(tick);
        if std::mem::take(&mut self.resume)
            && let MasterLogic::Optimizing(m) = &mut self.logic
        {
            tracing::warn!(
                tick,
                "resumed: the interrupted evaluation starts again here"
            );
            if let Err(e) = m.resume(tick, &mut self.sent) {
                self.fail(&mut out, e);
            }
        }
        if self.deaths.due(&self.schedule, began, tick) {
            self.deaths.count();
            out.dies = true;
            return out;
        }
        if let Some(topology) = self.watch.update(failed) {
            out.topology = Some(topology);
            for m in 0..self.modules {
                self.broadcast.set_live(m, !topology.contains(m));
            }
            if let Err(e) = self.logic.on_failures(tick, topology) {
                self.fail(&mut out, e);
            }
        }
        if self.failed {
            return out;
        }
        match self.logic.on_tick(tick, root, &mut self.sent) {
            Ok(evaluation) => out.evaluation = evaluation,
            Err(e) => {
                self.fail(&mut out, e);
                return out;
            }
        }
        let fitness = out
            .evaluation
            .as_ref()
            .zip(self.logic.optimizer())
            .and_then(|(record, m)| m.fitness_message(record));
        out.vector = self.broadcast.on_tick(tick, &self.sent, fitness, acks);
        out
    }

    fn fail(&mut self, out: &mut MasterOutput, e: OptimizingMasterError) {
        if !self.failed {
            self.failed = true;
            out.error = Some(e);
        }
    }

    /// The master that takes this one's place after its death, with `logic` (resumed from the
    /// checkpoint when `resumed`): the same death schedule, the deaths done so far included.
    pub fn successor(
        &self,
        logic: MasterLogic,
        robot: &Robot,
        links: &LinkPlan,
        resumed: bool,
    ) -> MasterSession {
        let schedule = self.schedule.clone();
        MasterSession::new(logic, robot, links, resumed, schedule, self.deaths)
    }

    /// From now on the master dies at the ticks of `schedule` not done yet (the in-process
    /// runner emulates the master's deaths only when asked to).
    pub fn schedule_deaths(&mut self, schedule: Vec<Tick>) {
        self.schedule = schedule;
    }

    /// The master's logic.
    pub fn logic(&self) -> &MasterLogic {
        &self.logic
    }

    /// Ends the session, keeping the logic (its records and optimiser state).
    pub fn into_logic(self) -> MasterLogic {
        self.logic
    }

    /// The parameter messages the logic issued in the last tick.
    pub fn sent(&self) -> &[ParameterMessage] {
        &self.sent
    }

    /// The scheduled deaths done so far (this master's included).
    pub fn deaths(&self) -> ScheduledDeaths {
        self.deaths
    }

    /// What the broadcast did so far.
    pub fn broadcast(&self) -> BroadcastReport {
        self.broadcast.report()
    }

    /// Resends of a vector not acknowledged in time, so far.
    pub fn resends(&self) -> u64 {
        self.broadcast.resends()
    }

    /// The vector in force.
    pub fn vector(&self) -> &[ParameterMessage] {
        self.broadcast.vector()
    }

    /// Whether the master wants the run to end after this tick (its optimisation is over).
    pub fn wants_stop(&self) -> bool {
        self.logic.wants_stop()
    }
}

#[cfg(test)]
mod tests;
