//! Table II: mean and standard deviation of each quantity over a row's runs, beside the paper's;
//! as markdown (`table2.md`) and CSV (`table2.csv`, and `runs.csv` with every run).

use super::Table2Error;
use super::paper::{PaperCell, paper_row};
use super::run::RunOutcome;
use super::spec::{Row, Table2};
use master_node::setup::OptimizationSummary;
use std::fmt::Write as _;
use std::path::Path;

/// A column of Table II.
pub struct Quantity {
    /// File-safe name.
    pub name: &'static str,
    /// The paper's column title, with unit.
    pub title: &'static str,
    /// Decimals shown in the markdown table.
    pub decimals: usize,
    /// Its value in a run.
    pub value: fn(&OptimizationSummary) -> f64,
}

/// The columns, in the paper's order.
pub const QUANTITIES: [Quantity; 5] = [
    Quantity {
        name: "initial_speed_m_s",
        title: "Initial speed (m/s)",
        decimals: 3,
        value: |s| s.initial_speed,
    },
    Quantity {
        name: "speed_after_powell_m_s",
        title: "Speed after Powell (m/s)",
        decimals: 3,
        value: |s| s.speed_after_powell,
    },
    Quantity {
        name: "minutes",
        title: "Time in minutes",
        decimals: 1,
        value: |s| s.minutes,
    },
    Quantity {
        name: "fitness_evaluations",
        title: "# fitness evaluations",
        decimals: 1,
        value: |s| s.fitness_evaluations as f64,
    },
    Quantity {
        name: "powell_iterations",
        title: "# Powell iterations",
        decimals: 2,
        value: |s| s.powell_iterations as f64,
    },
];

/// Mean and sample standard deviation (n - 1; 0 for a single value).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stat {
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation.
    pub std: f64,
    /// Number of values.
    pub n: usize,
}

impl Stat {
    /// The statistics of `values`; `None` without values.
    pub fn of(values: &[f64]) -> Option<Stat> {
        let n = values.len();
        if n == 0 {
            return None;
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let var = if n > 1 {
            values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64
        } else {
            0.0
        };
        Some(Stat {
            mean,
            std: var.sqrt(),
            n,
        })
    }
}

/// The runs of `row`.
pub fn runs_of(runs: &[RunOutcome], row: Row) -> impl Iterator<Item = &RunOutcome> {
    runs.iter().filter(move |r| r.row == row)
}

/// The statistics of `quantity` over the runs of `row`.
pub fn stat(runs: &[RunOutcome], row: Row, quantity: &Quantity) -> Option<Stat> {
    let values: Vec<f64> = runs_of(runs, row)
        .map(|r| (quantity.value)(&r.summary))
        .collect();
    Stat::of(&values)
}

fn ours_cell(stat: Option<Stat>, decimals: usize) -> String {
    match stat {
        Some(s) => format!("{:.*} ({:.*})", decimals, s.mean, decimals, s.std),
        None => "no run".into(),
    }
}

fn paper_cell(cell: PaperCell, decimals: usize) -> String {
    let std = format!("({:.2})", cell.std);
    match cell.mean {
        Some(m) if cell.approximate => format!("≈{m:.0} {std}"),
        Some(m) => format!("{m:.*} {std}", decimals.min(2)),
        None => format!("? {std}"),
    }
}

/// The table in the paper's layout: a row of ours and a row of the paper's per scenario, each
/// cell "mean (standard deviation)".
pub fn markdown_table(runs: &[RunOutcome]) -> String {
    let mut t = String::from("| Scenario | Source |");
    for q in &QUANTITIES {
        let _ = write!(t, " {} |", q.title);
    }
    t.push_str("\n|---|---|");
    for _ in &QUANTITIES {
        t.push_str("---|");
    }
    t.push('\n');
    for row in Row::ALL {
        let n = runs_of(runs, row).count();
        let _ = write!(t, "| {} | ours, {n} runs |", row.title());
        for q in &QUANTITIES {
            let _ = write!(t, " {} |", ours_cell(stat(runs, row, q), q.decimals));
        }
        let _ = write!(t, "\n| {} | paper, 10 runs |", row.title());
        for (q, cell) in QUANTITIES.iter().zip(paper_row(row)) {
            let _ = write!(t, " {} |", paper_cell(cell, q.decimals));
        }
        t.push('\n');
    }
    t
}

fn csv_error(path: &Path) -> impl Fn(csv::Error) -> Table2Error + '_ {
    move |e| Table2Error::Write {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| v.to_string())
}

