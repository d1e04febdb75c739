//! The module-node process: one module's [`crate::ModuleSession`] (its [`crate::Firmware`]) on
//! the iceoryx2 bus.
//!
//! Each tick the module blocks on the tick bell (no busy spin), takes the tick, hands the
//! firmware every message due (parent states, parameter vectors), and answers with its state to
//! its children and its setpoint to the physics server. Messages go through the same
//! [`crate::ModuleInbox`] as in the in-process runner (emulated links, released no earlier than the tick
//! after the one they were sent in), so the multi-process run delivers exactly what the
//! in-process runner delivers. A module holds one state subscription, on its delivery parent
//! ([`ModuleSession::state_source`]), so that its bus work and memory do not depend on its depth;
//! when the master's topology re-routes it, it switches the subscription at the end of that tick,
//! the tick both runners switch their link at (see [`crate::ModuleInbox`]). It also listens to
//! the master's topology and vectors.

use crate::checkpoint::{self, ModuleCheckpointError};
use crate::inbox::MasterMessage;
use crate::session::{Begin, Heard, ModuleSession};
use protocol::bus::{
    AnswerKind, Bus, BusDomain, BusError, Header, Participant, Rejected, StateEnvelope,
    StateSubscriber, TickError, TopologyMessage, decode_parameters,
};
use protocol::fault::FailedSet;
use protocol::names::{ProcessName, Sender};
use protocol::rejections;
use protocol::run_files::RunFile;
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
    #[error(transparent)]
    Record(#[from] protocol::run_files::RecordError),
    #[error(transparent)]
    Checkpoint(#[from] ModuleCheckpointError),
}

/// What a module process did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ModuleReport {
    /// Ticks handled.
    pub ticks: u64,
    /// Messages rejected (wrong version, run id or sender, or malformed).
    pub rejected: u64,
}

/// Runs the module until the server's stop tick or `stop`.
///
/// Faults the scenario schedules happen for real: at its death tick the module kills its own
/// process (SIGKILL, before answering). A process whose first tick is not 0 replaces a dead one:
/// it stays silent until its scheduled restart tick (or starts at once, as after `yamor
/// restart`), begins there from its initial state, and gets what the bus keeps (each ancestor's
/// latest state, the latest vector and topology) as the in-process runner gives it.
pub fn run(options: &ModuleOptions, stop: &AtomicBool) -> Result<ModuleReport, ModuleError> {
    let scenario = Scenario::load(&RunFile::Scenario.path(&options.run_dir))?;
    let me = options.module;
    let mut session = ModuleSession::new(&scenario, me).ok_or(ModuleError::NoSuchModule(me))?;
    if let Some(learner) = checkpoint::load(&options.run_dir, me)? {
        session.resume_learner(learner);
    }
    let bus = Bus::open_as(ProcessName::Module(me), &options.bus, scenario.robot.len())?;
    let run_id = options.run_id;
    let mut barrier = Participant::new(&bus, Sender::Module(me), run_id, options.silence_timeout)?;
    let state_publisher = bus.state_publisher(me)?;
    let mut state_subscriber = subscribe(&bus, session.state_source())?;
    let parameters = bus.parameter_subscriber()?;
    let topology = bus.topology_subscriber()?;

    let mut report = ModuleReport::default();
    let me_name = ProcessName::Module(me).to_string();
    // Messages the bus brought that this process refused (the firmware counts its own).
    let refused = std::cell::Cell::new(0u64);
    let reject = |why: Rejected| {
        refused.set(refused.get() + 1);
        tracing::warn!(%why, "message rejected");
    };
    while let Some(tick) = barrier.next_tick(stop)? {
        let k = tick.header.tick;
        if session.begin(k) == Begin::Die {
            tracing::error!(tick = k, "the scenario kills this module now");
            let rejected = rejected_total(refused.get(), &session, &barrier);
            if let Err(e) = rejections::add(&options.run_dir, &me_name, rejected) {
                tracing::error!("cannot count the rejected messages: {e}");
            }
            // SAFETY: raise(3) of SIGKILL on this process: the scheduled, real death.
            unsafe { libc::raise(libc::SIGKILL) };
        }
        // Everything that arrived, in order: the session holds back what a restarted process
        // must not see before its start and hands the rest to the inbox.
        if let Some((parent, sub)) = &state_subscriber {
            while let Ok(Some(sample)) = sub.receive() {
                let env: StateEnvelope = *sample.payload();
                match env.header.check_from(run_id, Sender::Module(*parent)) {
                    Ok(()) => session.hear(Heard::State(*parent, env.header.tick, env.state)),
                    Err(why) => reject(why),
                }
            }
        }
        while let Ok(Some(sample)) = topology.receive() {
            let message: TopologyMessage = *sample.payload();
            match message.header.check_from(run_id, Sender::Master) {
                Ok(()) => session.hear(Heard::Topology(
                    message.header.tick,
                    FailedSet(message.failed),
                )),
                Err(why) => reject(why),
            }
        }
        while let Ok(Some(sample)) = parameters.receive() {
            let header = *sample.user_header();
            if let Err(why) = header.check_from(run_id, Sender::Master) {
                reject(why);
                continue;
            }
            match decode_parameters(sample.payload()) {
                Some(message) => {
                    let message = MasterMessage::for_module(me, &message);
                    session.hear(Heard::Vector(header.tick, message));
                }
                None => reject(Rejected::Malformed("parameter vector")),
            }
        }
        let Some(out) = session.step(k) else {
            continue; // a restarted module waits for its tick, silent
        };
        if let Some(learner) = session.learner_to_save() {
            checkpoint::save(&options.run_dir, me, learner)?;
        }
        // Re-routed during this tick: listen to the new delivery parent from now on, before
        // answering, so that it hears everything that parent sends from the next tick on.
        if session.state_source() != state_subscriber.as_ref().map(|(p, _)| *p) {
            drop(state_subscriber.take()); // the old subscription goes first
            state_subscriber = subscribe(&bus, session.state_source())?;
            tracing::info!(tick = k, parent = ?session.state_source(), "state subscription moved");
        }
        if let Some(state) = out.state {
            let env = StateEnvelope {
                header: Header::new(Sender::Module(me), run_id, k),
                state,
            };
            state_publisher
                .send_copy(env)
                .map_err(BusError::send("yamor/state"))?;
        }
        barrier.answer(k, AnswerKind::Setpoint, out.setpoint)?;
        report.ticks += 1;
    }
    report.rejected = rejected_total(refused.get(), &session, &barrier);
    rejections::add(&options.run_dir, &me_name, report.rejected)?;
    Ok(report)
}

/// A subscription to `parent`'s states, if there is a parent.
fn subscribe(
    bus: &Bus,
    parent: Option<usize>,
) -> Result<Option<(usize, StateSubscriber)>, BusError> {
    parent
        .map(|p| Ok((p, bus.state_subscriber(p)?)))
        .transpose()
}

/// Every message this process refused: `refused` by this loop, the firmware's and the barrier's.
fn rejected_total(refused: u64, session: &ModuleSession, barrier: &Participant) -> u64 {
    refused + session.firmware().rejected() + barrier.rejected()
}
