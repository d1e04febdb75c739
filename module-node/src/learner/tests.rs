use super::*;
use protocol::units::{MAX_ENERGY, MIN_ENERGY};

fn eleven() -> Robot {
    Robot::from_toml(include_str!("../../../robots/eleven.toml"), None).expect("library robot")
}

fn setup(symmetric: bool) -> DistributedSetup {
    DistributedSetup {
        settings: DistributedSettings::default(),
        symmetric,
        seed: 7,
    }
}

fn fitness(evaluation: u64, fitness: f64) -> FitnessMessage {
    FitnessMessage {
        evaluation,
        segment: 0,
        fitness,
    }
}

/// Feeds `learner` the fitnesses of `evaluations` (each evaluation's speed from `speed` of the
/// genes it ran), starting from `genes`; returns the genes in force after each.
fn run(
    learner: &mut ModuleLearner,
    mut genes: (f64, f64),
    evaluations: impl IntoIterator<Item = u64>,
    mut speed: impl FnMut((f64, f64)) -> f64,
) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for n in evaluations {
        if let Some(next) = learner.hear(fitness(n, speed(genes)), genes) {
            genes = next;
        }
        out.push(genes);
    }
    out
}

#[test]
fn a_candidate_that_beats_the_incumbent_replaces_it_and_one_that_does_not_is_measured_again() {
    let mut r = SharedReward::new(4);
    assert_eq!(r.turn(), Turn::Start);
    assert_eq!(r.tell(0.05), Verdict::Started);
    assert_eq!(r.turn(), Turn::Candidate);
    assert_eq!(r.tell(0.08), Verdict::Accepted);
    assert_eq!(r.value(), Some(0.08));
    assert_eq!(r.tell(0.07), Verdict::Rejected);
    assert_eq!(r.turn(), Turn::Reevaluation);
    assert_eq!(r.tell(0.06), Verdict::Reevaluated);
    // The lucky 0.08 averaged down with its re-evaluation.
    assert!((r.value().expect("measured") - 0.07).abs() < 1e-12);
    assert_eq!(r.turn(), Turn::Candidate);
}

#[test]
fn the_incumbents_value_averages_at_most_its_latest_k_evaluations() {
    let mut r = SharedReward::new(2);
    r.tell(1.0);
    for speed in [0.0, 0.2, 0.0, 0.4] {
        // A rejected candidate (0.0), then the incumbent measured again.
        r.tell(speed);
    }
    // Evaluations of the incumbent: 1.0, 0.2, 0.4; the latest two average 0.3.
    assert!((r.value().expect("measured") - 0.3).abs() < 1e-12);
}

#[test]
fn mirrored_modules_that_hear_the_same_fitnesses_hold_the_same_energy() {
    let robot = eleven();
    let (left, right) = (
        robot.index_of("upper_arm").expect("module"),
        robot.index_of("upper_arm-m").expect("module"),
    );
    let s = setup(true);
    let speed = |(e, _): (f64, f64)| -(e - 0.3f64).powi(2);
    let start = (robot.modules[left].energy, robot.modules[left].phase);
    let mut a = s.learner(&robot, left).expect("oscillating");
    let mut b = s.learner(&robot, right).expect("oscillating");
    let ga = run(&mut a, start, 0..40, speed);
    let gb = run(&mut b, start, 0..40, speed);
    assert_eq!(ga, gb, "twins draw the same perturbations");
    // The limb's first module has a phase of its own: the shoulders' phases differ.
    let (sl, sr) = (
        robot.index_of("shoulder").expect("module"),
        robot.index_of("shoulder_r").expect("module"),
    );
    let mut a = s.learner(&robot, sl).expect("oscillating");
    let mut b = s.learner(&robot, sr).expect("oscillating");
    let ga = run(&mut a, start, 0..1, speed);
    let gb = run(&mut b, start, 0..1, speed);
    assert_eq!(ga[0].0, gb[0].0, "the shared energy");
    assert_ne!(ga[0].1, gb[0].1, "their own phases");
    // Without the symmetric mapping every module draws its own.
    let s = setup(false);
    let mut a = s.learner(&robot, left).expect("oscillating");
    let mut b = s.learner(&robot, right).expect("oscillating");
    assert_ne!(
        run(&mut a, start, 0..3, speed),
        run(&mut b, start, 0..3, speed)
    );
}

#[test]
fn every_gene_a_learner_sets_is_in_range() {
    let robot = eleven();
    let s = DistributedSetup {
        settings: DistributedSettings {
            step: 1.0,
            decay: 1.0,
            min_step: 1.0,
            reevaluation: 4,
        },
        ..setup(true)
    };
    let mut l = s.learner(&robot, 3).expect("oscillating");
    let mut k = 0u64;
    let genes = run(&mut l, (MAX_ENERGY, 6.2), 0..400, |_| {
        k += 1;
        (k % 7) as f64
    });
    for (e, phi) in genes {
        assert!((MIN_ENERGY..=MAX_ENERGY).contains(&e), "{e}");
        assert!((0.0..TAU).contains(&phi), "{phi}");
    }
}

