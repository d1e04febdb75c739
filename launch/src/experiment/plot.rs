//! Heatmaps of the sweep's metrics over latency x loss, one panel per policy, clock error and loss
//! model (a row per policy and clock error, a column per loss model), as SVG and PNG,
//! the same picture in both: titles, axis labels and the value in every cell (the PNG's text in
//! the embedded DejaVu Sans, see [`crate::plot::register_fonts`]).

use super::heatmap::color;
use super::output::{METRICS, Metric, panel_title, panels};
use super::sweep::{CellResult, Sweep, SweepError};
use crate::plot::{FONT, register_fonts, write_rgb_png};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

const PANEL: (u32, u32) = (440, 400);
const MARGIN: (i32, i32, i32, i32) = (70, 60, 20, 60); // left, top, right, bottom

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    sweep: &Sweep,
    results: &[CellResult],
    metric: &Metric,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let values: Vec<f64> = results
        .iter()
        .filter_map(|c| (metric.value)(c))
        .filter(|v| v.is_finite())
        .collect();
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let span = if hi > lo { hi - lo } else { 1.0 };
    let f = &sweep.file;
    let cells = panels(sweep);
    let (rows, cols) = grid(sweep);
    let areas = root.split_evenly((rows, cols));
    let font = (FONT, 13).into_font();
    let centre = Pos::new(HPos::Center, VPos::Center);
    for (panel, which) in areas.iter().zip(&cells) {
        let (w, h) = panel.dim_in_pixel();
        let (l, t, r, b) = MARGIN;
        let (gw, gh) = (w as i32 - l - r, h as i32 - t - b);
        let (nx, ny) = (f.latency.len() as i32, f.loss.len() as i32);
        let (cw, ch) = (gw / nx.max(1), gh / ny.max(1));
        for (yi, &loss) in f.loss.iter().enumerate() {
            for (xi, &latency) in f.latency.iter().enumerate() {
                let (x0, y0) = (l + xi as i32 * cw, t + yi as i32 * ch);
                let cell = results.iter().find(|c| {
                    c.cell.same_panel(which) && c.cell.loss == loss && c.cell.latency == latency
                });
                let value = cell.and_then(|c| (metric.value)(c));
                let fill = match value {
                    Some(v) if v.is_finite() => color((v - lo) / span),
                    _ => RGBColor(190, 190, 190),
                };
                panel
                    .draw(&Rectangle::new(
                        [(x0, y0), (x0 + cw - 1, y0 + ch - 1)],
                        fill.filled(),
                    ))
                    .map_err(e)?;
                let label = value.map_or("never".to_string(), |v| {
                    if metric.name == "phase_error" {
                        format!("{v:.1e}")
                    } else {
                        format!("{v:.3}")
                    }
                });
                let ink = if value.is_some_and(|v| (v - lo) / span > 0.6) {
                    BLACK
                } else {
                    WHITE
                };
                panel
                    .draw(&Text::new(
                        label,
                        (x0 + cw / 2, y0 + ch / 2),
                        font.clone().color(&ink).pos(centre),
                    ))
                    .map_err(e)?;
            }
        }
        let title = format!("{} ({})", metric.name, panel_title(which));
        panel
            .draw(&Text::new(title, (l, 18), (FONT, 16).into_font()))
            .map_err(e)?;
        panel
            .draw(&Text::new(
                "latency (ms) →",
                (l + gw / 2, h as i32 - 20),
                font.clone().color(&BLACK).pos(centre),
            ))
            .map_err(e)?;
        panel
            .draw(&Text::new("loss ↓", (6, t - 16), font.clone()))
            .map_err(e)?;
        for (xi, latency) in f.latency.iter().enumerate() {
            panel
                .draw(&Text::new(
                    format!("{latency}"),
                    (l + xi as i32 * cw + cw / 2, t + gh + 12),
                    font.clone().color(&BLACK).pos(centre),
                ))
                .map_err(e)?;
        }
        for (yi, loss) in f.loss.iter().enumerate() {
            panel
                .draw(&Text::new(
                    format!("{:.0} %", loss * 100.0),
                    (l - 8, t + yi as i32 * ch + ch / 2),
                    font.clone()
                        .color(&BLACK)
                        .pos(Pos::new(HPos::Right, VPos::Center)),
                ))
                .map_err(e)?;
        }
    }
    root.present().map_err(e)
}

/// Rows and columns of panels: a row per (policy, clock error), a column per loss model.
fn grid(sweep: &Sweep) -> (usize, usize) {
    let n = panels(sweep).len().max(1);
    let rows = (sweep.file.policies.len() * sweep.file.clock_ppm.len()).clamp(1, n);
    (rows, n.div_ceil(rows))
}

/// Writes `<metric>.svg` and `<metric>.png` for every metric into `dir`, and the phase error
/// against latency as lines ([`super::lines`]).
pub fn write_plots(sweep: &Sweep, results: &[CellResult], dir: &Path) -> Result<(), SweepError> {
    register_fonts();
    let (rows, cols) = grid(sweep);
    let size = (PANEL.0 * cols as u32, PANEL.1 * rows as u32);
    for metric in &METRICS {
        let svg = dir.join(format!("{}.svg", metric.name));
        let error = |path: &Path| {
            let path = path.to_path_buf();
            move |message: String| SweepError::Write { path, message }
        };
        {
            let root = SVGBackend::new(&svg, size).into_drawing_area();
            draw(&root, sweep, results, metric).map_err(error(&svg))?;
        }
        let png = dir.join(format!("{}.png", metric.name));
        let mut pixels = vec![0u8; (size.0 * size.1 * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
            draw(&root, sweep, results, metric).map_err(error(&png))?;
        }
        write_rgb_png(&png, &pixels, size).map_err(|e| error(&png)(e.to_string()))?;
    }
    super::lines::write_lines(sweep, results, dir)
}
