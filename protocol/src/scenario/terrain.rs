//! The ground of a scenario's world: `[world.terrain]` (docs/model.md, "Terrain").
//!
//! ```toml
//! [world.terrain]
//! kind = "rough"          # the relief: "flat" (default), "rough" or "steps"
//! slope = 5.0             # degrees: the whole ground tilts by this much (any relief)
//! slope_direction = 0.0   # degrees from +x, counter-clockwise: the uphill heading
//! amplitude = 0.01        # rough: m, the RMS height is amplitude / sqrt(2), peaks up to 2 x
//! wavelength = 0.3        # rough: m
//! seed = 1                # rough: the waves' directions and phases
//! # height = 0.01         # steps: m, the rise of each step
//! # spacing = 0.2         # steps: m, the run of each step along +x
//! extent = 10.0           # rough, steps: m, side of the square the relief covers
//! ```
//!
//! Heights are in the ground's own frame: `x`, `y` in the plane of the slope, `z` along its
//! normal. A slope tilts gravity, not the ground (the same physics: the laws of motion do not
//! depend on which way the world is drawn), so it can change during a run
//! (`[[world.change]]` with `slope`, `slope_direction`) without a collider moving under the
//! robot. The relief itself cannot change during a run: see [`RELIEF_CHANGE_REFUSED`].

use super::range::{Range, WorldSectionError};
use serde::{Deserialize, Serialize};

/// The relief of the ground.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TerrainKind {
    /// A plane: today's ground.
    #[default]
    Flat,
    /// A heightfield: a seeded sum of four sinusoidal waves ([`Relief::height`]).
    Rough,
    /// A staircase rising along `+x` ([`Relief::height`]).
    Steps,
}

impl TerrainKind {
    /// The name as written in a file.
    pub fn name(self) -> &'static str {
        match self {
            TerrainKind::Flat => "flat",
            TerrainKind::Rough => "rough",
            TerrainKind::Steps => "steps",
        }
    }
}

/// The `[world.terrain]` table. Every field is optional; an absent field takes the default of
/// [`Terrain::default`] (flat and level) or of its relief ([`ROUGH_DEFAULT`], [`STEPS_DEFAULT`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainSection {
    /// The relief.
    #[serde(default)]
    pub kind: Option<TerrainKind>,
    /// Tilt of the ground, degrees.
    #[serde(default)]
    pub slope: Option<f64>,
    /// Heading that climbs the slope, degrees from `+x` towards `+y`.
    #[serde(default)]
    pub slope_direction: Option<f64>,
    /// Rough: amplitude of each wave, m.
    #[serde(default)]
    pub amplitude: Option<f64>,
    /// Rough: wavelength of every wave, m.
    #[serde(default)]
    pub wavelength: Option<f64>,
    /// Rough: seed of the waves' directions and phases.
    #[serde(default)]
    pub seed: Option<u64>,
    /// Steps: rise of each step, m.
    #[serde(default)]
    pub height: Option<f64>,
    /// Steps: run of each step along `+x`, m.
    #[serde(default)]
    pub spacing: Option<f64>,
    /// Rough and steps: side of the square around the start that the relief covers, m.
    #[serde(default)]
    pub extent: Option<f64>,
}

/// Why `[[world.change]]` cannot set the relief.
pub const RELIEF_CHANGE_REFUSED: &str = "the relief cannot change during a run: a new relief \
     would appear through the modules resting on the old one, and rapier would push them out \
     with an impulse, not a motion any robot makes; only slope and slope_direction can change \
     (they turn gravity, which needs no new ground)";

/// The ranges of the `[world.terrain]` fields.
pub const TERRAIN_RANGES: [Range; 7] = [
    Range {
        field: "world.terrain.slope",
        min: 0.0,
        min_inclusive: true,
        max: 30.0,
        reason: "from level to a 30 degree ramp (tan 30 deg = 0.58, five times a wheelchair \
                 ramp's 1:12)",
    },
    Range {
        field: "world.terrain.slope_direction",
        min: -360.0,
        min_inclusive: true,
        max: 360.0,
        reason: "a heading in degrees, one turn either way",
    },
    Range {
        field: "world.terrain.amplitude",
        min: 0.0,
        min_inclusive: true,
        max: 0.025,
        reason: "peaks reach twice the amplitude: at 2.5 cm, 5 cm, more than a module's \
                 0.045 m height, bumps become obstacles, not roughness",
    },
    Range {
        field: "world.terrain.wavelength",
        min: 0.05,
        min_inclusive: true,
        max: 10.0,
        reason: "below 5 cm a wave is narrower than a module (0.047 m parts); beyond 10 m \
                 the ground is a gentle undulation",
    },
    Range {
        field: "world.terrain.height",
        min: 0.0,
        min_inclusive: true,
        max: 0.05,
        reason: "up to 5 cm, a module's height (0.045 m) and a bit",
    },
    Range {
        field: "world.terrain.spacing",
        min: 0.05,
        min_inclusive: true,
        max: 10.0,
        reason: "a step at least as long as a module part (0.047 m), at most 10 m",
    },
    Range {
        field: "world.terrain.extent",
        min: 1.0,
        min_inclusive: true,
        max: 200.0,
        reason: "from 1 m to 200 m around the start; beyond it the ground is flat at the \
                 relief's lowest level",
    },
];