#[test]
fn a_module_that_misses_a_fitness_skips_its_update_and_measures_its_incumbent_again() {
    let robot = eleven();
    let mut l = setup(true).learner(&robot, 3).expect("oscillating");
    let start = (0.4, 1.0);
    let candidate = l.hear(fitness(0, 0.05), start).expect("a candidate");
    assert_ne!(candidate, start);
    assert_eq!(l.told(), 1);
    // The fitness of evaluation 1 (the candidate's) is lost; that of 2 arrives.
    let next = l.hear(fitness(2, 0.09), candidate).expect("the incumbent");
    assert_eq!(
        next, start,
        "back to the incumbent, not judged on a fitness it cannot place"
    );
    assert_eq!((l.told(), l.skipped()), (1, 1));
    assert_eq!(l.incumbent().1, Some(0.05), "nothing was told");
    assert_eq!(l.expecting(), 3);
    // Evaluation 3 measured the incumbent again.
    l.hear(fitness(3, 0.07), next).expect("a candidate");
    assert!((l.incumbent().1.expect("measured") - 0.06).abs() < 1e-12);
}

#[test]
fn a_stale_a_duplicate_or_a_foreign_fitness_changes_nothing() {
    let robot = eleven();
    let mut l = setup(true).learner(&robot, 3).expect("oscillating");
    let genes = l.hear(fitness(0, 0.05), (0.4, 1.0)).expect("a candidate");
    let before = l.clone();
    assert_eq!(l.hear(fitness(0, 0.05), genes), None, "a duplicate");
    assert_eq!(l.hear(fitness(0, f64::NAN), genes), None, "not a speed");
    let foreign = FitnessMessage {
        evaluation: 0,
        segment: 5,
        fitness: 0.1,
    };
    assert_eq!(l.hear(foreign, genes), None, "before its segment");
    assert_eq!(l, before);
}

#[test]
fn after_a_new_optimisation_starts_every_gene_of_a_mirrored_module_is_its_own() {
    let robot = eleven();
    let s = setup(true);
    let left = robot.index_of("upper_arm").expect("module");
    let right = robot.index_of("upper_arm-m").expect("module");
    let mut a = s.learner(&robot, left).expect("oscillating");
    let mut b = s.learner(&robot, right).expect("oscillating");
    let start = (0.4, 1.0);
    for l in [&mut a, &mut b] {
        l.hear(fitness(0, 0.05), start);
    }
    let damaged = |evaluation| FitnessMessage {
        evaluation,
        segment: 1,
        fitness: 0.02,
    };
    // The segment's first evaluation measured the gait in force: it is the new incumbent.
    let ga = a.hear(damaged(1), start).expect("a candidate");
    let gb = b.hear(damaged(1), start).expect("a candidate");
    assert_eq!(a.incumbent(), (start, Some(0.02)));
    assert_ne!(ga, gb, "each draws its own now");
}

#[test]
fn the_modules_learners_together_climb_a_speed_with_a_known_maximum() {
    // Every oscillating module of eleven runs its learner; the speed is highest (0) at E = 0.3,
    // phi = 2 for every gene, and it hears it after every evaluation, without noise.
    let robot = eleven();
    let s = setup(true);
    let modules: Vec<usize> = (0..robot.len())
        .filter(|&i| robot.modules[i].role == Role::Oscillating)
        .collect();
    let mut learners: Vec<ModuleLearner> = modules
        .iter()
        .map(|&i| s.learner(&robot, i).expect("oscillating"))
        .collect();
    let mut genes: Vec<(f64, f64)> = modules.iter().map(|_| (0.7, 5.0)).collect();
    let speed = |genes: &[(f64, f64)]| -> f64 {
        -genes
            .iter()
            .map(|&(e, phi)| (e - 0.3).powi(2) + (1.0 - (phi - 2.0).cos()) * 0.05)
            .sum::<f64>()
    };
    let first = speed(&genes);
    for n in 0..600 {
        let f = fitness(n, speed(&genes));
        for (l, g) in learners.iter_mut().zip(genes.iter_mut()) {
            if let Some(next) = l.hear(f, *g) {
                *g = next;
            }
        }
    }
    let value = learners[0].incumbent().1.expect("measured");
    assert!(learners.iter().all(|l| l.incumbent().1 == Some(value)));
    assert!(value > first * 0.05, "from {first} to {value}");
}
