//! After a run with faults: `faults.toml` in the run directory, with the speed of the robot before
//! the first failure, right after it and at the end of the run (after adaptation), and which
//! modules were failed at the end. Made from `telemetry.csv` and `faults.csv`, for either runner.

use master_node::setup::OptimizationSummary;
use protocol::run_files::RunFile;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The window over which each speed is measured, s (ten CPG periods).
pub const WINDOW: f64 = 20.0;

/// What `faults.toml` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultReport {
    /// Simulated time of the first detected failure, s.
    pub first_failure: f64,
    /// The module that failed first.
    pub first_failed: String,
    /// Ground-plane speed of the root over the window before the failure, m/s.
    pub speed_before: f64,
    /// Over the window right after it, m/s.
    pub speed_right_after: f64,
    /// Over the last window of the run (after adaptation), m/s, if the run went on long enough
    /// after the failure for the windows not to overlap.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_at_end: Option<f64>,
    /// With online optimisation: the speed of the best gait for the damaged body (Powell's
    /// current point after the failure, the mean of its latest evaluations), m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_after_adaptation: Option<f64>,
    /// Modules failed at the end of the run.
    pub failed_at_end: Vec<String>,
    /// Modules still alive at the end.
    pub live_at_end: usize,
    /// A sentence for the reader.
    pub note: String,
}

/// Writing the report failed.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {message}")]
pub struct FaultReportError {
    path: String,
    message: String,
}

fn error(path: &Path, message: impl ToString) -> FaultReportError {
    FaultReportError {
        path: path.display().to_string(),
        message: message.to_string(),
    }
}

/// Root (t, x, y) of every telemetry row.
fn track(path: &Path) -> Result<Vec<(f64, f64, f64)>, FaultReportError> {
    let text = std::fs::read_to_string(path).map_err(|e| error(path, e))?;
    let mut rows = Vec::new();
    for line in text.lines().skip(1) {
        let mut cols = line.split(',').map(str::parse::<f64>);
        match (cols.next(), cols.next(), cols.next()) {
            (Some(Ok(t)), Some(Ok(x)), Some(Ok(y))) => rows.push((t, x, y)),
            _ => return Err(error(path, format!("malformed row '{line}'"))),
        }
    }
    Ok(rows)
}

/// Ground-plane speed of the root between times `a` and `b`, m/s.
fn speed(track: &[(f64, f64, f64)], a: f64, b: f64) -> f64 {
    let at = |t: f64| {
        let i = track.partition_point(|r| r.0 < t).min(track.len() - 1);
        track[i]
    };
    let (p, q) = (at(a), at(b));
    if q.0 > p.0 {
        (q.1 - p.1).hypot(q.2 - p.2) / (q.0 - p.0)
    } else {
        0.0
    }
}

/// Writes `faults.toml` into `dir` if its `faults.csv` records a failure; returns the report.
pub fn write(dir: &Path, modules: usize) -> Result<Option<FaultReport>, FaultReportError> {
    let events_path = RunFile::Faults.path(dir);
    let Ok(events) = std::fs::read_to_string(&events_path) else {
        return Ok(None);
    };
    let mut failed: Vec<String> = Vec::new();
    let mut first: Option<(f64, String)> = None;
    for line in events.lines().skip(1) {
        let cols: Vec<&str> = line.split(',').collect();
        let [_, time, event, module, _] = cols[..] else {
            return Err(error(&events_path, format!("malformed row '{line}'")));
        };
        if module == "master" {
            continue;
        }
        let time: f64 = time.parse().map_err(|e| error(&events_path, e))?;
        match event {
            "failed" => {
                first.get_or_insert((time, module.to_string()));
                failed.push(module.to_string());
            }
            "rejoined" => failed.retain(|m| m != module),
            _ => {}
        }
    }
    let Some((t, module)) = first else {
        return Ok(None);
    };
    let track = track(&RunFile::Telemetry.path(dir))?;
    let Some(&(end, _, _)) = track.last() else {
        return Ok(None);
    };
    let live = modules.saturating_sub(failed.len());
    let report = FaultReport {
        first_failure: t,
        first_failed: module,
        speed_before: speed(&track, (t - WINDOW).max(0.0), t),
        speed_right_after: speed(&track, t, (t + WINDOW).min(end)),
        speed_at_end: (end - t >= 2.0 * WINDOW).then(|| speed(&track, end - WINDOW, end)),
        speed_after_adaptation: std::fs::read_to_string(RunFile::Optimization.path(dir))
            .ok()
            .and_then(|text| toml::from_str::<OptimizationSummary>(&text).ok())
            .map(|o| o.speed_after_powell),
        note: if live <= 1 {
            "every module but the root failed: only the root was left".into()
        } else {
            format!("{live} of {modules} modules alive at the end")
        },
        failed_at_end: failed,
        live_at_end: live,
    };
    let path = RunFile::FaultReport.path(dir);
    let text = toml::to_string_pretty(&report).map_err(|e| error(&path, e))?;
    protocol::atomic::write_whole(&path, text.as_bytes()).map_err(|e| error(&path, e))?;
    Ok(Some(report))
}
