//! The module-node process: one module's [`Firmware`] on the iceoryx2 bus.
//!
//! Each tick the module blocks on the tick event (no busy spin), takes the tick, hands the
//! firmware every message due (parent states, parameter vectors), and answers with its state to
//! its children and its setpoint to the physics server. Messages go through the same
//! [`ModuleInbox`] as in the in-process runner (emulated links, released no earlier than the tick
//! after the one they were sent in), so the multi-process run delivers exactly what the
//! in-process runner delivers. A module listens to all its ancestors (to re-route around a dead
//! one without a new connection) and to the master's topology.

use crate::firmware::Firmware;
use crate::history::BusHistory;
use crate::inbox::{MasterMessage, ModuleInbox, ancestors};
use protocol::bus::{
    Bus, BusDomain, BusError, Header, Participant, Rejected, SENDER_MASTER, StateEnvelope,
    TickError, TopologyMessage, answer_kind, decode_parameters,
};
use protocol::fault::FailedSet;
use protocol::message::{StateMessage, Tick};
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

/// A message as it came off the bus, with the tick it was sent in.
#[derive(Debug, Clone)]
enum Received {
    State(usize, Tick, StateMessage),
    Topology(Tick, FailedSet),
    Vector(Tick, MasterMessage),
}

impl Received {
    fn sent(&self) -> Tick {
        match self {
            Received::State(_, t, _) | Received::Topology(t, _) | Received::Vector(t, _) => *t,
        }
    }
}

/// Keeps a message held back for a restarted process's start in its [`BusHistory`].
fn keep(history: &mut BusHistory, r: Received) {
    match r {
        Received::State(from, sent, state) => history.keep_state(from, sent, state),
        Received::Topology(sent, failed) => history.keep_topology(sent, failed),
        Received::Vector(sent, message) => history.keep_vector(sent, message),
    }
}

/// Runs the module until the server's stop tick or `stop`.
///
/// Faults the scenario schedules happen for real: at its death tick the module kills its own
/// process (SIGKILL, before answering). A process whose first tick is not 0 replaces a dead one:
/// it stays silent until its scheduled restart tick (or starts at once, as after `yamor
/// restart`), begins there from its initial state, and gets what the bus keeps (each ancestor's
/// latest state, the latest vector and topology) as the in-process runner gives it.
pub fn run(options: &ModuleOptions, stop: &AtomicBool) -> Result<ModuleReport, ModuleError> {
    let scenario = Scenario::load(&options.run_dir.join("scenario.toml"))?;
    let robot = Arc::new(scenario.robot.clone());
    let me = options.module;
    let mut firmware = Firmware::for_robot(&robot, me, scenario.file.seed, &scenario.timing())
        .ok_or(ModuleError::NoSuchModule(me))?;
    let bus = Bus::open(&format!("module-{me}"), &options.bus, robot.len())?;
    let run_id = options.run_id;
    let mut barrier = Participant::new(&bus, me as u32, run_id, options.silence_timeout)?;
    let state_publisher = bus.state_publisher(me)?;
    let my_ancestors = ancestors(&robot, me);
    let state_subscribers = my_ancestors
        .iter()
        .map(|&a| Ok((a, bus.state_subscriber(a)?)))
        .collect::<Result<Vec<_>, BusError>>()?;
    let parameters = bus.parameter_subscriber()?;
    let topology = bus.topology_subscriber()?;
    let death = scenario.faults.death(me);

    let mut report = ModuleReport::default();
    // The same delivery rule as the in-process runner: each message through its emulated link,
    // released at its delivery tick (never before the tick after the one it was sent in).
    let mut inbox = ModuleInbox::new(&robot, me, &scenario.links);
    let mut history: Option<BusHistory> = None;
    let mut reject = |why: Rejected| {
        report.rejected += 1;
        tracing::warn!(%why, "message rejected");
    };
    // The tick this process begins at (0 for a first process).
    let mut begins: Option<Tick> = None;
    let mut received: Vec<Received> = Vec::new();
    while let Some(tick) = barrier.next_tick(stop)? {
        let k = tick.header.tick;
        let start = *begins.get_or_insert_with(|| match death {
            _ if k == 0 => 0,
            Some(d) if k >= d => scenario.faults.restart(me).unwrap_or(k).max(k),
            _ => k,
        });
        if start > 0 && history.is_none() && k <= start {
            history = Some(BusHistory::default());
        }
        if start == 0 && death == Some(k) {
            tracing::error!(tick = k, "the scenario kills this module now");
            // SAFETY: raise(3) of SIGKILL on this process: the scheduled, real death.
            unsafe { libc::raise(libc::SIGKILL) };
        }
        // Everything that arrived, in order; then what was sent before a restarted process's
        // start is held back (the newest of each source), the rest goes to the inbox. What a
        // restarted process receives before its start tick that was sent at or after it (a
        // process that lags sees the next tick's states early) waits in `received` for it.
        for (ancestor, sub) in &state_subscribers {
            while let Ok(Some(sample)) = sub.receive() {
                let env: StateEnvelope = *sample.payload();
                match check(&env.header, run_id, *ancestor as u32) {
                    Ok(()) => received.push(Received::State(*ancestor, env.header.tick, env.state)),
                    Err(why) => reject(why),
                }
            }
        }
        while let Ok(Some(sample)) = topology.receive() {
            let message: TopologyMessage = *sample.payload();
            match check(&message.header, run_id, SENDER_MASTER) {
                Ok(()) => received.push(Received::Topology(
                    message.header.tick,
                    FailedSet(message.failed),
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
                Some((seq, vector)) => received.push(Received::Vector(
                    header.tick,
                    MasterMessage {
                        seq,
                        parameters: vector
                            .into_iter()
                            .filter(|p| p.module_index() == me)
                            .collect(),
                    },
                )),
                None => reject(Rejected::Malformed("parameter vector")),
            }
        }
        let held = |r: &Received| start > 0 && r.sent() < start;
        if let Some(h) = history.as_mut() {
            for r in received.iter().filter(|r| held(r)) {
                keep(h, r.clone());
            }
        }
        if k < start {
            received.retain(|r| !held(r));
            continue; // a restarted module waits for its tick, silent
        }
        if k == start && start > 0 {
            // A fresh inbox gets the held-back history first, as in the in-process runner.
            let failed = FailedSet(tick.failed);
            inbox =
                history
                    .take()
                    .unwrap_or_default()
                    .fresh_inbox(&robot, me, &scenario.links, failed);
            firmware = firmware.starting_at(k);
            tracing::warn!(tick = k, "restarted: joining the run");
        }
        for r in received.drain(..).filter(|r| !held(r)) {
            match r {
                Received::State(a, sent, state) => inbox.state(a, sent, state),
                Received::Topology(sent, failed) => inbox.topology(sent, failed),
                Received::Vector(sent, message) => inbox.master(sent, message),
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
