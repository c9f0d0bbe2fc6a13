//! Coverage that adapts to the polynomial: where phase 1 puts its seeds in one cell for one
//! isovalue. Both backends seed from [`cell_seeds`].
//!
//! The paper's fixed lattice of `n_s` seeds per cell ([`crate::seed_grid`]) misses sheets of
//! the surface that lie closer together than its spacing `h`, and surface that lies between
//! its points: seeds flow to the nearest sheet, so a sheet with no seed nearer to it than to
//! its neighbours gets no sample (the hard cases `cancel-product-q8` and `cancel-random-q7`
//! lost 1.2–1.4% of their pixels so, docs/hard-cases.md). With [`Coverage::Adaptive`] (the default) a cell whose polynomial is
//! proven monotone along some axis on its whole box keeps the lattice: every line along that
//! axis meets the isosurface once, so the surface is one sheet, a graph the lattice's seeds
//! all flow onto. Every other cell is subdivided, per isovalue, by Bernstein subdivision
//! ([`ihos_poly::BernsteinBox::split`]): a sub-box whose Bernstein range excludes the
//! isovalue, or that lies outside the element, is dropped; one proven monotone along an axis
//! is a leaf; the others are split at the midpoint of the axis along which the derivative's
//! coefficients change sign most often, down to [`MIN_LEAF`] of the lattice spacing (a box
//! whose only such axes are at that width is a leaf: around a flat-gradient surface it is not
//! cut along the surface as well), with at most [`MAX_LEAVES`] leaves. Each leaf gets seeds of
//! its own, at most the base spacing apart and at least one, so every sheet, in leaves of its
//! own, gets seeds next to it. Cells of simple fields keep their `n_s` seeds; the seeds go
//! where the polynomial needs them, and only where the isovalue can be.

use ihos_mesh::{Cell, Shape};
use ihos_poly::BernsteinBox;

use crate::Coverage;
use crate::sample::seed_spacing;
use crate::{Params, PreparedDataset};

/// The smallest leaf, as a fraction of the lattice spacing: sheets closer than this share a
/// leaf (a box around a critical point on the surface stops here too).
pub const MIN_LEAF: f64 = 1.0 / 8.0;

/// The most leaves one (cell, isovalue) pair is subdivided into: a bound on its seeds (one
/// per leaf narrower than the lattice spacing).
pub const MAX_LEAVES: usize = 4096;

/// One seed: its local position and the spacing of the lattice it belongs to (which sizes
/// its quad, [`crate::policy::quad_axes`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Seed {
    /// Local coordinates.
    pub at: [f64; 3],
    /// The local spacing of its lattice.
    pub spacing: f64,
}

/// Where phase 1 seeds one (cell, isovalue) pair.
#[derive(Clone, Debug, PartialEq)]
pub enum CellSeeds {
    /// The cell's [`crate::seed_grid`] (shared by every cell of its shape).
    Lattice,
    /// The seeds of the subdivided cell's leaves: possibly none, where every sub-box that
    /// holds the element excludes the isovalue.
    Subdivided(Vec<Seed>),
}

/// The seeds of `cell` (index into `data`) for `iso` under `params` (see the module's text).
pub fn cell_seeds(data: &PreparedDataset, cell: u32, iso: f64, params: &Params) -> CellSeeds {
    if uses_lattice(data, cell, params) {
        return CellSeeds::Lattice;
    }
    let c = &data.dataset().cells[cell as usize];
    CellSeeds::Subdivided(subdivided_seeds(c, iso, seed_spacing(c.shape, params.n_s)))
}

/// Whether `params` seed `cell` (index into `data`) with the lattice for every isovalue
/// ([`CellSeeds::Lattice`]): under fixed coverage, or where the cell is monotone.
pub fn uses_lattice(data: &PreparedDataset, cell: u32, params: &Params) -> bool {
    params.coverage == Coverage::Fixed || data.monotone()[cell as usize]
}

/// The finest local seed spacing `params` can give `cell`: the lattice's, or [`MIN_LEAF`] of
/// it where the cell may be subdivided. A closed surface cannot lie in a cell monotone along
/// an axis, so under adaptive coverage a small one gets seeds this close.
pub fn finest_spacing(data: &PreparedDataset, cell: u32, params: &Params) -> f64 {
    let c = &data.dataset().cells[cell as usize];
    let h = seed_spacing(c.shape, params.n_s);
    if uses_lattice(data, cell, params) {
        h
    } else {
        MIN_LEAF * h
    }
}

/// A sub-box `[lo, hi]` of the local box with the Bernstein form on it.
struct SubBox {
    lo: [f64; 3],
    hi: [f64; 3],
    bern: BernsteinBox,
}

