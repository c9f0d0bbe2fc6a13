//! The sample layout of phase 1 and the seed grid both backends start from.

use ihos_mesh::Shape;

/// One surface sample: where a seed landed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// World position on the isosurface.
    pub position: [f64; 3],
    /// Unit world normal (the normalised gradient).
    pub normal: [f64; 3],
    /// The two half-axes of the sample's surface-tangent quad (a rectangle), in world units
    /// ([`crate::policy::quad_axes`]).
    pub half_axes: [[f64; 3]; 2],
    /// The cell.
    pub cell: u32,
    /// Which isovalue (index into the [`crate::Isovalues`]).
    pub surface: u8,
}

/// What phase 1 produced and how much work it did.
#[derive(Clone, Debug, Default)]
pub struct Samples {
    /// The samples.
    pub samples: Vec<Sample>,
    /// (cell, isovalue) pairs whose cell range contains the isovalue.
    pub pairs: usize,
    /// Seeds placed: the seeds of every (cell, isovalue) pair whose value range contains the
    /// isovalue.
    pub seeds: usize,
}

/// The most seeds per cell a seed grid holds (`Params::validate` refuses more).
pub const MAX_SEEDS: u32 = 1_000_000;

/// The points a side of [`seed_grid`]'s lattice for `shape` and `n_s` (at least 2).
fn lattice_side(shape: Shape, n_s: u32) -> usize {
    let fill = match shape {
        Shape::Hexahedron => 1.0,
        Shape::Tetrahedron => 1.0 / 6.0,
        Shape::Wedge => 0.5,
    };
    ((f64::from(n_s.min(MAX_SEEDS)) / fill).cbrt().round() as usize).max(2)
}

/// The local spacing of [`seed_grid`]'s lattice, without building it.
pub fn seed_spacing(shape: Shape, n_s: u32) -> f64 {
    2.0 / (lattice_side(shape, n_s) - 1) as f64
}

/// The seed grid of `shape` with about `n_s` points inside (`n_s` at most [`MAX_SEEDS`]): a
/// regular lattice over `[-1,1]³` whose density gives `n_s` points in the element (the
/// tetrahedron fills 1/6 of the cube, the wedge 1/2), vertex-centred (its outermost points on
/// the element's faces), and its local spacing. Both backends place exactly these seeds. A
/// cell-centred lattice leaves a layer of half a spacing along every face without seeds, and
/// surface cut off by a face inside that layer got no sample: the hard-case suite's Chebyshev
/// products lost 1.5–6% of their pixels there (`docs/hard-cases.md`).
pub fn seed_grid(shape: Shape, n_s: u32) -> (Vec<[f64; 3]>, f64) {
    let (points, h) = lattice(shape, n_s);
    (points.into_iter().map(|(_, p)| p).collect(), h)
}

/// A lattice point: its integer position `[a, b, c]` on the lattice and its local coordinates.
pub(crate) type LatticePoint = ([usize; 3], [f64; 3]);

/// [`seed_grid`]'s points in its order, each with its integer position (the neighbours of
/// FTLE's separation, [`crate::ftle`]), and the spacing.
pub(crate) fn lattice(shape: Shape, n_s: u32) -> (Vec<LatticePoint>, f64) {
    let k = lattice_side(shape, n_s);
    let h = 2.0 / (k - 1) as f64;
    let mut out = Vec::new();
    for c in 0..k {
        for b in 0..k {
            for a in 0..k {
                let p = [a, b, c].map(|i| -1.0 + 2.0 * i as f64 / (k - 1) as f64);
                if shape.contains(p, 1e-12) {
                    out.push(([a, b, c], p));
                }
            }
        }
    }
    (out, h)
}
