//! The comparison's runs as one executor's work: a [`CellsWork`] of every cell's Table II (robot
//! x learner), into `<out>/<robot>-<learner>/`.

use super::LearnersError;
use super::spec::Learners;
use crate::experiment::table2::cells::CellsWork;
use std::path::Path;

/// The file a learners output directory holds: the comparison as run.
pub const SPEC: &str = "learners.toml";

/// The runs of `learners` into `out`.
pub fn work(learners: &Learners, out: &Path) -> Result<CellsWork, LearnersError> {
    let cells = learners
        .cells
        .iter()
        .map(|c| (c.name.clone(), c.table.clone()));
    CellsWork::new("learners", cells, &learners.file.rows, out).map_err(LearnersError::Table2)
}

/// The comparison in `out/learners.toml` and its runs (a task's view).
pub fn load(out: &Path) -> Result<(Learners, CellsWork), LearnersError> {
    let learners = Learners::load(&out.join(SPEC))?;
    let work = work(&learners, out)?;
    Ok((learners, work))
}
