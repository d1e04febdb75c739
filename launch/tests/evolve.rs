//! `yamor evolve`: a short evolution improves, a resumed run equals an uninterrupted one, every
//! genome can be built by the physics, and the records are usable by the other commands.

use coevolution::{EvolutionConfig, Limits, Mutation};
use indicatif::ProgressBar;
use launch::evolve::{
    EvolveOptions, EvolveSpec, Physics, can_assemble, evaluate_all, forward_speed, run_evolution,
};
use physics_server::RobotWorld;
use protocol::Robot;
use protocol::scenario::Scenario;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::Path;

/// A tiny, fast evolution: a few seconds of CPU.
fn tiny(seed: u64, population: usize, generations: usize) -> EvolveSpec {
    let text = format!(
        "[evolution]\npopulation = {population}\ngenerations = {generations}\nseed = {seed}\n\
         initial_nodes = 3\n[evolution.limits]\nmax_modules = 5\nmax_dof = 4\n\
         [evolution.selection]\nelite = 1\n[evaluation]\ntime = 3.0\nphysics = \"fast\"\n"
    );
    EvolveSpec::from_toml(&text, Path::new("tiny.toml")).expect("valid spec")
}

fn hidden() -> ProgressBar {
    ProgressBar::hidden()
}

#[test]
fn a_short_evolution_improves_the_best_fitness_and_leaves_usable_records() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("evolve");
    let spec = tiny(3, 6, 4);
    let outcome = run_evolution(
        &spec,
        Path::new("tiny.toml"),
        &out,
        &EvolveOptions::default(),
        &hidden(),
    )
    .expect("evolves");
    assert!(outcome.finished);
    let h = &outcome.history;
    assert_eq!(h.len(), 4);
    assert!(h[3].best > h[0].best, "{} -> {}", h[0].best, h[3].best);
    assert_eq!(outcome.evaluations, 6 + 3 * 5);

    // generations.csv: a header and one row per generation, best >= mean >= worst.
    let csv = std::fs::read_to_string(out.join("generations.csv")).expect("csv");
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(
        rows[0],
        "generation,best,mean,worst,evaluations,best_modules,best_dof"
    );
    assert_eq!(rows.len(), 5);
    for (row, s) in rows[1..].iter().zip(h) {
        let cols: Vec<f64> = row.split(',').map(|c| c.parse().expect("number")).collect();
        assert_eq!(cols[1], s.best);
        assert!(cols[1] >= cols[2] && cols[2] >= cols[3]);
    }

    // best.toml is a robot file `yamor check` / `sim` / `run` accept, and walks at the recorded
    // speed when evaluated again.
    let best = Robot::load(&out.join("best.toml")).expect("best.toml is a valid robot file");
    let again = forward_speed(
        best,
        spec.evaluation.time,
        spec.evaluation_seed(),
        &spec.evaluation.physics.world(),
    );
    assert_eq!(again, outcome.best);
    for g in 0..4 {
        Robot::load(&out.join(format!("best/generation-{g:03}.toml"))).expect("valid robot");
    }
    // The optimisation scenario of the best robot loads (yamor optimize's input).
    let scenario = Scenario::load(&out.join("optimize-best.toml")).expect("valid scenario");
    assert!(scenario.file.optimizer.is_some());

    // The plots.
    let png = std::fs::read(out.join("fitness.png")).expect("png");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let svg = std::fs::read_to_string(out.join("fitness.svg")).expect("svg");
    assert!(svg.contains("<svg") && svg.contains("generation") && svg.contains("best"));
}

#[test]
fn resuming_from_a_checkpoint_leaves_the_same_files_as_an_uninterrupted_run() {
    let dir = tempfile::tempdir().expect("temp dir");
    let spec = tiny(8, 4, 3);
    let file = Path::new("tiny.toml");
    let whole = dir.path().join("whole");
    run_evolution(&spec, file, &whole, &EvolveOptions::default(), &hidden()).expect("evolves");

    let parts = dir.path().join("parts");
    let first = EvolveOptions {
        resume: false,
        stop_after: Some(1),
        ..EvolveOptions::default()
    };
    let outcome = run_evolution(&spec, file, &parts, &first, &hidden()).expect("first part");
    assert!(!outcome.finished);
    assert_eq!(outcome.history.len(), 1);
    // Starting again over a run refuses; resuming with another spec refuses.
    assert!(run_evolution(&spec, file, &parts, &EvolveOptions::default(), &hidden()).is_err());
    let resume = EvolveOptions {
        resume: true,
        stop_after: None,
        ..EvolveOptions::default()
    };
    let other = tiny(9, 4, 3);
    let e = run_evolution(&other, file, &parts, &resume, &hidden()).expect_err("refused");
    assert!(e.to_string().contains("differs"), "{e}");
    let outcome = run_evolution(&spec, file, &parts, &resume, &hidden()).expect("resumed");
    assert!(outcome.finished);

    for name in [
        "generations.csv",
        "best.toml",
        "checkpoint.postcard",
        "best/generation-002.toml",
        "spec.toml",
    ] {
        let a = std::fs::read(whole.join(name)).expect("whole");
        let b = std::fs::read(parts.join(name)).expect("parts");
        assert!(a == b, "{name} differs after resuming");
    }
}