/// Whether the box `[lo, hi]` can meet the element: it reaches into every face's half-space.
fn meets(shape: Shape, lo: [f64; 3], hi: [f64; 3]) -> bool {
    shape.half_spaces().iter().all(|f| {
        let nearest: f64 = (0..3)
            .map(|a| f.normal[a] * if f.normal[a] > 0.0 { lo[a] } else { hi[a] })
            .sum();
        nearest <= f.offset + 1e-12
    })
}

/// The axis to split a sub-box along: of the axes along which the derivative's coefficients
/// change sign ([`BernsteinBox::sign_changes`]), the one with the most changes (then the
/// widest), if it is still wider than two [`MIN_LEAF`]s; with no such changes along any axis
/// (the field monotone along every line, but not the same way on all, as `x·y`), the widest
/// axis. `None` when the axes that need splitting are at the finest level already (a
/// flat-gradient surface, where the derivative vanishes on it: its box is not cut along the
/// surface as well).
fn split_axis(b: &SubBox, min_width: f64) -> Option<usize> {
    let width = |a: usize| b.hi[a] - b.lo[a];
    let changes = [0, 1, 2].map(|a| b.bern.sign_changes(a));
    let key = |a: usize| (changes[a], width(a));
    let best = |axes: &mut dyn Iterator<Item = usize>| {
        axes.max_by(|&a, &c| {
            let (ka, kc) = (key(a), key(c));
            ka.0.cmp(&kc.0).then(ka.1.total_cmp(&kc.1))
        })
    };
    let axis = if changes.iter().any(|&c| c > 0) {
        best(&mut (0..3).filter(|&a| changes[a] > 0))
    } else {
        best(&mut (0..3))
    }?;
    (width(axis) > 2.0 * min_width).then_some(axis)
}

/// The leaves of `cell`'s box for `iso` (breadth first, so that a budget cut leaves them
/// evenly refined), then their seeds.
fn subdivided_seeds(cell: &Cell, iso: f64, h: f64) -> Vec<Seed> {
    let min_width = MIN_LEAF * h;
    let mut queue = std::collections::VecDeque::from([SubBox {
        lo: [-1.0; 3],
        hi: [1.0; 3],
        bern: cell.poly.bernstein_box(),
    }]);
    let mut leaves = Vec::new();
    while let Some(b) = queue.pop_front() {
        if !meets(cell.shape, b.lo, b.hi) || !b.bern.may_take(iso) {
            continue;
        }
        let axis = split_axis(&b, min_width);
        let budget = leaves.len() + queue.len() + 1 < MAX_LEAVES;
        match axis {
            Some(axis) if budget && b.bern.monotone_axis().is_none() => {
                let mid = 0.5 * (b.lo[axis] + b.hi[axis]);
                let [low, high] = b.bern.split(axis);
                let (mut lo_hi, mut hi_lo) = (b.hi, b.lo);
                lo_hi[axis] = mid;
                hi_lo[axis] = mid;
                queue.push_back(SubBox {
                    lo: b.lo,
                    hi: lo_hi,
                    bern: low,
                });
                queue.push_back(SubBox {
                    lo: hi_lo,
                    hi: b.hi,
                    bern: high,
                });
            }
            _ => leaves.push((b.lo, b.hi)),
        }
    }
    let mut seeds = Vec::new();
    for (lo, hi) in leaves {
        leaf_seeds(cell.shape, lo, hi, h, &mut seeds);
    }
    seeds
}

/// The seeds of one leaf `[lo, hi]`: along each axis the centres of the fewest equal intervals
/// no longer than `h` (one for a leaf narrower than `h`, so a leaf costs a seed), and the
/// cell's own face where the leaf reaches it (surface cut off by a face still gets seeds, as
/// in the vertex-centred [`crate::seed_grid`]); points outside the element dropped.
fn leaf_seeds(shape: Shape, lo: [f64; 3], hi: [f64; 3], h: f64, out: &mut Vec<Seed>) {
    let axis = |a: usize| {
        let intervals = (((hi[a] - lo[a]) / h - 1e-9).ceil() as usize).max(1);
        let step = (hi[a] - lo[a]) / intervals as f64;
        let mut at: Vec<f64> = (0..intervals)
            .map(|i| lo[a] + (i as f64 + 0.5) * step)
            .collect();
        if lo[a] <= -1.0 {
            at.insert(0, -1.0);
        }
        if hi[a] >= 1.0 {
            at.push(1.0);
        }
        (at, step)
    };
    let [(xs, sx), (ys, sy), (zs, sz)] = [0, 1, 2].map(axis);
    let spacing = sx.max(sy).max(sz);
    for &z in &zs {
        for &y in &ys {
            for &x in &xs {
                if shape.contains([x, y, z], 1e-12) {
                    out.push(Seed {
                        at: [x, y, z],
                        spacing,
                    });
                }
            }
        }
    }
}
