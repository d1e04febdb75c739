//! The module-node process: one module's [`Firmware`] on the iceoryx2 bus.
//!
//! Each tick the module blocks on the tick event (no busy spin), takes the tick, hands the
//! firmware every message sent during earlier ticks (parent states, parameter vectors), and
//! answers with its state to its children and its setpoint to the physics server. Messages are
//! held back until the tick after the one they were sent in, so the multi-process run delivers
//! exactly what the in-process runner delivers.

use crate::firmware::{Firmware, Inbound};
use crate::network::ancestors;
use protocol::bus::{
    Bus, BusDomain, BusError, Header, Participant, Rejected, SENDER_MASTER, StateEnvelope,
    TickError, TopologyMessage, answer_kind, decode_parameters,
};
use protocol::fault::FailedSet;
use protocol::message::Tick;
use protocol::scenario::{Scenario, ScenarioError};
use std::path::PathBuf;
use std::sync::Arc;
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
///
/// Faults the scenario schedules happen for real: at its death tick the module kills its own
/// process (SIGKILL, before answering). A process started after that tick is the module's
/// restart: it stays silent until the scheduled restart tick (or answers at once when none is
/// scheduled, as after `yamor restart`) and begins there from its initial state.
pub fn run(options: &ModuleOptions, stop: &AtomicBool) -> Result<ModuleReport, ModuleError> {
    let scenario = Scenario::load(&options.run_dir.join("scenario.toml"))?;
    let robot = Arc::new(scenario.robot.clone());
    let me = options.module;
    let mut firmware =
        Firmware::for_robot(&robot, me, scenario.file.seed).ok_or(ModuleError::NoSuchModule(me))?;
    let bus = Bus::open(&format!("module-{me}"), &options.bus, robot.len())?;
    let run_id = options.run_id;
    let mut barrier = Participant::new(&bus, me as u32, run_id, options.silence_timeout)?;
    let state_publisher = bus.state_publisher(me)?;
    // Every ancestor's states: re-routing around a dead ancestor needs no new connection.
    let state_subscribers = ancestors(&robot, me)
        .into_iter()
        .map(|a| Ok((a, bus.state_subscriber(a)?)))
        .collect::<Result<Vec<_>, BusError>>()?;
    let parameters = bus.parameter_subscriber()?;
    let topology = bus.topology_subscriber()?;
    let death = scenario.faults.death(me);

    let mut report = ModuleReport::default();
    let mut pending: Vec<(Tick, Inbound)> = Vec::new();
    let mut inbox: Vec<Inbound> = Vec::new();
    let mut reject = |why: Rejected| {
        report.rejected += 1;
        tracing::warn!(%why, "message rejected");
    };
    // Whether this process is a restart, and the tick it begins at.
    let mut begins: Option<Tick> = None;
    while let Some(tick) = barrier.next_tick(stop)? {
        let k = tick.header.tick;
        // Every first process gets tick 0 (the server waits for all of them); one whose first
        // tick is later replaces a dead one.
        let start = *begins.get_or_insert_with(|| match death {
            _ if k == 0 => 0,
            Some(d) if k >= d => scenario.faults.restart(me).unwrap_or(k).max(k),
            _ => k,
        });
        if start > 0 && k == start {
            firmware = firmware.starting_at(k);
            tracing::warn!(tick = k, "restarted: joining the run");
        }
        if start == 0 && death == Some(k) {
            tracing::error!(tick = k, "the scenario kills this module now");
            // SAFETY: raise(3) of SIGKILL on this process: the scheduled, real death.
            unsafe { libc::raise(libc::SIGKILL) };
        }
        for (ancestor, sub) in &state_subscribers {
            while let Ok(Some(sample)) = sub.receive() {
                let env: StateEnvelope = *sample.payload();
                match check(&env.header, run_id, *ancestor as u32) {
                    Ok(()) => pending.push((env.header.tick, Inbound::State(env.state))),
                    Err(why) => reject(why),
                }
            }
        }
        while let Ok(Some(sample)) = topology.receive() {
            let message: TopologyMessage = *sample.payload();
            match check(&message.header, run_id, SENDER_MASTER) {
                Ok(()) => pending.push((
                    message.header.tick,
                    Inbound::Topology(FailedSet(message.failed)),
                )),
                Err(why) => reject(why),
            }
        }
        while let Ok(Some(sample)) = parameters.receive() {
            let header = *sample.user_header();
            if let Err(why) = check(&header, run_id, SENDER_MASTER) {
                reject(why);
                continue;
            }
            match decode_parameters(sample.payload()) {
                Some(vector) => pending.extend(
                    vector
                        .into_iter()
                        .filter(|p| p.module_index() == me)
                        .map(|p| (header.tick, Inbound::Parameters(p))),
                ),
                None => reject(Rejected::Malformed("parameter vector")),
            }
        }
        if k < start {
            continue; // a restarted module waits for its tick, silent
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
