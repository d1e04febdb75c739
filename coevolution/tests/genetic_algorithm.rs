//! The genetic algorithm: its operators keep genomes valid, the symmetric mapping mirrors limbs,
//! selection and replacement do what they say, and a checkpoint resumes bit-identically.

use coevolution::{
    Crossover, Evolution, EvolutionAsk, EvolutionConfig, EvolutionTellError, Genome, Limits,
    Mutation, Selection, any_assembly, degrees_of_freedom, elites, is_valid, normalise,
};
use nalgebra::{Isometry3, Matrix3, Vector3};
use protocol::geometry::{Part, child_pose, lever_pose};
use protocol::{Robot, Role};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn config(seed: u64) -> EvolutionConfig {
    EvolutionConfig {
        population: 8,
        generations: 6,
        seed,
        initial_nodes: 6,
        limits: Limits {
            max_modules: 12,
            max_dof: 9,
            ..Limits::default()
        },
        ..EvolutionConfig::default()
    }
}

fn random(seed: u64, c: &EvolutionConfig) -> Genome {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    Mutation::of(c).random_genome(c.initial_nodes, &c.limits, &any_assembly, &mut rng)
}

fn fits(g: &Genome, limits: &Limits) -> bool {
    let robot = g.to_robot("t").expect("a valid genome resolves");
    robot.len() <= limits.max_modules && degrees_of_freedom(&robot) <= limits.max_dof
}

#[test]
fn random_genomes_are_valid_normal_and_within_the_limits() {
    let c = config(0);
    for seed in 0..300 {
        let g = random(seed, &c);
        assert!(is_valid(&g, &c.limits, &any_assembly), "seed {seed}");
        assert_eq!(normalise(&g), g, "seed {seed}");
        assert!(fits(&g, &c.limits), "seed {seed}");
    }
}

#[test]
fn every_raw_mutation_resolves_after_the_repair() {
    // Without the retry: the repair alone makes every mutation a robot the protocol accepts.
    let mut c = config(0);
    c.mutation.structure = 0.5;
    c.mutation.control = 0.5;
    c.mutation.add_module = 0.6;
    c.mutation.remove_module = 0.3;
    let mutation = Mutation::of(&c);
    for seed in 0..200 {
        let mut rng = ChaCha8Rng::seed_from_u64(1000 + seed);
        let mut g = random(seed, &c);
        for step in 0..30 {
            g = mutation.mutate(&g, &mut rng);
            assert!(g.to_robot("t").is_ok(), "seed {seed} step {step}: {g:?}");
            assert_eq!(normalise(&g), g, "seed {seed} step {step}");
        }
    }
}

#[test]
fn every_mutation_keeps_genomes_valid_and_within_the_limits() {
    let mut c = config(0);
    c.mutation.add_module = 0.8;
    let mutation = Mutation::of(&c);
    for seed in 0..200 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut g = random(seed, &c);
        for _ in 0..20 {
            g = mutation.apply(&g, &c.limits, &any_assembly, &mut rng);
            assert!(is_valid(&g, &c.limits, &any_assembly), "seed {seed}");
            assert!(fits(&g, &c.limits), "seed {seed}");
        }
    }
}

#[test]
fn every_crossover_child_is_valid_and_raw_exchanges_resolve() {
    let c = config(0);
    let mut exchanged = 0;
    for seed in 0..300 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let a = random(seed, &c);
        let b = random(seed + 5000, &c);
        let (x, y) = Crossover::apply(&a, &b, &c.limits, &any_assembly, &mut rng);
        assert!(is_valid(&x, &c.limits, &any_assembly), "seed {seed}");
        assert!(is_valid(&y, &c.limits, &any_assembly), "seed {seed}");
        exchanged += usize::from(x != a) + usize::from(y != b);
        for i in 1..a.len() {
            for j in 1..b.len() {
                let raw = Crossover::exchange(&a, i, &b, j);
                assert!(raw.to_robot("t").is_ok(), "seed {seed} cut {i} {j}");
            }
        }
    }
    assert!(
        exchanged > 300,
        "crossover exchanged only {exchanged} times"
    );
}