/// Heightfield samples per wavelength. Between samples the collider is piecewise linear; a wave
/// of amplitude `a` and wave number `k = 2 pi / wavelength` departs from its chords by at most
/// `a k^2 c^2 / 8` for cell size `c = wavelength / 16`, that is `0.019 a`; the four waves of
/// amplitude `A / 2` together by at most `0.039 A` (0.39 mm for A = 1 cm).
pub const SAMPLES_PER_WAVELENGTH: f64 = 16.0;

/// Most heightfield samples along a side (2048^2 samples are 16 MB of `f32`).
pub const MAX_SAMPLES_PER_SIDE: f64 = 2048.0;

/// Most steps along the extent.
pub const MAX_STEPS: f64 = 2000.0;

/// The rough relief's amplitude when the table gives none, m.
const ROUGH_AMPLITUDE: f64 = 0.01;
/// The rough relief's wavelength when the table gives none, m.
const ROUGH_WAVELENGTH: f64 = 0.3;
/// The step height when the table gives none, m.
const STEP_HEIGHT: f64 = 0.01;
/// The step spacing when the table gives none, m.
const STEP_SPACING: f64 = 0.2;
/// The relief's extent when the table gives none, m.
const RELIEF_EXTENT: f64 = 10.0;

/// The rough relief when the table gives no value: amplitude 1 cm, wavelength 0.3 m, seed 0,
/// extent 10 m.
pub const ROUGH_DEFAULT: Relief = Relief::Rough {
    amplitude: ROUGH_AMPLITUDE,
    wavelength: ROUGH_WAVELENGTH,
    seed: 0,
    extent: RELIEF_EXTENT,
};

/// The staircase when the table gives no value: 1 cm steps every 0.2 m over 10 m.
pub const STEPS_DEFAULT: Relief = Relief::Steps {
    height: STEP_HEIGHT,
    spacing: STEP_SPACING,
    extent: RELIEF_EXTENT,
};

/// The relief, every value resolved.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Relief {
    /// The plane `z = 0`.
    #[default]
    Flat,
    /// `z = h(x, y)` of [`Relief::height`] for `|x|, |y| <= extent / 2`.
    Rough {
        /// m.
        amplitude: f64,
        /// m.
        wavelength: f64,
        /// Seed of the waves.
        seed: u64,
        /// m.
        extent: f64,
    },
    /// `z = height * round(x / spacing)` for `|x|, |y| <= extent / 2`.
    Steps {
        /// m.
        height: f64,
        /// m.
        spacing: f64,
        /// m.
        extent: f64,
    },
}

/// One wave of a rough relief: `z = a sin(k (x cos theta + y sin theta) + phi)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wave {
    /// Its heading, rad.
    pub theta: f64,
    /// Its phase, rad.
    pub phi: f64,
}

/// Number of waves of a rough relief.
pub const WAVES: usize = 4;

