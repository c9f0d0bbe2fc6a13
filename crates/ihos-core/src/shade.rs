//! Blinn–Phong shading: two-sided with a headlight ([`shade()`]), or with a scene's lights
//! ([`lit`]); the constants are those of [`crate::constants`], which the GPU's `shade` reads
//! too.

pub use crate::constants::{PALETTE, PALETTE_LEN};
use crate::constants::{SHADE_AMBIENT, SHADE_DIFFUSE, SHADE_SHININESS, SHADE_SPECULAR};
use crate::vec3::{dot, normalize, sub};

/// The background colour.
pub const BACKGROUND: [u8; 4] = [24, 26, 30, 255];

/// The palette colour of surface `surface` (the palette repeats).
#[inline]
pub fn palette_color(surface: usize) -> [f64; 3] {
    PALETTE[surface % PALETTE_LEN]
}

/// The affine map `x = (v − lo) · scale` that puts a field value `v` on a colour map spanning
/// `range = [lo, hi]` (`x` from 0 at `lo` to 1 at `hi`; a reversed range reverses the map):
/// `(lo, 1 / (hi − lo))`, or `(0, 0)` — every value at the map's start — where the range is
/// empty or not finite. The host's shading and the GPU's field upload both use it.
pub fn colormap_scale([lo, hi]: [f64; 2]) -> (f64, f64) {
    let width = hi - lo;
    if width != 0.0 && width.is_finite() && lo.is_finite() {
        (lo, 1.0 / width)
    } else {
        (0.0, 0.0)
    }
}

/// `normal` turned to face the eye along a ray of direction `dir` (its side of the surface
/// the one the ray meets).
pub fn facing(normal: [f64; 3], dir: [f64; 3]) -> [f64; 3] {
    if dot(normal, dir) > 0.0 {
        normal.map(|x| -x)
    } else {
        normal
    }
}

/// The colour of a surface point with unit normal `n` seen along the unit view direction
/// `dir`, lit by a light at the eye: ambient, diffuse `|n·l|` and a Blinn–Phong highlight.
/// Two-sided: the normal's sign does not matter. Channels round to the nearest 8-bit value,
/// as a `Rgba8Unorm` target stores the GPU's colour (by adding ½ and truncating: `f64::round`
/// is a library call on baseline x86-64: a few percent of a CPU frame's phase 2 on 2026-12-20).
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

/// A light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// A light at the eye, shining along each view ray (casts no visible shadow).
    Headlight {
        /// Its strength (1: the default shading).
        intensity: f64,
    },
    /// A light at infinity.
    Directional {
        /// The unit direction its light travels in (towards the scene).
        direction: [f64; 3],
        /// Its strength.
        intensity: f64,
    },
}

/// Blinn–Phong with the scene's lights, in ihos's constants: ambient, and per light `k` its
/// intensity times `visible(k)` (1 where lit, 0 in its shadow) times a diffuse term and a
/// white highlight. `n` is the unit normal facing the viewer, `dir` the unit view ray. A
/// headlight lights both sides (`|n·l|`, as [`shade()`], which one headlight of intensity 1
/// reproduces exactly); a directional light lights the side it faces.
pub fn lit(
    base: [f64; 3],
    n: [f64; 3],
    dir: [f64; 3],
    lights: &[Light],
    visible: impl Fn(usize) -> f64,
) -> [f64; 3] {
    let mut diffuse = 0.0;
    let mut spec = 0.0;
    for (k, light) in lights.iter().enumerate() {
        let (ndl, ndh, intensity) = match *light {
            Light::Headlight { intensity } => {
                let ndl = dot(n, dir).abs();
                (ndl, ndl, intensity)
            }
            Light::Directional {
                direction,
                intensity,
            } => {
                let l = direction.map(|x| -x);
                let ndl = dot(n, l).max(0.0);
                let h = normalize(sub(l, dir));
                let ndh = if ndl > 0.0 { dot(n, h).max(0.0) } else { 0.0 };
                (ndl, ndh, intensity)
            }
        };
        if ndl == 0.0 {
            continue;
        }
        let v = intensity * visible(k);
        diffuse += v * ndl;
        spec += v * ndh.powi(SHADE_SHININESS as i32);
    }
    base.map(|b| SHADE_AMBIENT * b + SHADE_DIFFUSE * b * diffuse + SHADE_SPECULAR * spec)
}
