//! The master-node process: takes part in the lockstep barrier and broadcasts the CPG
//! parameters.
//!
//! It runs the scenario's master ([`crate::setup::master_for`]): scripted changes, or the online
//! optimisation, which sees the root's position in every tick message and records each
//! evaluation in the run directory's `evaluations.csv` as it ends.
//!
//! The optimising master checkpoints its state after every evaluation. Started again on the same
//! run directory (the supervisor's restart, or `yamor restart`), it resumes from the checkpoint:
//! it rejoins the barrier at the current tick, sends the gait in force again and measures the
//! interrupted evaluation afresh; the records go on where they were.
//!
//! The master always publishes the whole parameter vector (every module's E and phi), on a
//! service that keeps the last vector for late joiners: a module that starts late, or restarts,
//! gets the current parameters at once. It publishes the vector at start and whenever a scripted
//! change is due, and again while a module has not acknowledged it ([`Broadcast`]: the modules'
//! acknowledgements come in the tick message), then acknowledges the tick to the physics server.
//! At the end it writes `broadcast.toml` (vectors, resends, acknowledgements).

use crate::broadcast::Broadcast;
use crate::deaths::{DEATHS_FILE, ScheduledDeaths};
use crate::records::{RecordError, Records};
use crate::setup::{OptimizerSetupError, master_in};
use crate::topology::{FailureWatch, TopologyLog};
use crate::{MasterLogic, OptimizingMasterError};
use protocol::bus::{
    Bus, BusDomain, BusError, Header, ParameterPublisher, Participant, SENDER_MASTER, TickError,
    TopologyMessage, TopologyPublisher, encode_parameters, reach_new_subscribers,
};
use protocol::fault::FailedSet;
use protocol::message::{ParameterMessage, Tick};
use protocol::scenario::{Scenario, ScenarioError};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

/// How the master process is started.
#[derive(Debug, Clone)]
pub struct MasterOptions {
    /// The run directory (holds `scenario.toml` and `robot.toml`).
    pub run_dir: PathBuf,
    /// The run id every message must carry.
    pub run_id: u64,
    /// The run's bus domain.
    pub bus: BusDomain,
    /// Give up when no tick arrives for this long.
    pub silence_timeout: Duration,
}

