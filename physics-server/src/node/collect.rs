//! The barrier's answers: the participants' hellos at the start, and the answers to each tick,
//! collected until every participant waited for has answered, its deadline passes or it is
//! found dead (docs/model.md, "Faults").

use super::{Counters, Roll, ServerError, ServerOptions};
use crate::core::ServerCore;
use crate::faults::Detection;
use protocol::bus::{Answer, AnswerListener, AnswerSubscriber, BusDomain, answer_kind};
use protocol::signals::stop_requested;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// Drains every answer received so far, calling `on` with the valid ones.
pub(super) fn drain(
    answers: &AnswerSubscriber,
    run_id: u64,
    counters: &mut Counters,
    mut on: impl FnMut(&Answer),
) {
    while let Ok(Some(sample)) = answers.receive() {
        let answer = *sample.payload();
        match answer.header.check(run_id) {
            Ok(()) => on(&answer),
            Err(why) => {
                counters.rejected += 1;
                tracing::warn!(%why, "answer rejected");
            }
        }
    }
}

pub(super) fn wait_for_hellos(
    options: &ServerOptions,
    roll: &Roll,
    (answers, listener): (&AnswerSubscriber, &AnswerListener),
    stop: &AtomicBool,
    (counters, incarnations): (&mut Counters, &mut [u64]),
) -> Result<(), ServerError> {
    let mut here = vec![false; roll.modules + 1];
    let until = Instant::now() + options.startup_timeout;
    loop {
        drain(answers, options.run_id, counters, |a| {
            if a.kind == answer_kind::HELLO
                && let Some(i) = roll.slot(a.header.sender)
            {
                here[i] = true;
                incarnations[i] = a.incarnation;
            }
        });
        if here.iter().all(|h| *h) {
            return Ok(());
        }
        if stop_requested(stop) {
            return Err(ServerError::Interrupted);
        }
        if Instant::now() >= until {
            let missing = roll
                .senders()
                .filter(|s| roll.slot(*s).is_some_and(|i| !here[i]))
                .map(|s| roll.name(s))
                .collect();
            return Err(ServerError::Startup {
                timeout: options.startup_timeout,
                missing,
            });
        }
        let _ = listener.timed_wait(|_| {}, Duration::from_millis(50));
    }
}

/// The senders waited for that have not answered.
pub(super) fn awaited(roll: &Roll, answered: &[bool], waited: &[bool]) -> Vec<u32> {
    roll.senders()
        .filter(|&s| roll.slot(s).is_some_and(|i| waited[i] && !answered[i]))
        .collect()
}

/// The tick being collected.
pub(super) struct Tick<'a> {
    pub k: u64,
    pub run_id: u64,
    pub until: Instant,
    /// Where to look for dead participants while waiting (lockstep only).
    pub domain: Option<&'a BusDomain>,
}

/// A participant still missing this long into a tick is looked for among the dead nodes, and
/// again at this interval.
const DEAD_CHECK: Duration = Duration::from_millis(20);

/// Collects the answers to tick `k` until every waited-for participant has answered or `until`
/// passes. `answered[i]` says who answered; `waited[i]` who is waited for. A participant still
/// missing after [`DEAD_CHECK`] is looked for among the dead nodes: returns the dead ones found
/// (their senders), which are then no longer waited for in this tick.
pub(super) fn collect(
    tick: Tick,
    roll: &Roll,
    (answers, listener): (&AnswerSubscriber, &AnswerListener),
    core: &mut ServerCore,
    (answered, waited, hellos): (&mut [bool], &[bool], &mut [bool]),
    (counters, incarnations): (&mut Counters, &mut [u64]),
) -> Vec<(u32, Detection)> {
    let Tick {
        k,
        run_id,
        until,
        domain,
    } = tick;
    let started = Instant::now();
    let mut next_check = started + DEAD_CHECK;
    let mut dead: Vec<(u32, Detection)> = Vec::new();
    let mut gone = vec![false; waited.len()];
    let mut late = 0;
    let mut stop_asked = false;
    loop {
        drain(answers, run_id, counters, |a| {
            let Some(slot) = roll.slot(a.header.sender) else {
                return;
            };
            // A hello of a new process (a process keeps saying hello until it sees its first
            // tick, so the one the server knows may repeat it during that tick: that is none).
            if a.kind == answer_kind::HELLO {
                if incarnations[slot] != a.incarnation {
                    incarnations[slot] = a.incarnation;
                    hellos[slot] = true;
                }
                return;
            }
            if a.header.tick != k {
                late += 1;
                return;
            }
            match a.kind {
                answer_kind::SETPOINT if slot < roll.modules && !answered[slot] => {
                    core.apply(slot, &a.setpoint);
                    answered[slot] = true;
                }
                answer_kind::ACK if slot == roll.modules => answered[slot] = true,
                answer_kind::ACK_STOP if slot == roll.modules => {
                    answered[slot] = true;
                    stop_asked = true;
                }
                _ => {}
            }
        });
        // A new process of a participant still waited for: the one waited for is dead.
        for (i, h) in hellos.iter().enumerate() {
            if *h && waited[i] && !answered[i] && !gone[i] {
                gone[i] = true;
                dead.push((roll.sender(i), Detection::Replaced));
            }
        }
        let complete = |answered: &[bool], gone: &[bool]| {
            answered
                .iter()
                .zip(waited)
                .zip(gone)
                .all(|((a, w), g)| *a || !*w || *g)
        };
        if complete(answered, &gone) {
            break;
        }
        let now = Instant::now();
        if now >= until {
            break;
        }
        if let Some(domain) = domain
            && now >= next_check
        {
            next_check = now + DEAD_CHECK;
            let awaited: Vec<u32> = roll
                .senders()
                .filter(|&s| {
                    roll.slot(s)
                        .is_some_and(|i| waited[i] && !answered[i] && !gone[i])
                })
                .collect();
            for (s, how) in crate::faults::dead_participants(domain, &awaited) {
                if let Some(i) = roll.slot(s) {
                    gone[i] = true;
                    dead.push((s, how));
                }
            }
            if complete(answered, &gone) {
                break;
            }
        }
        let wait = if domain.is_some() {
            (until - now).min(next_check.saturating_duration_since(now))
        } else {
            until - now
        };
        let _ = listener.timed_wait(|_| {}, wait.max(Duration::from_micros(100)));
    }
    counters.late += late;
    counters.stop_asked |= stop_asked;
    dead
}
