//! Heatmaps of the sweep's metrics over latency x loss, one panel per loss model, as SVG (with
//! titles, axis labels and the value in every cell) and PNG (the same picture without text:
//! plotters draws text in bitmaps only with a font engine, which this build leaves out).

use super::output::{METRICS, Metric};
use super::sweep::{CellResult, Sweep, SweepError};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

const PANEL: (u32, u32) = (440, 400);
const MARGIN: (i32, i32, i32, i32) = (70, 60, 20, 60); // left, top, right, bottom

/// Dark blue (low) to yellow (high), by `t` in [0, 1].
fn color(t: f64) -> RGBColor {
    const STOPS: [(f64, (f64, f64, f64)); 4] = [
        (0.0, (68.0, 1.0, 84.0)),
        (0.33, (49.0, 104.0, 142.0)),
        (0.66, (53.0, 183.0, 121.0)),
        (1.0, (253.0, 231.0, 37.0)),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let i = STOPS.iter().rposition(|s| s.0 <= t).unwrap_or(0).min(2);
    let (t0, a) = STOPS[i];
    let (t1, b) = STOPS[i + 1];
    let u = (t - t0) / (t1 - t0);
    let mix = |x: f64, y: f64| (x + (y - x) * u).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    sweep: &Sweep,
    results: &[CellResult],
    metric: &Metric,
    text: bool,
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
    let panels = root.split_evenly((1, f.variants.len()));
    let font = ("sans-serif", 13).into_font();
    for (panel, &variant) in panels.iter().zip(&f.variants) {
        let (w, h) = panel.dim_in_pixel();
        let (l, t, r, b) = MARGIN;
        let (gw, gh) = (w as i32 - l - r, h as i32 - t - b);
        let (nx, ny) = (f.latency.len() as i32, f.loss.len() as i32);
        let (cw, ch) = (gw / nx.max(1), gh / ny.max(1));
        for (yi, &loss) in f.loss.iter().enumerate() {
            for (xi, &latency) in f.latency.iter().enumerate() {
                let (x0, y0) = (l + xi as i32 * cw, t + yi as i32 * ch);
                let cell = results.iter().find(|c| {
                    c.cell.variant == variant && c.cell.loss == loss && c.cell.latency == latency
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
                if text {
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
                            (x0 + cw / 2 - 18, y0 + ch / 2 - 6),
                            font.clone().color(&ink),
                        ))
                        .map_err(e)?;
                }
            }
        }
        if text {
            let title = format!("{} ({} loss)", metric.name, variant.name());
            panel
                .draw(&Text::new(title, (l, 18), ("sans-serif", 16).into_font()))
                .map_err(e)?;
            panel
                .draw(&Text::new(
                    "latency (ms) →",
                    (l + gw / 2 - 40, h as i32 - 20),
                    font.clone(),
                ))
                .map_err(e)?;
            panel
                .draw(&Text::new("loss ↓", (6, t - 16), font.clone()))
                .map_err(e)?;
            for (xi, latency) in f.latency.iter().enumerate() {
                panel
                    .draw(&Text::new(
                        format!("{latency}"),
                        (l + xi as i32 * cw + cw / 2 - 8, t + gh + 6),
                        font.clone(),
                    ))
                    .map_err(e)?;
            }
            for (yi, loss) in f.loss.iter().enumerate() {
                panel
                    .draw(&Text::new(
                        format!("{:.0} %", loss * 100.0),
                        (12, t + yi as i32 * ch + ch / 2 - 6),
                        font.clone(),
                    ))
                    .map_err(e)?;
            }
        }
    }
    root.present().map_err(e)
}

fn write_png(path: &Path, pixels: &[u8], (w, h): (u32, u32)) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| e.to_string())?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(pixels).map_err(|e| e.to_string())
}

/// Writes `<metric>.svg` and `<metric>.png` for every metric into `dir`.
pub fn write_plots(sweep: &Sweep, results: &[CellResult], dir: &Path) -> Result<(), SweepError> {
    let size = (PANEL.0 * sweep.file.variants.len() as u32, PANEL.1);
    for metric in &METRICS {
        let svg = dir.join(format!("{}.svg", metric.name));
        let error = |path: &Path| {
            let path = path.to_path_buf();
            move |message: String| SweepError::Write { path, message }
        };
        {
            let root = SVGBackend::new(&svg, size).into_drawing_area();
            draw(&root, sweep, results, metric, true).map_err(error(&svg))?;
        }
        let png = dir.join(format!("{}.png", metric.name));
        let mut pixels = vec![0u8; (size.0 * size.1 * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
            draw(&root, sweep, results, metric, false).map_err(error(&png))?;
        }
        write_png(&png, &pixels, size).map_err(error(&png))?;
    }
    Ok(())
}
