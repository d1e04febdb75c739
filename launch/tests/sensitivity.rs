//! `yamor experiment sensitivity`: the file resolves to its grid, bad files are refused with the
//! field named, every cell runs under its own world, a resumed grid skips its finished runs,
//! and the CSVs, the report and the heatmaps are written. Tiny budgets: 2 x 1 cells, one seed,
//! one or two simulated minutes.

use launch::executor::Executor;
use launch::experiment::sensitivity::{Sensitivity, SensitivityError, run_sensitivity};
use launch::experiment::table2::Row;
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace")
        .to_path_buf()
}

/// A sensitivity file in `dir` on eleven: `body` after the robot and the failed module.
fn write_file(dir: &Path, body: &str) -> PathBuf {
    let robot = repo().join("robots/eleven.toml");
    let path = dir.join("grid.toml");
    let text = format!(
        "robot = {:?}\nfail = \"shoulder\"\n{body}",
        robot.display().to_string()
    );
    std::fs::write(&path, text).expect("written");
    path
}

fn load(dir: &Path, body: &str) -> Result<Sensitivity, SensitivityError> {
    Sensitivity::load(&write_file(dir, body))
}

fn run(
    grid: &Sensitivity,
    out: &Path,
    resume: bool,
) -> Result<Vec<Vec<launch::experiment::table2::RunOutcome>>, SensitivityError> {
    run_sensitivity(
        grid,
        out,
        &Executor::local(2),
        (resume, false),
        &indicatif::ProgressBar::hidden(),
    )
}

/// The stall torque a run directory's `world.toml` records, N m.
fn recorded_stall_torque(run: &Path) -> f64 {
    let text = std::fs::read_to_string(run.join("world.toml")).expect("world.toml");
    let world: toml::Table = toml::from_str(&text).expect("world.toml parses");
    world["servo"]["stall_torque"]
        .as_float()
        .expect("stall_torque recorded")
}

/// Width, height and number of distinct colours of a PNG.
fn png_stats(path: &Path) -> (u32, u32, usize) {
    let file = std::fs::File::open(path).expect("png");
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .expect("png header");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("png frame");
    let colours: std::collections::HashSet<&[u8]> = buf[..info.buffer_size()].chunks(3).collect();
    (info.width, info.height, colours.len())
}

#[test]
fn the_repository_file_is_the_default_grid_stall_torque_by_friction_of_two_rows() {
    let grid = Sensitivity::load(&repo().join("experiments/sensitivity.toml")).expect("valid");
    assert_eq!(grid.file.rows, vec![Row::Random, Row::Failure]);
    assert_eq!(grid.axes.len(), 2);
    assert_eq!(grid.axes[0].values, vec![0.73, 1.1, 1.5, 3.0]);
    assert_eq!(grid.axes[1].values, vec![0.5, 1.0, 1.5]);
    assert_eq!(grid.cells.len(), 12);
    // Every cell's Table II runs under the cell's world: its stall torque and friction, the
    // rest the defaults.
    for cell in &grid.cells {
        let world = cell.table.file.world.clone().expect("a cell has a world");
        assert_eq!(
            world.servo.and_then(|s| s.stall_torque),
            Some(cell.values[0])
        );
        assert_eq!(world.friction, Some(cell.values[1]));
        assert_eq!(world.gravity, None);
        let scenario = cell.table.scenario(Row::Random, 1).expect("scenario");
        assert_eq!(scenario.world().friction, Some(cell.values[1]));
    }
    assert_eq!(grid.cells[1].name, "stall_torque-0.73_friction-1");
    let quick = grid.with(Some(1), Some(2.0)).expect("overrides are valid");
    assert_eq!((quick.file.seeds, quick.file.minutes), (1, 2.0));
    assert!(quick.cells.iter().all(|c| c.table.file.minutes == 2.0));
}

