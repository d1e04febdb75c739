//! `yamor bench`: how fast the in-process simulation runs, and what the firmware costs on top of
//! the physics.
//!
//! Three measurements over the same simulated time, each the best of several repetitions:
//! - physics alone with fixed setpoints (every joint held at its initial angle);
//! - physics alone replaying the setpoints a full run produced (the same motion and contacts as
//!   the full run, without the firmware);
//! - the full in-process sim: firmware, master, in-memory bus, physics and the telemetry CSV.
//!
//! `--processes` adds `yamor run` against `yamor sim`, and `--chain` the same for chains of N
//! modules, with the run's memory ([`bench_chains`]). Every engine built in is measured, and
//! their figures are printed side by side ([`EnginesBenchReport`]).

mod chain;
mod engines;
mod processes;

pub use chain::{ChainBenchError, ChainReport, ChainRow, bench_chains, chain_robot_toml};
pub use engines::{EngineBench, EnginesBenchReport};
use in_process::{SimConfig, Simulation};
use physics_server::telemetry::TelemetryWriter;
use physics_server::{BuildError, RobotWorld};
pub use processes::{
    ProcessBenchError, ProcessBenchReport, ProcessBenchSeries, bench_processes,
    bench_processes_paired,
};
use protocol::Robot;
use protocol::units::TICK;
use std::time::Instant;

/// Simulated seconds per wall-clock second of each measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BenchReport {
    /// The engine measured.
    pub engine: physics_server::EngineKind,
    /// Simulated seconds measured.
    pub seconds: f64,
    /// Physics alone, fixed setpoints.
    pub physics_fixed: f64,
    /// Physics alone, replaying the full run's setpoints.
    pub physics_replay: f64,
    /// The full in-process sim.
    pub full: f64,
}

impl std::fmt::Display for BenchReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{}: simulated seconds per wall second, {} s simulated:",
            self.engine, self.seconds
        )?;
        writeln!(
            f,
            "  physics alone, fixed setpoints     {:8.1}",
            self.physics_fixed
        )?;
        writeln!(
            f,
            "  physics alone, replayed setpoints  {:8.1}",
            self.physics_replay
        )?;
        writeln!(f, "  full in-process sim                {:8.1}", self.full)?;
        writeln!(
            f,
            "  ratio full / physics fixed         {:8.3}",
            self.full / self.physics_fixed
        )?;
        write!(
            f,
            "  ratio full / physics replayed      {:8.3}",
            self.full / self.physics_replay
        )
    }
}

/// Measures `robot` in `world` over `seconds` of simulated time, best of `repeat`.
pub fn bench(
    robot: &Robot,
    world: &physics_server::WorldConfig,
    seconds: f64,
    repeat: u32,
) -> Result<BenchReport, BuildError> {
    let ticks = (seconds / TICK).round().max(1.0) as u64;
    let config = SimConfig {
        world: *world,
        ..SimConfig::default()
    };
    let simulated = ticks as f64 * TICK;
    let repeat = repeat.max(1);

    // The full run, recording its setpoints for the replay.
    let mut targets = Vec::with_capacity(ticks as usize);
    let mut full = f64::MAX;
    for r in 0..repeat {
        let mut sim = Simulation::new(robot.clone(), &config)?;
        let sink = std::io::sink();
        let mut writer = TelemetryWriter::new(sink, robot).ok();
        let started = Instant::now();
        for _ in 0..ticks {
            let row = sim.step();
            if let Some(w) = writer.as_mut() {
                let _ = w.write(row);
            }
            if r == 0 {
                targets.push(row.targets.clone());
            }
        }
        full = full.min(started.elapsed().as_secs_f64());
    }

    let setpoints = crate::accuracy::with_rates(&targets, targets.len());
    let mut fixed = f64::MAX;
    let mut replay = f64::MAX;
    for _ in 0..repeat {
        let mut world = RobotWorld::build(robot, &config.world)?;
        for (i, m) in robot.modules.iter().enumerate() {
            world.set_setpoint(i, m.angle, 0.0);
        }
        let started = Instant::now();
        for _ in 0..ticks {
            world.step_tick();
        }
        fixed = fixed.min(started.elapsed().as_secs_f64());

        replay = replay.min(replay_setpoints(robot, &setpoints, &config.world)?);
    }
    Ok(BenchReport {
        engine: world.engine,
        seconds: simulated,
        physics_fixed: simulated / fixed,
        physics_replay: simulated / replay,
        full: simulated / full,
    })
}

/// Replays `setpoints` ([`crate::accuracy::with_rates`]) on a new world of `robot` under
/// `world`; returns the wall seconds.
fn replay_setpoints(
    robot: &Robot,
    setpoints: &[Vec<(f64, f64)>],
    world: &physics_server::WorldConfig,
) -> Result<f64, BuildError> {
    let mut world = RobotWorld::build(robot, world)?;
    let started = Instant::now();
    crate::accuracy::replay(&mut world, setpoints);
    Ok(started.elapsed().as_secs_f64())
}

/// `yamor bench --physics ...`: physics alone under other settings against their engine's
/// today.
#[derive(Debug, Clone, PartialEq)]
pub struct PhysicsVsReport {
    /// Simulated seconds of each replay.
    pub seconds: f64,
    /// Rounds: in each, today's replay and then every candidate's.
    pub rounds: u32,
    /// Per candidate: its name and its wall time over today's in each round.
    pub ratios: Vec<(String, Vec<f64>)>,
}

