//! Thinning phase 1's samples to the quads phase 2 draws.
//!
//! Phase 1's seeds are a 3-D lattice of `k³` points per cell, each projected onto a 2-D
//! surface, so about `k` samples land per seed spacing² of surface: at the paper's `n_s = 10³`
//! and `s_q = 1.5`, each point of a sheet lies in some 90 quads (10 samples per spacing² over a
//! quad's (2 · 1.5)² spacings²), and phase 2's cost is those quads' fragments
//! ([`crate::phase2`]). Most of them are redundant: quads of nearly the same
//! place, orientation and size. [`thin`] keeps, of each cell's samples of one isovalue and
//! facing, at most [`Rule::per_voxel`] in each voxel of a local grid [`THIN_VOXEL`] times their
//! quad's half-size apart — the first in phase 1's order. Every quad keeps neighbours on all
//! sides much closer than its half-size, so the kept quads still overlap many deep, and where
//! the seeds were sparse (small `n_s`, a surface clipping a cell's corner) nothing is dropped.
//!
//! Where the kept samples are dense — at least [`Rule::dense_neighbours`] in the 3 × 3 × 3
//! voxels around a sample's, about one per seed spacing² of surface — the quads are drawn at
//! [`THIN_DENSE_SCALE`] of their size: the quad size the paper's `s_q` sets is what covers the
//! surface between samples as sparse as its seeds; where they are denser, smaller quads cover
//! it as well, and each pixel lies in about a third as many. At a sheet's edges in its cell,
//! along a fold's two sides (kept apart by their facing) and wherever the seeds were sparse the
//! neighbourhoods hold fewer samples and the quads stay whole. Measured (docs/perf-history.md):
//! 1.9× fewer fragments on the PyFR frame, holes and false hits unchanged on the test scenes,
//! the hard cases within their bounds.
//!
//! The rule depends on how many isovalues cross the cell ([`Rule::of`]): where one does (most
//! cells), one sample per voxel and smaller quads where five of the neighbourhood's voxels
//! hold one ([`ONE_SURFACE`]); where several do, two per voxel and eight neighbours
//! ([`SEVERAL_SURFACES`]), the rule everywhere before. Coarser rules everywhere were measured
//! and not kept: one sample per voxel of half the half-size (3× fewer fragments) or four per
//! voxel of the whole half-size left the hard case `254-isovalues` (`n_s = 27`, 254 sheets
//! 0.003 apart) with 1.4% of its pixels on the wrong sheet in exact depth, against 0.4%
//! unthinned: where sheets lie that close, which of them a pixel shows hangs on the quads that
//! cover it. In cells of one sheet the coarser rule draws 1.5× fewer fragments on PyFR's
//! frame; the fewer samples leave some silhouette pixels that no fragment's refinement
//! reaches, which phase 2 mends from their neighbours ([`crate::phase2`];
//! docs/perf-history.md).

use ihos_core::Sample;
use ihos_core::constants::{
    ONE_SURFACE_DENSE, ONE_SURFACE_PER_VOXEL, SEVERAL_SURFACES_DENSE, SEVERAL_SURFACES_PER_VOXEL,
    THIN_DENSE_SCALE, THIN_LEVEL_SLACK, THIN_LEVELS_PER_OCTAVE, THIN_MAX_VOXELS, THIN_VOXEL,
};
use ihos_core::vec3::dot;
use ihos_mesh::Dataset;

/// How a cell's samples are thinned (see the module's text).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rule {
    /// The most samples of one (cell, isovalue, facing) kept in one voxel.
    pub per_voxel: u32,
    /// The fewest kept samples in a voxel's neighbourhood (the 3 × 3 × 3 voxels around it,
    /// 1.5 half-sizes a side) at which its samples' quads are drawn at [`THIN_DENSE_SCALE`] of
    /// their size: about one sample per seed spacing² of the surface there, as dense as the
    /// seed lattice's columns land.
    pub dense_neighbours: u32,
}

