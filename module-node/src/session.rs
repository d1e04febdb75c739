//! One module process's life in a run, without IO: when it begins (tick 0, or its restart tick
//! when it replaces a dead process), when the scenario kills it, what it holds back for its
//! start, and its firmware behind its inbox. The module process (`node.rs`) feeds it the ticks
//! and what it hears on the bus, and sends what it returns; the tests below drive it without any
//! process.

use crate::firmware::{Firmware, Outbound};
use crate::history::BusHistory;
use crate::inbox::{MasterMessage, ModuleInbox};
use crate::learner::{DistributedSetup, ModuleLearner};
use protocol::fault::FailedSet;
use protocol::link::LinkPlan;
use protocol::message::{StateMessage, Tick};
use protocol::scenario::Scenario;
use protocol::{ModuleIndex, Robot};
use std::sync::Arc;

/// A message as it came off the bus, with the tick it was sent in.
#[derive(Debug, Clone, PartialEq)]
pub enum Heard {
    /// Ancestor `.0`'s state.
    State(ModuleIndex, Tick, StateMessage),
    /// The master's topology.
    Topology(Tick, FailedSet),
    /// The master's vector, already filtered to this module's parameters.
    Vector(Tick, MasterMessage),
}

impl Heard {
    fn sent(&self) -> Tick {
        match self {
            Heard::State(_, t, _) | Heard::Topology(t, _) | Heard::Vector(t, _) => *t,
        }
    }

    /// Keeps this message in `history` (held back for a restarted process's start); states are
    /// not kept (a restarted module hears its parent from its start on).
    fn keep_in(self, history: &mut BusHistory) {
        match self {
            Heard::State(..) => {}
            Heard::Topology(sent, failed) => history.keep_topology(sent, failed),
            Heard::Vector(sent, message) => history.keep_vector(sent, message),
        }
    }

    fn deliver_to(self, inbox: &mut ModuleInbox) {
        match self {
            Heard::State(from, sent, state) => inbox.state(from, sent, state),
            Heard::Topology(sent, failed) => inbox.topology(sent, failed),
            Heard::Vector(sent, message) => inbox.master(sent, message),
        }
    }
}

/// What a tick means for the process, before it hears anything.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Begin {
    /// The scenario kills this module now: the process dies before answering.
    Die,
    /// Go on: hear the bus, then [`ModuleSession::step`].
    Hear,
}

/// The module's process in the run.
pub struct ModuleSession {
    robot: Arc<Robot>,
    me: ModuleIndex,
    links: LinkPlan,
    death: Option<Tick>,
    restart: Option<Tick>,
    firmware: Firmware,
    inbox: ModuleInbox,
    /// What the bus keeps for a restarted process's start, gathered until then.
    history: Option<BusHistory>,
    /// The tick this process begins at (0 for a first process), fixed by its first tick.
    begins: Option<Tick>,
    /// What was heard and not yet handed on; a restarted process that lags may hear the next
    /// tick's states before its start: they wait here for it.
    heard: Vec<Heard>,
    /// The learner a restarted process resumes at its start (from its checkpoint).
    resumed: Option<ModuleLearner>,
}

impl ModuleSession {
    /// Module `me` of `scenario`'s robot; `None` if the robot has no such module.
    pub fn new(scenario: &Scenario, me: ModuleIndex) -> Option<ModuleSession> {
        let robot = Arc::new(scenario.robot.clone());
        let learner = DistributedSetup::of(scenario).and_then(|s| s.learner(&robot, me));
        let firmware = Firmware::for_robot(&robot, me, scenario.file.seed, &scenario.timing())?
            .with_learner(learner);
        Some(ModuleSession {
            inbox: ModuleInbox::new(&robot, me, &scenario.links),
            robot,
            me,
            links: scenario.links.clone(),
            death: scenario.faults.death(me),
            restart: scenario.faults.restart(me),
            firmware,
            history: None,
            begins: None,
            heard: Vec::new(),
            resumed: None,
        })
    }

    /// The tick this process begins at, fixed by the first tick it sees: 0 at the run's start;
    /// a process that first sees a tick at or after the module's death replaces the dead one and
    /// begins at the restart tick (or at once, as after `yamor restart`).
    fn start(&mut self, k: Tick) -> Tick {
        let (death, restart) = (self.death, self.restart);
        *self.begins.get_or_insert_with(|| match death {
            _ if k == 0 => 0,
            Some(d) if k >= d => restart.unwrap_or(k).max(k),
            _ => k,
        })
    }

    /// Tick `k` arrived.
    pub fn begin(&mut self, k: Tick) -> Begin {
        let start = self.start(k);
        if start > 0 && self.history.is_none() && k <= start {
            self.history = Some(BusHistory::default());
        }
        if start == 0 && self.death == Some(k) {
            return Begin::Die;
        }
        Begin::Hear
    }

    /// A message heard on the bus during tick `k` (in the order heard).
    pub fn hear(&mut self, message: Heard) {
        self.heard.push(message);
    }

    /// Handles tick `k`: what was sent before a restarted process's start is kept for it (the
    /// newest topology and vector); the rest reaches the inbox. `None` while a restarted process
    /// waits for its start tick, silent.
    pub fn step(&mut self, k: Tick) -> Option<Outbound> {
        let start = self.start(k);
        let held = |h: &Heard| start > 0 && h.sent() < start;
        if let Some(history) = self.history.as_mut() {
            for h in self.heard.iter().filter(|h| held(h)) {
                h.clone().keep_in(history);
            }
        }
        if k < start {
            self.heard.retain(|h| !held(h));
            return None;
        }
        if k == start && start > 0 {
            // A fresh inbox gets the held-back history first, as in the in-process runner.
            let history = self.history.take().unwrap_or_default();
            self.inbox = history.fresh_inbox(&self.robot, self.me, &self.links);
            self.firmware = self.firmware.clone().starting_at(k);
            if let Some(learner) = self.resumed.take() {
                self.firmware = self.firmware.clone().resuming(learner);
            }
            tracing::warn!(tick = k, "restarted: joining the run");
        }
        for h in self.heard.drain(..).filter(|h| !held(h)) {
            h.deliver_to(&mut self.inbox);
        }
        Some(self.inbox.step(&mut self.firmware, k))
    }

    /// The module whose states this module hears now (its delivery parent): the process keeps
    /// its one state subscription on it, switching at the end of the tick this changes.
    pub fn state_source(&self) -> Option<ModuleIndex> {
        self.inbox.state_source()
    }

    /// A process that replaces a dead one resumes `learner` (its checkpoint) at its start; a
    /// process that begins at tick 0 ignores it.
    pub fn resume_learner(&mut self, learner: ModuleLearner) {
        self.resumed = Some(learner);
    }

    /// The module's learner, if it changed in the tick just stepped: the process saves it in
    /// its checkpoint before it answers.
    pub fn learner_to_save(&mut self) -> Option<&ModuleLearner> {
        self.firmware.take_learner_change()
    }

    /// The firmware.
    pub fn firmware(&self) -> &Firmware {
        &self.firmware
    }
}

#[cfg(test)]
mod tests;