#[test]
fn a_subtree_exchange_moves_the_other_parents_branch_into_the_slot() {
    let c = config(0);
    let (a, b) = (random(3, &c), random(4, &c));
    assert!(a.len() > 1 && b.len() > 1);
    let child = Crossover::exchange(&a, 1, &b, 1);
    let branch = b.extract(1);
    let kept = a.without_subtree(1);
    // The child is `a` without its subtree, plus `b`'s branch (before any repair drops parts).
    assert!(child.len() <= kept.len() + branch.len());
    assert_eq!(child.nodes[..kept.len()], kept.nodes[..]);
    let grafted = &child.nodes[kept.len()];
    assert_eq!(grafted.parent, a.nodes[1].parent);
    assert_eq!(grafted.face, a.nodes[1].face);
    assert_eq!(grafted.energy, b.nodes[1].energy);
}

/// World frame of every module in the initial pose (the root at the origin).
fn frames(robot: &Robot) -> Vec<Isometry3<f64>> {
    let mut out: Vec<Isometry3<f64>> = Vec::new();
    for m in &robot.modules {
        let frame = match m.dock {
            None => Isometry3::identity(),
            Some(d) => {
                let parent = &robot.modules[d.parent];
                let part = match d.face.part() {
                    Part::Body => out[d.parent],
                    Part::Lever => out[d.parent] * lever_pose(parent.angle),
                };
                part * child_pose(d.face, d.rotation)
            }
        };
        out.push(frame);
    }
    out
}

#[test]
fn the_symmetric_mapping_places_mirror_limbs_at_the_reflections_of_their_originals() {
    let mut c = config(0);
    c.symmetry = 1.0;
    let reflect = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
    let mut mirrored = 0;
    for seed in 0..300 {
        let g = random(seed, &c);
        let robot = g.to_robot("t").expect("valid");
        let f = frames(&robot);
        for (i, m) in robot.modules.iter().enumerate() {
            if !m.mirrored {
                continue;
            }
            mirrored += 1;
            let o = robot
                .modules
                .iter()
                .position(|x| x.gene == m.gene && !x.mirrored)
                .expect("a mirror copy has an original");
            let original = &robot.modules[o];
            // Reflection in the root's x-z plane (the plane of symmetry).
            let want_t = reflect * f[o].translation.vector;
            let want_r = reflect * f[o].rotation.to_rotation_matrix().matrix() * reflect;
            assert!(
                (f[i].translation.vector - want_t).norm() < 1e-9,
                "seed {seed} {}",
                m.id
            );
            assert!(
                (f[i].rotation.to_rotation_matrix().matrix() - want_r).norm() < 1e-9,
                "seed {seed} {}",
                m.id
            );
            // Shared genes: amplitude, angle, role; the limb's first phase is its own.
            assert_eq!(
                (m.energy, m.angle, m.role),
                (original.energy, original.angle, original.role)
            );
            let node = &g.nodes[m.gene];
            if node.mirror_phase.is_some() {
                assert_eq!(Some(m.phase), node.mirror_phase, "seed {seed}");
            } else {
                assert_eq!(m.phase, original.phase, "seed {seed}");
            }
        }
    }
    assert!(mirrored > 100, "only {mirrored} mirrored modules drawn");
}

#[test]
fn a_tournament_of_the_whole_population_picks_the_fittest_and_of_one_picks_anyone() {
    let fitness = [0.1, 0.5, -0.2, 0.3];
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let big = Selection { size: 40 };
    assert!((0..100).all(|_| big.pick(&fitness, &mut rng) == 1));
    let one = Selection { size: 1 };
    let mut seen = [false; 4];
    for _ in 0..200 {
        seen[one.pick(&fitness, &mut rng)] = true;
    }
    assert_eq!(seen, [true; 4]);
}

#[test]
fn elitist_replacement_keeps_the_fittest_first() {
    assert_eq!(elites(&[0.1, 0.5, -0.2, 0.5, 0.3], 3), [1, 3, 4]);
    assert_eq!(elites(&[0.1], 0), Vec::<usize>::new());
}

/// A stand-in for walking: more oscillating modules and larger amplitudes are fitter.
fn synthetic(g: &Genome) -> f64 {
    let robot = g.to_robot("t").expect("valid");
    robot
        .modules
        .iter()
        .filter(|m| m.role == Role::Oscillating)
        .map(|m| 0.01 + m.energy.sqrt() * (1.0 + m.phase.cos()) / 10.0)
        .sum()
}

