//! The parameter space: genes of the library robots, vector <-> gait, clamping and wrapping.

use master_node::optimize::{
    ApplyError, Bound, Gene, GeneKind, MIN_ENERGY, ModuleGait, ParameterSpace, SpaceError,
    ToVectorError, genes_from_robot, without_modules, wrap_phase,
};
use protocol::Robot;
use std::f64::consts::{FRAC_PI_4, PI, TAU};

fn robot(text: &str) -> Robot {
    Robot::from_toml(text, None).expect("library robots are valid")
}

fn eleven() -> Robot {
    robot(include_str!("../../robots/eleven.toml"))
}

fn quadruped() -> Robot {
    robot(include_str!("../../robots/quadruped.toml"))
}

/// The gene of `kind` that module `id` belongs to.
fn gene_of<'a>(robot: &Robot, genes: &'a [Gene], id: &str, kind: GeneKind) -> Option<&'a Gene> {
    let index = robot.index_of(id)?;
    genes
        .iter()
        .find(|g| g.kind == kind && g.modules.contains(&index))
}

#[test]
fn the_eleven_dof_robot_has_12_symmetric_and_21_asymmetric_parameters() {
    let robot = eleven();
    assert_eq!(genes_from_robot(&robot, true).len(), 12);
    assert_eq!(genes_from_robot(&robot, false).len(), 21);
}

#[test]
fn mirrored_limbs_share_everything_but_their_first_phase() {
    let robot = eleven();
    let genes = genes_from_robot(&robot, true);
    let index = |id| robot.index_of(id).unwrap();
    let energy = gene_of(&robot, &genes, "shoulder", GeneKind::Energy).unwrap();
    assert_eq!(energy.modules, vec![index("shoulder"), index("shoulder_r")]);
    let phase = gene_of(&robot, &genes, "shoulder", GeneKind::Phase).unwrap();
    assert_eq!(phase.modules, vec![index("shoulder")]);
    let mirror_phase = gene_of(&robot, &genes, "shoulder_r", GeneKind::Phase).unwrap();
    assert_eq!(mirror_phase.modules, vec![index("shoulder_r")]);
    let mirrored_hand = robot
        .modules
        .iter()
        .position(|m| m.mirrored && m.gene == robot.modules[index("hand")].gene)
        .unwrap();
    for kind in [GeneKind::Energy, GeneKind::Phase] {
        let gene = gene_of(&robot, &genes, "hand", kind).unwrap();
        assert_eq!(gene.modules, vec![index("hand"), mirrored_hand]);
    }
}

#[test]
fn the_root_has_only_an_energy_and_rigid_modules_have_nothing() {
    let robot = eleven();
    for symmetric in [true, false] {
        let genes = genes_from_robot(&robot, symmetric);
        assert!(gene_of(&robot, &genes, "root", GeneKind::Energy).is_some());
        assert!(gene_of(&robot, &genes, "root", GeneKind::Phase).is_none());
        for rigid in ["head", "tail"] {
            assert!(gene_of(&robot, &genes, rigid, GeneKind::Energy).is_none());
            assert!(gene_of(&robot, &genes, rigid, GeneKind::Phase).is_none());
        }
    }
}

#[test]
fn the_quadruped_has_13_symmetric_and_19_asymmetric_parameters() {
    let robot = quadruped();
    assert_eq!(genes_from_robot(&robot, true).len(), 13);
    assert_eq!(genes_from_robot(&robot, false).len(), 19);
    assert!(ParameterSpace::new(genes_from_robot(&robot, true)).is_ok());
}

#[test]
fn a_failed_module_leaves_the_asymmetric_space() {
    let robot = eleven();
    let failed = robot.index_of("shoulder").unwrap();
    let genes = without_modules(genes_from_robot(&robot, false), &[failed]);
    assert_eq!(genes.len(), 19);
    assert!(genes.iter().all(|g| !g.modules.contains(&failed)));
}

/// The robot's own gait, (E, phi) per module.
fn gait_of(robot: &Robot) -> Vec<(f64, f64)> {
    robot.modules.iter().map(|m| (m.energy, m.phase)).collect()
}

