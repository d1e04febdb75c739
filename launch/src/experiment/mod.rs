//! Experiments over many in-process runs, executed by an [`Executor`] (threads here, [`jobs`],
//! or Slurm job arrays: [`crate::executor`]):
//! - `yamor experiment link-sweep`, the CPG and the gait under emulated Bluetooth latency and loss;
//! - `yamor experiment table2` ([`table2`]), the paper's Table II and its figures;
//! - `yamor experiment sensitivity` ([`sensitivity`]), Table II's rows over a grid of world
//!   parameters, with heatmaps ([`heatmap`]);
//! - `yamor experiment learners` ([`learners`]), Table II's rows for every online learner.
//!
//! The link sweep:
//! - [`sweep`]: the sweep file, its grid of link settings, and its runs as an executor's work
//!   (in-process simulations, one run directory each for its shard);
//! - [`metrics`]: what one run measured (phase-lock error, time to lock, speed);
//! - [`output`]: `results.csv` and `report.md`; [`plot`]: heatmaps as PNG and SVG; [`lines`]:
//!   the phase error against latency, with the analytic predictions;
//! - [`powell`]: online optimisation under a link (the sweep's `[powell]` section);
//!   [`powell_plots`]: the phases it chose against latency, as lines and heatmaps.

pub mod cell;
pub mod heatmap;
pub mod jobs;
pub mod learners;
pub mod lines;
pub mod metrics;
pub mod output;
pub mod plot;
pub mod powell;
pub mod powell_plots;
pub mod powell_spec;
pub mod sensitivity;
pub mod sweep;
pub mod table2;

pub use sweep::{CellResult, RunResult, Sweep, SweepError, SweepFile, Variant, run_sweep};

use crate::executor::Executor;
use indicatif::ProgressBar;
use std::path::Path;

/// `yamor experiment link-sweep`: loads the sweep file, runs it with `executor` and writes
/// `sweep.toml` (the file as run, without its executor), `results.csv`, `report.md` and the
/// plots into `out`; with a `[powell]` section also `powell.csv`, its figures and the report's section on it. `out` must not hold a sweep yet, unless `resume`: then it must hold this
/// sweep, and the runs whose run directories are complete are not run again. `engine`
/// (`--engine`) replaces the file's `engine`.
pub fn link_sweep(
    file: &Path,
    engine: Option<physics_server::EngineKind>,
    out: &Path,
    executor: &Executor,
    resume: bool,
    progress: &ProgressBar,
) -> Result<Vec<CellResult>, SweepError> {
    let given = Sweep::load(file)?;
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |e: std::io::Error| SweepError::Write {
            path,
            message: e.to_string(),
        }
    };
    let copy = out.join("sweep.toml");
    let mut as_run = given.file.clone();
    // The copy stands beside the runs, so its robot path is absolute.
    let robot = file.parent().unwrap_or(Path::new(".")).join(&as_run.robot);
    as_run.robot = std::path::absolute(&robot).map_err(io(&robot))?;
    as_run.executor = None;
    as_run.slurm = None;
    as_run.engine = engine.or(as_run.engine);
    let output = |message: String| SweepError::Output {
        dir: out.to_path_buf(),
        message,
    };
    match (copy.exists(), resume) {
        (true, false) => {
            return Err(output(
                "already holds a link sweep (sweep.toml); choose another --out or --resume it"
                    .into(),
            ));
        }
        (false, true) => return Err(output("holds no link sweep (sweep.toml) to resume".into())),
        (true, true) => {
            if Sweep::load(&copy)?.file != as_run {
                return Err(output(format!(
                    "holds another sweep than {} (only the executor may change on resume)",
                    file.display()
                )));
            }
        }
        (false, false) => {
            std::fs::create_dir_all(out).map_err(io(out))?;
            let text = toml::to_string(&as_run).map_err(|e| SweepError::Write {
                path: copy.clone(),
                message: e.to_string(),
            })?;
            std::fs::write(&copy, text).map_err(io(&copy))?;
        }
    }
    // Every executor runs the sweep as the tasks load it: from the copy.
    let sweep = Sweep::load(&copy)?;
    tracing::info!(
        cells = sweep.cells.len(),
        seeds = sweep.file.seeds.len(),
        executor = ?executor.kind(),
        "link sweep"
    );
    let results = sweep::run_sweep_with(&sweep, Some(out), executor, progress)?;
    output::write_csv(&results, out)?;
    output::write_report(&sweep, &results, out)?;
    plot::write_plots(&sweep, &results, out)?;
    let optimised = powell::run_powell(&sweep, out, executor, progress)?;
    if !optimised.is_empty() {
        powell::write_csv(&sweep, &optimised, out)?;
        powell_plots::write_plots(&sweep, &optimised, out)?;
        let path = out.join("report.md");
        let mut text = std::fs::read_to_string(&path).map_err(io(&path))?;
        text.push_str(&powell_plots::report(&sweep, &optimised));
        std::fs::write(&path, text).map_err(io(&path))?;
    }
    Ok(results)
}
