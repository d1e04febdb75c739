//! A small rasteriser: an indexed-colour canvas with a depth buffer, convex polygons filled at
//! pixel centres with depth interpolated across them, lines, and text in a tiny bitmap font.

use crate::camera::Projected;
use crate::font;

/// An image of palette indices with one depth value per pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct Canvas {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
    /// Palette index of each pixel, row by row from the top left.
    pub pixels: Vec<u8>,
    depth: Vec<f64>,
}

impl Canvas {
    /// A canvas filled with colour `background`, every depth at infinity.
    pub fn new(width: u32, height: u32, background: u8) -> Canvas {
        let n = width as usize * height as usize;
        Canvas {
            width,
            height,
            pixels: vec![background; n],
            depth: vec![f64::INFINITY; n],
        }
    }

    /// The palette index at pixel `(x, y)`, if inside.
    pub fn get(&self, x: u32, y: u32) -> Option<u8> {
        (x < self.width && y < self.height)
            .then(|| self.pixels[y as usize * self.width as usize + x as usize])
    }

    /// Forgets every depth: whatever is drawn next covers what is there.
    pub fn clear_depth(&mut self) {
        self.depth.iter_mut().for_each(|d| *d = f64::INFINITY);
    }

    /// Sets one pixel without a depth test (ignored outside the canvas).
    pub fn put(&mut self, x: i64, y: i64, colour: u8) {
        if x >= 0
            && y >= 0
            && (x as u64) < u64::from(self.width)
            && (y as u64) < u64::from(self.height)
        {
            self.pixels[y as usize * self.width as usize + x as usize] = colour;
        }
    }

    /// Fills a convex polygon (either winding) with `colour` where it is nearer than what is
    /// there. A pixel is covered when its centre is inside or on the edge; its depth is the
    /// polygon's plane at the centre (exact for a planar face under an orthographic camera).
    pub fn fill_convex(&mut self, points: &[Projected], colour: u8) {
        if points.len() < 3 {
            return;
        }
        // Signed area: its sign is the winding; a face seen edge-on covers nothing.
        let mut area = 0.0;
        for (k, a) in points.iter().enumerate() {
            let b = &points[(k + 1) % points.len()];
            area += a.x * b.y - b.x * a.y;
        }
        if area.abs() < 1e-9 {
            return;
        }
        let sign = area.signum();
        let Some((da, db, dc)) = depth_plane(points) else {
            return;
        };
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in points {
            x0 = x0.min(p.x);
            x1 = x1.max(p.x);
            y0 = y0.min(p.y);
            y1 = y1.max(p.y);
        }
        let clamp = |v: f64, max: u32| v.clamp(0.0, f64::from(max)) as u32;
        let (i0, i1) = (
            clamp((x0 - 0.5).floor(), self.width),
            clamp((x1 + 0.5).ceil(), self.width),
        );
        let (j0, j1) = (
            clamp((y0 - 0.5).floor(), self.height),
            clamp((y1 + 0.5).ceil(), self.height),
        );
        for j in j0..j1 {
            let cy = f64::from(j) + 0.5;
            for i in i0..i1 {
                let cx = f64::from(i) + 0.5;
                let inside = points.iter().enumerate().all(|(k, a)| {
                    let b = &points[(k + 1) % points.len()];
                    sign * ((b.x - a.x) * (cy - a.y) - (b.y - a.y) * (cx - a.x)) >= 0.0
                });
                if !inside {
                    continue;
                }
                let depth = da * cx + db * cy + dc;
                let idx = j as usize * self.width as usize + i as usize;
                if depth < self.depth[idx] {
                    self.depth[idx] = depth;
                    self.pixels[idx] = colour;
                }
            }
        }
    }

