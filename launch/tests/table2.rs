//! `yamor experiment table2` with a tiny budget: the table, the CSVs and the figures.

use launch::executor::Executor;
use launch::experiment::table2::table::{QUANTITIES, Stat};
use launch::experiment::table2::{Row, RunOutcome, Table2, Table2Error, run_table2};
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace")
        .to_path_buf()
}

fn table(seeds: u64, minutes: f64) -> Table2 {
    Table2::load(&repo().join("experiments/table2.toml"))
        .and_then(|t| t.with(Some(seeds), Some(minutes)))
        .expect("the repository's table2 file is valid")
}

fn run(table: &Table2, out: &Path, jobs: usize) -> Vec<RunOutcome> {
    run_table2(
        table,
        out,
        &Executor::local(jobs),
        false,
        &indicatif::ProgressBar::hidden(),
    )
    .expect("every run ends")
}

/// Width, height and number of distinct colours of a PNG.
fn png_stats(path: &Path) -> (u32, u32, usize) {
    let file = std::fs::File::open(path).expect("png");
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .expect("png header");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("png frame");
    let pixels = &buf[..info.buffer_size()];
    let colours: std::collections::HashSet<&[u8]> = pixels.chunks(3).collect();
    (info.width, info.height, colours.len())
}

fn mean(runs: &[RunOutcome], row: Row, q: usize) -> f64 {
    let values: Vec<f64> = runs
        .iter()
        .filter(|r| r.row == row)
        .map(|r| (QUANTITIES[q].value)(&r.summary))
        .collect();
    Stat::of(&values).expect("runs").mean
}

#[test]
fn table2_with_a_tiny_budget_writes_the_table_the_csvs_and_the_figures() {
    let out = tempfile::tempdir().expect("temp dir");
    let table = table(2, 2.0);
    let runs = run(&table, out.path(), 2);
    assert_eq!(runs.len(), 6);
    for r in &runs {
        assert!(r.summary.minutes > 0.0 && r.summary.minutes <= 2.0, "{r:?}");
        assert!(r.summary.fitness_evaluations >= 3, "{r:?}");
        assert!(r.summary.initial_speed >= 0.0 && r.summary.speed_after_powell >= 0.0);
        assert!(r.dir.join("evaluations.csv").exists() && r.dir.join("summary.toml").exists());
        // Only the first seed keeps its telemetry.
        assert_eq!(r.dir.join("telemetry.csv").exists(), r.seed == 1, "{r:?}");
    }
    // The symmetric robot has 12 free parameters; after the shoulder fails, the asymmetric
    // vector without the dead module's two: 21 - 2.
    for r in &runs {
        let expected = if r.row == Row::Failure { 19 } else { 12 };
        assert_eq!(r.summary.parameters, expected, "{r:?}");
    }
    // The failure row counts from the first evaluation on the damaged body, after 4 s (the one
    // under way at the failure is dropped).
    for r in runs.iter().filter(|r| r.row == Row::Failure) {
        assert!(r.evaluations[r.segment_start].started as f64 * 0.01 >= 4.0);
    }
    // The robot file's gait walks; a random one barely does; the failure slows the gait down.
    let random = mean(&runs, Row::Random, 0);
    let evolved = mean(&runs, Row::Evolved, 0);
    let failed = mean(&runs, Row::Failure, 0);
    assert!(evolved > 2.0 * random, "evolved {evolved}, random {random}");
    assert!(failed < evolved, "failure {failed}, evolved {evolved}");

    let md = std::fs::read_to_string(out.path().join("table2.md")).expect("table2.md");
    assert!(md.contains("| Random | ours, 2 runs |"), "{md}");
    assert!(md.contains("| Evolved gait w/ failure | paper, 10 runs | 0.22 (0.06)"));
    // Every cell of ours is the mean of runs.csv's column.
    let csv = std::fs::read_to_string(out.path().join("table2.csv")).expect("table2.csv");
    assert_eq!(csv.lines().count(), 1 + 3 * QUANTITIES.len() * 2, "{csv}");
    let line = format!("random,ours,initial_speed_m_s,{random},");
    assert!(csv.contains(&line), "{line} in {csv}");
    let runs_csv = std::fs::read_to_string(out.path().join("runs.csv")).expect("runs.csv");
    assert_eq!(runs_csv.lines().count(), 7, "{runs_csv}");
    let copy = std::fs::read_to_string(out.path().join("table2.toml")).expect("table2.toml");
    assert!(
        copy.contains("seeds = 2") && copy.contains("minutes = 2.0"),
        "{copy}"
    );

    for figure in [
        "fig4-cpg",
        "fig5-optimum",
        "fig5-best",
        "fig6-parameters",
        "fig6-fitness",
    ] {
        let (w, h, colours) = png_stats(&out.path().join(format!("{figure}.png")));
        assert_eq!((w, h), (900, 560), "{figure}");
        assert!(colours > 4, "{figure}.png has lines: {colours} colours");
        let svg = std::fs::read_to_string(out.path().join(format!("{figure}.svg"))).expect("svg");
        assert!(
            svg.contains("<svg") && svg.contains("Fig. "),
            "{figure}.svg"
        );
    }
    let fig4 = std::fs::read_to_string(out.path().join("fig4-cpg.svg")).expect("svg");
    assert!(
        fig4.contains("shoulder.x") && fig4.contains("hand-m.x"),
        "one line per module"
    );

    // A second table into the same directory is refused before anything is overwritten.
    let e = run_table2(
        &table,
        out.path(),
        &Executor::local(2),
        false,
        &indicatif::ProgressBar::hidden(),
    )
    .expect_err("the directory holds a table");
    assert!(matches!(e, Table2Error::Exists(_)), "{e}");
    assert_eq!(
        std::fs::read_to_string(out.path().join("table2.md")).expect("table2.md"),
        md
    );

    // Resuming the finished table runs nothing again (every run directory holds its shard,
    // untouched) and writes the same table; resuming with another table is refused.
    let shard = |r: &RunOutcome| r.dir.join(launch::experiment::table2::work::COMPLETE);
    let times: Vec<_> = runs
        .iter()
        .map(|r| {
            std::fs::metadata(shard(r))
                .and_then(|m| m.modified())
                .expect("shard")
        })
        .collect();
    // What --resume keeps, and what the command's closing line leaves out of this sitting.
    let kept = launch::experiment::table2::finished_runs(out.path()).expect("finished runs");
    let all: Vec<_> = runs.iter().map(|r| (r.row, r.seed)).collect();
    assert_eq!(kept, all);
    let empty = tempfile::tempdir().expect("dir");
    assert!(
        launch::experiment::table2::finished_runs(empty.path())
            .expect("no table")
            .is_empty()
    );
    let again = run_table2(
        &table,
        out.path(),
        &Executor::local(2),
        true,
        &indicatif::ProgressBar::hidden(),
    )
    .expect("resumed");
    assert_eq!(again, runs);
    for (r, t) in runs.iter().zip(&times) {
        let now = std::fs::metadata(shard(r)).and_then(|m| m.modified());
        assert_eq!(now.expect("shard"), *t, "{} ran again", r.dir.display());
    }
    assert_eq!(
        std::fs::read_to_string(out.path().join("runs.csv")).expect("runs.csv"),
        runs_csv
    );
    let other = self::table(3, 2.0);
    let e = run_table2(
        &other,
        out.path(),
        &Executor::local(2),
        true,
        &indicatif::ProgressBar::hidden(),
    )
    .expect_err("another table");
    assert!(matches!(e, Table2Error::Differs { .. }), "{e}");
}

