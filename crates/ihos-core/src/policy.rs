//! The pure rules both backends follow, beside the shared [`crate::constants`]. The WGSL
//! shaders (`shaders/common/`) implement the same rules with the same constants; the GPU
//! backend's tests pin the two together.

use ihos_mesh::vec3::{cross, normalize};

use crate::constants::{INTEGRATION_GAIN, TANGENT_HELPER_SWITCH};

/// Two unit vectors spanning the plane orthogonal to the unit normal `n`: the tangent frame of
/// a sample's quad.
#[inline]
pub fn tangent_frame(n: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let helper = if n[0].abs() < TANGENT_HELPER_SWITCH {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let t1 = normalize(cross(n, helper));
    (t1, cross(n, t1))
}

/// The fraction of a full Newton step each of phase 1's `n_i` integration steps takes.
#[inline]
pub fn integration_damping(n_i: u32) -> f64 {
    INTEGRATION_GAIN / f64::from(n_i.max(1))
}

/// A sample's quad half-size in world units: `s_q` seed spacings, the local spacing scaled by
/// the cell's mean linear size `scale` (`cbrt|det(local → world)|`).
#[inline]
pub fn quad_half_size(s_q: f64, local_spacing: f64, scale: f64) -> f64 {
    s_q * local_spacing * scale
}

/// An absolute field tolerance from one relative to the field's range (`ε1`, `ε2`).
#[inline]
pub fn field_tolerance(eps: f64, range: [f64; 2]) -> f64 {
    eps * (range[1] - range[0]).abs().max(f64::MIN_POSITIVE)
}
