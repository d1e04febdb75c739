//! A module's or the master's side of the tick barrier.

use super::bell::{Bell, BellName};
use super::payload::{Answer, AnswerKind, Rejected, TickFlag, TickMessage};
use super::services::{AnswerNotifier, AnswerPublisher, Bus, BusError, TickSubscriber};
use crate::message::{SetpointMessage, Tick};
use crate::names::Sender;
use crate::signals::stop_requested;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// Waiting for a tick failed.
#[derive(Debug, Clone, thiserror::Error)]
pub enum TickError {
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error("no tick from the physics server for {0:?}: it is gone")]
    ServerSilent(Duration),
}

/// The ports and state every participant (module or master) needs to take part in the barrier:
/// say hello until the first tick, block on the tick bell, answer each tick.
///
/// A module acts on a tick's first message, early ([`TickFlag::Early`]) or not, and sleeps on
/// the tick bell; the master acts only on the message with the state ([`TickFlag::RunOn`]) and
/// sleeps on the pose bell. Each tick is handed out once.
pub struct Participant {
    sender: Sender,
    /// The last tick handed out.
    last: Option<Tick>,
    run_id: u64,
    ticks: TickSubscriber,
    bell: Bell,
    answers: AnswerPublisher,
    notifier: AnswerNotifier,
    started: bool,
    last_tick_at: Instant,
    silence: Duration,
    rejected: u64,
    /// This process's id, the incarnation every answer carries (read once: getpid is a system
    /// call, and answers go out every tick).
    incarnation: u64,
}

const IDLE: SetpointMessage = SetpointMessage::IDLE;

impl Participant {
    /// Joins the barrier as `sender` of run `run_id`; gives up after `silence` without a tick.
    pub fn new(
        bus: &Bus,
        sender: Sender,
        run_id: u64,
        silence: Duration,
    ) -> Result<Self, BusError> {
        let bell = if takes_early(sender) {
            BellName::Tick
        } else {
            BellName::Pose
        };
        let (ticks, bell, answers, notifier) = bus.participant_ports(bell)?;
        Ok(Participant {
            sender,
            last: None,
            run_id,
            ticks,
            bell,
            answers,
            notifier,
            started: false,
            last_tick_at: Instant::now(),
            silence,
            rejected: 0,
            incarnation: u64::from(std::process::id()),
        })
    }

    /// Ticks rejected so far (wrong version, run id or sender).
    pub fn rejected(&self) -> u64 {
        self.rejected
    }

    /// Blocks until the next tick (asleep on its tick bell); says hello every 50 ms until the
    /// first one arrives. `None` when the run is over (the server's stop tick) or `stop` was
    /// raised. A tick already handed out (its early message, then the one with the state) is
    /// not handed out again.
    pub fn next_tick(&mut self, stop: &AtomicBool) -> Result<Option<TickMessage>, TickError> {
        loop {
            if stop_requested(stop) {
                return Ok(None);
            }
            if !self.started {
                self.answer(0, AnswerKind::Hello, IDLE)?;
            }
            // The ring count before looking: a ring after the look wakes the wait below at once.
            let seen = self.bell.seen();
            let mut newest = None;
            while let Ok(Some(sample)) = self.ticks.receive() {
                let tick = *sample.payload();
                let checked = tick.header.check_from(self.run_id, Sender::Server);
                match checked.and_then(|()| tick.flag()) {
                    Ok(flag) if self.takes(flag, tick.header.tick) => newest = Some((tick, flag)),
                    Ok(_) => {}
                    Err(why) => self.reject(why),
                }
            }
            match newest {
                Some((tick, flag)) => {
                    self.started = true;
                    self.last_tick_at = Instant::now();
                    if flag == TickFlag::Stop {
                        return Ok(None);
                    }
                    self.last = Some(tick.header.tick);
                    return Ok(Some(tick));
                }
                None if self.started && self.last_tick_at.elapsed() > self.silence => {
                    return Err(TickError::ServerSilent(self.silence));
                }
                None => {}
            }
            // Asleep until the ring (the master too: looking for its tick before sleeping cost
            // a processor more than the wake-up it saved, docs/architecture.md "One tick").
            let wait = Duration::from_millis(if self.started { 500 } else { 50 });
            self.bell.wait(seen, wait);
        }
    }

    /// Whether a tick message with `flag` for tick `k` is one to act on.
    fn takes(&self, flag: TickFlag, k: Tick) -> bool {
        acts_on(takes_early(self.sender), self.last, flag, k)
    }

    /// Answers tick `tick` and wakes the server.
    pub fn answer(
        &self,
        tick: Tick,
        kind: AnswerKind,
        setpoint: SetpointMessage,
    ) -> Result<(), BusError> {
        let send = BusError::send(super::services::ANSWER);
        let answer = Answer::new(
            self.sender,
            self.run_id,
            tick,
            kind,
            self.incarnation,
            setpoint,
        );
        self.answers.send_copy(answer).map_err(&send)?;
        self.notifier.ring();
        Ok(())
    }

    /// Acknowledges tick `tick` without a setpoint (the master); with `stop`, asks the server to
    /// end the run after this tick.
    pub fn acknowledge(&self, tick: Tick, stop: bool) -> Result<(), BusError> {
        let kind = if stop {
            AnswerKind::AckStop
        } else {
            AnswerKind::Ack
        };
        self.answer(tick, kind, IDLE)
    }

    fn reject(&mut self, why: Rejected) {
        self.rejected += 1;
        tracing::warn!(%why, "tick rejected");
    }
}

/// Whether `sender` acts on early ticks: a module does, the master does not.
fn takes_early(sender: Sender) -> bool {
    sender != Sender::Master
}

/// Whether a participant acts on a tick message with `flag` for tick `k`, when it takes early
/// ticks (`takes_early`: a module) or not (the master) and last handed out tick `last`.
fn acts_on(takes_early: bool, last: Option<Tick>, flag: TickFlag, k: Tick) -> bool {
    let new = last.is_none_or(|last| k > last);
    match flag {
        TickFlag::Stop => true,
        TickFlag::RunOn => new,
        TickFlag::Early => takes_early && new,
    }
}

#[cfg(test)]
mod tests {
    use super::acts_on;
    use crate::bus::TickFlag;

    #[test]
    fn a_module_acts_on_an_early_tick_and_not_again_on_its_state() {
        assert!(acts_on(true, Some(4), TickFlag::Early, 5));
        assert!(!acts_on(true, Some(5), TickFlag::RunOn, 5));
        assert!(acts_on(true, Some(5), TickFlag::Early, 6));
    }

    #[test]
    fn a_module_that_missed_the_early_tick_acts_on_its_state() {
        assert!(acts_on(true, Some(4), TickFlag::RunOn, 5));
        assert!(acts_on(true, None, TickFlag::RunOn, 0));
    }

    #[test]
    fn the_master_ignores_early_ticks_and_acts_on_the_state() {
        assert!(!acts_on(false, Some(4), TickFlag::Early, 5));
        assert!(acts_on(false, Some(4), TickFlag::RunOn, 5));
        assert!(!acts_on(false, Some(5), TickFlag::RunOn, 5));
    }

    #[test]
    fn everyone_acts_on_the_stop() {
        assert!(acts_on(true, Some(9), TickFlag::Stop, 9));
        assert!(acts_on(false, Some(9), TickFlag::Stop, 9));
    }
}
