//! The learners behind one interface: Powell through it asks what Powell asks, CMA-ES and SPSA
//! climb a synthetic speed with its maximum known, stay in range, are reproducible from their
//! seed, resume from a checkpoint exactly, and average their incumbent over its latest k
//! evaluations.

use master_node::optimize::learner::Incumbent;
use master_node::optimize::{
    Gene, GeneKind, MIN_ENERGY, ModuleGait, OnlineAsk, OnlineLearner, OnlinePowell, ParameterSpace,
    paper_config,
};
use protocol::scenario::{CmaesSettings, LearnerKind, LearnerSpec, SpsaSettings};
use std::f64::consts::{FRAC_PI_4, TAU};

/// A space of three modules: energies of two, phases of two.
fn space() -> ParameterSpace {
    let gene = |kind, module| Gene {
        kind,
        modules: vec![module],
    };
    ParameterSpace::new(vec![
        gene(GeneKind::Energy, 0),
        gene(GeneKind::Energy, 1),
        gene(GeneKind::Phase, 1),
        gene(GeneKind::Phase, 2),
    ])
    .expect("a valid space")
}

/// A synthetic speed, m/s: best at E0 = 0.5, E1 = pi/4 (on the bound), phi1 = 2, phi2 = 5.
fn speed(gait: &[ModuleGait]) -> f64 {
    let (e0, e1) = (gait[0].energy, gait[1].energy);
    let (p1, p2) = (gait[1].phase, gait[2].phase);
    0.25 - (e0 - 0.5).powi(2) + 0.1 * e1 + 0.05 * (p1 - 2.0).cos() + 0.03 * (p2 - 5.0).cos()
}

/// The synthetic speed's maximum, m/s.
const OPTIMUM: f64 = 0.25 + 0.1 * FRAC_PI_4 + 0.05 + 0.03;

fn start_gait() -> Vec<(f64, f64)> {
    vec![(0.2, 0.0), (0.3, 0.5), (0.4, 1.0)]
}

