//! [`PreparedDataset`]: a dataset with what every backend and every isovalue reuse, computed
//! once; and [`Isovalues`], a checked list of isovalues.

use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use rayon::prelude::*;

use ihos_mesh::{Dataset, IntervalTree};

use crate::coverage::uses_lattice;
use crate::ftle::{FTLE_A_MIN, FtleKey, levels, separation};
use crate::policy::field_tolerance;
use crate::policy::{Conditioning, F32_MONOMIAL_LIMIT, Precision, trustworthy};
use crate::{CoreError, Params, Progress};

/// The most isovalues one render draws: a sample and a pixel name their surface in a `u8`,
/// and `u8::MAX` means "none".
pub const MAX_SURFACES: usize = 254;

/// Isovalues to draw, one surface each, in order: finite, at most [`MAX_SURFACES`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Isovalues(Vec<f64>);

impl Isovalues {
    /// Checks and wraps a list of isovalues.
    ///
    /// # Errors
    /// [`CoreError::Isovalue`] for a NaN or infinite value, [`CoreError::TooManyIsovalues`]
    /// for more than [`MAX_SURFACES`].
    pub fn new(values: Vec<f64>) -> Result<Self, CoreError> {
        if values.len() > MAX_SURFACES {
            return Err(CoreError::TooManyIsovalues(values.len()));
        }
        if let Some(&v) = values.iter().find(|v| !v.is_finite()) {
            return Err(CoreError::Isovalue(v));
        }
        Ok(Self(values))
    }

    /// The values, in surface order.
    pub fn values(&self) -> &[f64] {
        &self.0
    }

    /// `(surface index, isovalue)` pairs, the index as samples and frames store it.
    pub fn surfaces(&self) -> impl Iterator<Item = (u8, f64)> + '_ {
        // At most MAX_SURFACES < 255 values, so the index fits.
        self.0.iter().enumerate().map(|(s, &v)| (s as u8, v))
    }
}

/// The range of a cell's values at an equispaced lattice in the element (`min(n, 5) + 1`
/// points per axis, the element's vertices included): a tight estimate of the range, where the
/// Bernstein enclosure can be hundreds of times too wide for oscillatory polynomials (`T₈`:
/// `[-143, 184]` for values in `[-1, 1]`). (Not Chebyshev points: `Tₙ` takes the same value at
/// every one of them when `n` is a multiple of their count.)
fn sampled_range(c: &ihos_mesh::Cell) -> [f64; 2] {
    let p = &c.poly;
    let m = p.degree().min(5);
    let nodes: Vec<f64> = (0..=m)
        .map(|k| 2.0 * f64::from(k) / f64::from(m) - 1.0)
        .collect();
    let mut range = [f64::INFINITY, f64::NEG_INFINITY];
    for &z in &nodes {
        for &y in &nodes {
            for &x in &nodes {
                if c.shape.contains([x, y, z], 1e-12) {
                    let v = p.value([x, y, z]);
                    range = [range[0].min(v), range[1].max(v)];
                }
            }
        }
    }
    range
}

/// A cell's [`Conditioning`], relative to its [`sampled_range`].
fn conditioning_of(c: &ihos_mesh::Cell, range: [f64; 2]) -> Conditioning {
    let p = &c.poly;
    let monomial = ihos_poly::chebyshev::conditioning(p.coeffs(), range);
    let chebyshev = (monomial > F32_MONOMIAL_LIMIT).then(|| {
        let cheb = ihos_poly::chebyshev::from_monomial(p.family(), p.degree(), p.coeffs());
        ihos_poly::chebyshev::conditioning(&cheb, range)
    });
    Conditioning {
        monomial,
        chebyshev,
    }
}

/// FTLE's quad scales, by projection parameters and cell ([`PreparedDataset::quad_scales`]).
type ScaleCache = Mutex<HashMap<(FtleKey, u32), Arc<[f32]>>>;

/// Identifies a [`PreparedDataset`] for the life of the process: what a backend's uploaded
/// data and surfaces are tagged with, so that surfaces of one dataset are never drawn with
/// another's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct DatasetId(u64);