/// Writes `table2.csv`: per scenario, source and quantity, the mean, the standard deviation and
/// the number of runs (the paper's unknown means are empty).
pub fn write_table_csv(runs: &[RunOutcome], dir: &Path) -> Result<(), Table2Error> {
    let path = dir.join("table2.csv");
    let mut w = csv::Writer::from_path(&path).map_err(csv_error(&path))?;
    w.write_record(["scenario", "source", "quantity", "mean", "std", "runs"])
        .map_err(csv_error(&path))?;
    for row in Row::ALL {
        for (q, paper) in QUANTITIES.iter().zip(paper_row(row)) {
            let ours = stat(runs, row, q);
            w.write_record([
                row.name(),
                "ours",
                q.name,
                &opt(ours.map(|s| s.mean)),
                &opt(ours.map(|s| s.std)),
                &ours.map_or(0, |s| s.n).to_string(),
            ])
            .map_err(csv_error(&path))?;
            w.write_record([
                row.name(),
                "paper",
                q.name,
                &opt(paper.mean),
                &paper.std.to_string(),
                "10",
            ])
            .map_err(csv_error(&path))?;
        }
    }
    w.flush().map_err(|e| Table2Error::Write {
        path: path.clone(),
        message: e.to_string(),
    })
}

/// Writes `runs.csv`: one row per run with its Table II columns.
pub fn write_runs_csv(runs: &[RunOutcome], dir: &Path) -> Result<(), Table2Error> {
    let path = dir.join("runs.csv");
    let mut w = csv::Writer::from_path(&path).map_err(csv_error(&path))?;
    let mut header = vec!["scenario", "seed"];
    header.extend(QUANTITIES.iter().map(|q| q.name));
    header.extend(["converged", "parameters", "wall_s", "run_dir"]);
    w.write_record(&header).map_err(csv_error(&path))?;
    for r in runs {
        let mut record = vec![r.row.name().to_string(), r.seed.to_string()];
        record.extend(QUANTITIES.iter().map(|q| (q.value)(&r.summary).to_string()));
        record.extend([
            r.summary.converged.to_string(),
            r.summary.parameters.to_string(),
            format!("{:.1}", r.wall),
            r.dir.display().to_string(),
        ]);
        w.write_record(&record).map_err(csv_error(&path))?;
    }
    w.flush().map_err(|e| Table2Error::Write {
        path: path.clone(),
        message: e.to_string(),
    })
}

/// The gain of a row, speed after Powell over initial speed: ours (ratio of the means) and the
/// paper's.
pub fn gains(runs: &[RunOutcome], row: Row) -> (Option<f64>, f64) {
    let paper = paper_row(row);
    let paper_gain = paper[1].mean.unwrap_or(f64::NAN) / paper[0].mean.unwrap_or(f64::NAN);
    let ours = stat(runs, row, &QUANTITIES[0])
        .zip(stat(runs, row, &QUANTITIES[1]))
        .map(|(a, b)| b.mean / a.mean);
    (ours, paper_gain)
}

