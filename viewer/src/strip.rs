//! A strip of snapshots in the manner of the paper's Fig. 7: the robot at evenly spaced times,
//! side by side, each panel following the root, with its time, the distance travelled and the
//! distance scale; rigid modules dark, oscillating ones light.

use crate::animation::render_times;
use crate::error::{EncodeError, ViewerError};
use crate::palette;
use crate::raster::Canvas;
use crate::recording::Recording;
use crate::render::View;
use std::io::Write;

/// `n` evenly spaced times from `from` to `to` inclusive, s (just `from` for `n = 1`).
pub fn snapshot_times(from: f64, to: f64, n: usize) -> Result<Vec<f64>, ViewerError> {
    if n == 0 || n > 64 {
        return Err(ViewerError::Request {
            what: "--frames",
            problem: format!("{n} snapshots: choose 1 to 64"),
        });
    }
    if !(from.is_finite() && to.is_finite() && from <= to) {
        return Err(ViewerError::Request {
            what: "--from/--to",
            problem: format!("[{from}, {to}] s is not a time span"),
        });
    }
    if n == 1 {
        return Ok(vec![from]);
    }
    Ok((0..n)
        .map(|k| from + (to - from) * k as f64 / (n - 1) as f64)
        .collect())
}

/// Pixels between two panels.
const GAP: u32 = 2;

/// Renders the snapshots at `times` into one canvas, panels left to right.
pub fn render_strip(recording: &Recording, view: &View, times: &[f64]) -> Canvas {
    let panels = render_times(recording, view, times, |_, _| {});
    let n = panels.len() as u32;
    let width = n * view.width + n.saturating_sub(1) * GAP;
    let mut strip = Canvas::new(width.max(1), view.height, palette::SEPARATOR);
    for (k, panel) in panels.iter().enumerate() {
        strip.blit(panel, i64::from(k as u32 * (view.width + GAP)), 0);
    }
    strip
}

/// Writes a canvas as an indexed-colour PNG.
pub fn write_png<W: Write>(out: W, canvas: &Canvas) -> Result<(), EncodeError> {
    let mut encoder = png::Encoder::new(out, canvas.width, canvas.height);
    encoder.set_color(png::ColorType::Indexed);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_palette(palette::palette_bytes());
    let mut writer = encoder.write_header()?;
    writer.write_image_data(&canvas.pixels)?;
    Ok(writer.finish()?)
}
