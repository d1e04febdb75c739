//! Line plots as PNG and SVG (plotters, bitmap and SVG backends only).
//!
//! The PNG carries no text: plotters draws text into a bitmap only with a TrueType font
//! (its `ttf` or `ab_glyph` features), and this project ships none and needs no system fonts.
//! The SVG has the title, axis labels, tick labels and the legend (SVG text needs no font file).
//! Both show the same lines in the same colours, listed in the SVG's legend.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// One line of a plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// Colour, RGB.
    pub color: (u8, u8, u8),
    /// Points (x, y), in x order.
    pub points: Vec<(f64, f64)>,
    /// Line width, px.
    pub width: u32,
}

/// A plot: title, axis descriptions and lines.
#[derive(Debug, Clone, PartialEq)]
pub struct Plot {
    /// Title.
    pub title: String,
    /// x axis description.
    pub x: String,
    /// y axis description.
    pub y: String,
    /// The lines.
    pub series: Vec<Series>,
    /// Horizontal reference lines (y, colour), e.g. a paper's values.
    pub references: Vec<(f64, (u8, u8, u8))>,
}

/// Writing a plot failed.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw {path}: {message}")]
pub struct PlotError {
    /// The file.
    pub path: PathBuf,
    /// What went wrong.
    pub message: String,
}

/// Size of both images, px.
const SIZE: (u32, u32) = (900, 560);

impl Plot {
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let points = || self.series.iter().flat_map(|s| s.points.iter());
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(x, y) in points() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        for &(y, _) in &self.references {
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if x0 > x1 {
            (x0, x1) = (0.0, 1.0);
        }
        if y0 > y1 {
            (y0, y1) = (0.0, 1.0);
        }
        if x1 - x0 < 1e-9 {
            x1 = x0 + 1.0;
        }
        let pad = ((y1 - y0) * 0.08).max(1e-3);
        ((x0, x1), (y0 - pad, y1 + pad))
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        text: bool,
    ) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        area.fill(&WHITE).map_err(e)?;
        let ((x0, x1), (y0, y1)) = self.ranges();
        let mut builder = ChartBuilder::on(area);
        builder.margin(20);
        if text {
            builder
                .caption(&self.title, ("sans-serif", 22))
                .x_label_area_size(45)
                .y_label_area_size(65);
        }
        let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(e)?;
        let mut mesh = chart.configure_mesh();
        if text {
            mesh.x_desc(self.x.as_str()).y_desc(self.y.as_str());
        } else {
            mesh.x_labels(0).y_labels(0);
        }
        mesh.draw().map_err(e)?;
        if !text {
            // Without tick labels plotters draws no grid: a light 10 x 8 grid and a frame.
            let grid = RGBColor(225, 225, 225).stroke_width(1);
            for k in 1..10 {
                let x = x0 + (x1 - x0) * f64::from(k) / 10.0;
                chart
                    .draw_series(LineSeries::new(vec![(x, y0), (x, y1)], grid))
                    .map_err(e)?;
            }
            for k in 1..8 {
                let y = y0 + (y1 - y0) * f64::from(k) / 8.0;
                chart
                    .draw_series(LineSeries::new(vec![(x0, y), (x1, y)], grid))
                    .map_err(e)?;
            }
            let frame = vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)];
            chart
                .draw_series(LineSeries::new(frame, BLACK.stroke_width(1)))
                .map_err(e)?;
        }
        for &(y, (r, g, b)) in &self.references {
            let style = RGBColor(r, g, b).stroke_width(1);
            chart
                .draw_series(DashedLineSeries::new(vec![(x0, y), (x1, y)], 8, 6, style))
                .map_err(e)?;
        }
        for s in &self.series {
            let (r, g, b) = s.color;
            let color = RGBColor(r, g, b);
            let drawn = chart
                .draw_series(LineSeries::new(
                    s.points.iter().copied(),
                    color.stroke_width(s.width),
                ))
                .map_err(e)?;
            if text && !s.name.is_empty() {
                drawn.label(s.name.as_str()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
                });
            }
        }
        if text && self.series.iter().any(|s| !s.name.is_empty()) {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::LowerRight)
                .draw()
                .map_err(e)?;
        }
        area.present().map_err(e)
    }

    /// Writes `<dir>/<stem>.png` and `<dir>/<stem>.svg`.
    pub fn write(&self, dir: &Path, stem: &str) -> Result<(), PlotError> {
        let png = dir.join(format!("{stem}.png"));
        let svg = dir.join(format!("{stem}.svg"));
        let png_error = |message: String| PlotError {
            path: png.clone(),
            message,
        };
        let mut pixels = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
        {
            let area = BitMapBackend::with_buffer(&mut pixels, SIZE).into_drawing_area();
            self.draw(&area, false).map_err(png_error)?;
        }
        write_png(&png, &pixels).map_err(png_error)?;
        let area = SVGBackend::new(&svg, SIZE).into_drawing_area();
        self.draw(&area, true).map_err(|message| PlotError {
            path: svg.clone(),
            message,
        })
    }
}

/// Encodes RGB pixels of [`SIZE`] as a PNG file.
fn write_png(path: &Path, rgb: &[u8]) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| e.to_string())?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), SIZE.0, SIZE.1);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(rgb).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())
}
