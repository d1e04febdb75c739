//! `yamor optimize`: online optimisation in one process, checked against its own telemetry.

use std::path::Path;
use std::process::Command;

fn repo() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Root (x, y) at every tick, from telemetry.csv.
fn root_track(dir: &Path) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(dir.join("telemetry.csv")).expect("telemetry");
    text.lines()
        .skip(1)
        .map(|line| {
            let mut cols = line
                .split(',')
                .skip(1)
                .map(|c| c.parse::<f64>().expect("number"));
            (cols.next().expect("x"), cols.next().expect("y"))
        })
        .collect()
}

#[test]
fn every_evaluation_is_recorded_and_its_fitness_is_the_speed_of_its_last_three_periods() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("opt");
    let scenario = repo().join("scenarios/optimize-snake.toml");
    let done = Command::new(env!("CARGO_BIN_EXE_yamor"))
        .args([
            "optimize",
            scenario.to_str().expect("utf-8"),
            "--duration",
            "90",
            "--out",
            out.to_str().expect("utf-8"),
        ])
        .env("YAMOR_LOG", "warn")
        .output()
        .expect("yamor runs");
    assert!(
        done.status.success(),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    let track = root_track(&out);
    let evaluations = std::fs::read_to_string(out.join("evaluations.csv")).expect("evaluations");
    let rows: Vec<Vec<&str>> = evaluations
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert!(rows.len() >= 8, "{} evaluations in 90 s", rows.len());
    let summary = std::fs::read_to_string(out.join("optimization.toml")).expect("summary");
    assert!(
        summary.contains(&format!("fitness_evaluations = {}", rows.len())),
        "{summary}"
    );
    let mut best = f64::MIN;
    let mut previous_end = 0.0;
    for row in &rows {
        let (started, ended): (f64, f64) = (row[1].parse().expect("s"), row[2].parse().expect("s"));
        let fitness: f64 = row[5].parse().expect("fitness");
        assert_eq!(started, previous_end, "evaluations follow each other");
        assert!(ended - started >= 6.0 - 1e-9, "at least three 2 s periods");
        previous_end = ended;
        // The mean of the last three period speeds, from the telemetry: the root's ground-plane
        // distance between the ends of each period over 2 s.
        let end = (ended * 100.0).round() as usize;
        let speed = |a: usize, b: usize| {
            let (p, q) = (track[a], track[b]);
            (q.0 - p.0).hypot(q.1 - p.1) / 2.0
        };
        let mean =
            (speed(end - 600, end - 400) + speed(end - 400, end - 200) + speed(end - 200, end))
                / 3.0;
        assert!(
            (fitness - mean).abs() < 1e-9,
            "fitness {fitness} vs telemetry {mean}"
        );
        best = best.max(fitness);
        let recorded_best: f64 = row[7].parse().expect("best");
        assert_eq!(recorded_best, best);
    }
    // The best gait so far is a robot file that `yamor sim` runs.
    let best_robot = out.join("best-robot.toml");
    let robot = protocol::Robot::load(&best_robot).expect("best-robot.toml is a valid robot");
    assert_eq!(robot.len(), 6);
    let sim = Command::new(env!("CARGO_BIN_EXE_yamor"))
        .args([
            "sim",
            best_robot.to_str().expect("utf-8"),
            "--duration",
            "2",
        ])
        .args(["--out", dir.path().join("sim").to_str().expect("utf-8")])
        .env("YAMOR_LOG", "warn")
        .output()
        .expect("yamor runs");
    assert!(
        sim.status.success(),
        "{}",
        String::from_utf8_lossy(&sim.stderr)
    );
    // A line per completed Powell iteration (none may have completed in 90 s).
    let iterations = std::fs::read_to_string(out.join("iterations.csv")).expect("iterations");
    assert!(iterations.starts_with("iteration,ended_s,evaluations,"));
}

/// An optimisation whose Powell's method stops ends the run then, in the in-process runner (the
/// same master and the same rule end a multi-process run).
#[test]
fn a_converged_optimisation_ends_the_run_when_the_scenario_asks() {
    use master_node::optimize::{FitnessConfig, Gene, GeneKind, OnlinePowell, ParameterSpace};
    use master_node::{MasterLogic, OptimizingMaster};
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = protocol::Robot::load(&repo().join("robots/snake.toml")).expect("snake");
    let scenario = protocol::scenario::Scenario::for_robot(
        robot.clone(),
        repo().join("robots/snake.toml"),
        1200.0,
        4,
    )
    .expect("scenario");
    // One parameter, one iteration: Powell stops after a line search and its extrapolation.
    let space = ParameterSpace::new(vec![Gene {
        kind: GeneKind::Energy,
        modules: vec![0],
    }])
    .expect("space");
    let mut config = master_node::optimize::paper_config();
    config.max_iterations = 1;
    let gait = robot.modules.iter().map(|m| (m.energy, m.phase)).collect();
    let optimizer = OnlinePowell::new(space, gait, config).expect("optimizer");
    let master = OptimizingMaster::new(optimizer, FitnessConfig::default())
        .expect("master")
        .stop_when_finished(true);
    let (summary, master) = in_process::run_with_master(
        &scenario,
        None,
        &dir.path().join("run"),
        &indicatif::ProgressBar::hidden(),
        MasterLogic::Optimizing(Box::new(master)),
    )
    .expect("runs");
    let m = master.optimizer().expect("optimising");
    assert!(m.finished());
    let last = m.records().last().expect("evaluated");
    assert_eq!(
        summary.ticks,
        last.ended + 1,
        "the run ends with the tick Powell stopped"
    );
    assert!(summary.ticks < scenario.ticks());
    let text = std::fs::read_to_string(dir.path().join("run/optimization.toml")).expect("toml");
    assert!(text.contains("powell_iterations = 1"), "{text}");
}

#[test]
fn optimize_refuses_a_scenario_without_an_optimizer_section() {
    let out = Command::new(env!("CARGO_BIN_EXE_yamor"))
        .args(["optimize", "scenarios/gait-change.toml", "--duration", "1"])
        .current_dir(repo())
        .env("YAMOR_LOG", "warn")
        .output()
        .expect("yamor runs");
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("[optimizer]"));
}

/// The run directory's robot file keeps the symmetric mapping, so the master of `yamor run`
/// (which loads it) optimises the same 12 shared parameters as `yamor optimize`.
#[test]
fn the_run_directory_keeps_the_robots_mirrors_for_the_master_process() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("sim");
    let done = Command::new(env!("CARGO_BIN_EXE_yamor"))
        .args(["sim", "robots/eleven.toml", "--duration", "0.1"])
        .args(["--out", out.to_str().expect("utf-8")])
        .current_dir(repo())
        .env("YAMOR_LOG", "warn")
        .output()
        .expect("yamor runs");
    assert!(
        done.status.success(),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    let original = protocol::Robot::load(&repo().join("robots/eleven.toml")).expect("eleven");
    let written = protocol::Robot::load(&out.join("robot.toml")).expect("robot.toml");
    assert_eq!(written.modules, original.modules);
    assert_eq!(
        master_node::optimize::genes_from_robot(&written, true).len(),
        12
    );
}
