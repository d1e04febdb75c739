//! A module's or the master's side of the tick barrier.

use super::payload::{Answer, Header, Rejected, SENDER_SERVER, TickMessage, answer_kind};
use super::services::{
    AnswerNotifier, AnswerPublisher, Bus, BusError, TickListener, TickSubscriber,
};
use crate::message::{SetpointMessage, Tick};
use crate::signals::stop_requested;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// Waiting for a tick failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TickError {
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error("no tick from the physics server for {0:?}: it is gone")]
    ServerSilent(Duration),
}

/// The ports and state every participant (module or master) needs to take part in the barrier:
/// say hello until the first tick, block on the tick event, answer each tick.
pub struct Participant {
    sender: u32,
    run_id: u64,
    ticks: TickSubscriber,
    listener: TickListener,
    answers: AnswerPublisher,
    notifier: AnswerNotifier,
    started: bool,
    last_tick_at: Instant,
    silence: Duration,
    rejected: u64,
}

/// An answer that carries no setpoint (hello, the master's ack).
const IDLE: SetpointMessage = SetpointMessage {
    target: 0.0,
    rate: 0.0,
    x: 0.0,
    v: 0.0,
    parent_age: u32::MAX,
    master_seq: 0,
};

impl Participant {
    /// Joins the barrier as `sender` of run `run_id`; gives up after `silence` without a tick.
    pub fn new(bus: &Bus, sender: u32, run_id: u64, silence: Duration) -> Result<Self, BusError> {
        let (ticks, listener, answers, notifier) = bus.participant_ports()?;
        Ok(Participant {
            sender,
            run_id,
            ticks,
            listener,
            answers,
            notifier,
            started: false,
            last_tick_at: Instant::now(),
            silence,
            rejected: 0,
        })
    }

    /// Ticks rejected so far (wrong version, run id or sender).
    pub fn rejected(&self) -> u64 {
        self.rejected
    }

    /// Blocks until the next tick; says hello every 50 ms until the first one arrives. `None`
    /// when the run is over (the server's stop tick) or `stop` was raised.
    pub fn next_tick(&mut self, stop: &AtomicBool) -> Result<Option<TickMessage>, TickError> {
        loop {
            if stop_requested(stop) {
                return Ok(None);
            }
            if !self.started {
                self.answer(0, answer_kind::HELLO, IDLE)?;
            }
            let wait = Duration::from_millis(if self.started { 500 } else { 50 });
            let _ = self.listener.timed_wait(|_| {}, wait);
            let mut newest = None;
            while let Ok(Some(sample)) = self.ticks.receive() {
                let tick = *sample.payload();
                match tick.header.check(self.run_id) {
                    Ok(()) if tick.header.sender == SENDER_SERVER => newest = Some(tick),
                    Ok(()) => self.reject(Rejected::Sender {
                        got: tick.header.sender,
                        expected: SENDER_SERVER,
                    }),
                    Err(why) => self.reject(why),
                }
            }
            match newest {
                Some(tick) => {
                    self.started = true;
                    self.last_tick_at = Instant::now();
                    return Ok((tick.stop == 0).then_some(tick));
                }
                None if self.started && self.last_tick_at.elapsed() > self.silence => {
                    return Err(TickError::ServerSilent(self.silence));
                }
                None => {}
            }
        }
    }

    /// Answers tick `tick` and wakes the server.
    pub fn answer(&self, tick: Tick, kind: u32, setpoint: SetpointMessage) -> Result<(), BusError> {
        let send = |e: String| BusError::Send {
            service: super::services::ANSWER.into(),
            message: e,
        };
        let answer = Answer {
            header: Header::new(self.sender, self.run_id, tick),
            kind,
            incarnation: u64::from(std::process::id()),
            setpoint,
        };
        self.answers
            .send_copy(answer)
            .map_err(|e| send(format!("{e:?}")))?;
        self.notifier.notify().map_err(|e| send(format!("{e:?}")))?;
        Ok(())
    }

    /// Acknowledges tick `tick` without a setpoint (the master); with `stop`, asks the server to
    /// end the run after this tick.
    pub fn acknowledge(&self, tick: Tick, stop: bool) -> Result<(), BusError> {
        let kind = if stop {
            answer_kind::ACK_STOP
        } else {
            answer_kind::ACK
        };
        self.answer(tick, kind, IDLE)
    }

    fn reject(&mut self, why: Rejected) {
        self.rejected += 1;
        tracing::warn!(%why, "tick rejected");
    }
}
