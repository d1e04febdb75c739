//! A labelled heatmap of one value over a grid of two parameters, as SVG and PNG (the same
//! picture in both): title, axis labels, tick labels, the value in every cell, and a colour bar
//! that can mark a reference value (a paper's number) and outline the cells within its
//! tolerance. The colour map is shared with the link sweep's heatmaps ([`super::plot`]).

use crate::plot::{FONT, register_fonts, write_rgb_png};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// A value to compare every cell with: drawn on the colour bar; the cells within
/// `value +- tolerance` are outlined.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    /// The value, in the heatmap's unit.
    pub value: f64,
    /// Half-width of the band around it (e.g. the paper's standard deviation); 0: no band.
    pub tolerance: f64,
    /// Its name on the colour bar ("paper 0.38").
    pub label: String,
}

/// A heatmap: `values[y][x]` over `x_ticks` (columns, left to right) and `y_ticks` (rows, top to
/// bottom); a `None` cell is grey and labelled "no run".
#[derive(Debug, Clone, PartialEq)]
pub struct Heatmap {
    /// Title, above the grid.
    pub title: String,
    /// The x axis: its parameter and unit.
    pub x_label: String,
    /// The y axis: its parameter and unit.
    pub y_label: String,
    /// Column labels.
    pub x_ticks: Vec<String>,
    /// Row labels.
    pub y_ticks: Vec<String>,
    /// The values, row by row.
    pub values: Vec<Vec<Option<f64>>>,
    /// Decimals of the value printed in each cell.
    pub decimals: usize,
    /// What the colour bar marks, if anything.
    pub reference: Option<Reference>,
}

