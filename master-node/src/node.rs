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

use crate::deaths::{DEATHS_FILE, ScheduledDeaths};
use crate::records::{RecordError, Records};
use crate::session::{MasterInput, MasterSession};
use crate::setup::master_in;
use crate::topology::TopologyLog;
use protocol::bus::{
    Bus, BusDomain, BusError, Header, ParameterPublisher, Participant, TopologyMessage,
    TopologyPublisher, encode_parameters, reach_new_subscribers,
};
use protocol::fault::FailedSet;
use protocol::message::{MasterBroadcast, Tick};
use protocol::names::{ProcessName, Sender};
use protocol::rejections;
use protocol::run_files::RunFile;
use protocol::scenario::Scenario;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

mod error;
pub use error::MasterError;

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

fn publish(
    publisher: &ParameterPublisher,
    run_id: u64,
    tick: Tick,
    message: &MasterBroadcast,
) -> Result<(), BusError> {
    let bytes = encode_parameters(message)?;
    let mut sample = publisher
        .loan_slice_uninit(bytes.len())
        .map_err(BusError::send("yamor/parameters"))?;
    *sample.user_header_mut() = Header::new(Sender::Master, run_id, tick);
    sample
        .write_from_slice(&bytes)
        .send()
        .map_err(BusError::send("yamor/parameters"))?;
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
            header: Header::new(Sender::Master, run_id, tick),
            failed: failed.0,
        })
        .map_err(BusError::send("yamor/topology"))?;
    Ok(())
}

/// Runs the master until the server's stop tick or `stop`.
pub fn run(options: &MasterOptions, stop: &AtomicBool) -> Result<MasterReport, MasterError> {
    let dir = &options.run_dir;
    let scenario = Scenario::load(&RunFile::Scenario.path(dir))?;
    let robot = &scenario.robot;
    let (logic, resumed) = master_in(&scenario, dir)?;
    if resumed {
        tracing::warn!(
            evaluations = logic.optimizer().map_or(0, |m| m.records().len()),
            "resuming from the checkpoint"
        );
    }
    let mut records = Records::create(&logic, robot, dir)?;
    // Scheduled deaths done by earlier processes of the master count in the run directory.
    let deaths = ScheduledDeaths::load(dir);
    let schedule = scenario.faults.master.clone();
    let mut master = MasterSession::new(logic, robot, &scenario.links, resumed, schedule, deaths);
    let bus = Bus::open_as(ProcessName::Master, &options.bus, robot.len())?;
    let run_id = options.run_id;
    let mut barrier = Participant::new(&bus, Sender::Master, run_id, options.silence_timeout)?;
    let parameters = bus.parameter_publisher()?;
    let topology = bus.topology_publisher()?;
    let mut topology_log = TopologyLog::new(dir);
    let mut report = MasterReport::default();
    let me = ProcessName::Master.to_string();
    while let Some(tick) = barrier.next_tick(stop)? {
        let k = tick.header.tick;
        let modules = (tick.modules as usize).min(tick.acks.len());
        let out = master.on_tick(MasterInput {
            tick: k,
            failed: FailedSet(tick.failed),
            root: [tick.root.position[0], tick.root.position[1]],
            acks: &tick.acks[..modules],
        });
        if out.dies {
            tracing::error!(tick = k, "the scenario kills the master now");
            if let Err(e) = master.deaths().save(dir) {
                tracing::error!("cannot count the death in {DEATHS_FILE}: {e}");
            }
            if let Err(e) = rejections::add(dir, &me, barrier.rejected()) {
                tracing::error!("cannot count the rejected messages: {e}");
            }
            // SAFETY: raise(3) of SIGKILL on this process: the scheduled, real death.
            unsafe { libc::raise(libc::SIGKILL) };
        }
        if let Some(failed) = out.topology {
            publish_topology(&topology, run_id, k, failed)?;
            topology_log
                .record(k, failed, robot)
                .map_err(|source| RecordError::Write {
                    path: RunFile::Topology.path(dir),
                    source,
                })?;
        }
        if let Some(e) = out.error {
            return Err(e.into());
        }
        if let Some(record) = &out.evaluation {
            records.evaluated(master.logic(), record)?;
        }
        if let Some(message) = &out.vector {
            publish(&parameters, run_id, k, message)?;
            let seq = message.seq;
            report.vectors += 1;
            tracing::info!(
                tick = k,
                seq,
                changes = master.sent().len(),
                "parameters sent"
            );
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
    rejections::add(dir, &me, report.rejected)?;
    report.resends = master.resends();
    records.finish(master.logic())?;
    master.broadcast().write(dir)?;
    Ok(report)
}
