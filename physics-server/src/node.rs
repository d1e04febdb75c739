//! The physics-server process: owns the clock and runs the lockstep barrier over iceoryx2.
//!
//! Tick k (DESIGN.md "Time"): publish `Tick{k}` with the telemetry of the state at t_k; wait until
//! every participant (each module, the master) has answered tick k, or the tick's wall-clock
//! deadline has passed (a missing answer is then late and its previous setpoint stays in force,
//! as a lost packet would); apply the setpoints, record the tick, step 10 ms of physics.
//! `--realtime` starts tick k at k * 10 ms of wall-clock time and never waits past it.

use crate::config::WorldConfig;
use crate::core::ServerCore;
use crate::error::BuildError;
use crate::faults::{self, Detection, FaultEvent, FaultLog};
use crate::records::{RecordsError, TickRecords};
use crate::summary::{Summary, TrackRecorder};
use protocol::bus::{Bus, BusDomain, BusError, Header, SENDER_MASTER, SENDER_SERVER, TickMessage};
use protocol::robot::MAX_MODULES;
use protocol::scenario::{ClockMode, Scenario, ScenarioError};
use protocol::signals::stop_requested;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

mod collect;
mod rejoin;
use collect::{Tick, awaited, collect, drain, wait_for_hellos};
use rejoin::{HelloWait, hello_due};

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

/// The server process failed.
#[derive(Debug, thiserror::Error)]
pub enum ServerError {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error("cannot build the world: {0}")]
    Build(#[from] BuildError),
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error("robot has {0} modules; the bus carries at most {MAX_MODULES}")]
    TooLarge(usize),
    #[error("cannot write {path}: {message}")]
    Record { path: PathBuf, message: String },
    #[error("participants never said hello within {timeout:?}: {missing:?}")]
    Startup {
        timeout: Duration,
        missing: Vec<String>,
    },
    #[error("stopped before the run started")]
    Interrupted,
}

impl From<RecordsError> for ServerError {
    fn from(e: RecordsError) -> ServerError {
        ServerError::Record {
            path: e.path,
            message: e.source.to_string(),
        }
    }
}

fn record_error(path: &std::path::Path) -> impl Fn(std::io::Error) -> ServerError + '_ {
    move |e| ServerError::Record {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Who answers each tick: every module and the master.
struct Roll {
    modules: usize,
}

impl Roll {
    fn name(&self, sender: u32) -> String {
        match sender {
            SENDER_MASTER => "master".into(),
            s => format!("module-{s}"),
        }
    }

    fn slot(&self, sender: u32) -> Option<usize> {
        match sender {
            SENDER_MASTER => Some(self.modules),
            s if (s as usize) < self.modules => Some(s as usize),
            _ => None,
        }
    }

    fn sender(&self, slot: usize) -> u32 {
        if slot == self.modules {
            SENDER_MASTER
        } else {
            slot as u32
        }
    }

    fn senders(&self) -> impl Iterator<Item = u32> + '_ {
        (0..self.modules as u32).chain(std::iter::once(SENDER_MASTER))
    }
}

/// Counts kept across the run.
#[derive(Debug, Default, Clone, Copy)]
struct Counters {
    late: u64,
    rejected: u64,
    /// The master asked to end the run after the tick (its optimisation is over).
    stop_asked: bool,
}