/// SplitMix64: the seeded generator of the waves (a fixed, documented sequence, so the terrain of
/// a seed never changes with a library's version).
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The waves of seed `seed`: wave `k` heads `theta_k = pi (k + u_k) / 4` (one in each quarter of
/// a half turn, so the bumps have no preferred heading) with phase `phi_k = 2 pi v_k`, where
/// `u_0, v_0, u_1, v_1, ...` are SplitMix64 draws from `seed`, each taken as its top 53 bits over
/// 2^53 (uniform in [0, 1)).
pub fn waves(seed: u64) -> [Wave; WAVES] {
    let mut state = seed;
    let mut unit = || (splitmix64(&mut state) >> 11) as f64 / (1u64 << 53) as f64;
    std::array::from_fn(|k| {
        let u = unit();
        let v = unit();
        Wave {
            theta: std::f64::consts::PI * (k as f64 + u) / WAVES as f64,
            phi: std::f64::consts::TAU * v,
        }
    })
}

impl Relief {
    /// Height of the ground at `(x, y)`, m, in the ground's frame:
    /// - flat: 0;
    /// - rough: `(A / 2) sum_k sin(2 pi (x cos theta_k + y sin theta_k) / wavelength + phi_k)`
    ///   over the four [`waves`] of the seed: RMS `A / sqrt(2)` (that of one sinusoid of amplitude
    ///   `A`), peaks at most `2 A`;
    /// - steps: `height * round(x / spacing)`: the step under the start is level 0 and spans
    ///   `-spacing / 2 <= x < spacing / 2`; the steps run across the whole extent in `y`.
    ///
    /// Outside the square of side `extent` around the origin (steps: outside the whole steps in
    /// it, [`Relief::last_step`]), [`Relief::lowest`].
    pub fn height(&self, x: f64, y: f64) -> f64 {
        match *self {
            Relief::Flat => 0.0,
            Relief::Rough {
                amplitude,
                wavelength,
                seed,
                extent,
            } => {
                if x.abs() > extent / 2.0 || y.abs() > extent / 2.0 {
                    return self.lowest();
                }
                let k = std::f64::consts::TAU / wavelength;
                waves(seed)
                    .iter()
                    .map(|w| (k * (x * w.theta.cos() + y * w.theta.sin()) + w.phi).sin())
                    .sum::<f64>()
                    * amplitude
                    / 2.0
            }
            Relief::Steps {
                height,
                spacing,
                extent,
            } => {
                let edge = (self.last_step() as f64 + 0.5) * spacing;
                if x.abs() > edge || y.abs() > extent / 2.0 {
                    return self.lowest();
                }
                height * self.step_index(x) as f64
            }
        }
    }

    /// Index of the step under `x`, `round(x / spacing)` clamped to the staircase (steps only;
    /// 0 otherwise).
    pub fn step_index(&self, x: f64) -> i64 {
        match *self {
            Relief::Steps { spacing, .. } => {
                let last = self.last_step();
                ((x / spacing).round() as i64).clamp(-last, last)
            }
            _ => 0,
        }
    }

    /// Steps: index of the highest step; the staircase is steps `-last ..= last`, the most that
    /// fit whole in the extent, covering `|x| <= (last + 1/2) spacing`. 0 for other reliefs.
    pub fn last_step(&self) -> i64 {
        match *self {
            Relief::Steps {
                spacing, extent, ..
            } => ((extent / 2.0 / spacing) - 0.5).floor().max(0.0) as i64,
            _ => 0,
        }
    }

    /// The relief's lowest level, m: the ground beyond the extent (flat: 0; rough: `-2 A`; steps:
    /// the lowest step).
    pub fn lowest(&self) -> f64 {
        match *self {
            Relief::Flat => 0.0,
            Relief::Rough { amplitude, .. } => -2.0 * amplitude,
            Relief::Steps { height, .. } => -height * self.last_step() as f64,
        }
    }

    /// The kind of this relief.
    pub fn kind(&self) -> TerrainKind {
        match self {
            Relief::Flat => TerrainKind::Flat,
            Relief::Rough { .. } => TerrainKind::Rough,
            Relief::Steps { .. } => TerrainKind::Steps,
        }
    }
}

/// The ground, every value resolved: a relief, tilted by a slope.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Terrain {
    /// The relief, in the ground's frame.
    pub relief: Relief,
    /// Tilt, degrees.
    pub slope: f64,
    /// Uphill heading, degrees from `+x` towards `+y`.
    pub slope_direction: f64,
}

impl Terrain {
    /// The upward vertical (against gravity) in the ground's frame, a unit vector:
    /// `(sin s cos d, sin s sin d, cos s)` for slope `s` and uphill heading `d`. Gravity is
    /// `-g` times it, so it pulls a robot on the ground towards `-(cos d, sin d)`, downhill.
    pub fn up(&self) -> [f64; 3] {
        let (s, d) = (self.slope.to_radians(), self.slope_direction.to_radians());
        [s.sin() * d.cos(), s.sin() * d.sin(), s.cos()]
    }

    /// Whether the ground is today's: flat and level.
    pub fn is_flat_and_level(&self) -> bool {
        self.relief == Relief::Flat && self.slope == 0.0
    }

    /// The section that gives back this terrain (what `world.toml` records): every value of its
    /// relief, none of another's.
    pub fn to_section(&self) -> TerrainSection {
        let mut s = TerrainSection {
            kind: Some(self.relief.kind()),
            slope: Some(self.slope),
            slope_direction: Some(self.slope_direction),
            ..TerrainSection::default()
        };
        match self.relief {
            Relief::Flat => {}
            Relief::Rough {
                amplitude,
                wavelength,
                seed,
                extent,
            } => {
                s.amplitude = Some(amplitude);
                s.wavelength = Some(wavelength);
                s.seed = Some(seed);
                s.extent = Some(extent);
            }
            Relief::Steps {
                height,
                spacing,
                extent,
            } => {
                s.height = Some(height);
                s.spacing = Some(spacing);
                s.extent = Some(extent);
            }
        }
        s
    }
}

