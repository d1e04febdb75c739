//! The constraints of the paper's Fig. 2 robot as limits of the genetic algorithm: an exact
//! number of oscillating modules (`limits.dof`) and symmetry about the spine
//! (`limits.symmetric`). Random genomes, mutations and crossovers keep them, and settings no
//! robot can meet are refused with the field's name.

use coevolution::{
    Crossover, Evolution, EvolutionConfig, Genome, Limits, Mutation, Node, any_assembly,
    degrees_of_freedom, is_valid,
};
use nalgebra::{Isometry3, Vector3};
use protocol::geometry::{Face, Part, QuarterTurn, child_pose, lever_pose};
use protocol::{Robot, Role};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The limits of experiments/evolve-fig2.toml.
fn fig2() -> EvolutionConfig {
    EvolutionConfig {
        population: 8,
        generations: 4,
        seed: 3,
        initial_nodes: 15,
        symmetry: 1.0,
        limits: Limits {
            max_modules: 15,
            max_dof: 11,
            dof: Some(11),
            symmetric: true,
        },
        ..EvolutionConfig::default()
    }
}

fn random(seed: u64, c: &EvolutionConfig) -> Genome {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    Mutation::of(c).random_genome(c.initial_nodes, &c.limits, &any_assembly, &mut rng)
}

/// World position of every module's body in the initial pose (the root at the origin), m.
fn positions(robot: &Robot) -> Vec<Vector3<f64>> {
    let mut frames: Vec<Isometry3<f64>> = Vec::new();
    for m in &robot.modules {
        let frame = match m.dock {
            None => Isometry3::identity(),
            Some(d) => {
                let parent = &robot.modules[d.parent];
                let part = match d.face.part() {
                    Part::Body => frames[d.parent],
                    Part::Lever => frames[d.parent] * lever_pose(parent.angle),
                };
                part * child_pose(d.face, d.rotation)
            }
        };
        frames.push(frame);
    }
    frames.iter().map(|f| f.translation.vector).collect()
}

/// Whether the robot's modules are symmetric about the root's x-z plane: every module off the
/// plane has a module at its reflection, with the same role.
fn mirror_symmetric(robot: &Robot) -> bool {
    let p = positions(robot);
    p.iter().enumerate().all(|(i, x)| {
        let image = Vector3::new(x.x, -x.y, x.z);
        p.iter().enumerate().any(|(j, y)| {
            (y - image).norm() < 1e-9 && robot.modules[j].role == robot.modules[i].role
        })
    })
}

/// The robot meets Fig. 2's constraints: exactly 11 oscillating modules, at most 15 in all,
/// symmetric about the spine.
fn meets_fig2(g: &Genome) -> bool {
    let robot = g.to_robot("t").expect("a valid genome resolves");
    degrees_of_freedom(&robot) == 11
        && robot.len() <= 15
        && g.is_symmetric()
        && mirror_symmetric(&robot)
}

#[test]
fn random_genomes_under_an_exact_dof_have_exactly_eleven_oscillating_modules_and_mirror_symmetry() {
    let c = fig2();
    let mut rigid = 0;
    let mut mirrored = 0;
    for seed in 0..200 {
        let g = random(seed, &c);
        assert!(is_valid(&g, &c.limits, &any_assembly), "seed {seed}");
        assert!(meets_fig2(&g), "seed {seed}: {g:?}");
        let robot = g.to_robot("t").expect("valid");
        rigid += robot
            .modules
            .iter()
            .filter(|m| m.role == Role::Rigid)
            .count();
        mirrored += robot.modules.iter().filter(|m| m.mirrored).count();
    }
    // Rigid modules are allowed and drawn, and limbs are mirrored, not only spines grown.
    assert!(rigid > 50, "only {rigid} rigid modules in 200 robots");
    assert!(
        mirrored > 200,
        "only {mirrored} mirror copies in 200 robots"
    );
}

