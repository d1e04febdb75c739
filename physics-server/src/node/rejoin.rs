//! Rejoins in lockstep: before a tick the clock waits for the hello of the new processes due
//! (a restarted module the tick before its restart tick, a dead master's successor the tick
//! after its death), so that every rejoin happens at its tick in both runners
//! (docs/model.md, "Faults").

use super::{Counters, Roll, drain};
use protocol::bus::{AnswerListener, AnswerSubscriber, answer_kind};
use protocol::scenario::Scenario;
use protocol::signals::stop_requested;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// Whether the clock waits for module `i`'s new process before tick `k`: the tick before its
/// restart, so that during that tick the master hands it the latest vector and topology and its
/// live ancestors send it their states, as the in-process runner gives them at the restart
/// (or at the restart tick itself when it follows the death at once: no new process can be
/// there before).
pub(super) fn hello_due(scenario: &Scenario, i: usize, k: u64) -> bool {
    match (scenario.faults.death(i), scenario.faults.restart(i)) {
        (Some(d), Some(r)) if r >= d + 2 => k + 1 == r,
        (_, Some(r)) => k == r,
        _ => false,
    }
}

/// Before a tick: waiting for the hello of new processes (restarted modules, the master).
pub(super) struct HelloWait<'a> {
    pub run_id: u64,
    pub until: Instant,
    pub stop: &'a AtomicBool,
}

impl HelloWait<'_> {
    /// Waits until every slot in `expected` has `greeted`, noting every hello of a new process
    /// drained (and its incarnation in `incarnations`; a repeated hello of a known process is
    /// none); gives up (with a warning) at `until` or on a stop request. Answers that are not
    /// hellos are late: no tick is open.
    pub fn wait(
        &self,
        roll: &Roll,
        (answers, listener): (&AnswerSubscriber, &AnswerListener),
        expected: &[usize],
        (greeted, incarnations): (&mut [bool], &mut [u64]),
        counters: &mut Counters,
    ) {
        let mut late = 0;
        loop {
            drain(answers, self.run_id, counters, |a| {
                match (a.kind, roll.slot(a.header.sender)) {
                    (answer_kind::HELLO, Some(slot)) => {
                        if incarnations[slot] != a.incarnation {
                            incarnations[slot] = a.incarnation;
                            greeted[slot] = true;
                        }
                    }
                    _ => late += 1,
                }
            });
            if expected.iter().all(|&i| greeted[i]) {
                break;
            }
            if Instant::now() >= self.until || stop_requested(self.stop) {
                let missing: Vec<String> = expected
                    .iter()
                    .filter(|&&i| !greeted[i])
                    .map(|&i| roll.name(roll.sender(i)))
                    .collect();
                tracing::warn!(
                    ?missing,
                    "new processes did not say hello in time: going on"
                );
                break;
            }
            let _ = listener.timed_wait(|_| {}, Duration::from_millis(5));
        }
        counters.late += late;
    }
}
