//! The physics-server process: owns the clock and runs the lockstep barrier over iceoryx2.
//!
//! Tick k (docs/architecture.md, "One tick"): publish `Tick{k}` with the telemetry of the state at
//! t_k; wait until every participant (each module, the master) has answered tick k, or the tick's
//! wall-clock deadline has passed (a missing answer is then late and its previous setpoint stays
//! in force, as a lost packet would); apply the setpoints, record the tick, step 10 ms of physics.
//! In lockstep the modules get tick k + 1 early, before that step (`TickFlag::Early`), and the
//! master its `Tick{k + 1}` after it. `--realtime` starts tick k at k * 10 ms of wall-clock time
//! and never waits past it.

use crate::barrier::Barrier;
use crate::config::WorldConfig;
use crate::core::ServerCore;
use crate::faults::{self, FaultLog};
use crate::records::TickRecords;
use crate::summary::{Summary, TrackRecorder};
use protocol::bus::{Bus, BusDomain};
use protocol::names::ProcessName;
use protocol::robot::MAX_MODULES;
use protocol::run_files::RunFile;
use protocol::scenario::{ClockMode, Scenario};
use protocol::signals::stop_requested;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

mod collect;
mod error;
mod messages;
mod pace;
mod rejoin;
use collect::{Tick, collect, drain, wait_for_hellos};
pub use error::ServerError;
use error::record_error;
use messages::{ServerBells, Wake, early_message, publish_tick, stop_message, tick_message};
use pace::Pace;
use rejoin::{HelloWait, welcome};

/// How the server process is started.
#[derive(Debug, Clone)]
pub struct ServerOptions {
    /// The run directory, holding `scenario.toml` and `robot.toml`; telemetry, poses and summary
    /// go here.
    pub run_dir: PathBuf,
    /// The run id every message must carry.
    pub run_id: u64,
    /// The run's bus domain.
    pub bus: BusDomain,
    /// How long to wait for every participant to say hello, s.
    pub startup_timeout: Duration,
}