    /// Draws a line of width 1 px between two points, without a depth test.
    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), colour: u8) {
        let steps = (b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil().max(1.0) as i64;
        if steps > 100_000 {
            return;
        }
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            let x = a.0 + (b.0 - a.0) * t;
            let y = a.1 + (b.1 - a.1) * t;
            self.put(x.floor() as i64, y.floor() as i64, colour);
        }
    }

    /// Fills an axis-aligned rectangle of pixels `[x, x + w) x [y, y + h)`, without a depth test.
    pub fn rect(&mut self, x: i64, y: i64, w: i64, h: i64, colour: u8) {
        for j in y..y + h {
            for i in x..x + w {
                self.put(i, j, colour);
            }
        }
    }

    /// Writes `text` with its top-left corner at `(x, y)`, each font pixel `size` px square.
    /// Characters the font lacks are left blank.
    pub fn text(&mut self, x: i64, y: i64, text: &str, size: i64, colour: u8) {
        let mut cx = x;
        for c in text.chars() {
            let glyph = font::glyph(c);
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..font::WIDTH {
                    if bits & (1 << (font::WIDTH - 1 - col)) != 0 {
                        self.rect(
                            cx + col as i64 * size,
                            y + row as i64 * size,
                            size,
                            size,
                            colour,
                        );
                    }
                }
            }
            cx += (font::WIDTH as i64 + 1) * size;
        }
    }

    /// Width of `text` in px at font pixel size `size`.
    pub fn text_width(text: &str, size: i64) -> i64 {
        let n = text.chars().count() as i64;
        (n * (font::WIDTH as i64 + 1) - 1).max(0) * size
    }

    /// Copies `other` into this canvas with its top-left corner at `(x, y)` (clipped).
    pub fn blit(&mut self, other: &Canvas, x: i64, y: i64) {
        for j in 0..other.height {
            for i in 0..other.width {
                let c = other.pixels[j as usize * other.width as usize + i as usize];
                self.put(x + i64::from(i), y + i64::from(j), c);
            }
        }
    }
}

/// The plane `depth = a x + b y + c` through the first three vertices that span it.
fn depth_plane(p: &[Projected]) -> Option<(f64, f64, f64)> {
    let o = p[0];
    for k in 1..p.len() - 1 {
        let (u, v) = (p[k], p[k + 1]);
        let (ux, uy, uz) = (u.x - o.x, u.y - o.y, u.depth - o.depth);
        let (vx, vy, vz) = (v.x - o.x, v.y - o.y, v.depth - o.depth);
        let det = ux * vy - uy * vx;
        if det.abs() > 1e-9 {
            let a = (uz * vy - vz * uy) / det;
            let b = (ux * vz - vx * uz) / det;
            return Some((a, b, o.depth - a * o.x - b * o.y));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64, depth: f64) -> Projected {
        Projected { x, y, depth }
    }

    #[test]
    fn a_square_covers_the_pixels_whose_centres_it_contains() {
        let mut c = Canvas::new(10, 10, 0);
        c.fill_convex(
            &[
                p(2.0, 2.0, 0.0),
                p(5.0, 2.0, 0.0),
                p(5.0, 6.0, 0.0),
                p(2.0, 6.0, 0.0),
            ],
            7,
        );
        let covered = c.pixels.iter().filter(|&&v| v == 7).count();
        assert_eq!(covered, 3 * 4);
        assert_eq!(c.get(2, 2), Some(7));
        assert_eq!(c.get(4, 5), Some(7));
        assert_eq!(c.get(5, 5), Some(0));
    }

    #[test]
    fn the_nearer_polygon_wins_whatever_the_drawing_order() {
        let square = |d: f64| {
            [
                p(0.0, 0.0, d),
                p(4.0, 0.0, d),
                p(4.0, 4.0, d),
                p(0.0, 4.0, d),
            ]
        };
        let mut c = Canvas::new(4, 4, 0);
        c.fill_convex(&square(1.0), 1);
        c.fill_convex(&square(2.0), 2);
        assert!(c.pixels.iter().all(|&v| v == 1));
    }
}
