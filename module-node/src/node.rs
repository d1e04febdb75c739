//! The module-node process: one module's [`Firmware`] on the iceoryx2 bus.
//!
//! Each tick the module blocks on the tick event (no busy spin), takes the tick, hands the
//! firmware every message due (parent states, parameter vectors), and answers with its state to
//! its children and its setpoint to the physics server. Messages go through the same
//! [`ModuleInbox`] as in the in-process runner (emulated links, released no earlier than the tick
//! after the one they were sent in), so the multi-process run delivers exactly what the
//! in-process runner delivers.

use crate::firmware::{Firmware, FirmwareConfig};
use crate::inbox::{MasterMessage, ModuleInbox};
use protocol::bus::{
    Bus, BusDomain, BusError, Header, Participant, Rejected, SENDER_MASTER, StateEnvelope,
    TickError, answer_kind, decode_parameters,
};
use protocol::scenario::{Scenario, ScenarioError};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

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
    #[error(transparent)]
    Tick(#[from] TickError),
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
    let run_id = options.run_id;
    let mut barrier = Participant::new(&bus, me as u32, run_id, options.silence_timeout)?;
    let state_publisher = bus.state_publisher(me)?;
    let state_subscriber = parent.map(|p| bus.state_subscriber(p)).transpose()?;
    let parameters = bus.parameter_subscriber()?;

    let mut report = ModuleReport::default();
    // The same delivery rule as the in-process runner: each message through its emulated link,
    // released at its delivery tick (never before the tick after the one it was sent in).
    let mut inbox = ModuleInbox::new(robot, me, &scenario.links);
    let mut reject = |why: Rejected| {
        report.rejected += 1;
        tracing::warn!(%why, "message rejected");
    };
    while let Some(tick) = barrier.next_tick(stop)? {
        let k = tick.header.tick;
        if let (Some(sub), Some(parent)) = (&state_subscriber, parent) {
            while let Ok(Some(sample)) = sub.receive() {
                let env: StateEnvelope = *sample.payload();
                match check(&env.header, run_id, parent as u32) {
                    Ok(()) => inbox.state(env.header.tick, env.state),
                    Err(why) => reject(why),
                }
            }
        }
        while let Ok(Some(sample)) = parameters.receive() {
            let header = *sample.user_header();
            if let Err(why) = check(&header, run_id, SENDER_MASTER) {
                reject(why);
                continue;
            }
            match decode_parameters(sample.payload()) {
                Some((seq, vector)) => inbox.master(
                    header.tick,
                    MasterMessage {
                        seq,
                        parameters: vector
                            .into_iter()
                            .filter(|p| p.module_index() == me)
                            .collect(),
                    },
                ),
                None => reject(Rejected::Malformed("parameter vector")),
            }
        }
        let out = inbox.step(&mut firmware, k);
        if let Some(state) = out.state {
            let env = StateEnvelope {
                header: Header::new(me as u32, run_id, k),
                state,
            };
            state_publisher
                .send_copy(env)
                .map_err(send_error("yamor/state"))?;
        }
        barrier.answer(k, answer_kind::SETPOINT, out.setpoint)?;
        report.ticks += 1;
    }
    report.rejected += firmware.rejected() + barrier.rejected();
    Ok(report)
}

/// Checks a message's version, run id and sender.
fn check(header: &Header, run_id: u64, sender: u32) -> Result<(), Rejected> {
    header.check(run_id)?;
    if header.sender != sender {
        return Err(Rejected::Sender {
            got: header.sender,
            expected: sender,
        });
    }
    Ok(())
}