#[test]
fn the_table_is_the_same_on_one_thread_as_on_three() {
    let table = table(1, 1.5);
    let (a, b) = (
        tempfile::tempdir().expect("dir"),
        tempfile::tempdir().expect("dir"),
    );
    let one = run(&table, a.path(), 1);
    let three = run(&table, b.path(), 3);
    assert_eq!(one.len(), 3);
    for (x, y) in one.iter().zip(&three) {
        assert_eq!((x.row, x.seed), (y.row, y.seed));
        assert_eq!(x.summary, y.summary);
        assert_eq!(x.evaluations, y.evaluations);
    }
}

fn write_file(dir: &Path, body: &str) -> PathBuf {
    let robot = repo().join("robots/eleven.toml");
    let path = dir.join("table2.toml");
    let text = format!("robot = {:?}\n{body}", robot.display().to_string());
    std::fs::write(&path, text).expect("write");
    path
}

#[test]
fn a_bad_table2_file_is_refused_with_the_field_named() {
    let dir = tempfile::tempdir().expect("dir");
    let cases = [
        ("fail = \"shoulder\"\nspeed = 1\n", "speed"),
        ("fail = \"nope\"\n", "fail"),
        ("fail = \"head\"\n", "fail"),
        ("fail = \"root\"\n", "fail"),
        ("fail = \"shoulder\"\nseeds = 0\n", "seeds"),
        ("fail = \"shoulder\"\nminutes = -1.0\n", "minutes"),
        (
            "fail = \"shoulder\"\nminutes = 1.0\nfail_at = 60.0\n",
            "fail_at",
        ),
        (
            "fail = \"shoulder\"\ntrajectory_window = 0.0\n",
            "trajectory_window",
        ),
        ("seeds = 3\n", "fail"),
    ];
    for (body, field) in cases {
        let path = write_file(dir.path(), body);
        let e = Table2::load(&path).expect_err(body);
        let message = e.to_string();
        assert!(message.contains(field), "{body}: {message}");
        assert!(
            matches!(e, Table2Error::Field { .. } | Table2Error::Syntax { .. }),
            "{body}: {e:?}"
        );
    }
    // The executor's options are checked too, the field named.
    let slurm = "fail = \"shoulder\"\nexecutor = \"slurm\"\n[slurm]\n";
    let e = Table2::load(&write_file(
        dir.path(),
        &format!("{slurm}cpus_per_task = 0\n"),
    ))
    .expect_err("no CPU");
    assert!(e.to_string().contains("'slurm.cpus_per_task'"), "{e}");
    let e = Table2::load(&write_file(dir.path(), &format!("{slurm}queue = \"x\"\n")))
        .expect_err("unknown field");
    assert!(e.to_string().contains("queue"), "{e}");
    let ok = Table2::load(&write_file(dir.path(), "fail = \"shoulder\"\n")).expect("valid");
    let e = ok.with(Some(0), None).expect_err("no seeds");
    assert!(e.to_string().contains("'seeds'"), "{e}");
}

#[test]
fn yamor_experiment_table2_prints_the_table_beside_the_papers() {
    let out = tempfile::tempdir().expect("dir");
    let result = Command::new(env!("CARGO_BIN_EXE_yamor"))
        .args([
            "experiment",
            "table2",
            "--seeds",
            "1",
            "--minutes",
            "1",
            "--out",
        ])
        .arg(out.path())
        .current_dir(repo())
        .env("YAMOR_LOG", "warn")
        .output()
        .expect("yamor runs");
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(
        result.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&result.stderr)
    );
    assert!(
        stdout.contains("| Random | paper, 10 runs | 0.14 (0.08)"),
        "{stdout}"
    );
    assert!(stdout.contains("3 runs on"), "{stdout}");
    assert!(out.path().join("fig5-optimum.svg").exists());
}
