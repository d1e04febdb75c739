//! Seeing a run: offline renderings, a replay page and an MCAP export, all from a run
//! directory's records (`robot.toml`, `poses.csv`, `telemetry.csv`, `evaluations.csv`).
//!
//! - [`recording`]: `poses.csv` read back with the robot's parts (boxes of the module's
//!   dimensions, rigid or oscillating).
//! - [`camera`], [`raster`], [`render`]: a fixed-orientation orthographic camera that follows the
//!   root, a depth-buffered convex-polygon rasteriser, one frame drawn (ground, grid, shadows,
//!   flat-shaded boxes, time, distance and a distance scale).
//! - [`animation`] (GIF) and [`strip`] (a PNG of snapshots in the manner of the paper's Fig. 7);
//!   [`render_run`] does both for `yamor render`.
//! - [`html`]: the self-contained replay page of `yamor view`.
//! - [`mcap_export`]: `yamor export --mcap`.

pub mod animation;
pub mod camera;
pub mod error;
pub mod evaluations;
mod font;
pub mod ground;
pub mod html;
pub mod mcap_export;
pub mod palette;
pub mod raster;
pub mod recording;
pub mod render;
pub mod strip;
pub mod vector;

pub use error::{EncodeError, ViewerError};
pub use recording::{Frame, PartBox, Recording};
pub use render::View;

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// Longest span `yamor render` shows when not told where to stop, s.
pub const DEFAULT_SPAN: f64 = 30.0;

/// What `yamor render` makes.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderRequest {
    /// First time shown, s (default: the recording's start).
    pub from: Option<f64>,
    /// Last time shown, s (default: the recording's end, at most [`DEFAULT_SPAN`] after `from`).
    pub to: Option<f64>,
    /// Snapshots in the strip.
    pub snapshots: usize,
    /// GIF frames per second.
    pub fps: f64,
    /// Image size and view direction.
    pub view: View,
    /// Where the files go (default: the run directory).
    pub out_dir: Option<PathBuf>,
}

impl Default for RenderRequest {
    fn default() -> Self {
        RenderRequest {
            from: None,
            to: None,
            snapshots: 6,
            fps: 25.0,
            view: View::default(),
            out_dir: None,
        }
    }
}

/// What `yamor render` wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Rendered {
    /// The animated GIF.
    pub gif: PathBuf,
    /// Its number of frames.
    pub gif_frames: usize,
    /// The PNG strip.
    pub strip: PathBuf,
    /// The times of the strip's snapshots, s.
    pub snapshot_times: Vec<f64>,
}

/// Renders `run.gif` and `strip.png` of a run directory. `progress` is told after each GIF
/// frame (done, total).
pub fn render_run(
    run_dir: &Path,
    request: &RenderRequest,
    progress: impl FnMut(usize, usize),
) -> Result<Rendered, ViewerError> {
    let recording = Recording::load(run_dir)?;
    let (start, end) = recording.span();
    let from = request.from.unwrap_or(start);
    let to = request.to.unwrap_or(end.min(from + DEFAULT_SPAN));
    let view = &request.view;
    if !(16..=4096).contains(&view.width) || !(16..=4096).contains(&view.height) {
        return Err(ViewerError::Request {
            what: "--width/--height",
            problem: format!(
                "{} x {} px: each side must be 16 to 4096",
                view.width, view.height
            ),
        });
    }
    let times = animation::frame_times(from, to, request.fps)?;
    let snapshot_times = strip::snapshot_times(from, to, request.snapshots)?;
    let out_dir = request
        .out_dir
        .clone()
        .unwrap_or_else(|| run_dir.to_path_buf());
    std::fs::create_dir_all(&out_dir).map_err(|e| ViewerError::io(&out_dir, e))?;

    let gif = out_dir.join("run.gif");
    let file = File::create(&gif).map_err(|e| ViewerError::io(&gif, e))?;
    let gif_frames = animation::render_gif(
        &recording,
        view,
        &times,
        BufWriter::new(file),
        request.fps,
        progress,
    )
    .map_err(|e| ViewerError::io(&gif, e))?;

    let strip_canvas = strip::render_strip(&recording, view, &snapshot_times);
    let strip_path = out_dir.join("strip.png");
    let file = File::create(&strip_path).map_err(|e| ViewerError::io(&strip_path, e))?;
    strip::write_png(BufWriter::new(file), &strip_canvas)
        .map_err(|e| ViewerError::io(&strip_path, e))?;
    Ok(Rendered {
        gif,
        gif_frames,
        strip: strip_path,
        snapshot_times,
    })
}

/// Writes the replay page of a run directory to `out` (default `RUN_DIR/view.html`); returns
/// its path.
pub fn write_page(run_dir: &Path, out: Option<&Path>) -> Result<PathBuf, ViewerError> {
    let recording = Recording::load(run_dir)?;
    let evaluations = evaluations::load(run_dir)?;
    let page = html::page(&recording, evaluations.as_deref());
    let path = out.map_or_else(|| run_dir.join("view.html"), Path::to_path_buf);
    std::fs::write(&path, page).map_err(|e| ViewerError::io(&path, e))?;
    Ok(path)
}

/// Writes the MCAP export of a run directory to `out` (default `RUN_DIR/run.mcap`); returns its
/// path and the messages per topic.
pub fn write_mcap(
    run_dir: &Path,
    out: Option<&Path>,
) -> Result<(PathBuf, mcap_export::ExportCounts), ViewerError> {
    let path = out.map_or_else(|| run_dir.join("run.mcap"), Path::to_path_buf);
    let file = File::create(&path).map_err(|e| ViewerError::io(&path, e))?;
    let counts = mcap_export::export(run_dir, BufWriter::new(file))?;
    Ok((path, counts))
}
