//! robots/evolved-11.toml, the product of experiments/evolve-fig2.toml: it loads with its
//! provenance, meets the spec's constraints, walks at the fitness the GA recorded (its gait is
//! the GA's, untouched by Powell), and Table II on it (experiments/table2-evolved.toml) writes
//! the table.

use coevolution::degrees_of_freedom;
use launch::evolve::{EvolveSpec, can_assemble, forward_speed};
use launch::executor::Executor;
use launch::experiment::table2::{Row, Table2, run_table2};
use protocol::Robot;
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace")
        .to_path_buf()
}

fn evolved() -> Robot {
    Robot::load(&repo().join("robots/evolved-11.toml")).expect("robots/evolved-11.toml is valid")
}

#[test]
fn the_evolved_robot_loads_with_its_provenance_meets_the_constraints_and_walks_at_its_fitness() {
    let robot = evolved();
    let p = robot
        .genotype
        .provenance
        .clone()
        .expect("the evolved robot records its provenance");
    assert_eq!(p.spec, "experiments/evolve-fig2.toml");
    let spec = EvolveSpec::load(&repo().join(&p.spec)).expect("its spec loads");
    assert_eq!(p.seed, spec.evolution.seed);
    assert!(p.generation < spec.evolution.generations);
    let limits = spec.evolution.limits;
    assert_eq!(Some(degrees_of_freedom(&robot)), limits.dof);
    assert!(robot.len() <= limits.max_modules);
    assert!(robot.modules.iter().any(|m| m.mirrored), "mirrored limbs");
    assert!(can_assemble(&robot, &spec.world_config()));
    // Its gait is the GA's: walked as the GA evaluated it, it reaches the recorded fitness.
    let speed = forward_speed(
        robot,
        spec.evaluation.time,
        spec.evaluation_seed(),
        &spec.world_config(),
    );
    assert!(
        (speed - p.fitness).abs() < 1e-9,
        "walks at {speed} m/s, the GA recorded {} m/s",
        p.fitness
    );
    assert!(speed > 0.0, "it walks forward: {speed} m/s");
}

#[test]
fn table2_on_the_evolved_robot_writes_the_table() {
    let table = Table2::load(&repo().join("experiments/table2-evolved.toml"))
        .and_then(|t| t.with(Some(1), Some(1.0)))
        .expect("experiments/table2-evolved.toml is valid");
    assert_eq!(table.robot.name, evolved().name);
    // The failure row kills the module that connects the left limb to the spine.
    let failed = table
        .robot
        .index_of(&table.file.fail)
        .expect("the failed module exists");
    let module = &table.robot.modules[failed];
    let dock = module.dock.expect("docked");
    assert_eq!(dock.face, protocol::Face::BodyLeft);
    assert!(module.has_oscillator());
    let out = tempfile::tempdir().expect("temp dir");
    let runs = run_table2(
        &table,
        out.path(),
        &Executor::local(2),
        false,
        &indicatif::ProgressBar::hidden(),
    )
    .expect("every run ends");
    assert_eq!(runs.len(), 3);
    for row in Row::ALL {
        assert!(runs.iter().any(|r| r.row == row));
    }
    let md = std::fs::read_to_string(out.path().join("table2.md")).expect("table2.md");
    assert!(md.contains(&format!("robot '{}'", table.robot.name)));
    for row in Row::ALL {
        assert!(md.contains(row.title()), "{md}");
    }
    let csv = std::fs::read_to_string(out.path().join("table2.csv")).expect("table2.csv");
    assert!(csv.lines().count() > 3, "{csv}");
}
