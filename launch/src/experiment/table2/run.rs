//! One run of the table: a row's scenario with one seed, simulated in process into its own run
//! directory (`<out>/<row>/seed-<n>`, which `yamor view` and `yamor render` read).

use super::Table2Error;
use super::spec::{Row, Table2};
use in_process::run_with_master;
use indicatif::ProgressBar;
use master_node::optimize::GeneKind;
use master_node::setup::{OptimizationSummary, master_for};
use master_node::{EvaluationRecord, IterationRecord};
use protocol::run_files::RunFile;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What one run measured (its shard, [`crate::executor::shard`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunOutcome {
    /// Its row.
    pub row: Row,
    /// Its seed.
    pub seed: u64,
    /// Its run directory (not in the shard: the driver's path to it is set on merging).
    #[serde(skip)]
    pub dir: PathBuf,
    /// The Table II columns of the run (after a failure: of the optimisation of the damaged body).
    pub summary: OptimizationSummary,
    /// Every fitness evaluation.
    pub evaluations: Vec<EvaluationRecord>,
    /// Every completed Powell iteration.
    pub iterations: Vec<IterationRecord>,
    /// The first evaluation the summary counts (after a failure, the first on the damaged body).
    pub segment_start: usize,
    /// The parameters of the final vector, as "E <module>" and "phi <module>".
    pub parameters: Vec<String>,
    /// Wall time of the run, s.
    pub wall: f64,
}

/// The run directory of `row` with `seed` under `out`.
pub fn run_dir(out: &Path, row: Row, seed: u64) -> PathBuf {
    out.join(row.name()).join(format!("seed-{seed}"))
}

/// Runs `row` with `seed` into [`run_dir`]. Unless the table keeps every run's telemetry, only
/// the first seed's `telemetry.csv` and `poses.csv` stay.
pub fn run_one(table: &Table2, row: Row, seed: u64, out: &Path) -> Result<RunOutcome, Table2Error> {
    let failed = |message: String| Table2Error::Run { row, seed, message };
    let started = Instant::now();
    let scenario = table.scenario(row, seed)?;
    let master = master_for(&scenario).map_err(|e| failed(e.to_string()))?;
    let dir = run_dir(out, row, seed);
    let (_, master) = run_with_master(&scenario, None, &dir, &ProgressBar::hidden(), master)
        .map_err(|e| failed(e.to_string()))?;
    let optimizer = master
        .optimizer()
        .ok_or_else(|| failed("the master did not optimise".into()))?;
    let summary = OptimizationSummary::of(optimizer)
        .ok_or_else(|| failed("no fitness evaluation ended within the run".into()))?;
    let parameters = optimizer
        .optimizer()
        .space()
        .genes()
        .iter()
        .map(|g| {
            let kind = match g.kind {
                GeneKind::Energy => "E",
                GeneKind::Phase => "phi",
            };
            let module = g
                .modules
                .first()
                .and_then(|&i| scenario.robot.modules.get(i))
                .map_or("?", |m| m.id.as_str());
            format!("{kind} {module}")
        })
        .collect();
    if !table.file.keep_telemetry && seed != 1 {
        for file in [RunFile::Telemetry, RunFile::Poses] {
            let path = file.path(&dir);
            std::fs::remove_file(&path).map_err(|e| Table2Error::Write {
                path,
                message: e.to_string(),
            })?;
        }
    }
    Ok(RunOutcome {
        row,
        seed,
        dir,
        summary,
        evaluations: optimizer.records().to_vec(),
        iterations: optimizer.iterations().to_vec(),
        segment_start: optimizer.segment_start(),
        parameters,
        wall: started.elapsed().as_secs_f64(),
    })
}