/// Dark blue (low) to yellow (high), by `t` in [0, 1] (a viridis-like map).
pub fn color(t: f64) -> RGBColor {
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

/// Size of one grid cell, px.
const CELL: (i32, i32) = (110, 70);
/// Margins around the grid, px: left, top, right (with the colour bar), bottom.
const MARGIN: (i32, i32, i32, i32) = (90, 60, 150, 70);

impl Heatmap {
    /// The image size, px, for this grid.
    pub fn size(&self) -> (u32, u32) {
        let (l, t, r, b) = MARGIN;
        let w = l + r + CELL.0 * self.x_ticks.len().max(1) as i32;
        let h = t + b + CELL.1 * self.y_ticks.len().max(1) as i32;
        (w.max(520) as u32, h.max(300) as u32)
    }

    /// The range the colours span: every finite value and the reference.
    fn range(&self) -> (f64, f64) {
        let values = self.values.iter().flatten().flatten().copied();
        let reference = self.reference.as_ref().map(|r| r.value);
        let (lo, hi) = values
            .chain(reference)
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        if lo.is_finite() && hi > lo {
            (lo, hi)
        } else if lo.is_finite() {
            (lo - 0.5, lo + 0.5)
        } else {
            (0.0, 1.0)
        }
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let (lo, hi) = self.range();
        let t = |v: f64| (v - lo) / (hi - lo);
        let font = (FONT, 14).into_font();
        let centre = Pos::new(HPos::Center, VPos::Center);
        let (l, top, _, _) = MARGIN;
        let (cw, ch) = CELL;
        let (nx, ny) = (self.x_ticks.len() as i32, self.y_ticks.len() as i32);
        let within = |v: f64| {
            self.reference
                .as_ref()
                .is_some_and(|r| r.tolerance > 0.0 && (v - r.value).abs() <= r.tolerance)
        };
        for (yi, row) in self.values.iter().enumerate().take(ny as usize) {
            for (xi, value) in row.iter().enumerate().take(nx as usize) {
                let (x0, y0) = (l + xi as i32 * cw, top + yi as i32 * ch);
                let value = value.filter(|v| v.is_finite());
                let fill = value.map_or(RGBColor(190, 190, 190), |v| color(t(v)));
                root.draw(&Rectangle::new(
                    [(x0, y0), (x0 + cw - 1, y0 + ch - 1)],
                    fill.filled(),
                ))
                .map_err(e)?;
                if value.is_some_and(within) {
                    root.draw(&Rectangle::new(
                        [(x0 + 2, y0 + 2), (x0 + cw - 3, y0 + ch - 3)],
                        RED.stroke_width(3),
                    ))
                    .map_err(e)?;
                }
                let label =
                    value.map_or("no run".to_string(), |v| format!("{v:.*}", self.decimals));
                let ink = if value.is_some_and(|v| t(v) > 0.6) {
                    BLACK
                } else {
                    WHITE
                };
                root.draw(&Text::new(
                    label,
                    (x0 + cw / 2, y0 + ch / 2),
                    font.clone().color(&ink).pos(centre),
                ))
                .map_err(e)?;
            }
        }
        let (gw, gh) = (nx * cw, ny * ch);
        root.draw(&Text::new(
            self.title.clone(),
            (l, 20),
            (FONT, 17).into_font(),
        ))
        .map_err(e)?;
        root.draw(&Text::new(
            format!("{} →", self.x_label),
            (l + gw / 2, top + gh + 45),
            font.clone().color(&BLACK).pos(centre),
        ))
        .map_err(e)?;
        root.draw(&Text::new(
            format!("{} ↓", self.y_label),
            (8, top - 18),
            font.clone(),
        ))
        .map_err(e)?;
        for (xi, tick) in self.x_ticks.iter().enumerate() {
            root.draw(&Text::new(
                tick.clone(),
                (l + xi as i32 * cw + cw / 2, top + gh + 16),
                font.clone().color(&BLACK).pos(centre),
            ))
            .map_err(e)?;
        }
        let right = Pos::new(HPos::Right, VPos::Center);
        for (yi, tick) in self.y_ticks.iter().enumerate() {
            root.draw(&Text::new(
                tick.clone(),
                (l - 10, top + yi as i32 * ch + ch / 2),
                font.clone().color(&BLACK).pos(right),
            ))
            .map_err(e)?;
        }
        self.draw_bar(root, (l + gw + 20, top), gh.max(CELL.1), (lo, hi))
    }

    /// The colour bar at `(x, y)`, `height` px tall, from `lo` (bottom) to `hi` (top), with the
    /// reference marked.
    fn draw_bar<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        (x, y): (i32, i32),
        height: i32,
        (lo, hi): (f64, f64),
    ) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let width = 18;
        for py in 0..height {
            let t = 1.0 - f64::from(py) / f64::from((height - 1).max(1));
            root.draw(&Rectangle::new(
                [(x, y + py), (x + width, y + py + 1)],
                color(t).filled(),
            ))
            .map_err(e)?;
        }
        let font = (FONT, 12).into_font();
        let left = Pos::new(HPos::Left, VPos::Center);
        let at = |v: f64| y + ((1.0 - (v - lo) / (hi - lo)) * f64::from(height - 1)).round() as i32;
        for v in [lo, hi] {
            root.draw(&Text::new(
                format!("{v:.*}", self.decimals),
                (x + width + 4, at(v)),
                font.clone().color(&BLACK).pos(left),
            ))
            .map_err(e)?;
        }
        if let Some(r) = &self.reference {
            let py = at(r.value);
            root.draw(&PathElement::new(
                vec![(x - 6, py), (x + width + 6, py)],
                RED.stroke_width(3),
            ))
            .map_err(e)?;
            root.draw(&Text::new(
                r.label.clone(),
                (x + width + 4, py + 14),
                font.clone().color(&RED).pos(left),
            ))
            .map_err(e)?;
        }
        Ok(())
    }

    /// Writes `<stem>.svg` and `<stem>.png` into `dir`.
    pub fn write(&self, dir: &Path, stem: &str) -> Result<(), crate::plot::PlotError> {
        register_fonts();
        let size = self.size();
        let error = |path: &Path| {
            let path = path.to_path_buf();
            move |message: String| crate::plot::PlotError { path, message }
        };
        let svg = dir.join(format!("{stem}.svg"));
        {
            let root = SVGBackend::new(&svg, size).into_drawing_area();
            self.draw(&root)
                .and_then(|()| root.present().map_err(|e| e.to_string()))
                .map_err(error(&svg))?;
        }
        let png = dir.join(format!("{stem}.png"));
        let mut pixels = vec![0u8; (size.0 * size.1 * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
            self.draw(&root)
                .and_then(|()| root.present().map_err(|e| e.to_string()))
                .map_err(error(&png))?;
        }
        write_rgb_png(&png, &pixels, size).map_err(|e| error(&png)(e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_colour_map_runs_from_dark_blue_to_yellow_and_clamps_outside() {
        assert_eq!(color(0.0), RGBColor(68, 1, 84));
        assert_eq!(color(1.0), RGBColor(253, 231, 37));
        assert_eq!(color(-3.0), color(0.0));
        assert_eq!(color(7.0), color(1.0));
        assert_eq!(color(f64::NAN), color(0.0));
    }

    #[test]
    fn the_colours_span_the_values_and_the_reference() {
        let map = Heatmap {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            x_ticks: vec!["1".into(), "2".into()],
            y_ticks: vec!["a".into()],
            values: vec![vec![Some(0.1), Some(0.2)]],
            decimals: 2,
            reference: Some(Reference {
                value: 0.38,
                tolerance: 0.07,
                label: "paper".into(),
            }),
        };
        assert_eq!(map.range(), (0.1, 0.38));
        let single = Heatmap {
            values: vec![vec![Some(0.2), None]],
            reference: None,
            ..map
        };
        assert_eq!(single.range(), (0.2 - 0.5, 0.2 + 0.5));
    }
}
