//! The comparison's outputs: `runs.csv` (every run), `learners.csv` (every robot, row, learner
//! and column: mean, standard deviation, runs), `learners.md` (the tables and what they say) and
//! `fig5-<robot>-<learner>` (Fig. 5 of every learner).

use super::metrics::{NEAR_FINAL, STUCK_BELOW, minutes_to, stuck_share};
use super::spec::Learners;
use super::{CellRuns, LearnersError};
use crate::experiment::table2::figures::{Fig5Line, fig5};
use crate::experiment::table2::table::{QUANTITIES, Stat};
use crate::experiment::table2::{Row, RunOutcome};
use protocol::scenario::LearnerKind;
use std::fmt::Write as _;
use std::path::Path;

/// A column of the comparison: Table II's five, then the comparison's own.
struct Column {
    name: &'static str,
    title: &'static str,
    decimals: usize,
    /// Its statistics over a group's runs; `best` is the best final speed of the robot and row.
    stat: fn(&[&RunOutcome], f64) -> Option<Stat>,
}

fn of_runs(runs: &[&RunOutcome], value: impl Fn(&RunOutcome) -> Option<f64>) -> Option<Stat> {
    let values: Vec<f64> = runs.iter().filter_map(|r| value(r)).collect();
    Stat::of(&values)
}

const EXTRA: [Column; 3] = [
    Column {
        name: "worst_speed_after_m_s",
        title: "Worst run's speed after (m/s)",
        decimals: 3,
        stat: |runs, _| {
            let worst = runs
                .iter()
                .map(|r| r.summary.speed_after_powell)
                .reduce(f64::min)?;
            Stat::of(&[worst])
        },
    },
    Column {
        name: "minutes_to_90_percent",
        title: "Minutes to 90 % of the final speed",
        decimals: 1,
        stat: |runs, _| of_runs(runs, |r| minutes_to(r, NEAR_FINAL)),
    },
    Column {
        name: "stuck_share",
        title: "Share stuck below half the best",
        decimals: 2,
        stat: |runs, best| stuck_share(runs, best).and_then(|s| Stat::of(&[s])),
    },
];

/// The runs of `row` in every cell of `robot` with `learner`.
fn group<'a>(
    learners: &Learners,
    runs: &'a CellRuns,
    robot: &str,
    learner: LearnerKind,
    row: Row,
) -> Vec<&'a RunOutcome> {
    learners
        .cells
        .iter()
        .zip(runs)
        .filter(|(c, _)| c.robot == robot && c.learner == learner)
        .flat_map(|(_, r)| r.iter().filter(|r| r.row == row))
        .collect()
}

/// The best final speed of any run of `robot` and `row`, m/s (any learner).
fn best_of(learners: &Learners, runs: &CellRuns, robot: &str, row: Row) -> f64 {
    learners
        .file
        .learners
        .iter()
        .flat_map(|&l| group(learners, runs, robot, l, row))
        .map(|r| r.summary.speed_after_powell)
        .fold(f64::NAN, f64::max)
}