#[test]
fn every_genome_the_operators_make_can_be_built_by_the_physics() {
    let world = Physics::Paper.world();
    let assembly = move |r: &Robot| can_assemble(r, &world);
    let config = EvolutionConfig {
        initial_nodes: 8,
        limits: Limits {
            max_modules: 16,
            max_dof: 16,
            ..Limits::default()
        },
        ..EvolutionConfig::default()
    };
    let mut rates = Mutation::of(&config);
    rates.rates.add_module = 0.9;
    rates.rates.structure = 0.3;
    let mut refused_raw = 0;
    for seed in 0..60 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut g = rates.random_genome(8, &config.limits, &assembly, &mut rng);
        for _ in 0..8 {
            let raw = rates.mutate(&g, &mut rng);
            let robot = raw.to_robot("t").expect("resolves");
            refused_raw += usize::from(!can_assemble(&robot, &world));
            g = rates.apply(&g, &config.limits, &assembly, &mut rng);
            let robot = g.to_robot("t").expect("resolves");
            RobotWorld::build(&robot, &world).expect("the physics builds every genome");
        }
    }
    // The check matters: some raw mutations do overlap, and were refused.
    assert!(refused_raw > 0);
}

#[test]
fn fitness_does_not_depend_on_the_number_of_threads() {
    let spec = tiny(4, 4, 1);
    let world = spec.evaluation.physics.world();
    let assembly = move |r: &Robot| can_assemble(r, &world);
    let e = coevolution::Evolution::new(spec.evolution, &assembly).expect("valid");
    let genomes: Vec<_> = e.population().iter().map(|i| i.genome.clone()).collect();
    assert_eq!(
        evaluate_all(&genomes, &spec, 1, &|| ()),
        evaluate_all(&genomes, &spec, 3, &|| ())
    );
}

#[test]
fn spec_errors_name_the_file_and_the_field() {
    let file = Path::new("bad.toml");
    let base = "[evolution]\npopulation = 4\ngenerations = 2\nseed = 1\n[evolution.limits]\n\
                max_modules = 5\nmax_dof = 4\n[evaluation]\ntime = 3.0\n";
    let err = |text: &str| {
        EvolveSpec::from_toml(text, file)
            .expect_err("refused")
            .to_string()
    };
    let e = err(&base.replace("population = 4", "population = 1"));
    assert!(
        e.contains("bad.toml") && e.contains("evolution.population"),
        "{e}"
    );
    let e = err(&base.replace("time = 3.0", "time = -1.0"));
    assert!(e.contains("evaluation.time"), "{e}");
    let e = err(&base.replace("seed = 1", "seed = 1\npopulaton = 3"));
    assert!(e.contains("populaton"), "{e}");
    let e = err(&base.replace("max_dof = 4", "max_dof = 0"));
    assert!(e.contains("evolution.limits.max_dof"), "{e}");
    let e = err(&format!("{base}physics = \"slow\"\n"));
    assert!(e.contains("slow"), "{e}");
}

#[test]
fn the_example_spec_is_valid() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/evolve-quick.toml");
    let spec = EvolveSpec::load(&path).expect("the example spec is valid");
    assert_eq!(spec.evaluation.physics, Physics::Paper);
}

/// The spec's `[world]` reaches every evaluation: on frictionless ground no horizontal force
/// acts on a robot, so no genome travels (its root only sways about the resting centre of mass),
/// and the same evolution on the default floor ends elsewhere. The section also survives the
/// postcard checkpoint of a resumed run.
#[test]
fn a_world_section_reaches_every_evaluation_and_survives_a_resume() {
    let dir = tempfile::tempdir().expect("temp dir");
    let on = |world: &str, name: &str| {
        let text = format!(
            "[evolution]\npopulation = 6\ngenerations = 2\nseed = 3\ninitial_nodes = 3\n\
             [evolution.limits]\nmax_modules = 5\nmax_dof = 4\n[evolution.selection]\n\
             elite = 1\n[evaluation]\ntime = 3.0\nphysics = \"fast\"\n{world}"
        );
        let spec = EvolveSpec::from_toml(&text, Path::new("world.toml")).expect("valid spec");
        let out = dir.path().join(name);
        let first = EvolveOptions {
            resume: false,
            stop_after: Some(1),
            ..EvolveOptions::default()
        };
        run_evolution(&spec, Path::new("world.toml"), &out, &first, &hidden()).expect("runs");
        let resume = EvolveOptions {
            resume: true,
            stop_after: None,
            ..EvolveOptions::default()
        };
        run_evolution(&spec, Path::new("world.toml"), &out, &resume, &hidden())
            .expect("resumes")
            .best
    };
    let ice = on("[world]\nfriction = 0.0\n", "ice");
    let floor = on("", "floor");
    // On ice the root only sways (a few mm about the resting centre of mass in 1.5 s).
    assert!(ice.abs() < 0.01, "a genome travelled {ice} m/s on ice");
    assert!(ice != floor, "the world made no difference: {ice} m/s both");
    let bad = "[evolution]\npopulation = 6\ngenerations = 2\nseed = 3\n[evaluation]\ntime = 3.0\n\
               [world]\nfriction = 0.5\n[[world.change]]\ntime = 1.0\nfriction = 0.1\n";
    let err = EvolveSpec::from_toml(bad, Path::new("bad.toml"))
        .expect_err("a change is refused")
        .to_string();
    assert!(err.contains("world.change"), "{err}");
}
