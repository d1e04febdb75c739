//! experiments/evolve-fig2.toml: the genetic algorithm under the constraints of the paper's
//! Fig. 2 robot. The spec resolves with them, and on a small budget every generation's best
//! robot has exactly 11 oscillating modules, is mirrored about its spine and can be built
//! (no parts overlap).

use coevolution::{Genome, degrees_of_freedom};
use indicatif::ProgressBar;
use launch::evolve::{EvolveOptions, EvolveSpec, Physics, can_assemble, run_evolution};
use physics_server::RobotWorld;
use protocol::Robot;
use protocol::pose::Pose;
use protocol::units::PERIOD;
use std::path::{Path, PathBuf};

fn spec_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace")
        .join("experiments/evolve-fig2.toml")
}

#[test]
fn the_fig2_spec_resolves_with_the_papers_constraints() {
    let spec = EvolveSpec::load(&spec_path()).expect("experiments/evolve-fig2.toml is valid");
    let l = spec.evolution.limits;
    assert_eq!(l.dof, Some(11), "exactly 11 oscillating modules");
    assert!(l.symmetric, "the symmetric mapping throughout");
    assert!(
        l.max_modules > 11,
        "room for rigid modules: {}",
        l.max_modules
    );
    assert_eq!(spec.evaluation.physics, Physics::Paper);
    // The CPG locks within 2-3 periods from random states: the unmeasured first half of an
    // evaluation lasts at least 4.
    assert!(spec.evaluation.time / 2.0 >= 4.0 * PERIOD);
}

/// Whether every part (body or lever) of `robot` has a part of a module of the same role at its
/// reflection in the root's x-z plane, judged from the physics' own initial poses (f32, so to
/// 0.1 mm).
fn mirrored(robot: &Robot, spec: &EvolveSpec) -> bool {
    let world = RobotWorld::build(robot, &spec.world_config()).expect("the robot builds");
    let mut parts = vec![Pose::default(); 2 * robot.len()];
    world.part_poses(&mut parts);
    let plane = world.root_pose().position[1];
    let role = |part: usize| robot.modules[part / 2].role;
    parts.iter().enumerate().all(|(i, x)| {
        let x = x.position;
        let image = [x[0], 2.0 * plane - x[1], x[2]];
        parts.iter().enumerate().any(|(j, y)| {
            let y = y.position;
            (0..3).all(|k| (y[k] - image[k]).abs() < 1e-4) && role(j) == role(i)
        })
    })
}

#[test]
fn each_generation_of_a_small_fig2_evolution_has_eleven_oscillating_mirrored_buildable_bests() {
    let mut spec = EvolveSpec::load(&spec_path()).expect("valid");
    spec.evolution.population = 4;
    spec.evolution.generations = 3;
    spec.evolution.selection.elite = 1;
    spec.evaluation.time = 2.0;
    spec.evaluation.physics = Physics::Fast;
    spec.validate().expect("the small budget is valid");
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("evolve");
    let outcome = run_evolution(
        &spec,
        &spec_path(),
        &out,
        &EvolveOptions::default(),
        &ProgressBar::hidden(),
    )
    .expect("evolves");
    assert!(outcome.finished);
    assert_eq!(outcome.history.len(), 3);
    let world = spec.world_config();
    let check = |genome: &Genome, what: &str| {
        let robot = genome.to_robot("best").expect("resolves");
        assert_eq!(degrees_of_freedom(&robot), 11, "{what}");
        assert!(robot.len() <= 15, "{what}: {} modules", robot.len());
        assert!(genome.is_symmetric(), "{what}");
        assert!(can_assemble(&robot, &world), "{what}: parts overlap");
        assert!(mirrored(&robot, &spec), "{what}: not mirror-symmetric");
    };
    for s in &outcome.history {
        check(&s.best_genome, &format!("generation {}", s.generation));
        assert_eq!(s.best_dof, 11);
    }
    let best = Robot::load(&out.join("best.toml")).expect("best.toml is a robot file");
    assert_eq!(degrees_of_freedom(&best), 11);
}
