//! A genome's fitness: simulate its robot in process and measure the root's forward speed.

use super::spec::EvolveSpec;
use coevolution::Genome;
use in_process::{SimConfig, Simulation};
use physics_server::{RobotWorld, WorldConfig};
use protocol::Robot;
use protocol::units::TICK;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Fitness given to a genome whose robot cannot be simulated or whose speed is not finite, m/s.
/// The operators only make robots that resolve and can be assembled, so this never happens in
/// practice; it is there so that a bad robot loses instead of stopping the run.
pub const PENALTY: f64 = -1.0;

/// Whether `robot` can be assembled in `world` (the assembly check the genetic algorithm uses).
pub fn can_assemble(robot: &Robot, world: &WorldConfig) -> bool {
    RobotWorld::check_assembly(robot, world).is_ok()
}

/// The forward speed of `robot`, m/s: the root's displacement along `x` over the second half of
/// `time` seconds (the scripted master sends nothing: the gait is the robot file's), divided by
/// that half's duration. [`PENALTY`] if the robot cannot be simulated.
pub fn forward_speed(robot: Robot, time: f64, seed: u64, world: &WorldConfig) -> f64 {
    let ticks = (time / TICK).round().max(2.0) as u64;
    let config = SimConfig {
        seed,
        world: *world,
        changes: Vec::new(),
        faults: Default::default(),
        links: protocol::link::LinkPlan::plain(seed),
        world_changes: Vec::new(),
        timing: Default::default(),
        learners: None,
    };
    let Ok(mut sim) = Simulation::new(robot, &config) else {
        return PENALTY;
    };
    let half = ticks / 2;
    for _ in 0..half {
        sim.step();
    }
    let start = sim.world().root_pose().position[0];
    for _ in half..ticks {
        sim.step();
    }
    let end = sim.world().root_pose().position[0];
    let speed = (end - start) / ((ticks - half) as f64 * TICK);
    if speed.is_finite() { speed } else { PENALTY }
}

/// The fitness of one genome under `spec`, m/s.
pub fn fitness(genome: &Genome, spec: &EvolveSpec) -> f64 {
    match genome.to_robot("genome") {
        Ok(robot) => forward_speed(
            robot,
            spec.evaluation.time,
            spec.evaluation_seed(),
            &spec.world_config(),
        ),
        Err(_) => PENALTY,
    }
}

/// The fitness of every genome, in order, evaluated on `threads` threads; `done` is called from
/// the worker threads after each evaluation. The result does not depend on `threads`.
pub fn evaluate_all(
    genomes: &[Genome],
    spec: &EvolveSpec,
    threads: usize,
    done: &(dyn Fn() + Sync),
) -> Vec<f64> {
    let next = AtomicUsize::new(0);
    let threads = threads.clamp(1, genomes.len().max(1));
    let mut results: Vec<(usize, f64)> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(|| {
                    let mut out = Vec::new();
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some(g) = genomes.get(i) else {
                            break;
                        };
                        out.push((i, fitness(g, spec)));
                        done();
                    }
                    out
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().unwrap_or_default())
            .collect()
    });
    results.sort_by_key(|&(i, _)| i);
    let mut fitness = vec![PENALTY; genomes.len()];
    for (i, f) in results {
        fitness[i] = f;
    }
    fitness
}
