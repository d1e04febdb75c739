//! The ground a run's robot walked on, as the viewer draws it (docs/model.md, "Terrain"): the
//! terrain of the run directory's `world.toml` (no file: flat and level), its slope changes from
//! `world.csv`, and the map from the ground's frame (where every pose is recorded) to the level
//! world the pictures show.
//!
//! A slope tilts gravity in the physics, so the records are in the ground's frame. The level
//! world turns them back: from the start to the first slope change, `T(p) = M_0 p` about the
//! origin, `M_k` the rotation that takes the slope's vertical `up` (`Terrain::up`) to `+z`. At
//! the `k`-th change the ground turns about the root's position `p_k` then (the robot's own
//! place on the ground stays put): `T_k(p) = M_k (p - p_k) + T_{k-1}(p_k)`.

use crate::error::ViewerError;
use crate::vector::{Affine, V3, add_scaled, cross, dot, sub};
use protocol::scenario::{Relief, Terrain, WorldSection};
use std::path::Path;

/// The rotation that takes `terrain.up()` to `+z`: a turn by the slope about the level axis
/// `(sin d, -cos d, 0)` (Rodrigues' formula). The identity on level ground.
pub fn level_rotation(terrain: &Terrain) -> Affine {
    if terrain.slope == 0.0 {
        return Affine::IDENTITY;
    }
    let (s, d) = (
        terrain.slope.to_radians(),
        terrain.slope_direction.to_radians(),
    );
    let a = [d.sin(), -d.cos(), 0.0];
    let (c, sn) = (s.cos(), s.sin());
    let k = [[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]];
    let m = std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let id = if i == j { 1.0 } else { 0.0 };
            id * c + sn * k[i][j] + (1.0 - c) * a[i] * a[j]
        })
    });
    let h = (s / 2.0).sin();
    Affine {
        m,
        offset: [0.0; 3],
        q: [a[0] * h, a[1] * h, a[2] * h, (s / 2.0).cos()],
    }
}

/// A piece of the ground's surface: four corners in order (ground frame, m) and the outward
/// normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Facet {
    /// Corners, m.
    pub corners: [V3; 4],
    /// Unit normal, pointing out of the ground.
    pub normal: V3,
}

/// The ground of a run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Ground {
    /// The terrain at the start.
    pub terrain: Terrain,
    /// From when on each map to the level world holds, s, in time order (the first from the
    /// start).
    pub maps: Vec<(f64, Affine)>,
}

impl Ground {
    /// Flat and level.
    pub fn flat() -> Ground {
        Ground {
            terrain: Terrain::default(),
            maps: vec![(f64::NEG_INFINITY, Affine::IDENTITY)],
        }
    }

    /// The ground of `terrain` with slope changes `(time s, slope deg, direction deg)` in time
    /// order; `root_at(t)` is the root's position at time `t` (ground frame), the pivot of each.
    pub fn new(
        terrain: Terrain,
        changes: &[(f64, f64, f64)],
        root_at: impl Fn(f64) -> V3,
    ) -> Ground {
        let mut maps = vec![(f64::NEG_INFINITY, level_rotation(&terrain))];
        let mut now = terrain;
        for &(t, slope, direction) in changes {
            now.slope = slope;
            now.slope_direction = direction;
            let previous = maps.last().map_or(Affine::IDENTITY, |m| m.1);
            let pivot = root_at(t);
            let there = previous.apply(pivot);
            let mut map = level_rotation(&now);
            let turned = map.rotate(pivot);
            map.offset = sub(there, turned);
            maps.push((t, map));
        }
        Ground { terrain, maps }
    }

