//! A module's or the master's side of the tick barrier.

use super::bell::Bell;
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
pub struct Participant {
    sender: Sender,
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
        let (ticks, bell, answers, notifier) = bus.participant_ports()?;
        Ok(Participant {
            sender,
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

    /// Blocks until the next tick (asleep on the tick bell); says hello every 50 ms until the
    /// first one arrives. `None` when the run is over (the server's stop tick) or `stop` was
    /// raised.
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
                    Ok(flag) => newest = Some((tick, flag)),
                    Err(why) => self.reject(why),
                }
            }
            match newest {
                Some((tick, flag)) => {
                    self.started = true;
                    self.last_tick_at = Instant::now();
                    return Ok((flag == TickFlag::RunOn).then_some(tick));
                }
                None if self.started && self.last_tick_at.elapsed() > self.silence => {
                    return Err(TickError::ServerSilent(self.silence));
                }
                None => {}
            }
            let wait = Duration::from_millis(if self.started { 500 } else { 50 });
            self.bell.wait(seen, wait);
        }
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
