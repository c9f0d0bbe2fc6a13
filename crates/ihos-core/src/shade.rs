//! Blinn–Phong shading, two-sided, with a headlight; the constants are those of
//! [`crate::constants`], which the GPU's `shade` reads too.

pub use crate::constants::{PALETTE, PALETTE_LEN};
use crate::constants::{SHADE_AMBIENT, SHADE_DIFFUSE, SHADE_SHININESS, SHADE_SPECULAR};

/// The background colour.
pub const BACKGROUND: [u8; 4] = [24, 26, 30, 255];

/// The palette colour of surface `surface` (the palette repeats).
#[inline]
pub fn palette_color(surface: usize) -> [f64; 3] {
    PALETTE[surface % PALETTE_LEN]
}

/// The colour of a surface point with unit normal `n` seen along the unit view direction
/// `dir`, lit by a light at the eye: ambient, diffuse `|n·l|` and a Blinn–Phong highlight.
/// Two-sided: the normal's sign does not matter. Channels round to the nearest 8-bit value,
/// as a `Rgba8Unorm` target stores the GPU's colour (by adding ½ and truncating: `f64::round`
/// is a library call on baseline x86-64, a few percent of a CPU frame's phase 2).
#[inline]
pub fn shade(base: [f64; 3], n: [f64; 3], dir: [f64; 3]) -> [u8; 4] {
    let ndl = (n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2]).abs();
    // With the light at the eye the half vector is the view direction itself.
    let spec = SHADE_SPECULAR * ndl.powi(SHADE_SHININESS as i32);
    let c = base.map(|b| {
        let x = (SHADE_AMBIENT * b + SHADE_DIFFUSE * b * ndl + spec).clamp(0.0, 1.0);
        (x * 255.0 + 0.5) as u8
    });
    [c[0], c[1], c[2], 255]
}
