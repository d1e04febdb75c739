//! The paper's first experiment in small: from random CPG parameters, the 11-DOF robot learns to
//! walk online. Over several seeds, its speed at least doubles within 45 simulated minutes.

use master_node::setup::OptimizationSummary;
use std::path::Path;

fn repo() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The seeds: four runs, two at a time on the two cores CI has.
const SEEDS: [u64; 4] = [1, 2, 3, 4];

fn optimise(seed: u64, out: &Path) -> OptimizationSummary {
    let file = repo().join("scenarios/optimize-eleven.toml");
    let mut scenario = protocol::scenario::Scenario::load(&file).expect("scenario");
    scenario.file.seed = seed;
    assert_eq!(scenario.file.duration, 2700.0, "45 simulated minutes");
    launch::sim::run_sim(&scenario, None, out, &indicatif::ProgressBar::hidden())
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
fn from_random_starts_the_11_dof_robot_at_least_doubles_its_speed_within_45_minutes() {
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
        assert!(r.minutes <= 45.0 + 1e-9);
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