/// Deterministic noise of evaluation `i`, in [-amplitude, amplitude] m/s.
fn noise(i: usize, amplitude: f64) -> f64 {
    let mut z = (i as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z ^= z >> 31;
    amplitude * (2.0 * ((z >> 11) as f64 / (1u64 << 53) as f64) - 1.0)
}

fn spec(learner: LearnerKind) -> LearnerSpec {
    LearnerSpec {
        learner,
        cmaes: (learner == LearnerKind::Cmaes).then(|| CmaesSettings {
            max_generations: 60,
            ..CmaesSettings::default()
        }),
        spsa: (learner == LearnerKind::Spsa).then(|| SpsaSettings {
            max_iterations: 150,
            ..SpsaSettings::default()
        }),
        distributed: None,
    }
}

fn learner(kind: LearnerKind, seed: u64) -> OnlineLearner {
    OnlineLearner::new(space(), start_gait(), spec(kind), seed).expect("a learner")
}

/// Runs `online` from evaluation `from` for at most `n` evaluations with noisy speeds; returns
/// the asked vectors.
fn drive(online: &mut OnlineLearner, from: usize, n: usize, amplitude: f64) -> Vec<Vec<f64>> {
    let mut asked = Vec::new();
    for i in from..from + n {
        let OnlineAsk::Evaluate(candidate) = online.next() else {
            break;
        };
        for module in &candidate.gait {
            assert!(
                (MIN_ENERGY..=FRAC_PI_4).contains(&module.energy),
                "{module:?}"
            );
            assert!((0.0..TAU).contains(&module.phase), "{module:?}");
        }
        online
            .tell(speed(&candidate.gait) + noise(i, amplitude))
            .expect("a finite speed");
        asked.push(candidate.vector);
    }
    asked
}

#[test]
fn powell_through_the_learner_interface_asks_exactly_what_powell_asks() {
    let mut direct = OnlinePowell::new(space(), start_gait(), paper_config()).expect("powell");
    let mut through = learner(LearnerKind::Powell, 7);
    for i in 0..400 {
        let (a, b) = (direct.next(), through.next());
        assert_eq!(a, b, "question {i}");
        let OnlineAsk::Evaluate(candidate) = a else {
            break;
        };
        let v = speed(&candidate.gait) + noise(i, 0.01);
        let events = direct.tell(v).expect("told");
        let ends = events
            .iter()
            .filter(|e| matches!(e, master_node::optimize::PowellEvent::IterationEnd { .. }))
            .count();
        assert_eq!(through.tell(v).expect("told").len(), ends);
        assert_eq!(through.iteration(), direct.powell().iteration());
        assert_eq!(through.line(), direct.powell().line());
    }
    assert_eq!(direct.best(), through.best());
}

#[test]
fn cmaes_and_spsa_climb_near_the_known_maximum_of_a_noiseless_speed() {
    for (kind, within) in [(LearnerKind::Cmaes, 0.01), (LearnerKind::Spsa, 0.03)] {
        let mut online = learner(kind, 3);
        let OnlineAsk::Evaluate(first) = online.next() else {
            panic!("{kind:?} asks the start gait first");
        };
        let start = speed(&first.gait);
        drive(&mut online, 0, 3000, 0.0);
        let (best, measured) = online.best().expect("measured");
        let truth = speed(&best.gait);
        assert!(truth > start + 0.1, "{kind:?}: from {start} to {truth}");
        assert!(
            OPTIMUM - truth < within,
            "{kind:?}: {truth} vs the optimum {OPTIMUM}"
        );
        assert!(
            (measured - truth).abs() < 1e-12,
            "noiseless: the value is the truth"
        );
    }
}

#[test]
fn the_same_seed_asks_the_same_gaits_and_another_seed_others() {
    for kind in [LearnerKind::Cmaes, LearnerKind::Spsa] {
        let a = drive(&mut learner(kind, 11), 0, 60, 0.01);
        let b = drive(&mut learner(kind, 11), 0, 60, 0.01);
        let c = drive(&mut learner(kind, 12), 0, 60, 0.01);
        assert_eq!(a, b, "{kind:?}");
        assert_eq!(a[0], c[0], "{kind:?}: the start gait is measured first");
        assert_ne!(a, c, "{kind:?}");
    }
}

#[test]
fn a_resumed_learner_asks_the_same_gaits_as_an_uninterrupted_one() {
    for kind in [LearnerKind::Powell, LearnerKind::Cmaes, LearnerKind::Spsa] {
        let mut uninterrupted = learner(kind, 5);
        let reference = drive(&mut uninterrupted, 0, 120, 0.02);
        for cut in [1, 9, 23, 41] {
            let mut first = learner(kind, 5);
            let mut asked = drive(&mut first, 0, cut, 0.02);
            let checkpoint = postcard::to_allocvec(&first).expect("encodes");
            drop(first);
            let mut resumed: OnlineLearner = postcard::from_bytes(&checkpoint).expect("decodes");
            asked.extend(drive(&mut resumed, cut, 120 - cut, 0.02));
            assert_eq!(asked, reference, "{kind:?} cut after {cut} evaluations");
            assert_eq!(resumed, uninterrupted, "{kind:?}");
        }
    }
}

#[test]
fn the_incumbent_is_the_mean_of_its_latest_k_evaluations_and_a_better_point_replaces_it() {
    let mut incumbent = Incumbent::new(vec![1.0], 0.5, 4);
    for v in [0.1, 0.2, 0.3, 0.4] {
        incumbent.reevaluated(v);
    }
    assert_eq!(incumbent.history(), &[0.1, 0.2, 0.3, 0.4]);
    assert!((incumbent.value() - 0.25).abs() < 1e-15);
    assert!(
        !incumbent.challenge(&[2.0], 0.25),
        "a tie keeps the incumbent"
    );
    assert!(incumbent.challenge(&[2.0], 0.26));
    assert_eq!(
        (incumbent.point.as_slice(), incumbent.value()),
        (&[2.0][..], 0.26)
    );
}

#[test]
fn under_noise_the_stochastic_learners_report_a_value_near_the_truth_of_their_incumbent() {
    // A single lucky measurement of +0.03 m/s would be kept as the best without re-evaluation;
    // the mean of up to 4 evaluations stays within the noise amplitude of the truth.
    for kind in [LearnerKind::Cmaes, LearnerKind::Spsa] {
        let mut online = learner(kind, 9);
        drive(&mut online, 0, 400, 0.03);
        let (best, measured) = online.best().expect("measured");
        let truth = speed(&best.gait);
        assert!(
            (measured - truth).abs() <= 0.03,
            "{kind:?}: {measured} vs {truth}"
        );
    }
}
