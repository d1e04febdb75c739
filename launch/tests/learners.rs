//! `yamor experiment learners`: the repository's file is the full design, bad files are refused
//! with the field named, every cell runs its own learner with the same budget, a resumed
//! comparison skips its finished runs, and the CSVs, the report and a Fig. 5 per learner are
//! written. Tiny budgets: one seed, half a simulated minute.

use launch::executor::Executor;
use launch::experiment::learners::{Learners, LearnersError, run_learners};
use launch::experiment::table2::Row;
use protocol::scenario::LearnerKind;
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace")
        .to_path_buf()
}

/// A learners file in `dir` on eleven: `body`, then the robot.
fn write_file(dir: &Path, body: &str) -> PathBuf {
    let robot = repo().join("robots/eleven.toml");
    let path = dir.join("learners.toml");
    let text = format!(
        "{body}\n[[robot]]\nname = \"eleven\"\nrobot = {:?}\nfail = \"shoulder\"\n",
        robot.display().to_string()
    );
    std::fs::write(&path, text).expect("written");
    path
}

fn load(dir: &Path, body: &str) -> Result<Learners, LearnersError> {
    Learners::load(&write_file(dir, body))
}

fn run(
    learners: &Learners,
    out: &Path,
    (resume, report_only): (bool, bool),
) -> Result<Vec<Vec<launch::experiment::table2::RunOutcome>>, LearnersError> {
    run_learners(
        learners,
        out,
        &Executor::local(2),
        (resume, report_only),
        &indicatif::ProgressBar::hidden(),
    )
}

#[test]
fn the_repository_file_is_the_full_design_of_four_learners_on_two_robots() {
    let learners = Learners::load(&repo().join("experiments/learners.toml")).expect("valid");
    let f = &learners.file;
    assert_eq!((f.seeds, f.minutes), (10, 60.0));
    assert_eq!(f.rows, Row::ALL.to_vec());
    assert_eq!(f.learners, LearnerKind::ALL.to_vec());
    let names: Vec<&str> = learners.cells.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "eleven-powell",
            "eleven-cmaes",
            "eleven-spsa",
            "eleven-distributed",
            "evolved-11-powell",
            "evolved-11-cmaes",
            "evolved-11-spsa",
            "evolved-11-distributed"
        ]
    );
    // Every cell's runs are Table II's with the cell's learner and the same budget.
    for cell in &learners.cells {
        for row in Row::ALL {
            let scenario = cell.table.scenario(row, 3).expect("scenario");
            let optimizer = scenario.file.optimizer.expect("optimises");
            assert_eq!(optimizer.learner, cell.learner);
            assert_eq!(scenario.file.duration, 3600.0);
            assert_eq!(scenario.file.seed, 3);
        }
    }
    let reduced = Learners::load(&repo().join("experiments/learners-reduced.toml")).expect("valid");
    assert_eq!(reduced.file.rows, vec![Row::Random]);
}

#[test]
fn bad_files_are_refused_with_the_field_named() {
    let dir = tempfile::tempdir().expect("temp dir");
    let cases = [
        ("learners = [\"annealing\"]", "annealing"),
        ("learners = [\"powell\", \"powell\"]", "'learners'"),
        ("learners = []", "'learners'"),
        (
            "learners = [\"distributed\"]\n[distributed]\ndecay = 0.0",
            "'distributed.decay'",
        ),
        (
            "learners = [\"cmaes\"]\n[cmaes]\nsigma = 5.0",
            "'cmaes.sigma'",
        ),
        (
            "learners = [\"spsa\"]\n[spsa]\nmax_step = 0.0",
            "'spsa.max_step'",
        ),
        ("rows = [\"random\", \"random\"]", "'rows'"),
        ("seeds = 0", "'seeds'"),
        ("learner = \"cmaes\"", "learner"),
    ];
    for (body, named) in cases {
        let e = load(dir.path(), body).expect_err(body);
        assert!(e.to_string().contains(named), "{body}: {e}");
    }
}

#[test]
fn every_learner_runs_the_same_rows_and_budget_and_a_resume_keeps_what_ended() {
    let dir = tempfile::tempdir().expect("temp dir");
    let body = "seeds = 1\nminutes = 0.5\nrows = [\"random\"]\n\
                learners = [\"powell\", \"cmaes\", \"spsa\"]\n[cmaes]\npopulation = 4\n";
    let learners = load(dir.path(), body).expect("valid");
    let out = dir.path().join("out");
    let first = run(&learners, &out, (false, false)).expect("every run ends");
    assert_eq!(first.len(), 3);
    for (cell, runs) in learners.cells.iter().zip(&first) {
        assert_eq!(runs.len(), 1, "{}", cell.name);
        let run = &runs[0];
        // The same start gait and budget: the first evaluation is the same measurement.
        assert_eq!(
            run.summary.initial_speed, first[0][0].summary.initial_speed,
            "{}",
            cell.name
        );
        assert!(run.summary.minutes <= 0.5 + 1e-9, "{}", cell.name);
        let scenario =
            std::fs::read_to_string(run.dir.join("scenario.toml")).expect("scenario.toml");
        if cell.learner != LearnerKind::Powell {
            assert!(
                scenario.contains(&format!("learner = \"{}\"", cell.learner.name())),
                "{scenario}"
            );
        }
    }
    for file in ["learners.md", "learners.csv", "runs.csv", "learners.toml"] {
        assert!(out.join(file).exists(), "{file}");
    }
    for cell in &learners.cells {
        for ext in ["png", "svg"] {
            assert!(out.join(format!("fig5-{}.{ext}", cell.name)).exists());
        }
    }
    let report = std::fs::read_to_string(out.join("learners.md")).expect("report");
    for name in ["powell", "cmaes", "spsa"] {
        assert!(
            report.contains(&format!("| Random | {name} | 1 |")),
            "{report}"
        );
    }
    // Refused without --resume; resumed, a finished run is kept and a killed one is run again.
    let err = run(&learners, &out, (false, false)).expect_err("exists");
    assert!(matches!(err, LearnersError::Exists(_)), "{err}");
    let kept = first[0][0].dir.clone();
    std::fs::write(kept.join("marker"), "kept").expect("marker");
    let redone = first[1][0].dir.clone();
    std::fs::remove_file(redone.join("result.postcard")).expect("shard");
    let so_far = run(&learners, &out, (true, true)).expect("report only");
    assert_eq!(so_far.iter().map(Vec::len).sum::<usize>(), 2);
    let again = run(&learners, &out, (true, false)).expect("resumed");
    assert!(kept.join("marker").exists(), "the finished run was kept");
    for (a, b) in again.iter().flatten().zip(first.iter().flatten()) {
        assert_eq!(a.summary, b.summary, "the run again is the same run");
        assert_eq!(a.evaluations, b.evaluations);
    }
}
