//! Experiments over many in-process runs, in parallel ([`jobs`]):
//! - `yamor experiment link-sweep`, the CPG and the gait under emulated Bluetooth latency and loss;
//! - `yamor experiment table2` ([`table2`]), the paper's Table II and its figures.
//!
//! The link sweep:
//! - [`sweep`]: the sweep file, its grid of link settings, and the parallel runner (in-process
//!   simulations, a work queue over `std::thread::scope`);
//! - [`metrics`]: what one run measured (phase-lock error, time to lock, speed);
//! - [`output`]: `results.csv` and `report.md`; [`plot`]: heatmaps as PNG and SVG.

pub mod jobs;
pub mod metrics;
pub mod output;
pub mod plot;
pub mod sweep;
pub mod table2;

pub use sweep::{CellResult, RunResult, Sweep, SweepError, SweepFile, Variant, run_sweep};

use indicatif::ProgressBar;
use std::path::Path;

/// `yamor experiment link-sweep`: loads the sweep file, runs it on `jobs` threads and writes
/// `sweep.toml` (the file as run), `results.csv`, `report.md` and the plots into `out`.
pub fn link_sweep(
    file: &Path,
    out: &Path,
    jobs: usize,
    progress: &ProgressBar,
) -> Result<Vec<CellResult>, SweepError> {
    let sweep = Sweep::load(file)?;
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |e: std::io::Error| SweepError::Write {
            path,
            message: e.to_string(),
        }
    };
    std::fs::create_dir_all(out).map_err(io(out))?;
    let copy = out.join("sweep.toml");
    std::fs::copy(file, &copy).map_err(io(&copy))?;
    tracing::info!(
        cells = sweep.cells.len(),
        seeds = sweep.file.seeds.len(),
        jobs,
        "link sweep"
    );
    let results = run_sweep(&sweep, jobs, progress)?;
    output::write_csv(&results, out)?;
    output::write_report(&sweep, &results, out)?;
    plot::write_plots(&sweep, &results, out)?;
    Ok(results)
}