/// Runs the server until the scenario's duration or `stop`. Returns the run's summary.
pub fn run(options: &ServerOptions, stop: &AtomicBool) -> Result<Summary, ServerError> {
    let scenario = Scenario::load(&RunFile::Scenario.path(&options.run_dir))?;
    let robot = &scenario.robot;
    if robot.len() > MAX_MODULES {
        return Err(ServerError::TooLarge(robot.len()));
    }
    let world = scenario.world();
    let mut core = ServerCore::new(robot, &WorldConfig::from_section(&world))?;
    core.schedule_world_changes(world.changes());
    let bus = Bus::open_as(ProcessName::PhysicsServer, &options.bus, robot.len())?;
    let (tick_pub, tick_bells, answers, listener) = bus.server_ports()?;
    let tick_bells = ServerBells::new(tick_bells)?;
    let mut records = TickRecords::create(&options.run_dir, robot, scenario.pose_interval())?;
    let modules = robot.len();
    let mut barrier = Barrier::new(modules);
    let mut rejected = 0u64;

    // Stopped while waiting for the participants: end the run cleanly with no tick.
    let ports = (&answers, &listener);
    let ticks = match wait_for_hellos(options, &mut barrier, ports, stop, &mut rejected) {
        Ok(()) => {
            tracing::info!(modules, "every participant is here; tick 0");
            scenario.ticks()
        }
        Err(ServerError::Interrupted) => {
            tracing::warn!("stop requested before the first tick");
            0
        }
        Err(e) => return Err(e),
    };

    let realtime = scenario.file.clock == ClockMode::Realtime;
    let mut pace = Pace::new(realtime, Duration::from_secs_f64(scenario.file.deadline));
    let mut track = TrackRecorder::default();
    let mut log = FaultLog::new(&options.run_dir);
    let faults_path = log.path().to_path_buf();
    let names: Vec<String> = robot.modules.iter().map(|m| m.id.clone()).collect();
    let mut ran = 0;
    // Whether the coming tick has started early for the modules (lockstep, see below).
    let mut started_early = false;
    for k in 0..ticks {
        // A tick the modules have started is run to its end.
        if !started_early && stop_requested(stop) {
            tracing::warn!(tick = k, "stop requested: ending the run early");
            break;
        }
        let wait_until = pace.start(k);
        let message = tick_message(&mut core, options.run_id);
        let wake = if started_early {
            Wake::Master
        } else {
            let hello = hello_wait(options, stop, realtime);
            welcome(k, &scenario, &mut barrier, ports, hello, &mut rejected);
            Wake::Everyone
        };
        publish_tick(&tick_pub, &tick_bells, message, wake)?;
        barrier.open(k);
        let tick = Tick {
            run_id: options.run_id,
            until: wait_until,
            domain: (!realtime).then_some(&options.bus),
        };
        let mut dead = collect(tick, &mut barrier, ports, &mut core, &mut rejected);
        if realtime && k % 10 == 0 {
            let unanswered = barrier.unanswered();
            if !unanswered.is_empty() {
                dead = faults::dead_participants(&options.bus, &unanswered);
            }
        }
        let held_failed = core.failed();
        let events = barrier.close(&dead, |i| held_failed.contains(i), !realtime);
        let fault_error = record_error(&faults_path);
        for event in events {
            let logged = core.carry_out(event, scenario.faults.policy);
            log.record(k, logged, &names).map_err(&fault_error)?;
        }
        // In lockstep the modules start the next tick now, while this tick's physics is
        // stepped: a module's tick needs only the messages sent before it, all on the bus once
        // the barrier closed (docs/architecture.md, "One tick"). The master waits for the
        // state.
        started_early =
            !realtime && k + 1 < ticks && !barrier.stop_asked() && !stop_requested(stop);
        if started_early {
            let hello = hello_wait(options, stop, realtime);
            welcome(k + 1, &scenario, &mut barrier, ports, hello, &mut rejected);
            let early = early_message(&core, options.run_id, k + 1);
            publish_tick(&tick_pub, &tick_bells, early, Wake::Modules)?;
        }
        records.write(core.row())?;
        track.push(core.row().root.position);
        core.finish_tick();
        ran += 1;
        if barrier.stop_asked() {
            tracing::info!(
                tick = k,
                "the master's optimisation is over: ending the run"
            );
            break;
        }
    }
    publish_tick(
        &tick_pub,
        &tick_bells,
        stop_message(&core, options.run_id, ran),
        Wake::Everyone,
    )?;
    records.finish()?;
    let end = core.world().root_pose().position;
    let mut summary = Summary::new(
        &robot.name,
        scenario.file.seed,
        ran,
        track.track(end),
        pace.elapsed(),
    );
    summary.late_answers = Some(barrier.late());
    // The server's own count; `yamor run` adds every other process's at the end.
    summary.rejected_messages = Some(rejected);
    let me = protocol::names::ProcessName::PhysicsServer.to_string();
    protocol::rejections::add(&options.run_dir, &me, rejected)?;
    if !barrier.dropped().is_empty() {
        let dropped = barrier.dropped().iter().map(|s| s.process().to_string());
        summary.dropped_participants = Some(dropped.collect());
    }
    if let Some((p50, p99)) = pace.jitter() {
        summary.tick_jitter_p50_ms = Some(p50);
        summary.tick_jitter_p99_ms = Some(p99);
    }
    summary.write(&options.run_dir)?;
    Ok(summary)
}

/// How the clock waits for new processes before a tick: in lockstep up to the startup timeout,
/// in real time not at all.
fn hello_wait<'a>(
    options: &ServerOptions,
    stop: &'a AtomicBool,
    realtime: bool,
) -> Option<HelloWait<'a>> {
    (!realtime).then(|| HelloWait {
        run_id: options.run_id,
        until: Instant::now() + options.startup_timeout,
        stop,
    })
}

pub use crate::barrier::MAX_MISSES;