    /// Reads `world.toml` and `world.csv` of `run_dir` (no `world.toml`: flat and level).
    pub fn load(run_dir: &Path, root_at: impl Fn(f64) -> V3) -> Result<Ground, ViewerError> {
        let path = protocol::run_files::RunFile::World.path(run_dir);
        let text = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Ground::flat()),
            Err(e) => return Err(ViewerError::io(&path, e)),
        };
        let world: WorldSection = toml::from_str(&text).map_err(|e| ViewerError::File {
            path: path.clone(),
            problem: e.to_string(),
        })?;
        let terrain = world.terrain.map(|t| t.terrain()).unwrap_or_default();
        let csv = protocol::run_files::RunFile::WorldChanges.path(run_dir);
        let mut changes: Vec<(f64, f64, f64)> = Vec::new();
        let mut now = (terrain.slope, terrain.slope_direction);
        match std::fs::read_to_string(&csv) {
            Ok(text) => {
                for (n, line) in text.lines().enumerate().skip(1) {
                    let bad = || ViewerError::Line {
                        path: csv.clone(),
                        line: n + 1,
                        problem: format!("not tick,t,field,value: {line:?}"),
                    };
                    let cells: Vec<&str> = line.split(',').collect();
                    let [_, t, field, value] = cells[..] else {
                        return Err(bad());
                    };
                    let (t, value): (f64, f64) = (
                        t.parse().map_err(|_| bad())?,
                        value.parse().map_err(|_| bad())?,
                    );
                    match field {
                        "terrain.slope" => now.0 = value,
                        "terrain.slope_direction" => now.1 = value,
                        _ => continue,
                    }
                    match changes.last_mut() {
                        Some(last) if last.0 == t => *last = (t, now.0, now.1),
                        _ => changes.push((t, now.0, now.1)),
                    }
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(ViewerError::io(&csv, e)),
        }
        Ok(Ground::new(terrain, &changes, root_at))
    }

    /// The map from the ground's frame to the level world at time `t`, s.
    pub fn map_at(&self, t: f64) -> Affine {
        self.maps
            .iter()
            .rev()
            .find(|(from, _)| *from <= t + 1e-9)
            .or(self.maps.first())
            .map_or(Affine::IDENTITY, |m| m.1)
    }

    /// Height of the ground at `(x, y)` of its frame, m.
    pub fn height(&self, x: f64, y: f64) -> f64 {
        self.terrain.relief.height(x, y)
    }

    /// Whether the ground has a relief (anything but a plane).
    pub fn has_relief(&self) -> bool {
        self.terrain.relief != Relief::Flat
    }

    /// The surface over `lo..hi` (ground frame, m) in cells of about `cell` m (rough; at most
    /// `max_cells` a side) or step by step (steps), plus the floor beyond the relief's extent
    /// as one facet under everything. Empty for a flat ground (drawn as a plane with a grid).
    pub fn surface(&self, lo: [f64; 2], hi: [f64; 2], cell: f64, max_cells: usize) -> Vec<Facet> {
        let mut out = Vec::new();
        let up = [0.0, 0.0, 1.0];
        let floor = self.terrain.relief.lowest();
        match self.terrain.relief {
            Relief::Flat => return out,
            Relief::Rough { extent, .. } => {
                out.push(rect(lo, hi, floor, up));
                let e = extent / 2.0;
                let (lo, hi) = ([lo[0].max(-e), lo[1].max(-e)], [hi[0].min(e), hi[1].min(e)]);
                if lo[0] >= hi[0] || lo[1] >= hi[1] {
                    return out;
                }
                let n = |a: usize| {
                    (((hi[a] - lo[a]) / cell).ceil() as usize).clamp(1, max_cells.max(1))
                };
                let (nx, ny) = (n(0), n(1));
                let (dx, dy) = ((hi[0] - lo[0]) / nx as f64, (hi[1] - lo[1]) / ny as f64);
                let at = |i: usize, j: usize| {
                    let (x, y) = (lo[0] + dx * i as f64, lo[1] + dy * j as f64);
                    [x, y, self.height(x, y)]
                };
                for i in 0..nx {
                    for j in 0..ny {
                        let c = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
                        let n = cross(sub(c[2], c[0]), sub(c[3], c[1]));
                        let len = dot(n, n).sqrt();
                        let normal = if len > 0.0 { n.map(|v| v / len) } else { up };
                        out.push(Facet { corners: c, normal });
                    }
                }
            }
            Relief::Steps {
                height,
                spacing,
                extent,
            } => {
                out.push(rect(lo, hi, floor, up));
                let last = self.terrain.relief.last_step();
                let edge = (last as f64 + 0.5) * spacing;
                let (y0, y1) = (lo[1].max(-extent / 2.0), hi[1].min(extent / 2.0));
                if y0 >= y1 {
                    return out;
                }
                let first = ((lo[0] / spacing).round() as i64).max(-last);
                let end = ((hi[0] / spacing).round() as i64).min(last);
                for k in first..=end {
                    let top = height * k as f64;
                    let (x0, x1) = (
                        (spacing * (k as f64 - 0.5)).max(lo[0]).max(-edge),
                        (spacing * (k as f64 + 0.5)).min(hi[0]).min(edge),
                    );
                    if x0 >= x1 {
                        continue;
                    }
                    out.push(rect([x0, y0], [x1, y1], top, up));
                    // The riser up to the next step (or down to the floor after the last),
                    // facing -x when it rises.
                    let next = if k < last { top + height } else { floor };
                    let x = spacing * (k as f64 + 0.5);
                    if x <= hi[0] && x >= lo[0] && next != top {
                        let sign = if next > top { -1.0 } else { 1.0 };
                        out.push(Facet {
                            corners: [[x, y0, top], [x, y1, top], [x, y1, next], [x, y0, next]],
                            normal: [sign, 0.0, 0.0],
                        });
                    }
                    // The riser up from the floor before the first step.
                    if k == -last && x0 == -edge && floor != top {
                        out.push(Facet {
                            corners: [
                                [x0, y0, floor],
                                [x0, y1, floor],
                                [x0, y1, top],
                                [x0, y0, top],
                            ],
                            normal: [-1.0, 0.0, 0.0],
                        });
                    }
                }
            }
        }
        out
    }
}

