//! The grid's results: `runs.csv` (one line per run), `cells.csv` (per cell and row: mean and
//! standard deviation of each Table II column, beside the paper's) and `report.md` (a grid table
//! per row and quantity, and the mean along each axis).

use super::spec::Sensitivity;
use super::{GridRuns, SensitivityError};
use crate::experiment::table2::paper::paper_row;
use crate::experiment::table2::table::{QUANTITIES, Quantity, Stat, runs_of, stat};
use crate::experiment::table2::{Row, RunOutcome};
use std::fmt::Write as _;
use std::path::Path;

/// The quantities the heatmaps and the report's grids show: the initial speed and the speed
/// after Powell (indices into [`QUANTITIES`] and [`paper_row`]).
pub const SHOWN: [usize; 2] = [1, 0];

fn csv_error(path: &Path) -> impl Fn(csv::Error) -> SensitivityError + '_ {
    move |e| SensitivityError::Write {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| v.to_string())
}

fn axis_header(grid: &Sensitivity) -> Vec<String> {
    grid.axes
        .iter()
        .map(|a| a.field.path().replace('.', "_"))
        .collect()
}

/// Writes `runs.csv`: the cell's axis values, then the run's Table II columns.
pub fn write_runs_csv(
    grid: &Sensitivity,
    runs: &GridRuns,
    dir: &Path,
) -> Result<(), SensitivityError> {
    let path = dir.join("runs.csv");
    let mut w = csv::Writer::from_path(&path).map_err(csv_error(&path))?;
    let mut header = axis_header(grid);
    header.extend(["scenario".to_string(), "seed".to_string()]);
    header.extend(QUANTITIES.iter().map(|q| q.name.to_string()));
    header.extend(["converged", "parameters", "wall_s", "run_dir"].map(String::from));
    w.write_record(&header).map_err(csv_error(&path))?;
    for (cell, cell_runs) in grid.cells.iter().zip(runs) {
        for r in cell_runs {
            let mut record: Vec<String> = cell.values.iter().map(f64::to_string).collect();
            record.extend([r.row.name().to_string(), r.seed.to_string()]);
            record.extend(QUANTITIES.iter().map(|q| (q.value)(&r.summary).to_string()));
            record.extend([
                r.summary.converged.to_string(),
                r.summary.parameters.to_string(),
                format!("{:.1}", r.wall),
                r.dir.display().to_string(),
            ]);
            w.write_record(&record).map_err(csv_error(&path))?;
        }
    }
    w.flush().map_err(|e| SensitivityError::Write {
        path: path.clone(),
        message: e.to_string(),
    })
}

/// Writes `cells.csv`: per cell and row, the runs, how many converged, every quantity's mean
/// and standard deviation, and the paper's speeds for the row.
pub fn write_cells_csv(
    grid: &Sensitivity,
    runs: &GridRuns,
    dir: &Path,
) -> Result<(), SensitivityError> {
    let path = dir.join("cells.csv");
    let mut w = csv::Writer::from_path(&path).map_err(csv_error(&path))?;
    let mut header = axis_header(grid);
    header.extend(["scenario", "runs", "converged"].map(String::from));
    for q in &QUANTITIES {
        header.push(format!("{}_mean", q.name));
        header.push(format!("{}_std", q.name));
    }
    for &q in &SHOWN {
        header.push(format!("paper_{}", QUANTITIES[q].name));
    }
    w.write_record(&header).map_err(csv_error(&path))?;
    for (cell, cell_runs) in grid.cells.iter().zip(runs) {
        for &row in &grid.file.rows {
            let mut record: Vec<String> = cell.values.iter().map(f64::to_string).collect();
            let n = runs_of(cell_runs, row).count();
            let converged = runs_of(cell_runs, row)
                .filter(|r| r.summary.converged)
                .count();
            record.extend([row.name().to_string(), n.to_string(), converged.to_string()]);
            for q in &QUANTITIES {
                let s = stat(cell_runs, row, q);
                record.push(opt(s.map(|s| s.mean)));
                record.push(opt(s.map(|s| s.std)));
            }
            for &q in &SHOWN {
                record.push(opt(paper_row(row)[q].mean));
            }
            w.write_record(&record).map_err(csv_error(&path))?;
        }
    }
    w.flush().map_err(|e| SensitivityError::Write {
        path: path.clone(),
        message: e.to_string(),
    })
}

/// The statistics of `quantity` over the runs of `row` in every cell at `at` on one axis
/// (`axis`, index `i`): the marginal along that axis.
fn marginal(
    grid: &Sensitivity,
    runs: &GridRuns,
    row: Row,
    quantity: &Quantity,
    axis: usize,
    i: usize,
) -> Option<Stat> {
    let values: Vec<f64> = grid
        .cells
        .iter()
        .zip(runs)
        .filter(|(c, _)| c.at[axis] == i)
        .flat_map(|(_, r)| runs_of(r, row).map(|r| (quantity.value)(&r.summary)))
        .collect();
    Stat::of(&values)
}

fn cell_text(s: Option<Stat>, decimals: usize) -> String {
    s.map_or("no run".into(), |s| {
        format!("{:.*} ({:.*})", decimals, s.mean, decimals, s.std)
    })
}

