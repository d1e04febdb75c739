//! The colours of rendered images: one 256-entry palette shared by every frame, so that GIF
//! frames and PNG strips need no colour quantisation.
//!
//! As in the paper's Fig. 7, rigid modules are dark and oscillating ones light. Each material has
//! a ramp of [`SHADES`] flat-shading levels.

/// Background above the ground.
pub const BACKGROUND: u8 = 0;
/// The ground plane.
pub const GROUND: u8 = 1;
/// Grid lines on the ground (every 10 cm).
pub const GRID: u8 = 2;
/// Labels and the distance scale.
pub const INK: u8 = 3;
/// Shadows on the ground.
pub const SHADOW: u8 = 4;
/// Lines between the panels of a strip.
pub const SEPARATOR: u8 = 5;
/// Shading levels per material.
pub const SHADES: u8 = 16;
/// First index of the rigid modules' ramp (dark).
pub const RIGID: u8 = 16;
/// First index of the oscillating modules' ramp (light).
pub const OSCILLATING: u8 = RIGID + SHADES;

/// First index of the relief's ramp (rough ground, steps).
pub const GROUND_RAMP: u8 = OSCILLATING + SHADES;

/// Base colour of rigid modules (fully lit), RGB.
pub const RIGID_RGB: [u8; 3] = [70, 82, 104];
/// Base colour of oscillating modules (fully lit), RGB.
pub const OSCILLATING_RGB: [u8; 3] = [246, 206, 132];

/// Brightness of shading level `level` (0 darkest): from 0.45 to 1.
pub fn brightness(level: u8) -> f64 {
    0.45 + 0.55 * f64::from(level.min(SHADES - 1)) / f64::from(SHADES - 1)
}

/// The shading level for a brightness in `[0.45, 1]`.
pub fn level(brightness: f64) -> u8 {
    let l = ((brightness - 0.45) / 0.55 * f64::from(SHADES - 1)).round();
    l.clamp(0.0, f64::from(SHADES - 1)) as u8
}

/// The whole palette, 256 RGB triples.
pub fn palette() -> Vec<[u8; 3]> {
    let mut p = vec![[0u8; 3]; 256];
    p[BACKGROUND as usize] = [246, 246, 243];
    p[GROUND as usize] = [214, 220, 205];
    p[GRID as usize] = [186, 194, 176];
    p[INK as usize] = [24, 24, 24];
    p[SHADOW as usize] = [176, 182, 168];
    p[SEPARATOR as usize] = [120, 120, 120];
    for (start, base) in [
        (RIGID, RIGID_RGB),
        (OSCILLATING, OSCILLATING_RGB),
        (GROUND_RAMP, [224, 230, 214]),
    ] {
        for l in 0..SHADES {
            let k = brightness(l);
            p[usize::from(start + l)] = base.map(|c| (f64::from(c) * k).round() as u8);
        }
    }
    p
}

/// The palette as the flat `r g b r g b ...` bytes image encoders take.
pub fn palette_bytes() -> Vec<u8> {
    palette().into_iter().flatten().collect()
}
