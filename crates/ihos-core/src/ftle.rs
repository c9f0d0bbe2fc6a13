//! FTLE quad sizing (the paper's Section 4.2): how far apart a cell's lattice seeds land on
//! the isosurface, per seed, so that its quad covers the gap to its neighbours' samples.
//!
//! Phase 1 moves each seed along the gradient field onto the isolevel `l` (the flow map
//! `φˡ`, [`crate::projection::project`]). Where the field lines spread, neighbouring seeds
//! land farther apart than the lattice spacing `h`, and quads of a fixed size leave holes;
//! where they converge, the samples crowd and the quads overlap. The separation factor of a
//! seed `x` (Eq. 7) is `sˡ(x) = max over lattice neighbours n of |φˡ(n) − φˡ(x)| / |n − x|`,
//! and its quad is sized by `ŝ(x) = max over isolevels l of sˡ(x)` (Eq. 8) times the seed
//! spacing: [`FTLE_LEVELS`] levels spread over the cell's sampled value range, so `ŝ`
//! depends on the seeds, the projection's parameters and the field, not on the isovalue, and
//! is computed once per cell ([`crate::PreparedDataset::quad_scales`] caches it).
//!
//! Neighbours that land on another sheet of the surface, or far along a curved one, would
//! make `ŝ` far too conservative; the paper's disjoint-surface test excludes them: along the
//! segment from `φˡ(x)` to `φˡ(n)` the gradient stays (nearly) orthogonal to the segment when
//! both lie close together on one sheet, so a neighbour is excluded where the largest
//! `|cos|` of that angle (its `a_min`, Eq. 9, over [`SEGMENT_POINTS`] points, in world
//! coordinates) exceeds [`FTLE_A_MIN`] (the paper's 0.5).
//!
//! `ŝ` is clamped to `[1, FTLE_MAX]`: FTLE only ever enlarges a quad (so it cannot open a hole
//! the fixed size closes; crowded samples keep their size), and a seed whose neighbours
//! spread without bound (near a critical point of the field) gets at most [`FTLE_MAX`] times
//! its quad. A seed that lands at no level, or has no neighbour that does, keeps `ŝ = 1`.
//! The seeds of subdivided cells ([`crate::coverage`]) are not a lattice: their leaves are
//! already sized to the polynomial, and they keep `ŝ = 1`.

use ihos_mesh::Cell;
use ihos_mesh::vec3::{dot, sub};

use crate::Params;
use crate::projection::project;
use crate::sample::lattice;

/// The isolevels `ŝ` is the maximum over, spread evenly over a cell's sampled value range
/// (at the centres of as many equal intervals).
pub const FTLE_LEVELS: usize = 6;

/// The disjoint-surface test's threshold on `a_min` (Eq. 9): a neighbour is excluded where the
/// gradient's `|cos|` to the segment between the two samples exceeds it (the paper's 0.5).
pub const FTLE_A_MIN: f64 = 0.5;

/// The points along the segment between two samples where the disjoint-surface test reads the
/// gradient (the centres of as many equal pieces).
pub const SEGMENT_POINTS: usize = 8;

/// The largest `ŝ`: a quad grows at most this many times.
pub const FTLE_MAX: f64 = 8.0;

/// What a cell's `ŝ` depends on besides its polynomial: the lattice (`n_s`) and the
/// projection's parameters (`n_i`, `n_N1`, `ε1`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FtleKey {
    n_s: u32,
    n_i: u32,
    n_n1: u32,
    eps1: u64,
}

impl FtleKey {
    /// The key of `params`.
    pub fn of(params: &Params) -> Self {
        Self {
            n_s: params.n_s,
            n_i: params.n_i,
            n_n1: params.n_n1,
            eps1: params.eps1.to_bits(),
        }
    }
}

/// `ŝ` of every point of `cell`'s seed lattice ([`crate::seed_grid`], in its order) over
/// `levels`, neighbours excluded where their `a_min` exceeds `a_min` (1 keeps them all),
/// clamped to `[1, FTLE_MAX]`; `tol` is phase 1's acceptance tolerance.
pub fn separation(cell: &Cell, levels: &[f64], params: &Params, tol: f64, a_min: f64) -> Vec<f64> {
    let (points, h) = lattice(cell.shape, params.n_s);
    let side = points.iter().map(|(i, _)| i[0]).max().unwrap_or(0) + 1;
    let slot = |i: [usize; 3]| i[0] + side * (i[1] + side * i[2]);
    // Lattice position → index into `points`.
    let mut index = vec![usize::MAX; side * side * side];
    for (n, (i, _)) in points.iter().enumerate() {
        index[slot(*i)] = n;
    }
    let mut scale = vec![0.0f64; points.len()];
    for &level in levels {
        let landed: Vec<Option<[f64; 3]>> = points
            .iter()
            .map(|&(_, p)| project(cell, level, p, h, params, tol, f64::INFINITY))
            .collect();
        for (n, &(i, _)) in points.iter().enumerate() {
            let Some(x) = landed[n] else { continue };
            for axis in 0..3 {
                let mut j = i;
                j[axis] += 1;
                if j[axis] >= side {
                    continue;
                }
                let m = index[slot(j)];
                let Some(y) = landed.get(m).copied().flatten() else {
                    continue;
                };
                if same_sheet(cell, x, y, a_min) {
                    let s = dot(sub(y, x), sub(y, x)).sqrt() / h;
                    scale[n] = scale[n].max(s);
                    scale[m] = scale[m].max(s);
                }
            }
        }
    }
    scale.into_iter().map(|s| s.clamp(1.0, FTLE_MAX)).collect()
}