impl std::fmt::Display for PhysicsVsReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "physics alone, the sim's setpoints replayed for {} s, {} rounds taking turns with \
             its engine's today: wall time / today's, median (min-max)",
            self.seconds, self.rounds
        )?;
        let w = self
            .ratios
            .iter()
            .map(|(n, _)| n.len())
            .max()
            .unwrap_or(0)
            .max(14)
            + 2;
        for (name, ratios) in &self.ratios {
            let (m, lo, hi) = processes::spread(ratios.clone());
            write!(f, "\n  {name:<w$}{m:8.3}  ({lo:.3}-{hi:.3})")?;
        }
        Ok(())
    }
}

/// Replays the in-process sim's setpoints of `robot` for `seconds` under each of `candidates`,
/// each right after its engine's today ([`crate::accuracy::today`]), in `repeat` rounds taking
/// turns, so that a drift of the machine's speed falls on all alike.
pub fn bench_physics_against(
    robot: &Robot,
    seconds: f64,
    repeat: u32,
    candidates: &[(String, physics_server::WorldConfig)],
) -> Result<PhysicsVsReport, BuildError> {
    let setpoints = crate::accuracy::record_setpoints(robot, seconds)?;
    let mut ratios: Vec<(String, Vec<f64>)> = candidates
        .iter()
        .map(|(n, _)| (n.clone(), Vec::new()))
        .collect();
    for _ in 0..repeat.max(1) {
        for ((_, world), (_, r)) in candidates.iter().zip(&mut ratios) {
            let today_world = crate::accuracy::today(world.engine);
            let today = replay_setpoints(robot, &setpoints, &today_world)?;
            r.push(replay_setpoints(robot, &setpoints, world)? / today);
        }
    }
    Ok(PhysicsVsReport {
        seconds: setpoints.len() as f64 * TICK,
        rounds: repeat.max(1),
        ratios,
    })
}

/// Online optimisation, in one process and as processes: wall seconds per simulated minute.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimizationBenchReport(pub ProcessBenchReport);

impl std::fmt::Display for OptimizationBenchReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = &self.0;
        let per_minute = |speed: f64| 60.0 / speed;
        writeln!(
            f,
            "online optimisation (random start), {} simulated s:",
            r.ticks as f64 * TICK
        )?;
        writeln!(
            f,
            "  yamor optimize, wall s per simulated minute {:8.2}",
            per_minute(r.sim)
        )?;
        writeln!(
            f,
            "  yamor run ({} processes), wall s per simulated minute {:8.2}",
            r.modules + 2,
            per_minute(r.run)
        )?;
        write!(
            f,
            "  ratio multi-process / in-process wall time        {:8.3}",
            r.sim / r.run
        )
    }
}

/// Genome evaluations per second of `yamor evolve`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvolveBenchReport {
    /// Genomes evaluated per measurement (the first generation of the spec's GA).
    pub genomes: usize,
    /// Simulated seconds per evaluation.
    pub evaluation_time: f64,
    /// Mean phenotype modules of those genomes.
    pub mean_modules: f64,
    /// Threads of the parallel measurement.
    pub threads: usize,
    /// Evaluations per wall second on one thread.
    pub single: f64,
    /// Evaluations per wall second on `threads` threads.
    pub parallel: f64,
}

impl std::fmt::Display for EvolveBenchReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "yamor evolve: {} random genomes ({:.1} modules on average), {} s simulated each:",
            self.genomes, self.mean_modules, self.evaluation_time
        )?;
        writeln!(
            f,
            "  evaluations per second, 1 thread     {:8.2}",
            self.single
        )?;
        writeln!(
            f,
            "  evaluations per second, {} threads    {:8.2}",
            self.threads, self.parallel
        )?;
        write!(
            f,
            "  parallel speed-up                    {:8.2}",
            self.parallel / self.single
        )
    }
}

/// Evaluates the first generation of `spec`'s GA on one thread and on every core, best of
/// `repeat`.
pub fn bench_evolve(spec: &crate::evolve::EvolveSpec, repeat: u32) -> EvolveBenchReport {
    use coevolution::Evolution;
    let world = spec.world_config();
    let assembly = move |r: &Robot| crate::evolve::can_assemble(r, &world);
    let genomes: Vec<_> = Evolution::new(spec.evolution, &assembly)
        .map(|e| e.population().iter().map(|i| i.genome.clone()).collect())
        .unwrap_or_default();
    let modules: usize = genomes
        .iter()
        .filter_map(|g| g.to_robot("bench").ok())
        .map(|r| r.len())
        .sum();
    let threads = spec.thread_count();
    let measure = |threads: usize| {
        let mut best = f64::MAX;
        for _ in 0..repeat.max(1) {
            let started = Instant::now();
            crate::evolve::evaluate_all(&genomes, spec, threads, &|| ());
            best = best.min(started.elapsed().as_secs_f64());
        }
        genomes.len() as f64 / best
    };
    EvolveBenchReport {
        genomes: genomes.len(),
        evaluation_time: spec.evaluation.time,
        mean_modules: modules as f64 / genomes.len().max(1) as f64,
        threads,
        single: measure(1),
        parallel: measure(threads),
    }
}