#[test]
fn a_robots_gait_survives_the_round_trip_through_the_vector() {
    let robot = eleven();
    let space = ParameterSpace::new(genes_from_robot(&robot, true)).unwrap();
    let gait = gait_of(&robot);
    let vector = space.to_vector(&gait).unwrap();
    let applied = space.apply(&vector, &gait).unwrap();
    assert_eq!(applied.len(), robot.len());
    for (entry, (module, &(energy, phase))) in applied.iter().zip(gait.iter().enumerate()) {
        assert_eq!(entry.module, module);
        assert!((entry.energy - energy).abs() < 1e-12);
        assert!((entry.phase - phase).abs() < 1e-12);
    }
}

#[test]
fn energies_are_clamped_and_phases_wrapped() {
    let genes = vec![
        Gene {
            kind: GeneKind::Energy,
            modules: vec![0, 2],
        },
        Gene {
            kind: GeneKind::Phase,
            modules: vec![1],
        },
        Gene {
            kind: GeneKind::Energy,
            modules: vec![1],
        },
    ];
    let space = ParameterSpace::new(genes).unwrap();
    let base = vec![(0.3, 0.0), (0.3, 1.0), (0.3, 2.0)];
    let gait = space.apply(&[2.0, -0.5, -1.0], &base).unwrap();
    let expected = [
        ModuleGait {
            module: 0,
            energy: FRAC_PI_4,
            phase: 0.0,
        },
        ModuleGait {
            module: 1,
            energy: MIN_ENERGY,
            phase: TAU - 0.5,
        },
        ModuleGait {
            module: 2,
            energy: FRAC_PI_4,
            phase: 2.0,
        },
    ];
    assert_eq!(gait, expected);
    assert_eq!(
        space.bounds(),
        vec![
            Bound::Interval {
                lo: MIN_ENERGY,
                hi: FRAC_PI_4
            },
            Bound::Periodic { span: TAU },
            Bound::Interval {
                lo: MIN_ENERGY,
                hi: FRAC_PI_4
            },
        ]
    );
    let vector = space
        .to_vector(&[(1.0, 0.0), (0.0, 7.0 * PI), (0.5, 0.0)])
        .unwrap();
    assert_eq!(vector, vec![FRAC_PI_4, PI, MIN_ENERGY]);
    assert_eq!(wrap_phase(-1e-18), 0.0);
}

#[test]
fn inconsistent_genes_and_vectors_are_rejected() {
    let energy = |modules: Vec<usize>| Gene {
        kind: GeneKind::Energy,
        modules,
    };
    assert_eq!(
        ParameterSpace::new(vec![energy(vec![])]),
        Err(SpaceError::EmptyGene { gene: 0 })
    );
    assert_eq!(
        ParameterSpace::new(vec![energy(vec![0, 1]), energy(vec![1])]),
        Err(SpaceError::SharedModule {
            module: 1,
            kind: GeneKind::Energy,
            first: 0,
            second: 1
        })
    );
    let space = ParameterSpace::new(vec![energy(vec![3])]).unwrap();
    assert_eq!(
        space.apply(&[0.1, 0.2], &[(0.1, 0.0); 4]),
        Err(ApplyError::Length {
            expected: 1,
            got: 2
        })
    );
    assert_eq!(
        space.apply(&[0.1], &[(0.1, 0.0); 3]),
        Err(ApplyError::MissingModule { module: 3, len: 3 })
    );
    assert_eq!(
        space.to_vector(&[(0.1, 0.0); 2]),
        Err(ToVectorError::MissingModule { module: 3, len: 2 })
    );
}

#[test]
fn a_space_survives_a_checkpoint_and_a_corrupt_one_is_refused() {
    let space = ParameterSpace::new(genes_from_robot(&eleven(), true)).unwrap();
    let bytes = postcard::to_allocvec(&space).unwrap();
    assert_eq!(postcard::from_bytes::<ParameterSpace>(&bytes), Ok(space));
    let empty_gene = vec![Gene {
        kind: GeneKind::Phase,
        modules: vec![],
    }];
    let bytes = postcard::to_allocvec(&empty_gene).unwrap();
    assert!(postcard::from_bytes::<ParameterSpace>(&bytes).is_err());
}