/// The rule in a cell that one isovalue crosses: one sample per voxel, smaller quads where five
/// of the neighbourhood's voxels hold one. Measured against [`SEVERAL_SURFACES`]' rule there
/// on 2026-12-19 (docs/perf-history.md): 1.5× fewer fragments on PyFR's frame (16.3 → 10.6 per
/// hit pixel); four neighbours (1.7× fewer) left 0.010% of `dg-flow`'s 1024² frame holes
/// (five: 0.002%) and 33 of its pixels coloured otherwise than the exact renderer's (five: 20;
/// a colour count, not today's wrong-sheet depth metric).
pub const ONE_SURFACE: Rule = Rule {
    per_voxel: ONE_SURFACE_PER_VOXEL,
    dense_neighbours: ONE_SURFACE_DENSE,
};

/// The rule in a cell that several isovalues cross: two samples per voxel, and eight
/// neighbours (on PyFR the median was 10, counted 2026-12-18) for smaller quads.
pub const SEVERAL_SURFACES: Rule = Rule {
    per_voxel: SEVERAL_SURFACES_PER_VOXEL,
    dense_neighbours: SEVERAL_SURFACES_DENSE,
};

impl Rule {
    /// The rule for one cell's samples: [`ONE_SURFACE`] where they are all of one isovalue.
    pub fn of(cell_samples: &[Sample]) -> Rule {
        match cell_samples.split_first() {
            Some((first, rest)) if rest.iter().any(|s| s.surface != first.surface) => {
                SEVERAL_SURFACES
            }
            _ => ONE_SURFACE,
        }
    }
}

/// The grid cell of a sample among its cell's, packed in 64 bits: isovalue (8), quad size
/// level (8), facing (3: the dominant axis of the normal and its sign, so that the two sides
/// of a fold stay apart) and the voxel of its local position (3 × 15).
type Key = u64;

/// The key of `s` in `ds` (see [`Key`]), or `None` for a quad without a usable size or on a
/// grid too fine (never thinned).
fn key(ds: &Dataset, s: &Sample) -> Option<Key> {
    let cell = &ds.cells[s.cell as usize];
    // A curved cell's voxels are those of its tangent map at the sample.
    let to_local = cell.local_frame(s.position)?;
    let axis = to_local.linear(s.half_axes[0]);
    // Both half-axes are images of unit local vectors times s_q·h: one length in local units.
    let a = dot(axis, axis).sqrt();
    if !(a.is_finite() && a > 0.0) {
        return None;
    }
    let level = (a.log2() * THIN_LEVELS_PER_OCTAVE + THIN_LEVEL_SLACK).floor();
    let voxel = THIN_VOXEL * (level / THIN_LEVELS_PER_OCTAVE).exp2();
    let p = to_local.apply(s.position);
    let mut packed = u64::from(s.surface) << 56 | ((level as i64 + 128) as u64 & 0xff) << 48;
    let n = s.normal;
    let dominant = (0..3)
        .max_by(|&i, &j| n[i].abs().total_cmp(&n[j].abs()))
        .unwrap_or(0);
    packed |= (2 * dominant as u64 + u64::from(n[dominant] > 0.0)) << 45;
    for (i, x) in p.iter().enumerate() {
        // Local positions lie in [-1, 1] up to the inside tolerance: a sample just outside a
        // face (the rounding of one on it) is in the face's voxel, not randomly unthinned by
        // the sign of its rounding. One voxel of margin (so that the neighbourhood's voxels,
        // one below, have coordinates too).
        let v = ((x + 1.0) / voxel).floor().max(0.0) + 1.0;
        if !(1.0..THIN_MAX_VOXELS).contains(&v) {
            return None;
        }
        packed |= (v as u64) << (30 - 15 * i);
    }
    Some(packed)
}

/// One voxel's step along each local axis in a [`Key`].
const VOXEL_STEP: [u64; 3] = [1 << 30, 1 << 15, 1];

/// Whether the 3 × 3 × 3 voxels around `key`'s hold `enough` samples or more of `counts`
/// (each voxel's kept samples, sorted by key). The middle rows first: most dense
/// neighbourhoods are decided before the corners'.
fn is_dense(counts: &[(Key, u32)], key: Key, enough: u32) -> bool {
    let mut n = 0;
    for (dx, dy) in [
        (1, 1),
        (0, 1),
        (2, 1),
        (1, 0),
        (1, 2),
        (0, 0),
        (0, 2),
        (2, 0),
        (2, 2),
    ] {
        // The row of three voxels along the last axis lies together in the key order.
        // Voxel coordinates start at 1 (see `key`): the one below is 0, no borrow.
        let first = key + dx * VOXEL_STEP[0] + dy * VOXEL_STEP[1] - VOXEL_STEP.iter().sum::<u64>();
        let at = counts.partition_point(|c| c.0 < first);
        n += counts[at..]
            .iter()
            .take_while(|c| c.0 <= first + 2)
            .map(|c| c.1)
            .sum::<u32>();
        if n >= enough {
            return true;
        }
    }
    false
}

