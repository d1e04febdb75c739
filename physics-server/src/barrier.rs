//! The lockstep barrier as a state machine, free of IO: who the physics server waits for, who
//! answered a tick, who is late, dead, new or back (docs/model.md, "Faults").
//!
//! It takes events (an answer arrived, a participant was found dead, the tick's deadline passed)
//! and returns what follows from them (apply this setpoint; this participant failed, detected
//! so; this one is back). The process adapter (`node.rs`) feeds it from the bus and carries out
//! what it returns; the unit tests below drive it without any process.
//!
//! A participant is a module or the master: one [`Slot`] each, modules first, the master last.

use crate::faults::Detection;
use protocol::bus::{AnswerKind, Received};
use protocol::fault::FaultSchedule;
use protocol::message::{SetpointMessage, Tick};
use protocol::names::Sender;

/// Lockstep participants that miss this many deadlines in a row are no longer waited for.
pub const MAX_MISSES: u32 = 3;

/// Whether the clock waits for module `i`'s new process before tick `k`: the tick before its
/// restart, so that during that tick the master hands it the latest vector and topology, as the
/// in-process runner gives them at the restart (or at the restart tick itself when it follows
/// the death at once: no new process can be there before).
pub fn hello_due(faults: &FaultSchedule, i: usize, k: Tick) -> bool {
    match (faults.death(i), faults.restart(i)) {
        (Some(d), Some(r)) if r >= d + 2 => k + 1 == r,
        (_, Some(r)) => k == r,
        _ => false,
    }
}

/// What the barrier knows of one participant.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
struct Slot {
    /// Still waited for at every tick.
    waited: bool,
    /// Answered the open tick.
    answered: bool,
    /// Found dead during the open tick (no longer waited for in it).
    gone: bool,
    /// Consecutive deadlines missed.
    misses: u32,
    /// A new process of it said hello during the open tick.
    hello: bool,
    /// A new process of it said hello since its death (it is there, subscribed to the ticks).
    greeted: bool,
    /// Waited for again before its first answer (a new master): its answer is a rejoin.
    rejoining: bool,
    /// The process its last hello named (0: none yet).
    incarnation: u64,
    /// Said hello before the first tick.
    here: bool,
}

/// What an answer asks of the server.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnswerEffect {
    /// Nothing (a hello, a duplicate, an answer of no participant).
    None,
    /// Module `module`'s setpoint for the open tick: apply it.
    Apply {
        module: usize,
        setpoint: SetpointMessage,
    },
}

/// What closing a tick found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BarrierEvent {
    /// The participant failed, noticed `how`: it is no longer waited for.
    Failed { who: Sender, how: Detection },
    /// The participant answers again: it is back in the barrier.
    Rejoined { who: Sender },
}

/// The lockstep barrier of a robot's modules and the master.
#[derive(Debug, Clone)]
pub struct Barrier {
    modules: usize,
    slots: Vec<Slot>,
    /// The open tick.
    tick: Tick,
    /// Answers to other ticks than the open one, and to no open tick, so far.
    late_answers: u64,
    /// Deadlines missed so far.
    missed: u64,
    /// The master asked to end the run after the open tick.
    stop_asked: bool,
    /// The master died: a new process of it is expected before the next tick.
    master_expected: bool,
    /// Participants no longer waited for after missing [`MAX_MISSES`] deadlines, in order.
    dropped: Vec<Sender>,
}

impl Barrier {
    /// A barrier of `modules` modules and the master, everyone waited for, none here yet.
    pub fn new(modules: usize) -> Barrier {
        let slot = Slot {
            waited: true,
            ..Slot::default()
        };
        Barrier {
            modules,
            slots: vec![slot; modules + 1],
            tick: 0,
            late_answers: 0,
            missed: 0,
            stop_asked: false,
            master_expected: false,
            dropped: Vec::new(),
        }
    }

    fn slot(&self, who: Sender) -> Option<usize> {
        match who {
            Sender::Master => Some(self.modules),
            Sender::Module(i) if i < self.modules => Some(i),
            _ => None,
        }
    }

    fn sender(&self, slot: usize) -> Sender {
        if slot == self.modules {
            Sender::Master
        } else {
            Sender::Module(slot)
        }
    }

