//! The sweep's phase error against latency as lines (`phase_vs_latency.svg` and `.png`): one line
//! per policy and clock error over the lossless cells of the first loss model, beside the
//! analytic predictions of `hold` and `extrapolate-local` (docs/model.md, "Module clocks and the
//! parent's state").

use super::sweep::{CellResult, Sweep, SweepError};
use crate::plot::{Plot, Series};
use protocol::clock::ParentState;
use protocol::units::{TAU, TICK};
use std::path::Path;

use crate::plot::LINE_COLORS as COLORS;

/// Delay of a state at its arrival with `latency` ms on its link, s (the bus tick included).
pub fn arrival_delay(latency: f64) -> f64 {
    ((latency / (TICK * 1e3)).floor() + 1.0) * TICK
}

/// The first-order prediction of the locked phase-lock error under `policy` with `latency` ms on
/// every link and no loss, rad: omega (d + T / 2) for `hold`, omega d for `extrapolate-local`,
/// 0 for `extrapolate-synced`.
pub fn predicted_lag(policy: ParentState, latency: f64) -> f64 {
    let d = arrival_delay(latency);
    match policy {
        ParentState::Hold => (d + TICK / 2.0) / TAU,
        ParentState::ExtrapolateLocal => d / TAU,
        ParentState::ExtrapolateSynced => 0.0,
    }
}

/// Writes `phase_vs_latency.svg` and `.png` into `dir`.
pub fn write_lines(sweep: &Sweep, results: &[CellResult], dir: &Path) -> Result<(), SweepError> {
    let f = &sweep.file;
    let mut series = Vec::new();
    let lossless = |c: &CellResult| c.cell.loss == 0.0 && c.cell.variant == f.variants[0];
    let mut color = COLORS.iter().cycle();
    for &policy in &f.policies {
        for &ppm in &f.clock_ppm {
            let mut points: Vec<(f64, f64)> = results
                .iter()
                .filter(|c| lossless(c) && c.cell.policy == policy && c.cell.ppm == ppm)
                .map(|c| (c.cell.latency, c.mean(|r| r.phase_error)))
                .collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            let &c = color.next().unwrap_or(&COLORS[0]);
            if policy != ParentState::ExtrapolateSynced && ppm == f.clock_ppm[0] {
                let mut latencies = f.latency.clone();
                latencies.sort_by(f64::total_cmp);
                series.push(Series {
                    name: format!("{policy}: prediction"),
                    color: (c.0 / 2 + 120, c.1 / 2 + 120, c.2 / 2 + 120),
                    points: latencies
                        .iter()
                        .map(|&l| (l, predicted_lag(policy, l)))
                        .collect(),
                    width: 1,
                });
            }
            series.push(Series {
                name: format!("{policy}, {ppm} ppm"),
                color: c,
                points,
                width: 2,
            });
        }
    }
    let plot = Plot {
        title: format!(
            "{}: mean phase-lock error against latency, no loss",
            sweep.robot.name
        ),
        x: "latency per link (ms)".into(),
        y: "phase-lock error (rad)".into(),
        series,
        references: Vec::new(),
    };
    plot.write(dir, "phase_vs_latency")
        .map_err(|e| SweepError::Write {
            path: e.path,
            message: e.message,
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hold_lags_one_and_a_half_ticks_on_the_plain_bus_and_local_one() {
        let omega = std::f64::consts::PI;
        assert!((predicted_lag(ParentState::Hold, 0.0) - omega * 0.015).abs() < 1e-12);
        assert!((predicted_lag(ParentState::ExtrapolateLocal, 0.0) - omega * 0.01).abs() < 1e-12);
        assert!((predicted_lag(ParentState::Hold, 150.0) - omega * 0.165).abs() < 1e-12);
        assert_eq!(predicted_lag(ParentState::ExtrapolateSynced, 200.0), 0.0);
    }
}