fn run(evolution: &mut Evolution, stop_after: usize) {
    for _ in 0..stop_after {
        let EvolutionAsk::Evaluate { genomes, .. } = evolution.next() else {
            return;
        };
        let f: Vec<f64> = genomes.iter().map(synthetic).collect();
        evolution.tell(&f, &any_assembly).expect("told");
    }
}

#[test]
fn evolution_improves_the_best_fitness_and_elitism_never_loses_it() {
    let mut e = Evolution::new(config(11), &any_assembly).expect("valid config");
    run(&mut e, usize::MAX);
    assert!(e.is_finished());
    assert_eq!(e.next(), EvolutionAsk::Done);
    let h = e.history();
    assert_eq!(h.len(), 6);
    for w in h.windows(2) {
        assert!(w[1].best >= w[0].best, "{} then {}", w[0].best, w[1].best);
    }
    assert!(h[5].best > h[0].best, "{} -> {}", h[0].best, h[5].best);
    for s in h {
        assert!(s.worst <= s.mean && s.mean <= s.best);
        assert_eq!(synthetic(&s.best_genome), s.best);
    }
    // Elites are not evaluated again: 8 + 5 generations of 6 offspring.
    assert_eq!(e.evaluations(), 8 + 5 * 6);
    assert_eq!(e.best().map(|(_, f)| f), Some(h[5].best));
}

#[test]
fn a_checkpoint_resumes_bit_identically() {
    let mut whole = Evolution::new(config(5), &any_assembly).expect("valid");
    run(&mut whole, usize::MAX);

    let mut first = Evolution::new(config(5), &any_assembly).expect("valid");
    run(&mut first, 2);
    let bytes = postcard::to_allocvec(&first).expect("serialises");
    let mut resumed: Evolution = postcard::from_bytes(&bytes).expect("deserialises");
    assert_eq!(resumed, first);
    run(&mut resumed, usize::MAX);
    assert_eq!(resumed, whole);
    assert_eq!(
        postcard::to_allocvec(&resumed).expect("serialises"),
        postcard::to_allocvec(&whole).expect("serialises")
    );
}

#[test]
fn extending_a_finished_run_equals_a_longer_run() {
    let mut short = Evolution::new(
        EvolutionConfig {
            generations: 3,
            ..config(2)
        },
        &any_assembly,
    )
    .expect("valid");
    run(&mut short, usize::MAX);
    short.extend(6, &any_assembly);
    run(&mut short, usize::MAX);
    let mut long = Evolution::new(config(2), &any_assembly).expect("valid");
    run(&mut long, usize::MAX);
    assert_eq!(short.history(), long.history());
    assert_eq!(short.population(), long.population());
}

#[test]
fn the_assembly_check_is_obeyed() {
    // An assembly that refuses robots of more than 3 modules acts as a limit.
    let small = |r: &Robot| r.len() <= 3;
    let mut c = config(9);
    c.mutation.add_module = 1.0;
    let mut e = Evolution::new(c, &small).expect("valid");
    for _ in 0..4 {
        let EvolutionAsk::Evaluate { genomes, .. } = e.next() else {
            break;
        };
        for g in &genomes {
            assert!(g.to_robot("t").expect("valid").len() <= 3);
        }
        let f: Vec<f64> = genomes.iter().map(|g| g.len() as f64).collect();
        e.tell(&f, &small).expect("told");
    }
}

#[test]
fn bad_fitnesses_and_settings_are_refused_with_their_names() {
    let mut e = Evolution::new(config(1), &any_assembly).expect("valid");
    assert_eq!(
        e.tell(&[1.0], &any_assembly),
        Err(EvolutionTellError::Count {
            expected: 8,
            got: 1
        })
    );
    let mut f = vec![0.0; 8];
    f[3] = f64::NAN;
    assert!(matches!(
        e.tell(&f, &any_assembly),
        Err(EvolutionTellError::NotFinite { index: 3, .. })
    ));
    let mut c = config(1);
    c.selection.elite = 8;
    let err = Evolution::new(c, &any_assembly).expect_err("refused");
    assert_eq!(err.field, "evolution.selection.elite");
    let mut c = config(1);
    c.mutation.control = 1.5;
    assert_eq!(
        c.validate().expect_err("refused").field,
        "evolution.mutation.control"
    );
    let mut c = config(1);
    c.limits.max_modules = 500;
    assert!(
        c.validate()
            .expect_err("refused")
            .to_string()
            .contains("max_modules")
    );
}