/// One row's quantity as a markdown grid: the first axis across, the second down.
pub fn grid_table(grid: &Sensitivity, runs: &GridRuns, row: Row, q: usize) -> String {
    let quantity = &QUANTITIES[q];
    let x = &grid.axes[0];
    let y = grid.axes.get(1);
    let corner = y.map_or(String::new(), |y| format!("{} ↓", y.field.label()));
    let mut t = format!("| {corner} \\ {} → |", x.field.label());
    for v in &x.values {
        let _ = write!(t, " {v} |");
    }
    t.push_str("\n|---|");
    for _ in &x.values {
        t.push_str("---|");
    }
    t.push('\n');
    let rows: Vec<Option<f64>> =
        y.map_or(vec![None], |y| y.values.iter().copied().map(Some).collect());
    for (yi, yv) in rows.iter().enumerate() {
        let _ = write!(t, "| {} |", yv.map_or(String::new(), |v| v.to_string()));
        for xi in 0..x.values.len() {
            let at: Vec<usize> = if y.is_some() { vec![xi, yi] } else { vec![xi] };
            let s = grid
                .cells
                .iter()
                .position(|c| c.at == at)
                .and_then(|c| stat(&runs[c], row, quantity));
            let _ = write!(t, " {} |", cell_text(s, quantity.decimals));
        }
        t.push('\n');
    }
    t
}

/// The runs of a row over the whole grid.
fn all_of(runs: &GridRuns, row: Row) -> Vec<&RunOutcome> {
    runs.iter().flat_map(|r| runs_of(r, row)).collect()
}

/// Writes `report.md`: the setup, per row a grid of each shown quantity beside the paper's
/// value, the mean along each axis, the runs that failed or are not complete yet, and the
/// files.
pub fn write_report(
    grid: &Sensitivity,
    runs: &GridRuns,
    (failures, pending): (&[String], usize),
    dir: &Path,
) -> Result<(), SensitivityError> {
    let f = &grid.file;
    let world = f.world.as_ref().map_or("the defaults".to_string(), |w| {
        toml::to_string(w).map_or_else(|e| e.to_string(), |s| s.trim().replace('\n', "; "))
    });
    let axes: Vec<String> = grid
        .axes
        .iter()
        .map(|a| {
            let values: Vec<String> = a.values.iter().map(f64::to_string).collect();
            format!("{} in {{{}}}", a.field.label(), values.join(", "))
        })
        .collect();
    let rows: Vec<&str> = f.rows.iter().map(|r| r.title()).collect();
    let mut md = format!(
        "# Sensitivity of Table II to the world, robot '{}'\n\n\
         Rows of Table II ({}) over a grid of world parameters: {}. Every cell ran seeds 1 to {} \
         per row, each an in-process simulation of at most {} simulated minutes that ends when \
         Powell's method stops. The rest of the world: {}. The failure row kills module '{}' at \
         {} s (its servo: {:?}). Each cell is the mean and, in parentheses, the sample standard \
         deviation over its runs.\n",
        grid.cells[0].table.robot.name,
        rows.join(", "),
        axes.join(" x "),
        f.seeds,
        f.minutes,
        world,
        f.fail,
        f.fail_at,
        f.policy
    );
    for &row in &f.rows {
        let _ = writeln!(md, "\n## {}\n", row.title());
        for &q in &SHOWN {
            let quantity = &QUANTITIES[q];
            let paper = paper_row(row)[q];
            let paper = paper
                .mean
                .map_or("unknown".into(), |m| format!("{m} ({})", paper.std));
            let _ = writeln!(
                md,
                "{}, paper (10 runs, 60 min): {paper}.\n",
                quantity.title
            );
            md.push_str(&grid_table(grid, runs, row, q));
            md.push('\n');
        }
        md.push_str("Mean along each axis (over the other axis's cells):\n\n");
        for (a, axis) in grid.axes.iter().enumerate() {
            for &q in &SHOWN {
                let quantity = &QUANTITIES[q];
                let along: Vec<String> = (0..axis.values.len())
                    .map(|i| {
                        let s = marginal(grid, runs, row, quantity, a, i);
                        format!("{}: {}", axis.values[i], cell_text(s, quantity.decimals))
                    })
                    .collect();
                let _ = writeln!(
                    md,
                    "- {}, {}: {}",
                    axis.field.label(),
                    quantity.title,
                    along.join("; ")
                );
            }
        }
        let all = all_of(runs, row);
        let converged = all.iter().filter(|r| r.summary.converged).count();
        let _ = writeln!(
            md,
            "\nPowell's method stopped before the time was up in {converged} of {} runs.",
            all.len()
        );
    }
    if pending > 0 {
        let _ = writeln!(
            md,
            "\n{pending} runs are not complete yet (`--resume` runs them): the tables hold the \
             others."
        );
    }
    if !failures.is_empty() {
        md.push_str("\nRuns that failed (not in the tables):\n\n");
        for f in failures {
            let _ = writeln!(md, "- {f}");
        }
    }
    md.push_str(
        "\nFiles: `runs.csv` (every run), `cells.csv` (per cell and row), `<cell>/<row>/seed-<n>/` \
         (every run's directory, its `world.toml` the cell's world: `yamor view`, `yamor \
         render`). Heatmaps `<row>-<quantity>.svg` and `.png` (the same labelled picture): the \
         mean over the cell's runs; the colour bar marks the paper's mean in red, and the cells \
         within one paper standard deviation of it are outlined in red.\n",
    );
    let path = dir.join("report.md");
    std::fs::write(&path, md).map_err(|e| SensitivityError::Write {
        path,
        message: e.to_string(),
    })
}