/// The part of the ground a whole recording shows: the box around every root position
/// (ground frame) widened by `margin` m on every side.
pub fn region(roots: impl Iterator<Item = V3>, margin: f64) -> ([f64; 2], [f64; 2]) {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for r in roots {
        for a in 0..2 {
            lo[a] = lo[a].min(r[a]);
            hi[a] = hi[a].max(r[a]);
        }
    }
    if !(lo[0] <= hi[0] && lo[1] <= hi[1]) {
        (lo, hi) = ([0.0; 2], [0.0; 2]);
    }
    (
        [lo[0] - margin, lo[1] - margin],
        [hi[0] + margin, hi[1] + margin],
    )
}

/// The facets of the ground a whole recording shows, in the ground's frame: the relief's
/// ([`Ground::surface`], cells of a sixth of a wavelength, at most `max_cells` a side), or one
/// square for a flat ground.
pub fn recording_facets(
    ground: &Ground,
    roots: impl Iterator<Item = V3>,
    max_cells: usize,
) -> Vec<Facet> {
    let (lo, hi) = region(roots, 1.5);
    if !ground.has_relief() {
        return vec![rect(lo, hi, 0.0, [0.0, 0.0, 1.0])];
    }
    let cell = match ground.terrain.relief {
        Relief::Rough { wavelength, .. } => wavelength / 6.0,
        _ => 1.0,
    };
    ground.surface(lo, hi, cell, max_cells)
}

fn rect(lo: [f64; 2], hi: [f64; 2], z: f64, normal: V3) -> Facet {
    Facet {
        corners: [
            [lo[0], lo[1], z],
            [hi[0], lo[1], z],
            [hi[0], hi[1], z],
            [lo[0], hi[1], z],
        ],
        normal,
    }
}

/// The facets' centre, for depth sorting.
pub fn centre(f: &Facet) -> V3 {
    let mut c = [0.0; 3];
    for p in &f.corners {
        c = add_scaled(c, 0.25, *p);
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn terrain(text: &str) -> Terrain {
        toml::from_str::<protocol::scenario::TerrainSection>(text)
            .expect(text)
            .terrain()
    }

    #[test]
    fn the_level_rotation_stands_the_slopes_vertical_upright() {
        let t = terrain("slope = 10.0\nslope_direction = 30.0");
        let m = level_rotation(&t);
        let z = m.rotate(t.up());
        assert!((z[0]).abs() < 1e-12 && (z[1]).abs() < 1e-12 && (z[2] - 1.0).abs() < 1e-12);
        // The quaternion turns the same way as the matrix.
        let q = m.orient([0.0, 0.0, 0.0, 1.0]);
        let v = [1.0, 0.0, 0.0];
        let (u, w) = ([q[0], q[1], q[2]], q[3]);
        let t1 = cross(u, v);
        let t2 = cross(u, t1);
        let by_q = [
            v[0] + 2.0 * (w * t1[0] + t2[0]),
            v[1] + 2.0 * (w * t1[1] + t2[1]),
            v[2] + 2.0 * (w * t1[2] + t2[2]),
        ];
        let by_m = m.rotate(v);
        for a in 0..3 {
            assert!((by_q[a] - by_m[a]).abs() < 1e-12);
        }
        // Uphill along +x, rotated into the level world, climbs: z = sin 10 deg.
        let t = terrain("slope = 10.0");
        let up_hill = level_rotation(&t).rotate([1.0, 0.0, 0.0]);
        assert!((up_hill[2] - 10f64.to_radians().sin()).abs() < 1e-12);
    }

    #[test]
    fn a_slope_change_turns_the_ground_about_the_root_and_moves_it_not() {
        let t = terrain("slope = 5.0");
        let ground = Ground::new(t, &[(2.0, 10.0, 0.0)], |_| [1.0, 0.5, 0.03]);
        let (before, after) = (ground.map_at(1.0), ground.map_at(3.0));
        let (a, b) = (
            before.apply([1.0, 0.5, 0.03]),
            after.apply([1.0, 0.5, 0.03]),
        );
        for k in 0..3 {
            assert!((a[k] - b[k]).abs() < 1e-12);
        }
        assert_eq!(Ground::flat().map_at(5.0), Affine::IDENTITY);
    }
}