/// Writes `table2.md`: the setup, the table, the gains, the runs that failed, the plots.
pub fn write_report(
    table: &Table2,
    runs: &[RunOutcome],
    failures: &[String],
    dir: &Path,
) -> Result<(), Table2Error> {
    let f = &table.file;
    let mut md = format!(
        "# Table II: performance of the online optimisation, robot '{}'\n\n\
         Each scenario ran {} seeds (1 to {}), in one process each, for at most {} simulated \
         minutes; a run ends when Powell's method stops. The evolved gait is the robot file's. \
         The failure row kills module '{}' at {} s (its servo: {:?}); its columns count from the \
         failure on (the first evaluation on the damaged body). Each cell is the mean and, in \
         parentheses, the sample standard deviation. The paper's cells marked ? lost their mean \
         in the PDF extraction; ≈60 is the text's \"one hour\".\n\n",
        table.robot.name, f.seeds, f.seeds, f.minutes, f.fail, f.fail_at, f.policy
    );
    md.push_str(&markdown_table(runs));
    md.push_str("\nGain (speed after Powell / initial speed, ratio of the means):\n\n");
    for row in Row::ALL {
        let (ours, paper) = gains(runs, row);
        let ours = ours.map_or("no run".into(), |g| format!("{g:.2}"));
        let _ = writeln!(md, "- {}: ours {ours}, paper {paper:.2}", row.title());
    }
    let converged: Vec<String> = Row::ALL
        .iter()
        .map(|&row| {
            let all = runs_of(runs, row).count();
            let done = runs_of(runs, row).filter(|r| r.summary.converged).count();
            format!("{}: {done} of {all}", row.title())
        })
        .collect();
    let _ = writeln!(
        md,
        "\nRuns in which Powell's method stopped before the time was up: {}.",
        converged.join("; ")
    );
    if !failures.is_empty() {
        md.push_str("\nRuns that failed (not in the table):\n\n");
        for f in failures {
            let _ = writeln!(md, "- {f}");
        }
    }
    md.push_str(
        "\nFiles: `table2.csv` (this table), `runs.csv` (every run), `<scenario>/seed-<n>/` \
         (every run's directory: `yamor view`, `yamor render`). Plots, each as `.svg` and `.png` \
         (the same labelled picture):\n\n\
         - `fig5-optimum`: the current optimum after each Powell iteration against simulated \
           minutes, every run from a random start (the first point is the initial speed, the last \
           the speed after Powell). Dashed: the mean initial speed (red), the mean current \
           optimum after two iterations (blue, runs that completed two) and the mean speed of the \
           evolved gait (green, the evolved row's initial speed). `fig5-best`: the same with the \
           best fitness of any evaluation so far, which never drops.\n\
         - `fig6-parameters` and `fig6-fitness`: one run from a random start (seed 1): every CPG \
           parameter over simulated minutes, and the current (thin) and best (bold) fitness.\n\
         - `fig4-cpg`: the oscillators' states x of the same run over its first seconds, one \
           line per module, offset downwards in the robot's order; the grey verticals are the \
           gait changes (a new gait sent).\n",
    );
    let path = dir.join("table2.md");
    std::fs::write(&path, md).map_err(|e| Table2Error::Write {
        path,
        message: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sample_standard_deviation_of_known_values_is_exact() {
        let s = Stat::of(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]).unwrap();
        assert_eq!(s.mean, 5.0);
        assert!((s.std - (32.0f64 / 7.0).sqrt()).abs() < 1e-12);
        assert_eq!(Stat::of(&[3.0]).unwrap().std, 0.0);
        assert!(Stat::of(&[]).is_none());
    }

    #[test]
    fn the_papers_gains_follow_from_its_speeds() {
        let (ours, paper) = gains(&[], Row::Random);
        assert!(ours.is_none());
        assert!((paper - 0.38 / 0.14).abs() < 1e-12);
        assert!((gains(&[], Row::Failure).1 - 0.38 / 0.22).abs() < 1e-12);
    }

    #[test]
    fn the_table_has_a_row_of_ours_and_of_the_papers_per_scenario() {
        let t = markdown_table(&[]);
        assert_eq!(t.lines().count(), 2 + 2 * Row::ALL.len());
        assert!(t.contains("| Random | paper, 10 runs | 0.14 (0.08) | 0.38 (0.07) | 44.0 (19.13)"));
        assert!(t.contains("| Evolved gait | paper, 10 runs | 0.37 (0.03) | 0.44 (0.03) | ≈60"));
        assert!(t.contains("? (219.82)"));
    }
}