/// Every statistic of one group: Table II's five, then the extra columns.
fn stats(runs: &[&RunOutcome], best: f64) -> Vec<(&'static str, usize, Option<Stat>)> {
    let mut out: Vec<(&'static str, usize, Option<Stat>)> = QUANTITIES
        .iter()
        .map(|q| {
            (
                q.name,
                q.decimals,
                of_runs(runs, |r| Some((q.value)(&r.summary))),
            )
        })
        .collect();
    out.extend(
        EXTRA
            .iter()
            .map(|c| (c.name, c.decimals, (c.stat)(runs, best))),
    );
    out
}

fn cell(stat: Option<Stat>, decimals: usize) -> String {
    match stat {
        Some(s) if s.n > 1 => format!("{:.*} ({:.*})", decimals, s.mean, decimals, s.std),
        Some(s) => format!("{:.*}", decimals, s.mean),
        None => "-".into(),
    }
}

/// The comparison's table for `robot`: a line per row and learner, each cell "mean (standard
/// deviation)" (single values, such as the worst run, without one).
pub fn markdown_table(learners: &Learners, runs: &CellRuns, robot: &str) -> String {
    let mut t = String::from("| Scenario | Learner | Runs |");
    for q in &QUANTITIES {
        let title = q.title.replace("Powell", "learning");
        let _ = write!(t, " {title} |");
    }
    for c in &EXTRA {
        let _ = write!(t, " {} |", c.title);
    }
    t.push_str("\n|---|---|---|");
    for _ in 0..QUANTITIES.len() + EXTRA.len() {
        t.push_str("---|");
    }
    t.push('\n');
    for &row in &learners.file.rows {
        let best = best_of(learners, runs, robot, row);
        for &learner in &learners.file.learners {
            let group = group(learners, runs, robot, learner, row);
            let _ = write!(
                t,
                "| {} | {} | {} |",
                row.title(),
                learner.name(),
                group.len()
            );
            for (_, decimals, stat) in stats(&group, best) {
                let _ = write!(t, " {} |", cell(stat, decimals));
            }
            t.push('\n');
        }
    }
    t
}

fn csv_error(path: &Path) -> impl Fn(csv::Error) -> LearnersError + '_ {
    move |e| LearnersError::Write {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

fn flush(mut w: csv::Writer<std::fs::File>, path: &Path) -> Result<(), LearnersError> {
    w.flush().map_err(|e| LearnersError::Write {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// Writes `runs.csv`: one line per run with its robot, learner, Table II's columns and the
/// minutes to 90 % of its final speed.
pub fn write_runs_csv(
    learners: &Learners,
    runs: &CellRuns,
    dir: &Path,
) -> Result<(), LearnersError> {
    let path = dir.join("runs.csv");
    let mut w = csv::Writer::from_path(&path).map_err(csv_error(&path))?;
    let mut header = vec!["robot", "learner", "scenario", "seed"];
    header.extend(QUANTITIES.iter().map(|q| q.name));
    header.extend([
        "minutes_to_90_percent",
        "converged",
        "parameters",
        "wall_s",
        "run_dir",
    ]);
    w.write_record(&header).map_err(csv_error(&path))?;
    for (c, cell_runs) in learners.cells.iter().zip(runs) {
        for r in cell_runs {
            let mut record = vec![
                c.robot.clone(),
                c.learner.name().to_string(),
                r.row.name().to_string(),
                r.seed.to_string(),
            ];
            record.extend(QUANTITIES.iter().map(|q| (q.value)(&r.summary).to_string()));
            record.extend([
                minutes_to(r, NEAR_FINAL).map_or(String::new(), |m| m.to_string()),
                r.summary.converged.to_string(),
                r.summary.parameters.to_string(),
                format!("{:.1}", r.wall),
                r.dir.display().to_string(),
            ]);
            w.write_record(&record).map_err(csv_error(&path))?;
        }
    }
    flush(w, &path)
}

/// Writes `learners.csv`: per robot, row, learner and column the mean, the standard deviation
/// and the number of values.
pub fn write_learners_csv(
    learners: &Learners,
    runs: &CellRuns,
    dir: &Path,
) -> Result<(), LearnersError> {
    let path = dir.join("learners.csv");
    let mut w = csv::Writer::from_path(&path).map_err(csv_error(&path))?;
    w.write_record([
        "robot", "scenario", "learner", "quantity", "mean", "std", "n",
    ])
    .map_err(csv_error(&path))?;
    for robot in learners.file.robots.iter().map(|r| r.name.as_str()) {
        for &row in &learners.file.rows {
            let best = best_of(learners, runs, robot, row);
            for &learner in &learners.file.learners {
                let group = group(learners, runs, robot, learner, row);
                for (name, _, stat) in stats(&group, best) {
                    let (mean, std, n) = stat.map_or((String::new(), String::new(), 0), |s| {
                        (s.mean.to_string(), s.std.to_string(), s.n)
                    });
                    w.write_record([
                        robot,
                        row.name(),
                        learner.name(),
                        name,
                        &mean,
                        &std,
                        &n.to_string(),
                    ])
                    .map_err(csv_error(&path))?;
                }
            }
        }
    }
    flush(w, &path)
}

/// Writes `learners.md`: the design, a table per robot, the runs that failed or are missing,
/// the files.
pub fn write_report(
    learners: &Learners,
    runs: &CellRuns,
    (failures, pending): (&[String], usize),
    dir: &Path,
) -> Result<(), LearnersError> {
    let f = &learners.file;
    let names: Vec<&str> = f.learners.iter().map(|l| l.name()).collect();
    let rows: Vec<&str> = f.rows.iter().map(|r| r.name()).collect();
    let mut md = format!(
        "# Online learners compared on Table II's rows\n\n\
         Learners: {}. Rows: {}. Every robot, row and learner ran {} seeds (1 to {}), in one \
         process each, for at most {} simulated minutes (a run ends earlier when its learner \
         stops). The failure row kills the robot's `fail` module at {} s (its servo: {:?}). \
         Each cell is the mean and, in parentheses, the sample standard deviation. \"Speed \
         after learning\" is the incumbent's speed at the end (a mean of its latest \
         evaluations); minutes to 90 % count from the first evaluation until the incumbent \
         first reached {:.0} % of the run's final speed (resolution: one iteration or \
         generation); a run is stuck when its final speed is below {:.0} % of the best final \
         speed of any run of the same robot and row.\n",
        names.join(", "),
        rows.join(", "),
        f.seeds,
        f.seeds,
        f.minutes,
        f.fail_at,
        f.policy,
        NEAR_FINAL * 100.0,
        STUCK_BELOW * 100.0,
    );
    for robot in &f.robots {
        let _ = write!(
            md,
            "\n## {} ({}, failure: {})\n\n",
            robot.name,
            robot.robot.display(),
            robot.fail
        );
        md.push_str(&markdown_table(learners, runs, &robot.name));
    }
    if pending > 0 {
        let _ = writeln!(
            md,
            "\n{pending} runs are not complete yet (not in the tables)."
        );
    }
    if !failures.is_empty() {
        md.push_str("\nRuns that failed (not in the tables):\n\n");
        for f in failures {
            let _ = writeln!(md, "- {f}");
        }
    }
    md.push_str(
        "\nFiles: `learners.csv` (these tables), `runs.csv` (every run), \
         `<robot>-<learner>/<scenario>/seed-<n>/` (every run's directory). Plots, each as `.svg` \
         and `.png`: `fig5-<robot>-<learner>`, Fig. 5 of every learner: the incumbent's speed \
         after each iteration or generation of every run from a random start.\n",
    );
    let path = dir.join("learners.md");
    std::fs::write(&path, md).map_err(|e| LearnersError::Write {
        path,
        message: e.to_string(),
    })
}

/// Writes Fig. 5 of every cell: `fig5-<robot>-<learner>`.
pub fn write_plots(learners: &Learners, runs: &CellRuns, dir: &Path) -> Result<(), LearnersError> {
    for (c, cell_runs) in learners.cells.iter().zip(runs) {
        let mut plot = fig5(cell_runs, Fig5Line::CurrentOptimum);
        plot.title = format!(
            "Fig. 5 with {}: the incumbent after each iteration, {} from a random start",
            c.learner.name(),
            c.robot
        );
        plot.write(dir, &format!("fig5-{}", c.name))?;
    }
    Ok(())
}
