//! The sweep's files: `results.csv` (one row per run) and `report.md` (a table per metric).

use super::sweep::{Cell, CellResult, Sweep, SweepError};
use std::fmt::Write as _;
use std::path::Path;

/// A metric of the report: its name, unit, and its value in a cell (`None`: no value).
pub struct Metric {
    /// File-safe name.
    pub name: &'static str,
    /// Title with unit.
    pub title: &'static str,
    /// The cell's value.
    pub value: fn(&CellResult) -> Option<f64>,
}

/// The metrics reported and plotted.
pub const METRICS: [Metric; 4] = [
    Metric {
        name: "phase_error",
        title: "mean phase-lock error over the last window (rad)",
        value: |c| Some(c.mean(|r| r.phase_error)),
    },
    Metric {
        name: "lock_time",
        title: "time to lock from random states (s; mean over the seeds that locked)",
        value: |c| c.lock().0,
    },
    Metric {
        name: "speed",
        title: "forward speed of the fixed gait over the second half (m/s)",
        value: |c| Some(c.mean(|r| r.speed)),
    },
    Metric {
        name: "resends",
        title: "parameter vectors resent by the master (per run)",
        value: |c| Some(c.mean(|r| r.resends as f64)),
    },
];

fn write(path: &Path, text: &str) -> Result<(), SweepError> {
    std::fs::write(path, text).map_err(|e| SweepError::Write {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// Writes `results.csv`: one row per run.
pub fn write_csv(results: &[CellResult], dir: &Path) -> Result<(), SweepError> {
    let path = dir.join("results.csv");
    let error = |e: csv::Error| SweepError::Write {
        path: path.clone(),
        message: e.to_string(),
    };
    let mut w = csv::Writer::from_path(&path).map_err(error)?;
    w.write_record([
        "variant",
        "latency_ms",
        "loss",
        "seed",
        "phase_error_rad",
        "worst_error_rad",
        "lock_time_s",
        "speed_m_s",
        "state_loss_measured",
        "resends",
        "policy",
        "clock_ppm",
        "burst_length",
    ])
    .map_err(error)?;
    for cell in results {
        for r in &cell.runs {
            w.write_record([
                cell.cell.variant.name().to_string(),
                cell.cell.latency.to_string(),
                cell.cell.loss.to_string(),
                r.seed.to_string(),
                r.phase_error.to_string(),
                r.worst_error.to_string(),
                r.lock_time.map_or(String::new(), |t| t.to_string()),
                r.speed.to_string(),
                r.state_loss.to_string(),
                r.resends.to_string(),
                cell.cell.policy.to_string(),
                cell.cell.ppm.to_string(),
                cell.cell.burst_length.to_string(),
            ])
            .map_err(error)?;
        }
    }
    w.flush().map_err(|e| SweepError::Write {
        path: path.clone(),
        message: e.to_string(),
    })
}

/// The panels of the report and the plots: one cell of each (policy, clock error, loss model), in
/// the sweep's order.
pub fn panels(sweep: &Sweep) -> Vec<Cell> {
    let mut out: Vec<Cell> = Vec::new();
    for c in &sweep.cells {
        if !out.iter().any(|p| p.same_panel(c)) {
            out.push(*c);
        }
    }
    out
}

/// A panel's title: policy, clock error, loss model.
pub fn panel_title(panel: &Cell) -> String {
    format!(
        "{}, {} ppm, {} loss",
        panel.policy,
        panel.ppm,
        panel.model()
    )
}

/// The cells of one panel as a loss x latency table of `metric`.
pub fn table(sweep: &Sweep, results: &[CellResult], panel: &Cell, metric: &Metric) -> String {
    let mut t = String::from("| loss \\ latency (ms) |");
    for l in &sweep.file.latency {
        let _ = write!(t, " {l} |");
    }
    t.push_str("\n|---|");
    for _ in &sweep.file.latency {
        t.push_str("---|");
    }
    t.push('\n');
    for &loss in &sweep.file.loss {
        let _ = write!(t, "| {:.0} % |", loss * 100.0);
        for &latency in &sweep.file.latency {
            let cell = results.iter().find(|c| {
                c.cell.same_panel(panel) && c.cell.loss == loss && c.cell.latency == latency
            });
            match cell.and_then(|c| (metric.value)(c).map(|v| (v, c))) {
                Some((v, c)) if metric.name == "lock_time" => {
                    let _ = write!(t, " {v:.2} ({}/{}) |", c.lock().1, c.runs.len());
                }
                Some((v, _)) if metric.name == "phase_error" => {
                    let _ = write!(t, " {v:.1e} |");
                }
                Some((v, _)) => {
                    let _ = write!(t, " {v:.3} |");
                }
                None => t.push_str(" never |"),
            }
        }
        t.push('\n');
    }
    t
}

/// Writes `report.md`: the setup and a table per metric and variant.
pub fn write_report(sweep: &Sweep, results: &[CellResult], dir: &Path) -> Result<(), SweepError> {
    let f = &sweep.file;
    let mut md = format!(
        "# Link sweep: robot '{}'\n\n{} s per run, seeds {:?}, jitter {} ms, bursty mean bursts \
         {:?} messages, lock threshold {} rad, phase error over the last {} s. Every link (states \
         parent -> child, master -> module, module -> master) has the cell's latency and loss; \
         every module's clock rate error is drawn in [-ppm, +ppm].\n\n\
         Plots: `<metric>.svg` and `<metric>.png`, the same labelled heatmaps, one panel per \
         policy, clock error and loss model (loss grows downwards, latency to the right; dark = \
         low, bright = high); `phase_vs_latency.svg`/`.png`: the phase error against latency, \
         lossless, one line per policy, beside hold's prediction omega (d + T / 2).\n",
        sweep.robot.name, f.duration, f.seeds, f.jitter, f.burst_length, f.lock_threshold, f.window
    );
    for metric in &METRICS {
        let _ = write!(md, "\n## {}\n", metric.title);
        for panel in panels(sweep) {
            let _ = write!(
                md,
                "\n{}:\n\n{}",
                panel_title(&panel),
                table(sweep, results, &panel, metric)
            );
        }
    }
    write(&dir.join("report.md"), &md)
}
