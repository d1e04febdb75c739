//! The barrier's answers off the bus: the participants' hellos at the start, and the answers to
//! each tick, fed to the [`Barrier`] until every participant waited for has answered, its
//! deadline passes or it is found dead (docs/model.md, "Faults"). The decisions are the
//! barrier's; this file only waits, drains and looks for dead nodes.

use super::{ServerError, ServerOptions};
use crate::barrier::{AnswerEffect, Barrier};
use crate::core::ServerCore;
use crate::faults::Detection;
use protocol::bus::{AnswerListener, AnswerSubscriber, BusDomain, Received};
use protocol::names::Sender;
use protocol::signals::stop_requested;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// Drains every answer received so far, calling `on` with the valid ones decoded; counts the
/// rejected ones in `rejected`.
pub(super) fn drain(
    answers: &AnswerSubscriber,
    run_id: u64,
    rejected: &mut u64,
    mut on: impl FnMut(&Received),
) {
    while let Ok(Some(sample)) = answers.receive() {
        match sample.payload().decode(run_id) {
            Ok(answer) => on(&answer),
            Err(why) => {
                *rejected += 1;
                tracing::warn!(%why, "answer rejected");
            }
        }
    }
}

/// Waits until every participant has said hello, or the startup timeout.
pub(super) fn wait_for_hellos(
    options: &ServerOptions,
    barrier: &mut Barrier,
    (answers, listener): (&AnswerSubscriber, &AnswerListener),
    stop: &AtomicBool,
    rejected: &mut u64,
) -> Result<(), ServerError> {
    let until = Instant::now() + options.startup_timeout;
    loop {
        // The ring count before looking: a hello after the look wakes the wait below at once.
        let seen = listener.seen();
        drain(answers, options.run_id, rejected, |a| {
            barrier.hello_at_start(a)
        });
        let missing = barrier.not_here();
        if missing.is_empty() {
            return Ok(());
        }
        if stop_requested(stop) {
            return Err(ServerError::Interrupted);
        }
        if Instant::now() >= until {
            return Err(ServerError::Startup {
                timeout: options.startup_timeout,
                missing: missing.iter().map(|s| s.process().to_string()).collect(),
            });
        }
        listener.wait(seen, Duration::from_millis(50));
    }
}

/// The tick being collected.
pub(super) struct Tick<'a> {
    pub run_id: u64,
    pub until: Instant,
    /// Where to look for dead participants while waiting (lockstep only).
    pub domain: Option<&'a BusDomain>,
}

/// A participant still missing this long into a tick is looked for among the dead nodes, and
/// again at this interval.
const DEAD_CHECK: Duration = Duration::from_millis(20);

/// How long the server looks for answers before it sleeps on the answer bell: in lockstep the
/// last answers of a tick come soon after the tick's state (the master's first of all).
const ANSWER_SPIN: Duration = Duration::from_micros(200);

/// Collects the answers to the barrier's open tick until it is complete or `until` passes,
/// applying each setpoint to `core`. A participant still missing after [`DEAD_CHECK`] is looked
/// for among the dead nodes. Returns the dead found (new processes' hellos included), in the
/// order found.
pub(super) fn collect(
    tick: Tick,
    barrier: &mut Barrier,
    (answers, listener): (&AnswerSubscriber, &AnswerListener),
    core: &mut ServerCore,
    rejected: &mut u64,
) -> Vec<(Sender, Detection)> {
    let Tick {
        run_id,
        until,
        domain,
    } = tick;
    let mut next_check = Instant::now() + DEAD_CHECK;
    let mut dead: Vec<(Sender, Detection)> = Vec::new();
    loop {
        let seen = listener.seen();
        drain(answers, run_id, rejected, |a| {
            if let AnswerEffect::Apply { module, setpoint } = barrier.answer(a) {
                core.apply(module, &setpoint);
            }
        });
        dead.extend(barrier.replaced());
        if barrier.complete() {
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
            for (s, how) in crate::faults::dead_participants(domain, &barrier.awaited()) {
                if barrier.found_dead(s) {
                    dead.push((s, how));
                }
            }
            if barrier.complete() {
                break;
            }
        }
        let wait = if domain.is_some() {
            (until - now).min(next_check.saturating_duration_since(now))
        } else {
            until - now
        };
        listener.wait_spinning(seen, ANSWER_SPIN, wait.max(Duration::from_micros(100)));
    }
    dead
}
