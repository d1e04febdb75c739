//! Online optimisation: re-evaluation under noise, maximising speed over a parameter space, and
//! checkpoint/resume.

use master_node::optimize::{
    Gene, GeneKind, LineConfig, MIN_ENERGY, OnlineAsk, OnlinePowell, ParameterSpace, Powell,
    PowellAsk, PowellConfig, PowellEvent, Reevaluation, Stage, paper_config,
};
use std::f64::consts::{FRAC_PI_4, TAU};

/// A seeded source of Gaussian noise (splitmix64 + Box-Muller), so the tests need no extra crate.
struct Noise {
    state: u64,
}

impl Noise {
    fn new(seed: u64) -> Noise {
        Noise { state: seed }
    }

    fn uniform(&mut self) -> f64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn gaussian(&mut self, sigma: f64) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        sigma * (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
    }
}

const SIGMA: f64 = 0.05;
const K: usize = 4;

fn bowl(p: &[f64]) -> f64 {
    let (x, y) = (p[0] - 1.0, p[1] + 0.5);
    x * x + 2.0 * y * y + x * y
}

fn noisy_config(reevaluation: Reevaluation) -> PowellConfig {
    PowellConfig {
        line: LineConfig {
            initial_step: 1.0,
            tolerance: 0.1,
            max_evaluations: 20,
        },
        ftol: 0.0,
        ftol_abs: 0.0,
        max_iterations: 8,
        reevaluation,
        ..PowellConfig::default()
    }
}

/// Runs Powell on the noisy bowl; calls `check(powell)` after every tell. Returns the error of the
/// reported optimum's value at the end, how many of its evaluations it averages, and its true
/// value.
fn noisy_run(
    seed: u64,
    reevaluation: Reevaluation,
    mut check: impl FnMut(&Powell),
) -> (f64, usize, f64) {
    let mut noise = Noise::new(seed);
    let mut powell = Powell::new(vec![3.0, 2.0], noisy_config(reevaluation)).unwrap();
    while let PowellAsk::Evaluate(x) = powell.next() {
        powell.tell(bowl(&x) + noise.gaussian(SIGMA)).unwrap();
        check(&powell);
    }
    let truth = bowl(powell.point());
    let reported = powell.value().unwrap();
    (reported - truth, powell.value_history().len(), truth)
}

/// The noise band of a mean of `n` evaluations of the optimum: 3 sigma / sqrt(n), plus the
/// selection bias of the first of them (the best of a line's noisy values, at most about
/// 1.5 sigma below the truth, averaged in with weight 1 / n).
fn band(n: usize) -> f64 {
    3.0 * SIGMA / (n as f64).sqrt() + 1.5 * SIGMA / n as f64
}

#[test]
fn re_evaluation_keeps_the_optimums_value_within_the_noise_band() {
    let mut full_windows = 0;
    let mut reevaluated = 0;
    let (mut bias_averaged, mut bias_single) = (0.0, 0.0);
    let seeds = 50;
    for seed in 0..seeds {
        let (error, n, truth) = noisy_run(seed, Reevaluation::Mean { window: K }, |powell| {
            let n = powell.value_history().len();
            assert!(n <= K);
            if matches!(powell.stage(), Stage::Reevaluation(_)) {
                reevaluated += 1;
            }
            if n == K {
                full_windows += 1;
                let (reported, truth) = (powell.value().unwrap(), bowl(powell.point()));
                assert!(
                    (reported - truth).abs() < band(K),
                    "seed {seed}: reported {reported}, true {truth}"
                );
            }
        });
        assert!(
            error.abs() < band(n),
            "seed {seed}: error {error} after {n}"
        );
        // Within 3 sigma of the minimum (0) the noise hides the difference.
        assert!(
            truth < 3.0 * SIGMA,
            "seed {seed}: ended at a true value of {truth}"
        );
        bias_averaged += error / seeds as f64;
        let (error, n, _) = noisy_run(seed, Reevaluation::Off, |_| {});
        assert_eq!(n, 1);
        bias_single += error / seeds as f64;
    }
    assert!(reevaluated > 50, "{reevaluated} re-evaluations asked");
    assert!(
        full_windows > 10,
        "{full_windows} checks with a full window"
    );
    // Without re-evaluation the reported optimum is the luckiest draw: biased low (here by about
    // 1.7 sigma); averaging re-evaluations removes much of that (here to about 0.8 sigma, the rest
    // from runs whose last line moved the optimum).
    assert!(
        bias_single < -SIGMA,
        "bias without re-evaluation {bias_single}"
    );
    assert!(
        bias_averaged.abs() < 0.75 * bias_single.abs(),
        "bias with re-evaluation {bias_averaged}, without {bias_single}"
    );
}