/// Runs the server until the scenario's duration or `stop`. Returns the run's summary.
pub fn run(options: &ServerOptions, stop: &AtomicBool) -> Result<Summary, ServerError> {
    let scenario = Scenario::load(&options.run_dir.join("scenario.toml"))?;
    let robot = &scenario.robot;
    if robot.len() > MAX_MODULES {
        return Err(ServerError::TooLarge(robot.len()));
    }
    let roll = Roll {
        modules: robot.len(),
    };
    let world = scenario.world();
    let mut core = ServerCore::new(robot, &WorldConfig::from_section(&world))?;
    core.schedule_world_changes(world.changes());
    let bus = Bus::open("physics-server", &options.bus, robot.len())?;
    let (tick_pub, tick_notify, answers, listener) = bus.server_ports()?;
    let mut records = TickRecords::create(&options.run_dir, robot, scenario.pose_interval())?;
    let mut counters = Counters::default();

    // Stopped while waiting for the participants: end the run cleanly with no tick.
    // The process of every participant, as its hello names it (0: none yet).
    let mut incarnations = vec![0u64; roll.modules + 1];
    let hellos_at_start = wait_for_hellos(
        options,
        &roll,
        (&answers, &listener),
        stop,
        (&mut counters, &mut incarnations),
    );
    let ticks = match hellos_at_start {
        Ok(()) => {
            tracing::info!(modules = roll.modules, "every participant is here; tick 0");
            scenario.ticks()
        }
        Err(ServerError::Interrupted) => {
            tracing::warn!("stop requested before the first tick");
            0
        }
        Err(e) => return Err(e),
    };

    let realtime = scenario.file.clock == ClockMode::Realtime;
    let deadline = Duration::from_secs_f64(scenario.file.deadline);
    let tick_length = Duration::from_secs_f64(protocol::units::TICK);
    let started = Instant::now();
    let mut track = TrackRecorder::default();
    let mut log = FaultLog::new(&options.run_dir);
    let faults_path = log.path().to_path_buf();
    let names: Vec<String> = robot.modules.iter().map(|m| m.id.clone()).collect();
    let mut lateness = Vec::new();
    let mut answered = vec![false; roll.modules + 1];
    // Participants still waited for, and their consecutive missed deadlines.
    let mut waited = vec![true; roll.modules + 1];
    let mut misses = vec![0u32; roll.modules + 1];
    let mut dropped: Vec<String> = Vec::new();
    // Who said hello during the last tick, and who said hello since their death (a new process
    // is there, subscribed to the ticks).
    let mut hellos = vec![false; roll.modules + 1];
    let mut greeted = vec![false; roll.modules + 1];
    // The master is dead and a new process of it is expected (lockstep: the clock waits for it).
    let mut master_expected = false;
    // Participants waited for again before their first answer (a new master): their answer is
    // a rejoin.
    let mut rejoining = vec![false; roll.modules + 1];
    let mut ran = 0;
    for k in 0..ticks {
        if stop_requested(stop) {
            tracing::warn!(tick = k, "stop requested: ending the run early");
            break;
        }
        let tick_start = if realtime {
            let due = started + tick_length * (k as u32);
            let now = Instant::now();
            if now < due {
                std::thread::sleep(due - now);
            }
            lateness.push(Instant::now().saturating_duration_since(due).as_secs_f64() * 1e3);
            due
        } else {
            Instant::now()
        };
        let failed = core.failed().0;
        let row = core.begin_tick();
        let mut message = TickMessage {
            header: Header::new(SENDER_SERVER, options.run_id, k),
            stop: 0,
            modules: roll.modules as u32,
            root: row.root,
            angles: [0.0; MAX_MODULES],
            failed,
            acks: [0; MAX_MODULES],
        };
        message.angles[..roll.modules].copy_from_slice(&row.angles);
        message.acks[..roll.modules].copy_from_slice(core.acks());
        // A module scheduled to come back at this tick is waited for again; in lockstep the
        // clock first waits for its new process to say hello (so that it gets this tick), and
        // for a dead master's new process, which thus always rejoins at the tick after its death.
        let mut expected: Vec<usize> = Vec::new();
        for (i, w) in waited.iter_mut().enumerate().take(roll.modules) {
            if scenario.faults.restart(i) == Some(k) {
                *w = true;
            }
            if hello_due(&scenario, i, k) {
                expected.push(i);
            }
        }
        if std::mem::take(&mut master_expected) {
            expected.push(roll.modules);
        }
        if !realtime {
            let until = Instant::now() + options.startup_timeout;
            let hello = HelloWait {
                run_id: options.run_id,
                until,
                stop,
            };
            hello.wait(
                &roll,
                (&answers, &listener),
                &expected,
                (&mut greeted, &mut incarnations),
                &mut counters,
            );
            // A new master that said hello is waited for from this tick on: it rejoins now.
            let m = roll.modules;
            if expected.contains(&m) && greeted[m] && !waited[m] {
                waited[m] = true;
                rejoining[m] = true;
            }
        }
        publish_tick(&tick_pub, &tick_notify, message)?;
        let wait_until = tick_start + if realtime { tick_length } else { deadline };
        answered.iter_mut().for_each(|a| *a = false);
        hellos.iter_mut().for_each(|h| *h = false);
        let mut dead = collect(
            Tick {
                k,
                run_id: options.run_id,
                until: wait_until,
                domain: (!realtime).then_some(&options.bus),
            },
            &roll,
            (&answers, &listener),
            &mut core,
            (&mut answered, &waited, &mut hellos),
            (&mut counters, &mut incarnations),
        );
        if realtime && k % 10 == 0 {
            let awaited = awaited(&roll, &answered, &waited);
            if !awaited.is_empty() {
                dead = faults::dead_participants(&options.bus, &awaited);
            }
        }
        let fault_error = record_error(&faults_path);
        for (s, how) in dead {
            let Some(i) = roll.slot(s) else { continue };
            if !waited[i] || answered[i] {
                continue;
            }
            waited[i] = false;
            misses[i] = 0;
            // A hello in the tick of the death is the new process's already.
            greeted[i] = hellos[i];
            master_expected |= i == roll.modules;
            let event = participant_failed(&mut core, &roll, i, &scenario, how);
            log.record(k, event, &names).map_err(&fault_error)?;
        }
        for (g, (h, w)) in greeted.iter_mut().zip(hellos.iter().zip(&waited)) {
            *g |= *h && !*w;
        }
        for s in roll.senders() {
            let Some(i) = roll.slot(s) else { continue };
            if answered[i] {
                misses[i] = 0;
                if !waited[i] || std::mem::take(&mut rejoining[i]) || core.failed().contains(i) {
                    waited[i] = true;
                    greeted[i] = false;
                    tracing::warn!(
                        tick = k,
                        who = roll.name(s),
                        "answering again: back in the barrier"
                    );
                    let event = if i < roll.modules {
                        core.revive(i);
                        FaultEvent::ModuleRejoined { module: i }
                    } else {
                        FaultEvent::MasterBack
                    };
                    log.record(k, event, &names).map_err(&fault_error)?;
                }
                continue;
            }
            if !waited[i] {
                continue;
            }
            counters.late += 1;
            misses[i] += 1;
            if !realtime {
                tracing::warn!(
                    tick = k,
                    who = roll.name(s),
                    "late: no answer before the deadline"
                );
                if misses[i] >= MAX_MISSES {
                    waited[i] = false;
                    dropped.push(roll.name(s));
                    tracing::error!(
                        tick = k,
                        who = roll.name(s),
                        "missed {MAX_MISSES} deadlines in a row: no longer waited for"
                    );
                    // (A hung master is not replaced: no new one is waited for.)
                    greeted[i] = hellos[i];
                    let how = Detection::MissedDeadlines;
                    let event = participant_failed(&mut core, &roll, i, &scenario, how);
                    log.record(k, event, &names).map_err(&fault_error)?;
                }
            }
        }
        records.write(core.row())?;
        track.push(core.row().root.position);
        core.finish_tick();
        ran += 1;
        if counters.stop_asked {
            tracing::info!(
                tick = k,
                "the master's optimisation is over: ending the run"
            );
            break;
        }
    }
    let last = TickMessage {
        header: Header::new(SENDER_SERVER, options.run_id, ran),
        stop: 1,
        modules: roll.modules as u32,
        root: core.world().root_pose(),
        angles: [0.0; MAX_MODULES],
        failed: core.failed().0,
        acks: [0; MAX_MODULES],
    };
    publish_tick(&tick_pub, &tick_notify, last)?;
    records.finish()?;
    let end = core.world().root_pose().position;
    let mut summary = Summary::new(
        &robot.name,
        scenario.file.seed,
        ran,
        track.track(end),
        started.elapsed().as_secs_f64(),
    );
    summary.late_answers = Some(counters.late);
    summary.rejected_messages = Some(counters.rejected);
    if !dropped.is_empty() {
        summary.dropped_participants = Some(dropped);
    }
    if realtime && !lateness.is_empty() {
        lateness.sort_by(f64::total_cmp);
        let at = |q: f64| lateness[((lateness.len() - 1) as f64 * q).round() as usize];
        summary.tick_jitter_p50_ms = Some(at(0.5));
        summary.tick_jitter_p99_ms = Some(at(0.99));
    }
    summary
        .write(&options.run_dir)
        .map_err(|message| ServerError::Record {
            path: options.run_dir.join("summary.toml"),
            message,
        })?;
    Ok(summary)
}

/// Participant slot `i` (a module, or the master after the modules) failed, detected `how`: a
/// module's servo takes the scenario's dead-servo policy. Returns the event to log.
fn participant_failed(
    core: &mut ServerCore,
    roll: &Roll,
    i: usize,
    scenario: &Scenario,
    how: Detection,
) -> FaultEvent {
    if i < roll.modules {
        core.fail(i, scenario.faults.policy);
        FaultEvent::ModuleFailed { module: i, how }
    } else {
        FaultEvent::MasterGone { how }
    }
}

fn publish_tick(
    publisher: &protocol::bus::TickPublisher,
    notifier: &protocol::bus::TickNotifier,
    message: TickMessage,
) -> Result<(), BusError> {
    let send = |e: String| BusError::Send {
        service: "yamor/tick".into(),
        message: e,
    };
    publisher
        .send_copy(message)
        .map_err(|e| send(format!("{e:?}")))?;
    notifier.notify().map_err(|e| send(format!("{e:?}")))?;
    Ok(())
}

/// Lockstep participants that miss this many deadlines in a row are no longer waited for.
pub const MAX_MISSES: u32 = 3;
