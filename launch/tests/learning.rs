//! The paper's first experiment in small: from random CPG parameters, the 11-DOF robot learns to
//! walk online. Over several seeds, its speed at least doubles within 20 simulated minutes (the
//! paper gives Powell 45; a shorter budget keeps the test suite's run short).

use master_node::setup::OptimizationSummary;
use std::path::Path;

fn repo() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The seeds: four runs, two at a time on the two cores CI has.
const SEEDS: [u64; 4] = [1, 2, 3, 4];

/// Simulated minutes of online optimisation per seed.
const MINUTES: f64 = 20.0;

fn optimise(seed: u64, out: &Path) -> OptimizationSummary {
    let file = repo().join("scenarios/optimize-eleven.toml");
    let scenario = protocol::scenario::Scenario::load(&file).expect("scenario");
    let mut run = scenario.file;
    run.seed = seed;
    run.duration = MINUTES * 60.0;
    let scenario =
        protocol::scenario::Scenario::new(run, scenario.robot_path, scenario.robot, &file)
            .expect("valid");
    in_process::run_sim(&scenario, None, out, &indicatif::ProgressBar::hidden())
        .expect("optimisation runs");
    let text = std::fs::read_to_string(out.join("optimization.toml")).expect("optimization.toml");
    toml::from_str(&text).expect("summary")
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

#[test]
fn from_random_starts_the_11_dof_robot_at_least_doubles_its_speed_within_20_minutes() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut results = Vec::new();
    for pair in SEEDS.chunks(2) {
        let handles: Vec<_> = pair
            .iter()
            .map(|&seed| {
                let out = dir.path().join(format!("seed{seed}"));
                std::thread::spawn(move || (seed, optimise(seed, &out)))
            })
            .collect();
        for h in handles {
            results.push(h.join().expect("optimisation thread"));
        }
    }
    println!("seed  initial m/s  after Powell m/s  ratio  minutes  evaluations  iterations");
    let mut ratios = Vec::new();
    for (seed, r) in &results {
        let ratio = r.speed_after_powell / r.initial_speed;
        ratios.push(ratio);
        println!(
            "{seed:4}  {:11.4}  {:16.4}  {ratio:5.1}  {:7.1}  {:11}  {:10}",
            r.initial_speed,
            r.speed_after_powell,
            r.minutes,
            r.fitness_evaluations,
            r.powell_iterations
        );
        assert!(r.minutes <= MINUTES + 1e-9);
        assert_eq!(r.parameters, 12, "the symmetric vector");
    }
    let (low, high) = (
        ratios.iter().copied().fold(f64::INFINITY, f64::min),
        ratios.iter().copied().fold(0.0, f64::max),
    );
    let m = median(&mut ratios);
    println!("speed ratio after / before: median {m:.2}, range {low:.2} to {high:.2}");
    assert!(m >= 2.0, "median speed ratio {m:.2}");
}

/// The paper's third experiment, shortened: the 11-DOF robot walks its gait, the left shoulder's
/// process dies at 60 s, and the master adapts the gait of the damaged body for 14 minutes.
#[test]
fn after_a_limb_module_fails_the_11_dof_robot_regains_speed_by_adapting_its_gait() {
    let dir = tempfile::tempdir().expect("temp dir");
    let seeds = [1u64, 2, 3];
    let run = |seed: u64| {
        let file = repo().join("scenarios/fault-limb.toml");
        let mut scenario = protocol::scenario::Scenario::load(&file).expect("scenario");
        scenario.file.seed = seed;
        scenario.file.duration = 900.0;
        let scenario = protocol::scenario::Scenario::new(
            scenario.file,
            scenario.robot_path,
            scenario.robot,
            &file,
        )
        .expect("valid");
        let out = dir.path().join(format!("seed{seed}"));
        in_process::run_sim(&scenario, None, &out, &indicatif::ProgressBar::hidden())
            .expect("runs");
        let modules = scenario.robot.len();
        let report = launch::fault_report::write(&out, modules)
            .expect("report")
            .expect("a failure was recorded");
        (seed, report)
    };
    let mut results = Vec::new();
    std::thread::scope(|s| {
        let handles: Vec<_> = seeds[..2]
            .iter()
            .map(|&seed| s.spawn(move || run(seed)))
            .collect();
        results.extend(handles.into_iter().map(|h| h.join().expect("thread")));
    });
    results.push(run(seeds[2]));
    println!("seed  before m/s  right after m/s  after adaptation m/s");
    let (mut after, mut right_after) = (Vec::new(), Vec::new());
    for (seed, r) in &results {
        let adapted = r.speed_after_adaptation.expect("an optimisation ran");
        println!(
            "{seed:4}  {:10.4}  {:15.4}  {adapted:20.4}",
            r.speed_before, r.speed_right_after
        );
        assert_eq!(r.first_failed, "shoulder");
        assert_eq!(r.first_failure, 60.0);
        assert!(
            r.speed_right_after < r.speed_before,
            "the failure slows the robot"
        );
        after.push(adapted);
        right_after.push(r.speed_right_after);
    }
    let (a, r) = (median(&mut after), median(&mut right_after));
    println!("median right after {r:.4} m/s, after adaptation {a:.4} m/s");
    assert!(
        a >= 2.0 * r,
        "adaptation regains speed: {a:.4} vs {r:.4} m/s"
    );
}