#[test]
fn mutations_and_crossovers_keep_eleven_oscillating_modules_and_the_symmetry() {
    let mut c = fig2();
    c.mutation.structure = 0.3;
    c.mutation.add_module = 0.8;
    c.mutation.remove_module = 0.3;
    let mutation = Mutation::of(&c);
    let mut changed = 0;
    for seed in 0..60 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut a = random(seed, &c);
        let mut b = random(seed + 1000, &c);
        for step in 0..10 {
            let (x, y) = Crossover::apply(&a, &b, &c.limits, &any_assembly, &mut rng);
            let x = mutation.apply(&x, &c.limits, &any_assembly, &mut rng);
            let y = mutation.apply(&y, &c.limits, &any_assembly, &mut rng);
            assert!(meets_fig2(&x) && meets_fig2(&y), "seed {seed} step {step}");
            changed += usize::from(x != a) + usize::from(y != b);
            (a, b) = (x, y);
        }
    }
    assert!(
        changed > 600,
        "the operators changed only {changed} of 1200 genomes"
    );
}

#[test]
fn an_unmirrored_side_limb_breaks_the_symmetry_and_its_mirror_restores_it() {
    let limb = Node {
        parent: Some(0),
        face: Face::BodyLeft,
        rotation: QuarterTurn(0),
        angle: 0.0,
        role: Role::Oscillating,
        energy: 0.3,
        phase: 1.0,
        mirror_phase: None,
    };
    let mut g = Genome::single(0.3);
    g.nodes.push(limb);
    assert!(!g.is_symmetric());
    let limits = Limits {
        max_modules: 3,
        max_dof: 3,
        dof: None,
        symmetric: true,
    };
    assert!(!is_valid(&g, &limits, &any_assembly));
    g.nodes[1].mirror_phase = Some(2.0);
    assert!(g.is_symmetric());
    assert!(is_valid(&g, &limits, &any_assembly));
    assert!(mirror_symmetric(&g.to_robot("t").expect("valid")));
    // Exactly 3 oscillating modules: the root, the limb and its mirror copy.
    let exact = Limits {
        dof: Some(3),
        ..limits
    };
    assert!(is_valid(&g, &exact, &any_assembly));
    let exact = Limits {
        dof: Some(2),
        max_dof: 3,
        ..limits
    };
    assert!(!is_valid(&g, &exact, &any_assembly));
}

#[test]
fn an_exact_dof_no_robot_can_have_is_refused_naming_the_field() {
    let mut c = fig2();
    c.limits.dof = Some(12);
    let err = c.validate().expect_err("more than max_dof");
    assert_eq!(err.field, "evolution.limits.dof");
    assert!(err.to_string().contains("max_dof"), "{err}");
    let mut c = fig2();
    c.limits.max_dof = 20;
    c.limits.dof = Some(16);
    let err = c.validate().expect_err("more than max_modules");
    assert_eq!(err.field, "evolution.limits.dof");
    assert!(err.to_string().contains("max_modules"), "{err}");
    let mut c = fig2();
    c.limits.dof = Some(0);
    assert_eq!(
        c.validate().expect_err("zero").field,
        "evolution.limits.dof"
    );
    // Within the limits, but the assembly check lets no robot of 11 oscillating modules be
    // built: the first generation cannot be drawn, and the error says which field asks for it.
    let small = |r: &Robot| r.len() <= 5;
    let err = Evolution::new(fig2(), &small).expect_err("unreachable");
    assert_eq!(err.field, "evolution.limits.dof");
}

#[test]
fn every_generation_of_a_constrained_evolution_fits_the_constraints() {
    let mut e = Evolution::new(fig2(), &any_assembly).expect("valid");
    while let coevolution::EvolutionAsk::Evaluate { genomes, .. } = e.next() {
        for g in &genomes {
            assert!(meets_fig2(g));
        }
        // A synthetic fitness that favours long robots, so that selection has work to do.
        let f: Vec<f64> = genomes.iter().map(|g| g.len() as f64).collect();
        e.tell(&f, &any_assembly).expect("told");
    }
    assert_eq!(e.history().len(), 4);
    for s in e.history() {
        assert!(meets_fig2(&s.best_genome), "generation {}", s.generation);
        assert_eq!(s.best_dof, 11);
    }
}
