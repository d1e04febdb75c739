//! The grid's runs as one executor's work: a [`CellsWork`] of every cell's Table II, into
//! `<out>/<cell>/` (its runs `<out>/<cell>/<row>/seed-<n>`).

use super::SensitivityError;
use super::spec::Sensitivity;
use crate::experiment::table2::cells::CellsWork;
use std::path::Path;

/// The file a sensitivity output directory holds: the grid as run.
pub const SPEC: &str = "sensitivity.toml";

/// The runs of `grid` into `out`.
pub fn work(grid: &Sensitivity, out: &Path) -> Result<CellsWork, SensitivityError> {
    let cells = grid.cells.iter().map(|c| (c.name.clone(), c.table.clone()));
    CellsWork::new("sensitivity", cells, &grid.file.rows, out).map_err(SensitivityError::Table2)
}

/// The grid in `out/sensitivity.toml` and its runs (a task's view).
pub fn load(out: &Path) -> Result<(Sensitivity, CellsWork), SensitivityError> {
    let grid = Sensitivity::load(&out.join(SPEC))?;
    let work = work(&grid, out)?;
    Ok((grid, work))
}
