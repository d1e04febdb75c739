//! The grid's heatmaps: per row, the mean speed after Powell and the mean initial speed over the
//! grid (`<row>-speed_after_powell.svg`/`.png`, `<row>-initial_speed...`), the paper's mean
//! marked on the colour bar and the cells within one paper standard deviation outlined.

use super::output::SHOWN;
use super::spec::Sensitivity;
use super::{GridRuns, SensitivityError};
use crate::experiment::heatmap::{Heatmap, Reference};
use crate::experiment::table2::Row;
use crate::experiment::table2::paper::paper_row;
use crate::experiment::table2::table::{QUANTITIES, stat};
use std::path::Path;

/// The file stem of `row`'s heatmap of quantity `q` (an index into [`QUANTITIES`]).
pub fn stem(row: Row, q: usize) -> String {
    let name = QUANTITIES[q].name.trim_end_matches("_m_s");
    format!("{}-{name}", row.name())
}

/// `row`'s heatmap of quantity `q`: the first axis across, the second (if any) down.
pub fn heatmap(grid: &Sensitivity, runs: &GridRuns, row: Row, q: usize) -> Heatmap {
    let quantity = &QUANTITIES[q];
    let x = &grid.axes[0];
    let y = grid.axes.get(1);
    let ny = y.map_or(1, |y| y.values.len());
    let values = (0..ny)
        .map(|yi| {
            (0..x.values.len())
                .map(|xi| {
                    let at: Vec<usize> = if y.is_some() { vec![xi, yi] } else { vec![xi] };
                    grid.cells
                        .iter()
                        .position(|c| c.at == at)
                        .and_then(|c| stat(&runs[c], row, quantity))
                        .map(|s| s.mean)
                })
                .collect()
        })
        .collect();
    let paper = paper_row(row)[q];
    let reference = paper.mean.map(|value| Reference {
        value,
        tolerance: paper.std,
        label: format!("paper {value} ± {}", paper.std),
    });
    let ticks = |values: &[f64]| values.iter().map(f64::to_string).collect();
    Heatmap {
        title: format!(
            "{}: {}, mean of {} seed(s), ≤ {} min",
            row.title(),
            quantity.title,
            grid.file.seeds,
            grid.file.minutes
        ),
        x_label: x.field.label(),
        y_label: y.map_or(String::new(), |y| y.field.label()),
        x_ticks: ticks(&x.values),
        y_ticks: y.map_or(vec![String::new()], |y| ticks(&y.values)),
        values,
        decimals: 3,
        reference,
    }
}

/// Writes every row's heatmaps into `dir`.
pub fn write_heatmaps(
    grid: &Sensitivity,
    runs: &GridRuns,
    dir: &Path,
) -> Result<(), SensitivityError> {
    for &row in &grid.file.rows {
        for &q in &SHOWN {
            heatmap(grid, runs, row, q).write(dir, &stem(row, q))?;
        }
    }
    Ok(())
}