/// The samples phase 2 draws of one cell's (in phase 1's order), by the cell's [`Rule`]: the
/// first [`Rule::per_voxel`] in each voxel (see the module's text), in their order; where a
/// voxel's neighbourhood holds [`Rule::dense_neighbours`] kept samples or more, its samples'
/// quads scaled by [`THIN_DENSE_SCALE`].
pub fn thin(ds: &Dataset, cell_samples: Vec<Sample>) -> Vec<Sample> {
    let rule = Rule::of(&cell_samples);
    let mut keyed: Vec<(Key, u32)> = Vec::with_capacity(cell_samples.len());
    for (i, s) in cell_samples.iter().enumerate() {
        if let Some(k) = key(ds, s) {
            keyed.push((k, i as u32));
        }
    }
    keyed.sort_unstable();
    let voxels: Vec<&[(Key, u32)]> = keyed.chunk_by(|a, b| a.0 == b.0).collect();
    let counts: Vec<(Key, u32)> = voxels
        .iter()
        .map(|v| (v[0].0, (v.len() as u32).min(rule.per_voxel)))
        .collect();
    // Each sample's quad scale where it is drawn (samples without a key are drawn whole).
    let mut scale = vec![Some(1.0); cell_samples.len()];
    for voxel in voxels {
        let drawn = if is_dense(&counts, voxel[0].0, rule.dense_neighbours) {
            THIN_DENSE_SCALE
        } else {
            1.0
        };
        for (k, &(_, i)) in voxel.iter().enumerate() {
            scale[i as usize] = (k < rule.per_voxel as usize).then_some(drawn);
        }
    }
    cell_samples
        .into_iter()
        .zip(scale)
        .filter_map(|(mut s, k)| {
            let k = k?;
            s.half_axes = s.half_axes.map(|t| t.map(|x| k * x));
            Some(s)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use ihos_core::vec3::sub;
    use ihos_core::{Isovalues, NoProgress, Params, PreparedDataset};
    use std::collections::HashMap;

    /// Phase 1's samples of the first test scene, and its prepared dataset.
    fn scene_samples() -> (PreparedDataset, Vec<Sample>) {
        let (ds, iso) = ihos_testkit::scenes().into_iter().next().unwrap();
        let data = PreparedDataset::new(ds);
        let isos = Isovalues::new(vec![iso]).unwrap();
        let all =
            crate::phase1::project_seeds(&data, &isos, &Params::default(), &NoProgress).samples;
        (data, all)
    }

    /// Whether `kept` is sample `s`, its quad scaled by 1 or [`THIN_DENSE_SCALE`].
    fn is_drawn_from(kept: &Sample, s: &Sample) -> bool {
        let scaled = |k: f64| s.half_axes.map(|t| t.map(|x| k * x));
        (kept.position, kept.normal, kept.cell, kept.surface)
            == (s.position, s.normal, s.cell, s.surface)
            && (kept.half_axes == s.half_axes || kept.half_axes == scaled(THIN_DENSE_SCALE))
    }

    #[test]
    fn at_most_per_voxel_kept_and_a_lone_sample_never_dropped() {
        let (data, all) = scene_samples();
        let ds = data.dataset();
        let kept: Vec<Sample> = all
            .chunk_by(|a, b| a.cell == b.cell)
            .flat_map(|run| thin(ds, run.to_vec()))
            .collect();
        // Kept samples are phase 1's, in its order, their quads as they were or smaller.
        let mut rest = all.iter();
        let drawn: Vec<Sample> = kept
            .iter()
            .map(|k| {
                *rest
                    .find(|s| is_drawn_from(k, s))
                    .expect("a sample of phase 1's")
            })
            .collect();
        let tally = |samples: &[Sample]| {
            let mut t: HashMap<(u32, Key), u32> = HashMap::new();
            for s in samples {
                if let Some(k) = key(ds, s) {
                    *t.entry((s.cell, k)).or_default() += 1;
                }
            }
            t
        };
        let rules: HashMap<u32, Rule> = all
            .chunk_by(|a, b| a.cell == b.cell)
            .map(|run| (run[0].cell, Rule::of(run)))
            .collect();
        let (before, after) = (tally(&all), tally(&drawn));
        for (k, n) in &before {
            assert_eq!(after[k], (*n).min(rules[&k.0].per_voxel), "{k:?}");
        }
        // The scene's sheets are sampled densely inside and sparsely at their edges.
        let smaller = kept
            .iter()
            .zip(&drawn)
            .filter(|(k, s)| k.half_axes != s.half_axes);
        let smaller = smaller.count();
        assert!(
            smaller > kept.len() / 4 && smaller < kept.len(),
            "{smaller} of {}",
            kept.len()
        );
    }

    #[test]
    fn quads_shrink_where_samples_are_dense_and_stay_whole_where_sparse() {
        let (data, all) = scene_samples();
        let ds = data.dataset();
        // The sample nearest its cell's centre, copied on a square grid in its tangent plane
        // `step` half-sizes apart, `(2n + 1)²` of them.
        let local = |s: &Sample| ds.cells[s.cell as usize].to_local.apply(s.position);
        let centre = *all
            .iter()
            .min_by(|a, b| dot(local(a), local(a)).total_cmp(&dot(local(b), local(b))))
            .unwrap();
        let grid = |step: f64, n: i32| -> Vec<Sample> {
            let [t1, t2] = centre.half_axes;
            let mut out = Vec::new();
            for i in -n..=n {
                for j in -n..=n {
                    let (a, b) = (step * f64::from(i), step * f64::from(j));
                    let mut s = centre;
                    s.position = [0, 1, 2].map(|k| centre.position[k] + a * t1[k] + b * t2[k]);
                    out.push(s);
                }
            }
            out
        };
        // 2.5 half-sizes apart (five voxels; more than two along some local axis): every
        // sample kept, every quad whole.
        let sparse = grid(2.5, 1);
        assert_eq!(thin(ds, sparse.clone()), sparse);
        // A fifth of a half-size apart: the patch's middle drawn with smaller quads.
        let dense = grid(0.2, 5);
        let kept = thin(ds, dense.clone());
        assert!(kept.len() < dense.len());
        // The kept sample nearest the patch's middle (which of a voxel's samples are kept
        // depends on where the voxels' boundaries fall).
        let dist = |k: &Sample| {
            let d = sub(k.position, centre.position);
            dot(d, d)
        };
        let middle = kept
            .iter()
            .min_by(|a, b| dist(a).total_cmp(&dist(b)))
            .unwrap();
        let smaller = centre.half_axes.map(|t| t.map(|x| THIN_DENSE_SCALE * x));
        assert_eq!(middle.half_axes, smaller);
    }

    #[test]
    fn the_two_sides_of_a_fold_are_kept_apart() {
        let (data, all) = scene_samples();
        let one = all[0];
        let mut flipped = one;
        flipped.normal = one.normal.map(|x| -x);
        let per_voxel = ONE_SURFACE.per_voxel;
        let many: Vec<Sample> = (0..2 * per_voxel).flat_map(|_| [one, flipped]).collect();
        let kept = thin(data.dataset(), many);
        assert_eq!(kept.len(), 2 * per_voxel as usize);
        assert_eq!(
            kept.iter().filter(|s| s.normal == one.normal).count(),
            per_voxel as usize
        );
    }

    #[test]
    fn a_cell_of_several_surfaces_keeps_more_per_voxel() {
        let (data, all) = scene_samples();
        let one = all[0];
        let mut other = one;
        other.surface = one.surface + 1;
        let copies = |s: Sample| vec![s; 4 * SEVERAL_SURFACES.per_voxel as usize];
        assert_eq!(Rule::of(&copies(one)), ONE_SURFACE);
        assert_eq!(
            thin(data.dataset(), copies(one)).len(),
            ONE_SURFACE.per_voxel as usize
        );
        let both = [copies(one), copies(other)].concat();
        assert_eq!(Rule::of(&both), SEVERAL_SURFACES);
        let kept = thin(data.dataset(), both);
        for surface in [one.surface, other.surface] {
            let n = kept.iter().filter(|s| s.surface == surface).count();
            assert_eq!(n, SEVERAL_SURFACES.per_voxel as usize, "surface {surface}");
        }
    }
}
