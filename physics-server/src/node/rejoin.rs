//! Rejoins in lockstep: before a tick the clock waits for the hello of the new processes due
//! (a restarted module the tick before its restart tick, a dead master's successor the tick
//! after its death), so that every rejoin happens at its tick in both runners
//! (docs/model.md, "Faults").

use super::drain;
use crate::barrier::Barrier;
use protocol::bus::{AnswerListener, AnswerSubscriber};
use protocol::names::Sender;
use protocol::scenario::Scenario;
use protocol::signals::stop_requested;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// Before a tick: waiting for the hello of new processes (restarted modules, the master).
pub(super) struct HelloWait<'a> {
    pub run_id: u64,
    pub until: Instant,
    pub stop: &'a AtomicBool,
}

impl HelloWait<'_> {
    /// Waits until every participant in `expected` has said hello as a new process (the
    /// barrier notes each; answers that are not hellos are late: no tick is open); gives up
    /// (with a warning) at `until` or on a stop request.
    pub fn wait(
        &self,
        barrier: &mut Barrier,
        (answers, listener): (&AnswerSubscriber, &AnswerListener),
        expected: &[Sender],
        rejected: &mut u64,
    ) {
        loop {
            let seen = listener.seen();
            drain(answers, self.run_id, rejected, |a| {
                barrier.hello_between_ticks(a)
            });
            if expected.iter().all(|&s| barrier.greeted(s)) {
                break;
            }
            if Instant::now() >= self.until || stop_requested(self.stop) {
                let missing: Vec<String> = expected
                    .iter()
                    .filter(|&&s| !barrier.greeted(s))
                    .map(|s| s.process().to_string())
                    .collect();
                tracing::warn!(
                    ?missing,
                    "new processes did not say hello in time: going on"
                );
                break;
            }
            listener.wait(seen, Duration::from_millis(5));
        }
    }
}

/// Before tick `k`'s first message: the barrier learns who comes back at `k`, and in lockstep
/// (`hello`) the clock waits for the new processes due, so that they get this tick.
pub(super) fn welcome(
    k: protocol::message::Tick,
    scenario: &Scenario,
    barrier: &mut Barrier,
    ports: (&AnswerSubscriber, &AnswerListener),
    hello: Option<HelloWait>,
    rejected: &mut u64,
) {
    let expected = barrier.before_tick(k, &scenario.faults);
    if let Some(hello) = hello {
        hello.wait(barrier, ports, &expected, rejected);
        barrier.hellos_done(&expected);
    }
}
