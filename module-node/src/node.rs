//! The module-node process: one module's [`Firmware`] on the iceoryx2 bus.
//!
//! Each tick the module blocks on the tick event (no busy spin), takes the tick, hands the
//! firmware every message sent during earlier ticks (parent states, parameter vectors), and
//! answers with its state to its children and its setpoint to the physics server. Messages are
//! held back until the tick after the one they were sent in, so the multi-process run delivers
//! exactly what the in-process runner delivers.

use crate::firmware::{Firmware, FirmwareConfig, Inbound};
use protocol::bus::{
    Answer, Bus, BusDomain, BusError, Header, Rejected, SENDER_MASTER, SENDER_SERVER,
    StateEnvelope, answer_kind, decode_parameters,
};
use protocol::message::{SetpointMessage, Tick};
use protocol::scenario::{Scenario, ScenarioError};
use protocol::signals::stop_requested;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// How a module process is started.
#[derive(Debug, Clone)]
pub struct ModuleOptions {
    /// The run directory (holds `scenario.toml` and `robot.toml`).
    pub run_dir: PathBuf,
    /// The run id every message must carry.
    pub run_id: u64,
    /// The run's bus domain.
    pub bus: BusDomain,
    /// This module's index in the robot.
    pub module: usize,
    /// Give up when no tick arrives for this long.
    pub silence_timeout: Duration,
}

/// The module process failed.
#[derive(Debug, thiserror::Error)]
pub enum ModuleError {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error("the robot has no module {0}")]
    NoSuchModule(usize),
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error("no tick from the physics server for {0:?}: it is gone")]
    ServerSilent(Duration),
}

/// What a module process did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ModuleReport {
    /// Ticks handled.
    pub ticks: u64,
    /// Messages rejected (wrong version, run id or sender, or malformed).
    pub rejected: u64,
}

fn send_error<E: std::fmt::Debug>(service: &'static str) -> impl Fn(E) -> BusError {
    move |e| BusError::Send {
        service: service.into(),
        message: format!("{e:?}"),
    }
}

/// Runs the module until the server's stop tick or `stop`.
pub fn run(options: &ModuleOptions, stop: &AtomicBool) -> Result<ModuleReport, ModuleError> {
    let scenario = Scenario::load(&options.run_dir.join("scenario.toml"))?;
    let robot = &scenario.robot;
    let me = options.module;
    let config = FirmwareConfig::from_robot(robot, me, scenario.file.seed)
        .ok_or(ModuleError::NoSuchModule(me))?;
    let parent = robot.modules[me].parent();
    let mut firmware = Firmware::new(config);
    let bus = Bus::open(&format!("module-{me}"), &options.bus, robot.len())?;
    let (ticks, tick_listener, answers, answer_notifier) = bus.participant_ports()?;
    let state_publisher = bus.state_publisher(me)?;
    let state_subscriber = parent.map(|p| bus.state_subscriber(p)).transpose()?;
    let parameters = bus.parameter_subscriber()?;

    let mut report = ModuleReport::default();
    let mut pending: Vec<(Tick, Inbound)> = Vec::new();
    let mut inbox: Vec<Inbound> = Vec::new();
    let mut last_tick_at = Instant::now();
    let mut started = false;
    let run_id = options.run_id;
    let reject = |report: &mut ModuleReport, why: Rejected| {
        report.rejected += 1;
        tracing::warn!(%why, "message rejected");
    };
    loop {
        if stop_requested(stop) {
            break;
        }
        if !started {
            let hello = Answer {
                header: Header::new(me as u32, run_id, 0),
                kind: answer_kind::HELLO,
                setpoint: idle_setpoint(),
            };
            answers
                .send_copy(hello)
                .map_err(send_error("yamor/answer"))?;
            answer_notifier
                .notify()
                .map_err(send_error("yamor/answer"))?;
        }
        let wait = if started {
            Duration::from_millis(500)
        } else {
            Duration::from_millis(50)
        };
        let _ = tick_listener.timed_wait(|_| {}, wait);
        // The newest valid tick.
        let mut tick = None;
        while let Ok(Some(sample)) = ticks.receive() {
            let t = *sample.payload();
            match t.header.check(run_id) {
                Ok(()) if t.header.sender == SENDER_SERVER => tick = Some(t),
                Ok(()) => reject(
                    &mut report,
                    Rejected::Sender {
                        got: t.header.sender,
                        expected: SENDER_SERVER,
                    },
                ),
                Err(why) => reject(&mut report, why),
            }
        }
        let Some(tick) = tick else {
            if started && last_tick_at.elapsed() > options.silence_timeout {
                return Err(ModuleError::ServerSilent(options.silence_timeout));
            }
            continue;
        };
        started = true;
        last_tick_at = Instant::now();
        if tick.stop != 0 {
            break;
        }
        let k = tick.header.tick;
        if let Some(sub) = &state_subscriber {
            while let Ok(Some(sample)) = sub.receive() {
                let env: StateEnvelope = *sample.payload();
                let expected = parent.map_or(u32::MAX, |p| p as u32);
                match env.header.check(run_id) {
                    Ok(()) if env.header.sender == expected => {
                        pending.push((env.header.tick, Inbound::State(env.state)));
                    }
                    Ok(()) => reject(
                        &mut report,
                        Rejected::Sender {
                            got: env.header.sender,
                            expected,
                        },
                    ),
                    Err(why) => reject(&mut report, why),
                }
            }
        }
        while let Ok(Some(sample)) = parameters.receive() {
            let header = *sample.user_header();
            if let Err(why) = header.check(run_id) {
                reject(&mut report, why);
                continue;
            }
            if header.sender != SENDER_MASTER {
                reject(
                    &mut report,
                    Rejected::Sender {
                        got: header.sender,
                        expected: SENDER_MASTER,
                    },
                );
                continue;
            }
            match decode_parameters(sample.payload()) {
                Some(vector) => pending.extend(
                    vector
                        .into_iter()
                        .filter(|p| p.module_index() == me)
                        .map(|p| (header.tick, Inbound::Parameters(p))),
                ),
                None => reject(&mut report, Rejected::Malformed("parameter vector")),
            }
        }
        // Deliver what was sent during earlier ticks; keep the rest for later.
        inbox.clear();
        pending.retain(|(sent, message)| {
            if *sent < k {
                inbox.push(*message);
                false
            } else {
                true
            }
        });
        let out = firmware.step(k, &inbox);
        if let Some(state) = out.state {
            let env = StateEnvelope {
                header: Header::new(me as u32, run_id, k),
                state,
            };
            state_publisher
                .send_copy(env)
                .map_err(send_error("yamor/state"))?;
        }
        let answer = Answer {
            header: Header::new(me as u32, run_id, k),
            kind: answer_kind::SETPOINT,
            setpoint: out.setpoint,
        };
        answers
            .send_copy(answer)
            .map_err(send_error("yamor/answer"))?;
        answer_notifier
            .notify()
            .map_err(send_error("yamor/answer"))?;
        report.ticks += 1;
    }
    report.rejected += firmware.rejected();
    Ok(report)
}

fn idle_setpoint() -> SetpointMessage {
    SetpointMessage {
        target: 0.0,
        rate: 0.0,
        x: 0.0,
        v: 0.0,
        parent_age: u32::MAX,
    }
}
