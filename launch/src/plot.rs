//! Line plots as PNG and SVG (plotters, bitmap and SVG backends only).
//!
//! Both carry the same picture: title, axis labels, tick labels and the legend. The PNG's text is
//! rasterised by plotters's `ab_glyph` feature with DejaVu Sans, which the `dejavu` crate embeds
//! in the binary (no system fonts needed; [`register_fonts`]); the SVG names the family and
//! leaves the drawing to the viewer.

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

/// The colours of a plot's lines, in order (RGB), for plots that draw a line per policy, start
/// or gene.
pub const LINE_COLORS: [(u8, u8, u8); 6] = [
    (31, 119, 180),
    (214, 39, 40),
    (44, 160, 44),
    (148, 103, 189),
    (255, 127, 14),
    (23, 190, 207),
];

/// The font family every plot's text names.
pub const FONT: &str = "sans-serif";

/// Registers DejaVu Sans as [`FONT`] for plotters's text layout and bitmap text, once per
/// process. Every drawing with text needs it first (plotters's `ab_glyph` feature knows no font
/// by itself); the embedded font always parses, so a failure here is a broken build.
pub fn register_fonts() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let registered =
            plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        assert!(
            registered.is_ok(),
            "the embedded DejaVu Sans does not parse"
        );
    });
}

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

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        area.fill(&WHITE).map_err(e)?;
        let ((x0, x1), (y0, y1)) = self.ranges();
        let mut chart = ChartBuilder::on(area)
            .margin(20)
            .caption(&self.title, (FONT, 22))
            .x_label_area_size(45)
            .y_label_area_size(65)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc(self.x.as_str())
            .y_desc(self.y.as_str())
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 16))
            .draw()
            .map_err(e)?;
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
            if !s.name.is_empty() {
                drawn.label(s.name.as_str()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
                });
            }
        }
        if self.series.iter().any(|s| !s.name.is_empty()) {
            chart
                .configure_series_labels()
                .label_font((FONT, 14))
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
        register_fonts();
        let mut pixels = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
        {
            let area = BitMapBackend::with_buffer(&mut pixels, SIZE).into_drawing_area();
            self.draw(&area).map_err(png_error)?;
        }
        write_png(&png, &pixels).map_err(|e| png_error(e.to_string()))?;
        let area = SVGBackend::new(&svg, SIZE).into_drawing_area();
        self.draw(&area).map_err(|message| PlotError {
            path: svg.clone(),
            message,
        })
    }
}

/// Encodes RGB pixels of [`SIZE`] as a PNG file.
fn write_png(path: &Path, rgb: &[u8]) -> Result<(), PngError> {
    write_rgb_png(path, rgb, SIZE)
}

/// Writing a PNG file failed.
#[derive(Debug, thiserror::Error)]
pub enum PngError {
    #[error("cannot create the file: {0}")]
    Io(#[from] std::io::Error),
    #[error("PNG encoding failed: {0}")]
    Encode(#[from] png::EncodingError),
}

/// Encodes `w` x `h` RGB pixels as a PNG file.
pub fn write_rgb_png(path: &Path, rgb: &[u8], (w, h): (u32, u32)) -> Result<(), PngError> {
    let file = std::fs::File::create(path)?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(rgb)?;
    Ok(writer.finish()?)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The RGB pixels of a PNG file of [`SIZE`].
    fn pixels(path: &Path) -> Vec<u8> {
        let decoder = png::Decoder::new(std::io::BufReader::new(
            std::fs::File::open(path).expect("png"),
        ));
        let mut reader = decoder.read_info().expect("png header");
        let mut buffer = vec![0; reader.output_buffer_size().expect("size")];
        let info = reader.next_frame(&mut buffer).expect("png frame");
        assert_eq!((info.width, info.height), SIZE);
        buffer.truncate(info.buffer_size());
        buffer
    }

    /// Pixels in the rectangle [x0, x1) x [y0, y1) that are clearly darker than white.
    fn inked(rgb: &[u8], (x0, x1): (u32, u32), (y0, y1): (u32, u32)) -> usize {
        (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| ((y * SIZE.0 + x) * 3) as usize))
            .filter(|&i| rgb[i..i + 3].iter().map(|&c| u32::from(c)).sum::<u32>() < 3 * 160)
            .count()
    }

    #[test]
    fn a_png_plot_has_its_title_axis_labels_and_legend_in_text() {
        let dir = tempfile::tempdir().expect("temp dir");
        let plot = Plot {
            title: "Best fitness over the generations".into(),
            x: "generation".into(),
            y: "fitness (m/s)".into(),
            series: vec![Series {
                name: "best".into(),
                color: (30, 90, 200),
                points: vec![(0.0, 0.0), (1.0, 0.02), (2.0, 0.03)],
                width: 2,
            }],
            references: vec![],
        };
        plot.write(dir.path(), "fig").expect("written");
        let rgb = pixels(&dir.path().join("fig.png"));
        let (w, h) = SIZE;
        // The title sits above the plot area (margin 20 px, then the caption).
        assert!(inked(&rgb, (w / 4, 3 * w / 4), (20, 42)) > 200, "no title");
        // The x axis description: the bottom of the x label area, below the tick labels.
        assert!(
            inked(&rgb, (w / 3, 2 * w / 3), (h - 42, h - 20)) > 60,
            "no x label"
        );
        // The y axis description, turned, at the left edge of the y label area.
        assert!(inked(&rgb, (20, 42), (h / 3, 2 * h / 3)) > 60, "no y label");
        // Tick labels left of the y axis.
        assert!(inked(&rgb, (45, 82), (60, h - 70)) > 60, "no y tick labels");
        // The legend box (lower right): its border and the series name.
        assert!(
            inked(&rgb, (w - 200, w - 25), (h - 140, h - 70)) > 60,
            "no legend"
        );
    }
}