#[test]
fn a_bad_sensitivity_file_is_refused_with_the_field_named() {
    let dir = tempfile::tempdir().expect("temp dir");
    let axis = "[[axis]]\nfield = \"friction\"\nvalues = [0.5, 1.0]\n";
    for (body, named) in [
        (format!("seeds = 0\n{axis}"), "field 'seeds'"),
        (format!("minutes = 0.0\n{axis}"), "field 'minutes'"),
        (format!("rows = []\n{axis}"), "field 'rows'"),
        (
            format!("rows = [\"random\", \"random\"]\n{axis}"),
            "field 'rows'",
        ),
        (format!("rows = [\"sideways\"]\n{axis}"), "sideways"),
        (format!("fail_at = 9999.0\n{axis}"), "field 'fail_at'"),
        (format!("colour = 3\n{axis}"), "colour"),
        (String::new(), "axis"),
        (
            "[[axis]]\nfield = \"stall_torque\"\nvalues = [1.0]\n".into(),
            "field 'axis.field'",
        ),
        (
            format!("{axis}[[axis]]\nfield = \"world.friction\"\nvalues = [2.0]\n"),
            "field 'axis.field'",
        ),
        (
            "[[axis]]\nfield = \"friction\"\nvalues = []\n".into(),
            "field 'axis.values'",
        ),
        (
            "[[axis]]\nfield = \"friction\"\nvalues = [1.0, 1.0]\n".into(),
            "field 'axis.values'",
        ),
        (
            "[[axis]]\nfield = \"friction\"\nvalues = [1.0, 4.0]\n".into(),
            "field 'axis.values'",
        ),
        (
            "[[axis]]\nfield = \"servo.stall_torque\"\nvalues = [0.0]\n".into(),
            "field 'axis.values'",
        ),
        (
            format!(
                "{axis}[[axis]]\nfield = \"gravity\"\nvalues = [1.0]\n[[axis]]\nfield = \"contact_hz\"\nvalues = [60.0]\n"
            ),
            "field 'axis'",
        ),
        (
            format!("[world]\nfriction = 1.0\n{axis}"),
            "field 'axis.field'",
        ),
        (
            format!("[world]\ngravity = -1.0\n{axis}"),
            "field 'world.gravity'",
        ),
    ] {
        let err = load(dir.path(), &body).expect_err(&body).to_string();
        assert!(err.contains(named), "{body}\n=> {err}\n(expected {named})");
    }
    // A bad axis value names the world field and its range.
    let err = load(
        dir.path(),
        "[[axis]]\nfield = \"friction\"\nvalues = [4.0]\n",
    )
    .expect_err("out of range")
    .to_string();
    assert!(err.contains("friction: 4 is outside [0, 3]"), "{err}");
    // An unknown field names the ones allowed.
    let err = load(dir.path(), "[[axis]]\nfield = \"mass\"\nvalues = [1.0]\n")
        .expect_err("unknown field")
        .to_string();
    assert!(
        err.contains("servo.stall_torque") && err.contains("friction"),
        "{err}"
    );
    // A module that is not the first of a limb cannot be the failed one: Table II's check.
    let path = write_file(dir.path(), axis);
    let text = std::fs::read_to_string(&path)
        .expect("read")
        .replace("fail = \"shoulder\"", "fail = \"nobody\"");
    std::fs::write(&path, text).expect("written");
    let err = Sensitivity::load(&path)
        .expect_err("no such module")
        .to_string();
    assert!(err.contains("field 'fail'"), "{err}");
}

#[test]
fn a_tiny_grid_runs_each_cell_under_its_world_and_writes_csvs_report_and_heatmaps() {
    let dir = tempfile::tempdir().expect("temp dir");
    let grid = load(
        dir.path(),
        "seeds = 1\nminutes = 1.0\n[world]\nsolver = \"fast\"\n\
         [[axis]]\nfield = \"servo.stall_torque\"\nvalues = [0.73, 3.0]\n\
         [[axis]]\nfield = \"friction\"\nvalues = [1.0]\n",
    )
    .expect("valid");
    let out = dir.path().join("out");
    let runs = run(&grid, &out, false).expect("every run ends");
    assert_eq!(runs.len(), 2);
    for (cell, cell_runs) in grid.cells.iter().zip(&runs) {
        let rows: Vec<Row> = cell_runs.iter().map(|r| r.row).collect();
        assert_eq!(rows, vec![Row::Random, Row::Failure], "{}", cell.name);
        for r in cell_runs {
            assert!(
                r.dir.starts_with(out.join(&cell.name)),
                "{}",
                r.dir.display()
            );
            // The run's own record of its world is the cell's.
            assert_eq!(
                recorded_stall_torque(&r.dir),
                cell.values[0],
                "{}",
                r.dir.display()
            );
            let scenario = std::fs::read_to_string(r.dir.join("scenario.toml")).expect("scenario");
            assert!(
                scenario.contains(&format!("stall_torque = {}", cell.values[0])),
                "{scenario}"
            );
            assert!(r.summary.minutes > 0.0 && r.summary.minutes <= 1.0, "{r:?}");
        }
    }
    let runs_csv = std::fs::read_to_string(out.join("runs.csv")).expect("runs.csv");
    assert_eq!(runs_csv.lines().count(), 1 + 4, "{runs_csv}");
    assert!(
        runs_csv.starts_with("servo_stall_torque,friction,scenario,seed,"),
        "{runs_csv}"
    );
    assert!(runs_csv.contains("\n3,1,failure,1,"), "{runs_csv}");
    let cells_csv = std::fs::read_to_string(out.join("cells.csv")).expect("cells.csv");
    assert_eq!(cells_csv.lines().count(), 1 + 4, "{cells_csv}");
    // The cell's mean of one run is that run's value.
    let strong_random = &runs[1][0];
    assert!(
        cells_csv.contains(&format!(
            "3,1,random,1,{},{},0,{}",
            usize::from(strong_random.summary.converged),
            strong_random.summary.initial_speed,
            strong_random.summary.speed_after_powell
        )),
        "{cells_csv}"
    );
    // The paper's speeds of the row close the line: after Powell, then initial.
    let first = cells_csv.lines().nth(1).expect("a cell");
    assert!(first.ends_with(",0.38,0.14"), "{cells_csv}");
    let report = std::fs::read_to_string(out.join("report.md")).expect("report.md");
    for needle in [
        "## Random",
        "## Evolved gait w/ failure",
        "| friction ↓ \\ stall_torque (N m) → | 0.73 | 3 |",
        "Speed after Powell (m/s), paper (10 runs, 60 min): 0.38 (0.07).",
        "Initial speed (m/s), paper (10 runs, 60 min): 0.22 (0.06).",
        "- stall_torque (N m), Speed after Powell (m/s): 0.73: ",
    ] {
        assert!(report.contains(needle), "{needle} in\n{report}");
    }
    for row in ["random", "failure"] {
        for quantity in ["speed_after_powell", "initial_speed"] {
            let stem = format!("{row}-{quantity}");
            let (w, h, colours) = png_stats(&out.join(format!("{stem}.png")));
            assert!(w >= 520 && h >= 300, "{stem}: {w} x {h}");
            assert!(
                colours > 4,
                "{stem}.png has cells and text: {colours} colours"
            );
            let svg = std::fs::read_to_string(out.join(format!("{stem}.svg"))).expect("svg");
            assert!(
                svg.contains("stall_torque (N m)") && svg.contains("paper 0."),
                "{stem}.svg"
            );
        }
    }
}

