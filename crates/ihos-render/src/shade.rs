//! Blinn–Phong shading, two-sided, with a headlight.

/// Default surface colours, one per isovalue in order (then repeated).
pub const PALETTE: [[f64; 3]; 6] = [
    [0.90, 0.55, 0.25],
    [0.30, 0.60, 0.90],
    [0.45, 0.80, 0.45],
    [0.85, 0.40, 0.60],
    [0.80, 0.80, 0.35],
    [0.55, 0.50, 0.85],
];

/// The background colour.
pub const BACKGROUND: [u8; 4] = [24, 26, 30, 255];

/// The colour of a surface point with unit normal `n` seen along the unit view direction
/// `dir`, lit by a light at the eye: ambient, diffuse `|n·l|` and a Blinn–Phong highlight.
/// Two-sided: the normal is flipped to face the viewer.
pub fn shade(base: [f64; 3], n: [f64; 3], dir: [f64; 3]) -> [u8; 4] {
    let ndl = (n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2]).abs();
    // With the light at the eye the half vector is the view direction itself.
    let spec = 0.35 * ndl.powi(48);
    let c = base.map(|b| (0.12 * b + 0.88 * b * ndl + spec).clamp(0.0, 1.0));
    [c[0], c[1], c[2]]
        .map(|x| (x * 255.0).round() as u8)
        .into_iter()
        .chain([255])
        .collect::<Vec<_>>()
        .try_into()
        .expect("four channels")
}