    /// Every participant: the modules, then the master.
    pub fn participants(&self) -> impl Iterator<Item = Sender> + '_ {
        (0..=self.modules).map(|i| self.sender(i))
    }

    // --- Before the first tick -------------------------------------------------------------

    /// A hello before the first tick: `who` is here, as process `incarnation`.
    pub fn hello_at_start(&mut self, answer: &Received) {
        if answer.kind == AnswerKind::Hello
            && let Some(i) = self.slot(answer.sender)
        {
            self.slots[i].here = true;
            self.slots[i].incarnation = answer.incarnation;
        }
    }

    /// Who has not said hello yet (empty: the first tick can start).
    pub fn not_here(&self) -> Vec<Sender> {
        self.participants()
            .filter(|&s| self.slot(s).is_some_and(|i| !self.slots[i].here))
            .collect()
    }

    // --- Between ticks: new processes ------------------------------------------------------

    /// Module `module` comes back at the coming tick (the scenario's restart): waited for again.
    pub fn restart_due(&mut self, module: usize) {
        if let Some(i) = self.slot(Sender::Module(module)) {
            self.slots[i].waited = true;
        }
    }

    /// Whether a dead master's new process is expected before the coming tick; asking clears it.
    pub fn take_master_expected(&mut self) -> bool {
        std::mem::take(&mut self.master_expected)
    }

    /// Before tick `k`: the modules `faults` brings back at `k` are waited for again. Returns the
    /// participants whose new process the clock waits for before the tick in lockstep: the
    /// modules whose hello is due ([`hello_due`]) and a dead master's successor, which thus
    /// always rejoins at the tick after its death. Then [`Barrier::hellos_done`].
    pub fn before_tick(&mut self, k: Tick, faults: &FaultSchedule) -> Vec<Sender> {
        let mut expected = Vec::new();
        for i in 0..self.modules {
            if faults.restart(i) == Some(k) {
                self.restart_due(i);
            }
            if hello_due(faults, i, k) {
                expected.push(Sender::Module(i));
            }
        }
        if self.take_master_expected() {
            expected.push(Sender::Master);
        }
        expected
    }

    /// The clock has waited for the hellos of `expected` (lockstep): a new master that said
    /// hello is waited for from the coming tick on, and its first answer is a rejoin.
    pub fn hellos_done(&mut self, expected: &[Sender]) {
        if expected.contains(&Sender::Master) {
            self.master_rejoins_if_greeted();
        }
    }

    /// A hello between ticks (no tick is open): notes a new process. Any other answer is late.
    pub fn hello_between_ticks(&mut self, answer: &Received) {
        match (answer.kind, self.slot(answer.sender)) {
            (AnswerKind::Hello, Some(i)) => {
                if self.note_new_process(i, answer.incarnation) {
                    self.slots[i].greeted = true;
                }
            }
            _ => self.late_answers += 1,
        }
    }

    /// Whether the new process of `who` has said hello since its death.
    pub fn greeted(&self, who: Sender) -> bool {
        self.slot(who).is_some_and(|i| self.slots[i].greeted)
    }

    /// A new master that said hello is waited for from the coming tick on, and its first answer
    /// is a rejoin.
    fn master_rejoins_if_greeted(&mut self) {
        let m = &mut self.slots[self.modules];
        if m.greeted && !m.waited {
            m.waited = true;
            m.rejoining = true;
        }
    }

    /// `true` when `incarnation` is another process than the one known for slot `i` (and notes
    /// it). A process says hello until it sees its first tick, so the known one may repeat it.
    fn note_new_process(&mut self, i: usize, incarnation: u64) -> bool {
        let slot = &mut self.slots[i];
        let new = slot.incarnation != incarnation;
        slot.incarnation = incarnation;
        new
    }

    // --- One tick --------------------------------------------------------------------------

    /// Opens tick `k`: nobody has answered it yet.
    pub fn open(&mut self, k: Tick) {
        self.tick = k;
        for s in &mut self.slots {
            s.answered = false;
            s.hello = false;
            s.gone = false;
        }
    }

    /// An answer arrived during the open tick.
    pub fn answer(&mut self, answer: &Received) -> AnswerEffect {
        let Some(i) = self.slot(answer.sender) else {
            return AnswerEffect::None;
        };
        if answer.kind == AnswerKind::Hello {
            if self.note_new_process(i, answer.incarnation) {
                self.slots[i].hello = true;
            }
            return AnswerEffect::None;
        }
        if answer.tick != self.tick {
            self.late_answers += 1;
            return AnswerEffect::None;
        }
        let master = i == self.modules;
        let slot = &mut self.slots[i];
        match answer.kind {
            AnswerKind::Setpoint if !master && !slot.answered => {
                slot.answered = true;
                return AnswerEffect::Apply {
                    module: i,
                    setpoint: answer.setpoint,
                };
            }
            AnswerKind::Ack if master => slot.answered = true,
            AnswerKind::AckStop if master => {
                slot.answered = true;
                self.stop_asked = true;
            }
            _ => {}
        }
        AnswerEffect::None
    }

    /// A new process of a participant still waited for said hello: the one waited for is dead.
    /// Returns those, now no longer waited for in the open tick.
    pub fn replaced(&mut self) -> Vec<(Sender, Detection)> {
        let mut dead = Vec::new();
        for i in 0..self.slots.len() {
            let s = &mut self.slots[i];
            if s.hello && s.waited && !s.answered && !s.gone {
                s.gone = true;
                dead.push((self.sender(i), Detection::Replaced));
            }
        }
        dead
    }

    /// Participants waited for that have neither answered the open tick nor been found dead.
    pub fn awaited(&self) -> Vec<Sender> {
        (0..self.slots.len())
            .filter(|&i| {
                let s = &self.slots[i];
                s.waited && !s.answered && !s.gone
            })
            .map(|i| self.sender(i))
            .collect()
    }

    /// `who` was found dead during the open tick (`how`): no longer waited for in it. Returns
    /// whether this is news (it was awaited).
    pub fn found_dead(&mut self, who: Sender) -> bool {
        match self.slot(who) {
            Some(i) if !self.slots[i].gone => {
                self.slots[i].gone = true;
                true
            }
            _ => false,
        }
    }

    /// Participants waited for that have not answered the open tick (found dead or not).
    pub fn unanswered(&self) -> Vec<Sender> {
        (0..self.slots.len())
            .filter(|&i| self.slots[i].waited && !self.slots[i].answered)
            .map(|i| self.sender(i))
            .collect()
    }

    /// Every participant waited for has answered or was found dead.
    pub fn complete(&self) -> bool {
        self.slots.iter().all(|s| s.answered || !s.waited || s.gone)
    }

    /// Closes the open tick: the deaths found in it (`dead`, in the order found), then every
    /// participant's answer or missed deadline. `failed(i)` says whether the server holds module
    /// `i` failed; `drop_after_misses` whether missed deadlines count (lockstep) or a late
    /// participant just keeps its last setpoint (real time). Returns the events in order.
    pub fn close(
        &mut self,
        dead: &[(Sender, Detection)],
        failed: impl Fn(usize) -> bool,
        drop_after_misses: bool,
    ) -> Vec<BarrierEvent> {
        let mut events = Vec::new();
        for &(who, how) in dead {
            let Some(i) = self.slot(who) else { continue };
            let s = &mut self.slots[i];
            if !s.waited || s.answered {
                continue;
            }
            s.waited = false;
            s.misses = 0;
            // A hello in the tick of the death is the new process's already.
            s.greeted = s.hello;
            self.master_expected |= i == self.modules;
            events.push(BarrierEvent::Failed { who, how });
        }
        for s in &mut self.slots {
            s.greeted |= s.hello && !s.waited;
        }
        for i in 0..self.slots.len() {
            let who = self.sender(i);
            let s = &mut self.slots[i];
            if s.answered {
                s.misses = 0;
                let failed_module = i < self.modules && failed(i);
                if !s.waited || std::mem::take(&mut s.rejoining) || failed_module {
                    s.waited = true;
                    s.greeted = false;
                    tracing::warn!(
                        tick = self.tick,
                        who = %who.process(),
                        "answering again: back in the barrier"
                    );
                    events.push(BarrierEvent::Rejoined { who });
                }
                continue;
            }
            if !s.waited {
                continue;
            }
            self.missed += 1;
            s.misses += 1;
            if drop_after_misses {
                tracing::warn!(tick = self.tick, who = %who.process(), "late: no answer before the deadline");
            }
            if drop_after_misses && s.misses >= MAX_MISSES {
                tracing::error!(
                    tick = self.tick,
                    who = %who.process(),
                    "missed {MAX_MISSES} deadlines in a row: no longer waited for"
                );
                s.waited = false;
                // (A hung master is not replaced: no new one is waited for.)
                s.greeted = s.hello;
                self.dropped.push(who);
                events.push(BarrierEvent::Failed {
                    who,
                    how: Detection::MissedDeadlines,
                });
            }
        }
        events
    }

    /// Whether `who` is waited for.
    pub fn is_waited(&self, who: Sender) -> bool {
        self.slot(who).is_some_and(|i| self.slots[i].waited)
    }

    /// Whether `who` answered the open tick.
    pub fn has_answered(&self, who: Sender) -> bool {
        self.slot(who).is_some_and(|i| self.slots[i].answered)
    }

    /// Late answers plus missed deadlines so far (the summary's `late_answers`).
    pub fn late(&self) -> u64 {
        self.late_answers + self.missed
    }

    /// Whether the master asked to end the run after the tick it acknowledged.
    pub fn stop_asked(&self) -> bool {
        self.stop_asked
    }

    /// Participants dropped after missing [`MAX_MISSES`] deadlines, in order.
    pub fn dropped(&self) -> &[Sender] {
        &self.dropped
    }
}

#[cfg(test)]
mod tests;