/// The levels of [`FTLE_LEVELS`] over the value range `range`: none for a constant cell.
pub fn levels(range: [f64; 2]) -> Vec<f64> {
    let width = range[1] - range[0];
    if width.is_nan() || width <= 0.0 {
        return Vec::new();
    }
    (0..FTLE_LEVELS)
        .map(|k| range[0] + (k as f64 + 0.5) / FTLE_LEVELS as f64 * width)
        .collect()
}

/// The disjoint-surface test between the samples `x` and `y` (local coordinates) of `cell`:
/// whether the gradient's largest `|cos|` to the segment, in world coordinates, is at most
/// `a_min` (points where the gradient vanishes say nothing).
fn same_sheet(cell: &Cell, x: [f64; 3], y: [f64; 3], a_min: f64) -> bool {
    let s = sub(y, x);
    let sw = cell.to_world.linear(s);
    let len = dot(sw, sw).sqrt();
    if len == 0.0 {
        return true;
    }
    (0..SEGMENT_POINTS).all(|k| {
        let t = (k as f64 + 0.5) / SEGMENT_POINTS as f64;
        let (_, g) = cell.poly.value_grad([0, 1, 2].map(|a| x[a] + t * s[a]));
        let gw = cell.world_gradient(g);
        let norm = dot(gw, gw).sqrt();
        // The directional derivative s·g is the same in local and world coordinates.
        norm == 0.0 || dot(s, g).abs() <= a_min * len * norm
    })
}

#[cfg(test)]
mod tests {
    use ihos_mesh::{Affine, Cell, Shape};
    use ihos_poly::{Family, Poly};

    use super::*;

    /// One Q(`degree`) hexahedron `[-1,1]³` of the polynomial with coefficients `coeff`.
    fn cell(degree: u32, coeff: impl Fn([u32; 3]) -> f64) -> Cell {
        let poly = Poly::from_fn(Family::Q, degree, coeff).unwrap();
        Cell::new(Shape::Hexahedron, Affine::IDENTITY, poly).unwrap()
    }

    fn scales(c: &Cell, range: [f64; 2], a_min: f64) -> Vec<f64> {
        separation(c, &levels(range), &Params::default(), 1e-9, a_min)
    }

    #[test]
    fn parallel_planes_keep_the_fixed_quad() {
        // f = x: seeds flow straight across, their neighbours stay a spacing apart.
        let c = cell(1, |i| if i == [1, 0, 0] { 1.0 } else { 0.0 });
        let s = scales(&c, [-1.0, 1.0], FTLE_A_MIN);
        assert!(s.iter().all(|&x| (x - 1.0).abs() < 1e-9), "{s:?}");
    }

    #[test]
    fn spreading_field_lines_enlarge_the_quads_and_converging_ones_do_not_shrink_them() {
        // f = |x|²: seeds near the centre flow out onto the spheres and spread apart.
        let c = cell(2, |i| {
            if i.iter().sum::<u32>() == 2 && i.contains(&2) {
                1.0
            } else {
                0.0
            }
        });
        let s = scales(&c, [0.0, 3.0], FTLE_A_MIN);
        let (points, _) = lattice(Shape::Hexahedron, Params::default().n_s);
        let radius = |p: [f64; 3]| dot(p, p).sqrt();
        let inner = (0..points.len())
            .min_by(|&a, &b| radius(points[a].1).total_cmp(&radius(points[b].1)))
            .unwrap();
        assert!(s[inner] > 1.5, "innermost seed: {}", s[inner]);
        assert!(s.iter().all(|&x| (1.0..=FTLE_MAX).contains(&x)));
        // A corner flows inwards onto the spheres: its samples crowd, its quad stays.
        assert_eq!(s[0], 1.0);
    }

    #[test]
    fn neighbours_on_the_other_sheet_are_excluded() {
        // f = x²: the sheets x = ±√l; seeds either side of x = 0 land on different sheets.
        let c = cell(2, |i| if i == [2, 0, 0] { 1.0 } else { 0.0 });
        let with = scales(&c, [0.0, 1.0], FTLE_A_MIN);
        assert!(with.iter().all(|&x| (x - 1.0).abs() < 1e-6), "{with:?}");
        // Without the disjoint-surface test the seeds next to x = 0 get the largest quads.
        let without = scales(&c, [0.0, 1.0], 1.0);
        assert!(without.contains(&FTLE_MAX), "{without:?}");
    }
}