fn range(field: &str) -> &'static Range {
    TERRAIN_RANGES
        .iter()
        .find(|r| r.field == field)
        .expect("every terrain field has a range")
}

/// Checks `value` (if given) against the range of `field` (a name in [`TERRAIN_RANGES`]).
pub(crate) fn check(field: &str, value: Option<f64>) -> Result<(), WorldSectionError> {
    match value {
        Some(v) => range(field).check(v),
        None => Ok(()),
    }
}

impl TerrainSection {
    /// Checks every value against [`TERRAIN_RANGES`], that no field belongs to another relief,
    /// and that the relief's collider stays within its size limits. The error names the field.
    pub fn validate(&self) -> Result<(), WorldSectionError> {
        check("world.terrain.slope", self.slope)?;
        check("world.terrain.slope_direction", self.slope_direction)?;
        check("world.terrain.amplitude", self.amplitude)?;
        check("world.terrain.wavelength", self.wavelength)?;
        check("world.terrain.height", self.height)?;
        check("world.terrain.spacing", self.spacing)?;
        check("world.terrain.extent", self.extent)?;
        let kind = self.kind.unwrap_or_default();
        let owners = [
            ("amplitude", self.amplitude.is_some(), TerrainKind::Rough),
            ("wavelength", self.wavelength.is_some(), TerrainKind::Rough),
            ("seed", self.seed.is_some(), TerrainKind::Rough),
            ("height", self.height.is_some(), TerrainKind::Steps),
            ("spacing", self.spacing.is_some(), TerrainKind::Steps),
        ];
        for (name, given, owner) in owners {
            if given && owner != kind {
                return Err(WorldSectionError {
                    field: format!("world.terrain.{name}"),
                    problem: format!(
                        "belongs to kind = \"{}\", and the terrain is kind = \"{}\"",
                        owner.name(),
                        kind.name()
                    ),
                });
            }
        }
        if self.extent.is_some() && kind == TerrainKind::Flat {
            return Err(WorldSectionError {
                field: "world.terrain.extent".into(),
                problem: "a flat ground has no relief to bound: give kind = \"rough\" or \
                          \"steps\""
                    .into(),
            });
        }
        match self.terrain().relief {
            Relief::Rough {
                wavelength, extent, ..
            } => {
                let samples = extent / wavelength * SAMPLES_PER_WAVELENGTH;
                if samples > MAX_SAMPLES_PER_SIDE {
                    return Err(WorldSectionError {
                        field: "world.terrain.extent".into(),
                        problem: format!(
                            "{extent} m of {wavelength} m waves needs {samples:.0} heightfield \
                             samples a side, {SAMPLES_PER_WAVELENGTH} per wavelength; at most \
                             {MAX_SAMPLES_PER_SIDE}: shorten the extent or lengthen the \
                             wavelength"
                        ),
                    });
                }
            }
            Relief::Steps {
                spacing, extent, ..
            } => {
                let steps = extent / spacing;
                if steps > MAX_STEPS {
                    return Err(WorldSectionError {
                        field: "world.terrain.extent".into(),
                        problem: format!(
                            "{extent} m of {spacing} m steps are {steps:.0} steps; at most \
                             {MAX_STEPS}: shorten the extent or lengthen the spacing"
                        ),
                    });
                }
            }
            Relief::Flat => {}
        }
        Ok(())
    }

    /// The terrain this table describes, defaults filled in.
    pub fn terrain(&self) -> Terrain {
        let relief = match self.kind.unwrap_or_default() {
            TerrainKind::Flat => Relief::Flat,
            TerrainKind::Rough => Relief::Rough {
                amplitude: self.amplitude.unwrap_or(ROUGH_AMPLITUDE),
                wavelength: self.wavelength.unwrap_or(ROUGH_WAVELENGTH),
                seed: self.seed.unwrap_or(0),
                extent: self.extent.unwrap_or(RELIEF_EXTENT),
            },
            TerrainKind::Steps => Relief::Steps {
                height: self.height.unwrap_or(STEP_HEIGHT),
                spacing: self.spacing.unwrap_or(STEP_SPACING),
                extent: self.extent.unwrap_or(RELIEF_EXTENT),
            },
        };
        Terrain {
            relief,
            slope: self.slope.unwrap_or(0.0),
            slope_direction: self.slope_direction.unwrap_or(0.0),
        }
    }
}

#[cfg(test)]
mod tests;
