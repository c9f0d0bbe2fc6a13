//! Thinning phase 1's samples to the quads phase 2 draws.
//!
//! Phase 1's seeds are a 3-D lattice of `k³` points per cell, each projected onto a 2-D
//! surface, so about `k` samples land per seed spacing² of surface: at the paper's `n_s = 10³`
//! and `s_q = 1.5`, each point of a sheet lies in some 80 quads, and phase 2's cost is those
//! quads' fragments ([`crate::phase2`]). Most of them are redundant: quads of nearly the same
//! place, orientation and size. [`thin`] keeps, of each cell's samples of one isovalue and
//! facing, at most [`PER_VOXEL`] in each voxel of a local grid [`VOXEL`] times their quad's
//! half-size apart — the first in phase 1's order. Every quad keeps neighbours on all sides
//! much closer than its half-size, so the kept quads still overlap many deep, and where the
//! seeds were sparse (small `n_s`, a surface clipping a cell's corner) nothing is dropped.
//!
//! Measured with phase 1's near seeds ([`crate::phase1::SEED_REACH`]; README, "Rendering"):
//! 3.4–7.3× fewer fragments at the paper's defaults on 1024² frames (1.4× at s_q 0.75), with
//! holes and false hits against the exact renderer the same to 0.001% of the pixels, and every
//! hard case within its bounds. Coarser rules were measured and not kept:
//! one sample per voxel of half the half-size (3× fewer fragments) or four per voxel of the
//! whole half-size left the hard case `254-isovalues` (`n_s = 27`, 254 sheets 0.003 apart)
//! with 1.4% of its pixels on the wrong sheet in exact depth, against 0.4% unthinned.

use ihos_core::Sample;
use ihos_core::vec3::dot;
use ihos_mesh::Dataset;

/// The most samples of one (cell, isovalue, facing) kept in one voxel (see the module's
/// text).
pub const PER_VOXEL: u32 = 2;

/// The voxel's side as a fraction of its samples' quad half-size: with [`PER_VOXEL`], at
/// least 32 samples' worth of quads may overlap each quad's area before any is dropped.
pub const VOXEL: f64 = 0.5;

/// Steps of the voxel size per octave: samples whose quads differ in size by more than
/// 2^(1/8) (FTLE's scales, adaptive coverage's finer leaves) fall in different grids, each
/// voxel within 9% below [`VOXEL`] of its samples' half-size.
const LEVELS_PER_OCTAVE: f64 = 8.0;

/// Voxels a side of the local box a grid may have: finer grids (quads below 2⁻¹³ of the cell)
/// are not thinned.
const MAX_VOXELS: f64 = 16384.0;

/// The grid cell of a sample among its cell's, packed in 64 bits: isovalue (8), quad size
/// level (8), facing (3: the dominant axis of the normal and its sign, so that the two sides
/// of a fold stay apart) and the voxel of its local position (3 × 15).
type Key = u64;

/// The key of `s` in `ds` (see [`Key`]), or `None` for a quad without a usable size or on a
/// grid too fine (never thinned).
fn key(ds: &Dataset, s: &Sample) -> Option<Key> {
    let cell = &ds.cells[s.cell as usize];
    let axis = cell.to_local.linear(s.half_axes[0]);
    // Both half-axes are images of unit local vectors times s_q·h: one length in local units.
    let a = dot(axis, axis).sqrt();
    if !(a.is_finite() && a > 0.0) {
        return None;
    }
    let level = (a.log2() * LEVELS_PER_OCTAVE).floor();
    let voxel = VOXEL * (level / LEVELS_PER_OCTAVE).exp2();
    let p = cell.to_local.apply(s.position);
    let mut packed = u64::from(s.surface) << 56 | ((level as i64 + 128) as u64 & 0xff) << 48;
    let n = s.normal;
    let dominant = (0..3)
        .max_by(|&i, &j| n[i].abs().total_cmp(&n[j].abs()))
        .unwrap_or(0);
    packed |= (2 * dominant as u64 + u64::from(n[dominant] > 0.0)) << 45;
    for (i, x) in p.iter().enumerate() {
        // Local positions lie in [-1, 1] up to the inside tolerance; one voxel of margin.
        let v = ((x + 1.0) / voxel).floor() + 1.0;
        if !(0.0..MAX_VOXELS).contains(&v) {
            return None;
        }
        packed |= (v as u64) << (30 - 15 * i);
    }
    Some(packed)
}

/// The samples phase 2 draws of one cell's (in phase 1's order): the first [`PER_VOXEL`] in
/// each voxel (see the module's text), in their order.
pub fn thin(ds: &Dataset, cell_samples: Vec<Sample>) -> Vec<Sample> {
    let mut keyed: Vec<(Key, u32)> = Vec::with_capacity(cell_samples.len());
    for (i, s) in cell_samples.iter().enumerate() {
        if let Some(k) = key(ds, s) {
            keyed.push((k, i as u32));
        }
    }
    keyed.sort_unstable();
    let mut kept = vec![true; cell_samples.len()];
    for group in keyed.chunk_by(|a, b| a.0 == b.0) {
        for &(_, i) in group.iter().skip(PER_VOXEL as usize) {
            kept[i as usize] = false;
        }
    }
    cell_samples
        .into_iter()
        .zip(kept)
        .filter_map(|(s, k)| k.then_some(s))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use ihos_core::{Isovalues, NoProgress, Params, PreparedDataset};
    use std::collections::HashMap;

    #[test]
    fn at_most_per_voxel_kept_and_a_lone_sample_never_dropped() {
        let (ds, iso) = ihos_testkit::scenes().into_iter().next().unwrap();
        let data = PreparedDataset::new(ds);
        let isos = Isovalues::new(vec![iso]).unwrap();
        let all = crate::phase1::run(&data, &isos, &Params::default(), &NoProgress).samples;
        let ds = data.dataset();
        let kept: Vec<Sample> = all
            .chunk_by(|a, b| a.cell == b.cell)
            .flat_map(|run| thin(ds, run.to_vec()))
            .collect();
        let tally = |samples: &[Sample]| {
            let mut t: HashMap<(u32, Key), u32> = HashMap::new();
            for s in samples {
                *t.entry((s.cell, key(ds, s).unwrap())).or_default() += 1;
            }
            t
        };
        let (before, after) = (tally(&all), tally(&kept));
        for (k, n) in &before {
            assert_eq!(after[k], (*n).min(PER_VOXEL), "{k:?}");
        }
        // Kept samples are phase 1's, in its order.
        let mut rest = all.iter();
        assert!(kept.iter().all(|k| rest.any(|s| s == k)));
    }

    #[test]
    fn the_two_sides_of_a_fold_are_kept_apart() {
        let (ds, iso) = ihos_testkit::scenes().into_iter().next().unwrap();
        let data = PreparedDataset::new(ds);
        let isos = Isovalues::new(vec![iso]).unwrap();
        let one = crate::phase1::run(&data, &isos, &Params::default(), &NoProgress).samples[0];
        let mut flipped = one;
        flipped.normal = one.normal.map(|x| -x);
        let many: Vec<Sample> = (0..2 * PER_VOXEL).flat_map(|_| [one, flipped]).collect();
        let kept = thin(data.dataset(), many);
        assert_eq!(kept.len(), 2 * PER_VOXEL as usize);
        assert_eq!(
            kept.iter().filter(|s| s.normal == one.normal).count(),
            PER_VOXEL as usize
        );
    }
}
