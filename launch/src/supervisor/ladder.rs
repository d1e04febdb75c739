//! The stop ladder (dora-rs style): after the Clock ended, wait `grace` for everyone to exit on
//! their own, SIGTERM the rest, wait `term`, SIGKILL the rest, reap. On an interrupt the Clock
//! first gets SIGINT and `grace` to end the run itself. One more interrupt during the ladder
//! skips straight to SIGKILL.

use super::child::Sent;
use super::outcome::SupervisorEvent;
use super::run::Fleet;
use super::spec::{Role, StopLadder};
use super::wake::Wake;
use std::time::Duration;
use tokio::time::Instant;

/// How long SIGKILLed processes get to be reaped before they are given up on.
const KILL_REAP: Duration = Duration::from_secs(5);
/// How long the log pipes get to deliver their last lines after every process was reaped (a
/// grandchild that escaped its group may hold a pipe open).
const DRAIN: Duration = Duration::from_secs(1);

/// Why a wait ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Waited {
    Done,
    Deadline,
    Hurry,
}

impl Fleet<'_> {
    /// Reaps until `done` holds, `deadline` passes or (when `hurry` is honoured) one interrupt
    /// more than at the start of the stop arrived.
    async fn wait_for(
        &mut self,
        deadline: Instant,
        honour_hurry: bool,
        done: impl Fn(&Fleet<'_>) -> bool,
    ) -> Waited {
        loop {
            self.reap(false);
            if done(self) {
                return Waited::Done;
            }
            if honour_hurry && self.interrupts > self.interrupts_at_stop {
                return Waited::Hurry;
            }
            if Instant::now() >= deadline {
                return Waited::Deadline;
            }
            if let Wake::Interrupt(signal) = self.wakers.next(deadline).await {
                self.interrupt(signal);
            }
        }
    }

    /// Asks the Clock to end the run (SIGINT) and waits up to `grace` for it.
    pub(super) async fn interrupt_clock(&mut self, grace: Duration) {
        self.signal_all(Sent::Int, |r| r == Role::Clock);
        let deadline = Instant::now() + grace;
        let waited = self.wait_for(deadline, true, |f| !f.clock_running()).await;
        tracing::info!(?waited, "clock interrupted");
    }

    /// Stops everything still running, step by step; returns once every process was reaped (or
    /// given up on after SIGKILL and [`KILL_REAP`]).
    pub(super) async fn ladder(&mut self, ladder: StopLadder) {
        let all_gone = |f: &Fleet<'_>| f.running.is_empty();
        let deadline = Instant::now() + ladder.grace;
        let mut waited = self.wait_for(deadline, true, all_gone).await;
        if waited == Waited::Deadline {
            self.signal_all(Sent::Term, |_| true);
            let deadline = Instant::now() + ladder.term;
            waited = self.wait_for(deadline, true, all_gone).await;
        }
        if waited != Waited::Done {
            self.signal_all(Sent::Kill, |_| true);
            let deadline = Instant::now() + KILL_REAP;
            waited = self.wait_for(deadline, false, all_gone).await;
        }
        if waited != Waited::Done {
            let at = self.elapsed();
            for r in std::mem::take(&mut self.running) {
                tracing::error!(process = %r.name, pid = r.pid, "not reaped after SIGKILL");
                let exit = r.exit(None, at);
                self.pipes.extend(r.finish());
                self.record(exit);
            }
        }
    }

    /// Sends `sig` to every running process whose role passes `which`.
    fn signal_all(&mut self, sig: Sent, which: impl Fn(Role) -> bool) {
        let mut sent = Vec::new();
        for r in self.running.iter_mut().filter(|r| which(r.role)) {
            r.signal(sig);
            tracing::info!(process = %r.name, pid = r.pid, ?sig, "signalled");
            sent.push((r.name.clone(), r.pid));
        }
        let signal = sig.number();
        for (name, pid) in sent {
            self.emit(SupervisorEvent::Signalled { name, pid, signal });
        }
    }

    /// Lets the log pipes write their last lines, for at most [`DRAIN`] in all.
    pub(super) async fn drain(&mut self) {
        let deadline = Instant::now() + DRAIN;
        for pipe in std::mem::take(&mut self.pipes) {
            let abort = pipe.abort_handle();
            if tokio::time::timeout_at(deadline, pipe).await.is_err() {
                tracing::warn!("a log pipe stayed open after its process ended");
                abort.abort();
            }
        }
    }
}