#[test]
fn a_resumed_grid_runs_only_what_is_missing_and_refuses_another_grid() {
    let dir = tempfile::tempdir().expect("temp dir");
    let body = "seeds = 1\nminutes = 1.0\nrows = [\"random\"]\n[world]\nsolver = \"fast\"\n\
                [[axis]]\nfield = \"friction\"\nvalues = [0.5, 1.5]\n";
    let grid = load(dir.path(), body).expect("valid");
    let out = dir.path().join("out");
    let first = run(&grid, &out, false).expect("every run ends");
    // A second start into the same directory is refused unless resumed.
    let err = run(&grid, &out, false).expect_err("exists");
    assert!(matches!(err, SensitivityError::Exists(_)), "{err}");
    // The first cell's run is finished (a marker stays in its directory); the second's is as a
    // killed run leaves it: no shard.
    let kept = first[0][0].dir.clone();
    std::fs::write(kept.join("marker"), "kept").expect("marker");
    let redone = first[1][0].dir.clone();
    std::fs::remove_file(redone.join("result.postcard")).expect("shard");
    std::fs::write(redone.join("marker"), "stale").expect("marker");
    // The outputs so far, running nothing: the incomplete run is left out and counted.
    let so_far = run_sensitivity(
        &grid,
        &out,
        &Executor::local(2),
        (true, true),
        &indicatif::ProgressBar::hidden(),
    )
    .expect("the outputs so far");
    assert_eq!(so_far.iter().map(Vec::len).collect::<Vec<_>>(), vec![1, 0]);
    assert!(
        !redone.join("result.postcard").exists(),
        "--report-only ran a run"
    );
    let report = std::fs::read_to_string(out.join("report.md")).expect("report.md");
    assert!(report.contains("1 runs are not complete yet"), "{report}");
    let runs_csv = std::fs::read_to_string(out.join("runs.csv")).expect("runs.csv");
    assert_eq!(runs_csv.lines().count(), 2, "{runs_csv}");
    let again = run(&grid, &out, true).expect("resumed");
    assert!(
        kept.join("marker").exists(),
        "the finished run was run again"
    );
    assert!(
        !redone.join("marker").exists(),
        "the unfinished run was not started afresh"
    );
    assert!(redone.join("result.postcard").exists());
    // Deterministic: the run done again measured what it measured the first time.
    assert_eq!(again[1][0].summary, first[1][0].summary);
    assert_eq!(again[0][0].summary, first[0][0].summary);
    // Another grid cannot resume this one.
    let other = load(dir.path(), &body.replace("[0.5, 1.5]", "[0.5, 1.0]")).expect("valid");
    let err = run(&other, &out, true).expect_err("differs");
    assert!(matches!(err, SensitivityError::Differs { .. }), "{err}");
    let empty = dir.path().join("empty");
    let err = run(&grid, &empty, true).expect_err("nothing to resume");
    assert!(matches!(err, SensitivityError::NothingToResume(_)), "{err}");
}

#[test]
fn a_stronger_servo_walks_a_random_gait_faster() {
    // The same random gait (seed 1) on the paper solver: a 0.73 N m servo saturates on eleven's
    // limbs, a 3 N m one follows the CPG's amplitude, so the robot goes further per period.
    let dir = tempfile::tempdir().expect("temp dir");
    let grid = load(
        dir.path(),
        "seeds = 1\nminutes = 2.0\nrows = [\"random\"]\n\
         [[axis]]\nfield = \"servo.stall_torque\"\nvalues = [0.73, 3.0]\n",
    )
    .expect("valid");
    let runs = run(&grid, &dir.path().join("out"), false).expect("every run ends");
    let (weak, strong) = (&runs[0][0].summary, &runs[1][0].summary);
    assert!(
        strong.initial_speed > weak.initial_speed,
        "3 N m: {strong:?}\n0.73 N m: {weak:?}"
    );
}