#[test]
fn without_re_evaluation_a_line_that_does_not_move_asks_nothing_more() {
    let mut noise = Noise::new(7);
    let mut powell = Powell::new(vec![3.0, 2.0], noisy_config(Reevaluation::Off)).unwrap();
    while let PowellAsk::Evaluate(x) = powell.next() {
        let events = powell.tell(bowl(&x) + noise.gaussian(SIGMA)).unwrap();
        assert!(events.iter().all(|e| !matches!(
            e,
            PowellEvent::Evaluated(ev) if matches!(ev.stage, Stage::Reevaluation(_))
        )));
        assert_eq!(powell.value_history().len(), 1);
    }
}

/// A space of two modules: energies and phases of both.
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
    .unwrap()
}

/// A synthetic speed, m/s: best at E0 = 0.5, E1 = pi/4 (on the bound), phi1 = 2, phi2 = 5.
fn speed(gait: &[master_node::optimize::ModuleGait]) -> f64 {
    let (e0, e1) = (gait[0].energy, gait[1].energy);
    let (p1, p2) = (gait[1].phase, gait[2].phase);
    0.25 - (e0 - 0.5).powi(2) + 0.1 * e1 + 0.05 * (p1 - 2.0).cos() + 0.03 * (p2 - 5.0).cos()
}

fn start_gait() -> Vec<(f64, f64)> {
    vec![(0.2, 0.0), (0.3, 0.5), (0.4, 1.0)]
}

#[test]
fn the_online_optimiser_maximises_speed_and_keeps_parameters_in_range() {
    let mut online = OnlinePowell::new(space(), start_gait(), paper_config()).unwrap();
    let start = speed(
        &space()
            .apply(&space().to_vector(&start_gait()).unwrap(), &start_gait())
            .unwrap(),
    );
    let mut noise = Noise::new(3);
    let mut asks = 0;
    while let OnlineAsk::Evaluate(candidate) = online.next() {
        asks += 1;
        assert!(asks < 500, "it stops");
        for module in &candidate.gait {
            assert!((MIN_ENERGY..=FRAC_PI_4).contains(&module.energy));
            assert!((0.0..TAU).contains(&module.phase));
        }
        online
            .tell(speed(&candidate.gait) + noise.gaussian(0.005))
            .unwrap();
    }
    let (best, measured) = online.best().unwrap();
    let truth = speed(&best.gait);
    let optimum = 0.25 + 0.1 * FRAC_PI_4 + 0.05 + 0.03;
    assert!(truth > start + 0.1, "from {start} to {truth}");
    assert!(
        optimum - truth < 0.01,
        "{truth} vs the optimum {optimum}: {best:?}"
    );
    assert!((measured - truth).abs() < 0.02);
}

/// Runs `online` for `n` evaluations (or until done) with speeds from a noise stream keyed by
/// the evaluation number; returns the asked vectors.
fn drive(online: &mut OnlinePowell, from: usize, n: usize) -> Vec<Vec<f64>> {
    let mut asked = Vec::new();
    for i in from..from + n {
        let OnlineAsk::Evaluate(candidate) = online.next() else {
            break;
        };
        let mut noise = Noise::new(1000 + i as u64);
        online
            .tell(speed(&candidate.gait) + noise.gaussian(0.02))
            .unwrap();
        asked.push(candidate.vector);
    }
    asked
}

#[test]
fn a_resumed_optimiser_asks_the_same_candidates_as_an_uninterrupted_one() {
    let fresh = || OnlinePowell::new(space(), start_gait(), paper_config()).unwrap();
    let mut uninterrupted = fresh();
    let reference = drive(&mut uninterrupted, 0, 80);

    for cut in [1, 9, 23, 41] {
        let mut first = fresh();
        let mut asked = drive(&mut first, 0, cut);
        let checkpoint = postcard::to_allocvec(&first).unwrap();
        drop(first);
        let mut resumed: OnlinePowell = postcard::from_bytes(&checkpoint).unwrap();
        asked.extend(drive(&mut resumed, cut, 80 - cut));
        assert_eq!(asked, reference, "cut after {cut} evaluations");
        assert_eq!(resumed, uninterrupted);
    }
}