/// The master process failed.
#[derive(Debug, thiserror::Error)]
pub enum MasterError {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error(transparent)]
    Tick(#[from] TickError),
    #[error("cannot set up the optimiser: {0}")]
    Setup(#[from] OptimizerSetupError),
    #[error("the optimiser failed: {0}")]
    Optimizer(#[from] OptimizingMasterError),
    #[error(transparent)]
    Record(#[from] RecordError),
}

/// What the master process did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MasterReport {
    /// Ticks handled.
    pub ticks: u64,
    /// Parameter vectors published (resends included).
    pub vectors: u64,
    /// Of those, resends of a vector not acknowledged in time.
    pub resends: u64,
    /// Messages rejected.
    pub rejected: u64,
}

fn send_error<E: std::fmt::Debug>(service: &'static str) -> impl Fn(E) -> BusError {
    move |e| BusError::Send {
        service: service.into(),
        message: format!("{e:?}"),
    }
}

fn publish(
    publisher: &ParameterPublisher,
    run_id: u64,
    tick: Tick,
    seq: u64,
    vector: &[ParameterMessage],
) -> Result<(), BusError> {
    let bytes = encode_parameters(seq, vector)?;
    let mut sample = publisher
        .loan_slice_uninit(bytes.len())
        .map_err(send_error("yamor/parameters"))?;
    *sample.user_header_mut() = Header::new(SENDER_MASTER, run_id, tick);
    sample
        .write_from_slice(&bytes)
        .send()
        .map_err(send_error("yamor/parameters"))?;
    Ok(())
}

fn publish_topology(
    publisher: &TopologyPublisher,
    run_id: u64,
    tick: Tick,
    failed: FailedSet,
) -> Result<(), BusError> {
    publisher
        .send_copy(TopologyMessage {
            header: Header::new(SENDER_MASTER, run_id, tick),
            failed: failed.0,
        })
        .map_err(send_error("yamor/topology"))?;
    Ok(())
}

/// Runs the master until the server's stop tick or `stop`.
pub fn run(options: &MasterOptions, stop: &AtomicBool) -> Result<MasterReport, MasterError> {
    let scenario = Scenario::load(&options.run_dir.join("scenario.toml"))?;
    let robot = &scenario.robot;
    let (mut master, resumed) = master_in(&scenario, &options.run_dir)?;
    if resumed {
        tracing::warn!(
            evaluations = master.optimizer().map_or(0, |m| m.records().len()),
            "resuming from the checkpoint"
        );
    }
    let mut records = Records::create(&master, robot, &options.run_dir)?;
    // Sequence numbers, acknowledgements and resends: the same code as the in-process runner.
    let mut broadcast = if resumed {
        Broadcast::resumed(robot, &scenario.links)
    } else {
        Broadcast::new(robot, &scenario.links)
    };
    let bus = Bus::open("master", &options.bus, robot.len())?;
    let run_id = options.run_id;
    let mut barrier = Participant::new(&bus, SENDER_MASTER, run_id, options.silence_timeout)?;
    let parameters = bus.parameter_publisher()?;
    let topology = bus.topology_publisher()?;
    let mut watch = FailureWatch::default();
    let mut topology_log = TopologyLog::new(&options.run_dir);
    let mut report = MasterReport::default();
    let mut sent = Vec::new();
    let mut first = true;
    // Scheduled deaths done by earlier processes of the master; this one's first tick.
    let mut deaths = ScheduledDeaths::load(&options.run_dir);
    let mut first_tick: Option<Tick> = None;
    while let Some(tick) = barrier.next_tick(stop)? {
        let k = tick.header.tick;
        sent.clear();
        if std::mem::take(&mut first)
            && resumed
            && let MasterLogic::Optimizing(m) = &mut master
        {
            m.resume(k, &mut sent)?;
            tracing::warn!(
                tick = k,
                "resumed: the interrupted evaluation starts again here"
            );
        }
        let began = *first_tick.get_or_insert(k);
        if deaths.due(&scenario.faults.master, began, k) {
            tracing::error!(tick = k, "the scenario kills the master now");
            if let Err(e) = deaths.record(&options.run_dir) {
                tracing::error!("cannot count the death in {DEATHS_FILE}: {e}");
            }
            // SAFETY: raise(3) of SIGKILL on this process: the scheduled, real death.
            unsafe { libc::raise(libc::SIGKILL) };
        }
        if let Some(failed) = watch.update(FailedSet(tick.failed)) {
            publish_topology(&topology, run_id, k, failed)?;
            topology_log
                .record(k, failed, robot)
                .map_err(|e| RecordError::Write {
                    path: options.run_dir.join("topology.csv"),
                    message: e.to_string(),
                })?;
            for m in 0..robot.len() {
                broadcast.set_live(m, !failed.contains(m));
            }
            master.on_failures(k, failed)?;
        }
        let root = tick.root.position;
        if let Some(record) = master.on_tick(k, [root[0], root[1]], &mut sent)? {
            records.evaluated(&master, &record)?;
        }
        let modules = (tick.modules as usize).min(tick.acks.len());
        if let Some((seq, vector)) = broadcast.on_tick(k, &sent, &tick.acks[..modules]) {
            publish(&parameters, run_id, k, seq, vector)?;
            report.vectors += 1;
            tracing::info!(tick = k, seq, changes = sent.len(), "parameters sent");
        }
        // A process that subscribed since the last tick (a restarted module) gets the latest
        // vector and topology now, before its start tick (the server waited for its hello before
        // this tick): iceoryx2 hands a publisher's history to new subscribers only here or at the
        // next send.
        if let Err(e) = reach_new_subscribers(&parameters, &topology) {
            tracing::warn!("cannot reach new subscribers: {e}");
        }
        barrier.acknowledge(k, master.wants_stop())?;
        report.ticks += 1;
    }
    report.rejected = barrier.rejected();
    report.resends = broadcast.resends();
    records.finish(&master)?;
    broadcast
        .report()
        .write(&options.run_dir)
        .map_err(|message| RecordError::Write {
            path: options.run_dir.join("broadcast.toml"),
            message,
        })?;
    Ok(report)
}