/// A dataset ready to render: each cell's rigorous value range (Bernstein bounds) and the
/// interval tree over them, built once; the bounding box and diameter. Every backend and every
/// isovalue change reuse them.
#[derive(Debug)]
pub struct PreparedDataset {
    dataset: Dataset,
    tree: IntervalTree,
    bounds: [[f64; 3]; 2],
    diameter: f64,
    value_range: [f64; 2],
    sampled: Vec<[f64; 2]>,
    conditioning: Vec<Conditioning>,
    monotone: Vec<bool>,
    quad_scales: ScaleCache,
    id: DatasetId,
}

impl PreparedDataset {
    /// Prepares `dataset`: `O(n log n)` in the cells, plus per cell two Bernstein conversions (range, monotony)
    /// and a lattice of at most 6³ evaluations (and a Chebyshev conversion where the monomials
    /// cancel).
    pub fn new(dataset: Dataset) -> Self {
        static NEXT: AtomicU64 = AtomicU64::new(0);
        let ranges = dataset.cell_ranges();
        let sampled: Vec<[f64; 2]> = dataset.cells.iter().map(sampled_range).collect();
        let conditioning = dataset
            .cells
            .iter()
            .zip(&sampled)
            .map(|(c, &r)| conditioning_of(c, r))
            .collect();
        let monotone = dataset
            .cells
            .iter()
            .map(|c| c.poly.bernstein_box().monotone_axis().is_some())
            .collect();
        let tree = IntervalTree::new(&ranges);
        let bounds = dataset.bounds();
        let value_range = ranges
            .iter()
            .fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], r| {
                [lo.min(r[0]), hi.max(r[1])]
            });
        Self {
            bounds,
            diameter: ihos_mesh::affine::dist(bounds[0], bounds[1]),
            dataset,
            tree,
            value_range,
            sampled,
            conditioning,
            monotone,
            quad_scales: Mutex::default(),
            id: DatasetId(NEXT.fetch_add(1, Ordering::Relaxed)),
        }
    }

    /// The dataset.
    pub fn dataset(&self) -> &Dataset {
        &self.dataset
    }

    /// This preparation's identity.
    pub fn id(&self) -> DatasetId {
        self.id
    }

    /// The world bounding box of all cells.
    pub fn bounds(&self) -> [[f64; 3]; 2] {
        self.bounds
    }

    /// The bounding box's diagonal: the unit of depth errors.
    pub fn diameter(&self) -> f64 {
        self.diameter
    }

    /// The union of the cells' value ranges: no isosurface exists outside it. It contains the
    /// nodal range `Dataset::field_range` and can exceed it where polynomials overshoot
    /// their nodes.
    pub fn value_range(&self) -> [f64; 2] {
        self.value_range
    }

    /// Every cell's range of values at an equispaced lattice in its element (`min(n, 5) + 1`
    /// points per axis), in cell order: inside the true range, where the rigorous (Bernstein)
    /// range behind [`PreparedDataset::pairs`] contains it and can be far wider.
    pub fn sampled_ranges(&self) -> &[[f64; 2]] {
        &self.sampled
    }

    /// Every cell's [`Conditioning`], in cell order: which basis an `f32` backend needs
    /// ([`crate::policy::f32_basis`]) and whether a backend can be trusted with the cell
    /// ([`crate::policy::trustworthy`]).
    pub fn conditioning(&self) -> &[Conditioning] {
        &self.conditioning
    }

    /// Per cell, in cell order, whether its polynomial is proven monotone along some axis on
    /// its local box ([`ihos_poly::BernsteinBox::monotone_axis`]): such cells keep the seed
    /// lattice under adaptive coverage ([`crate::coverage`]).
    pub fn monotone(&self) -> &[bool] {
        &self.monotone
    }

    /// FTLE's quad scale `ŝ` ([`crate::ftle`]) of every seed of each of `cells`, in `cells`'
    /// order (each in [`crate::seed_grid`]'s order), where `params` ask for FTLE and seed the
    /// cell with its lattice ([`crate::coverage::uses_lattice`]); `None` elsewhere (the quads
    /// keep `s_q`). Computed in parallel where this dataset has not computed it for the same
    /// lattice and projection before (reporting each such cell to `progress`), then kept for
    /// later isovalues.
    pub fn quad_scales(
        &self,
        cells: &[u32],
        params: &Params,
        progress: &dyn Progress,
    ) -> Vec<Option<Arc<[f32]>>> {
        let scaled = |c: u32| params.ftle && uses_lattice(self, c, params);
        let key = FtleKey::of(params);
        let lock = || self.quad_scales.lock().unwrap_or_else(|e| e.into_inner());
        let missing: Vec<u32> = {
            let cache = lock();
            cells
                .iter()
                .copied()
                .filter(|&c| scaled(c) && !cache.contains_key(&(key, c)))
                .collect()
        };
        if !missing.is_empty() {
            let tol = field_tolerance(params.eps1, self.dataset.field_range);
            progress.start("FTLE quad sizes", missing.len() as u64);
            let computed: Vec<(u32, Arc<[f32]>)> = missing
                .par_iter()
                .map(|&c| {
                    let cell = &self.dataset.cells[c as usize];
                    let at = levels(self.sampled[c as usize]);
                    let s = separation(cell, &at, params, tol, FTLE_A_MIN);
                    progress.advance(1);
                    (c, s.into_iter().map(|x| x as f32).collect())
                })
                .collect();
            progress.finish();
            lock().extend(computed.into_iter().map(|(c, s)| ((key, c), s)));
        }
        let cache = lock();
        cells
            .iter()
            .map(|&c| scaled(c).then(|| cache[&(key, c)].clone()))
            .collect()
    }

    /// The cells of `cells` that `precision` cannot be trusted with
    /// ([`crate::policy::trustworthy`]): where its rounding may move the surface by more than
    /// [`crate::policy::PLACEMENT_LIMIT`] of the cell.
    pub fn untrusted(&self, cells: &[u32], precision: Precision) -> Vec<u32> {
        cells
            .iter()
            .copied()
            .filter(|&c| !trustworthy(self.conditioning[c as usize], precision))
            .collect()
    }

    /// The cells any of `isos` can cross, ascending, without repeats.
    pub fn active_any(&self, isos: &Isovalues) -> Vec<u32> {
        Self::cells_of(&self.pairs(isos))
    }

    /// The cells of pairs from [`PreparedDataset::pairs`], ascending, without repeats.
    pub fn cells_of(pairs: &[(u32, u8)]) -> Vec<u32> {
        let mut out: Vec<u32> = pairs.iter().map(|&(c, _)| c).collect();
        out.dedup();
        out
    }

    /// Every (cell, surface) pair whose cell range contains the surface's isovalue, by cell
    /// ascending, then surface: phase 1's work list.
    pub fn pairs(&self, isos: &Isovalues) -> Vec<(u32, u8)> {
        let mut out = Vec::new();
        for (s, iso) in isos.surfaces() {
            self.tree.stab(iso, |c| out.push((c as u32, s)));
        }
        out.sort_unstable();
        out
    }

    /// The isovalues of `isos` that no cell's range contains: nothing can be drawn for them.
    pub fn unreachable(&self, isos: &Isovalues) -> Vec<f64> {
        isos.values()
            .iter()
            .copied()
            .filter(|&iso| {
                let mut any = false;
                self.tree.stab(iso, |_| any = true);
                !any
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::AtomicU64;

    use super::*;
    use crate::NoProgress;

    /// Counts the cells reported.
    #[derive(Default)]
    struct Count(AtomicU64);

    impl Progress for Count {
        fn start(&self, _: &'static str, _: u64) {}
        fn advance(&self, n: u64) {
            self.0.fetch_add(n, Ordering::Relaxed);
        }
        fn finish(&self) {}
    }

    #[test]
    fn isovalues_must_be_finite_and_at_most_max_surfaces() {
        assert!(
            matches!(Isovalues::new(vec![0.0, f64::NAN]), Err(CoreError::Isovalue(v)) if v.is_nan())
        );
        assert!(matches!(
            Isovalues::new(vec![f64::INFINITY]),
            Err(CoreError::Isovalue(_))
        ));
        assert!(matches!(
            Isovalues::new(vec![0.0; MAX_SURFACES + 1]),
            Err(CoreError::TooManyIsovalues(n)) if n == MAX_SURFACES + 1
        ));
        let isos = Isovalues::new(vec![0.5; MAX_SURFACES]).unwrap();
        assert_eq!(isos.surfaces().last(), Some((253, 0.5)));
    }

    #[test]
    fn pairs_are_exactly_the_cells_whose_rigorous_range_holds_the_isovalue() {
        for name in ["tangle", "dg-flow"] {
            let data = PreparedDataset::new(ihos_mesh::builtin::builtin(name).unwrap());
            let ranges = data.dataset().cell_ranges();
            let [lo, hi] = data.value_range();
            assert!(lo <= data.dataset().field_range[0] && data.dataset().field_range[1] <= hi);
            let values: Vec<f64> = (0..=8)
                .map(|k| lo + (hi - lo) * f64::from(k) / 8.0)
                .collect();
            let isos = Isovalues::new(values.clone()).unwrap();
            let mut want = Vec::new();
            for (c, r) in ranges.iter().enumerate() {
                // The sampled range is inside the rigorous one.
                let s = data.sampled_ranges()[c];
                assert!(
                    r[0] <= s[0] && s[1] <= r[1],
                    "{name} cell {c}: {s:?} outside {r:?}"
                );
                for (k, &v) in values.iter().enumerate() {
                    if r[0] <= v && v <= r[1] {
                        want.push((c as u32, k as u8));
                    }
                }
            }
            want.sort_unstable();
            assert_eq!(data.pairs(&isos), want, "{name}");
            let cells = data.active_any(&isos);
            assert!(cells.windows(2).all(|w| w[0] < w[1]));
            assert_eq!(cells, PreparedDataset::cells_of(&want));
            let beyond = Isovalues::new(vec![hi + 1.0, 0.5 * (lo + hi), lo - 1.0]).unwrap();
            assert_eq!(data.unreachable(&beyond), [hi + 1.0, lo - 1.0], "{name}");
            // The box holds every cell's vertices; the diameter is its diagonal.
            let [blo, bhi] = data.bounds();
            for p in data.dataset().cells.iter().flat_map(|c| c.world_vertices()) {
                assert!((0..3).all(|a| blo[a] <= p[a] && p[a] <= bhi[a]));
            }
            assert!((data.diameter() - ihos_mesh::affine::dist(blo, bhi)).abs() == 0.0);
        }
    }

    #[test]
    fn ftle_quad_scales_are_computed_once_per_lattice_and_kept() {
        let data = PreparedDataset::new(ihos_mesh::builtin::builtin("tangle").unwrap());
        let cells: Vec<u32> = (0..data.dataset().cells.len() as u32).collect();
        let without = Params::default();
        assert!(
            data.quad_scales(&cells, &without, &NoProgress)
                .iter()
                .all(Option::is_none)
        );
        // FTLE sizes the quads of cells seeded with the lattice: all of them with fixed
        // coverage.
        let ftle = Params {
            ftle: true,
            coverage: crate::Coverage::Fixed,
            ..without
        };
        let count = Count::default();
        let first = data.quad_scales(&cells, &ftle, &count);
        let computed = count.0.load(Ordering::Relaxed);
        assert!(computed > 0 && first.iter().any(Option::is_some));
        let again = data.quad_scales(&cells, &ftle, &count);
        assert_eq!(
            count.0.load(Ordering::Relaxed),
            computed,
            "kept, not computed again"
        );
        assert_eq!(first, again);
        // Another lattice is another computation.
        let other = Params { n_s: 512, ..ftle };
        data.quad_scales(&cells, &other, &count);
        assert!(count.0.load(Ordering::Relaxed) > computed);
        // Two preparations are told apart.
        let twin = PreparedDataset::new(ihos_mesh::builtin::builtin("tangle").unwrap());
        assert_ne!(twin.id(), data.id());
    }
}
