//! The animated GIF of a run: one frame per requested time, the camera following the root.

use crate::error::{EncodeError, ViewerError};
use crate::palette;
use crate::raster::Canvas;
use crate::recording::Recording;
use crate::render::{View, fitted_camera, render_frame};
use std::io::Write;

/// The times a replay shows, s: `from`, `from + 1/fps`, ... up to `to` (inclusive within a
/// microsecond).
pub fn frame_times(from: f64, to: f64, fps: f64) -> Result<Vec<f64>, ViewerError> {
    if !(fps.is_finite() && fps > 0.0 && fps <= 100.0) {
        return Err(ViewerError::Request {
            what: "--fps",
            problem: format!("{fps} is not in (0, 100] frames per second"),
        });
    }
    if !(from.is_finite() && to.is_finite() && from <= to) {
        return Err(ViewerError::Request {
            what: "--from/--to",
            problem: format!("[{from}, {to}] s is not a time span"),
        });
    }
    let n = ((to - from) * fps + 1e-6).floor() as u64 + 1;
    if n > 100_000 {
        return Err(ViewerError::Request {
            what: "--fps",
            problem: format!("{n} frames is too many; lower --fps or shorten --from/--to"),
        });
    }
    Ok((0..n).map(|k| from + k as f64 / fps).collect())
}

/// Renders the frames shown at `times`. `progress` is told after each frame (done, total).
pub fn render_times(
    recording: &Recording,
    view: &View,
    times: &[f64],
    mut progress: impl FnMut(usize, usize),
) -> Vec<Canvas> {
    let base = fitted_camera(recording, view, 0);
    times
        .iter()
        .enumerate()
        .map(|(k, &t)| {
            let frame = recording.frame_at(t);
            let camera = base.looking_at(recording.root(frame));
            let canvas = render_frame(recording, frame, &camera);
            progress(k + 1, times.len());
            canvas
        })
        .collect()
}

/// A looping GIF being written frame by frame (frames are not kept: a long run's replay needs
/// no more memory than one frame). GIF delays are whole centiseconds: 25 fps is exact, other
/// rates are rounded.
pub struct GifWriter<W: Write> {
    encoder: gif::Encoder<W>,
    size: (u16, u16),
    delay: u16,
    frames: usize,
}

impl<W: Write> GifWriter<W> {
    /// Starts a GIF of `width` x `height` px at `fps` frames per second.
    pub fn new(out: W, width: u32, height: u32, fps: f64) -> Result<Self, EncodeError> {
        let side =
            |what, px: u32| u16::try_from(px).map_err(|_| EncodeError::TooLarge { what, px });
        let size = (side("width", width)?, side("height", height)?);
        let mut encoder = gif::Encoder::new(out, size.0, size.1, &palette::palette_bytes())?;
        encoder.set_repeat(gif::Repeat::Infinite)?;
        Ok(GifWriter {
            encoder,
            size,
            delay: (100.0 / fps).round().clamp(1.0, 65535.0) as u16,
            frames: 0,
        })
    }

    /// Appends a frame of the GIF's size.
    pub fn frame(&mut self, canvas: &Canvas) -> Result<(), EncodeError> {
        let expected = (u32::from(self.size.0), u32::from(self.size.1));
        if (canvas.width, canvas.height) != expected {
            return Err(EncodeError::FrameSize {
                expected,
                got: (canvas.width, canvas.height),
            });
        }
        let mut frame =
            gif::Frame::from_indexed_pixels(self.size.0, self.size.1, canvas.pixels.clone(), None);
        frame.delay = self.delay;
        self.encoder.write_frame(&frame)?;
        self.frames += 1;
        Ok(())
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Writes the GIF's trailer, flushes, and returns the frame count.
    pub fn finish(self) -> Result<usize, EncodeError> {
        let mut out = self.encoder.into_inner()?;
        out.flush()?;
        Ok(self.frames)
    }
}

/// Writes frames as a looping GIF at `fps` frames per second.
pub fn write_gif<W: Write>(out: W, frames: &[Canvas], fps: f64) -> Result<(), EncodeError> {
    let Some(first) = frames.first() else {
        return Err(EncodeError::NoFrames);
    };
    let mut gif = GifWriter::new(out, first.width, first.height, fps)?;
    for canvas in frames {
        gif.frame(canvas)?;
    }
    gif.finish().map(|_| ())
}

/// Renders the frames shown at `times` straight into a GIF at `fps`; returns the frame count.
/// `progress` is told after each frame (done, total).
pub fn render_gif<W: Write>(
    recording: &Recording,
    view: &View,
    times: &[f64],
    out: W,
    fps: f64,
    mut progress: impl FnMut(usize, usize),
) -> Result<usize, EncodeError> {
    let base = fitted_camera(recording, view, 0);
    let mut gif = GifWriter::new(out, view.width, view.height, fps)?;
    for (k, &t) in times.iter().enumerate() {
        let frame = recording.frame_at(t);
        let camera = base.looking_at(recording.root(frame));
        gif.frame(&render_frame(recording, frame, &camera))?;
        progress(k + 1, times.len());
    }
    gif.finish()
}
