//! Phase 1 (object space): seeds in every active cell (where [`cell_seeds`] puts them), moved
//! towards the isolevel along the gradient, projected by directional Newton, kept when they
//! land on the surface inside their cell. Runs per isovalue set (and when the data or phase-1
//! parameters change), not per frame. [`project_seeds`] projects every seed (the paper's phase
//! 1); [`project_seeds_thinned`], what both backends draw, only the seeds near the surface, and
//! thins the samples ([`crate::thinning`]; the GPU's phase 1 does the same on the device).

use ihos_core::coverage::{CellSeeds, Seed, cell_seeds};
use ihos_core::policy::{field_tolerance, quad_axes, seed_reach};
use ihos_core::projection::project;
use ihos_core::vec3::normalize;
use ihos_core::{Isovalues, Params, PreparedDataset, Progress, Sample, Samples, seed_grid};
use rayon::prelude::*;

/// Runs phase 1 for `isos` over the cells of `data` whose ranges contain them, calling
/// `progress` once per active cell (from worker threads): every sample projected.
pub fn project_seeds(
    data: &PreparedDataset,
    isos: &Isovalues,
    params: &Params,
    progress: &dyn Progress,
) -> Samples {
    samples(data, isos, params, progress, false).0
}

/// [`project_seeds`] for what phase 2 draws: only seeds within [`seed_reach`] of the surface
/// projected, each cell's samples thinned ([`crate::thinning::thin`]); and how many samples
/// were projected.
pub fn project_seeds_thinned(
    data: &PreparedDataset,
    isos: &Isovalues,
    params: &Params,
    progress: &dyn Progress,
) -> (Samples, usize) {
    samples(data, isos, params, progress, true)
}

/// Phase 1 (see [`project_seeds`]); where `drawn` is set, for what phase 2 draws (see
/// [`project_seeds_thinned`]); and the count of samples projected.
fn samples(
    data: &PreparedDataset,
    isos: &Isovalues,
    params: &Params,
    progress: &dyn Progress,
    drawn: bool,
) -> (Samples, usize) {
    let ds = data.dataset();
    let tol = field_tolerance(params.eps1, ds.field_range);
    let reach = if drawn {
        seed_reach(params.s_q)
    } else {
        f64::INFINITY
    };
    // The work list, grouped by cell: (cell, its surfaces).
    let mut cells: Vec<(u32, Vec<u8>)> = Vec::new();
    let pairs = data.pairs(isos);
    for &(c, s) in &pairs {
        match cells.last_mut() {
            Some((last, list)) if *last == c => list.push(s),
            _ => cells.push((c, vec![s])),
        }
    }
    // FTLE's quad scales, where asked for.
    let ids: Vec<u32> = cells.iter().map(|&(c, _)| c).collect();
    let scales = data.quad_scales(&ids, params, progress);
    progress.start("phase 1", cells.len() as u64);
    let per_cell: Vec<(usize, usize, Vec<Sample>)> = cells
        .par_iter()
        .zip(&scales)
        .map(|((c, surfaces), scale)| {
            let cell = &ds.cells[*c as usize];
            let (lattice, h) = seed_grid(cell.shape, params.n_s);
            let lattice: Vec<Seed> = lattice
                .into_iter()
                .map(|at| Seed { at, spacing: h })
                .collect();
            let (mut placed, mut out) = (0, Vec::new());
            for &s in surfaces {
                let iso = isos.values()[usize::from(s)];
                let subdivided;
                let (seeds, quad_scales) = match cell_seeds(data, *c, iso, params) {
                    CellSeeds::Lattice => (&lattice, scale.as_deref()),
                    CellSeeds::Subdivided(seeds) => {
                        subdivided = seeds;
                        (&subdivided, None)
                    }
                };
                placed += seeds.len();
                for (k, seed) in seeds.iter().enumerate() {
                    let h = seed.spacing;
                    let s_q = params.s_q * quad_scales.map_or(1.0, |s| f64::from(s[k]));
                    if let Some(p) = project(cell, iso, seed.at, h, params, tol, reach * h) {
                        let (_, g) = cell.poly.value_grad(p);
                        let n = normalize(cell.world_gradient_at(p, g));
                        if n.iter().all(|x| x.is_finite()) {
                            // A curved cell's quad is sized by its tangent map at the sample.
                            out.push(Sample {
                                position: cell.world(p),
                                normal: n,
                                half_axes: quad_axes(&cell.tangent_map(p), g, s_q, h),
                                cell: *c,
                                surface: s,
                            });
                        }
                    }
                }
            }
            let projected = out.len();
            if drawn {
                out = crate::thinning::thin(ds, out);
            }
            (placed, projected, out)
        })
        .inspect(|_| progress.advance(1))
        .collect();
    progress.finish();
    let seeds = per_cell.iter().map(|(n, _, _)| n).sum();
    let projected = per_cell.iter().map(|(_, n, _)| n).sum();
    let samples = Samples {
        samples: per_cell.into_iter().flat_map(|(_, _, s)| s).collect(),
        pairs: pairs.len(),
        seeds,
    };
    (samples, projected)
}
