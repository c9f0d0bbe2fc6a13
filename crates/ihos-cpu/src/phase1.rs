//! Phase 1 (object space): seeds in every active cell (where [`cell_seeds`] puts them), moved towards the isolevel along the
//! gradient, projected by directional Newton, kept when they land on the surface inside their
//! cell. Runs per isovalue set (and when the data or phase-1 parameters change), not per frame.

use ihos_core::constants::{INTEGRATION_MAX_STEP, PROJECTION_MAX_STEP, SEED_INSIDE_TOL};
use ihos_core::coverage::{CellSeeds, Seed, cell_seeds};
use ihos_core::policy::{field_tolerance, integration_damping, quad_axes};
use ihos_core::vec3::normalize;
use ihos_core::{Isovalues, Params, PreparedDataset, Progress, Sample, Samples, seed_grid};
use ihos_mesh::Cell;
use rayon::prelude::*;

/// One damped gradient-Newton step towards `f = iso` (Eq. 2 scaled by `damping`), at most
/// `max_len` long in local units; `None` at a critical point (no direction to move in).
fn gradient_step(
    cell: &Cell,
    iso: f64,
    p: [f64; 3],
    damping: f64,
    max_len: f64,
) -> Option<[f64; 3]> {
    let (v, g) = cell.poly.value_grad(p);
    let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
    if g2.is_nan() || g2 <= 0.0 || g2.is_infinite() {
        return None;
    }
    let mut s = -(v - iso) / g2 * damping;
    let len = s.abs() * g2.sqrt();
    if len > max_len {
        s *= max_len / len;
    }
    Some([0, 1, 2].map(|a| p[a] + s * g[a]))
}

/// Projects one seed (local coordinates) onto `f = iso` in `cell`; `None` when it leaves the
/// cell or does not converge to within `tol`.
fn project(
    cell: &Cell,
    iso: f64,
    seed: [f64; 3],
    h: f64,
    params: &Params,
    tol: f64,
) -> Option<[f64; 3]> {
    let mut p = seed;
    // Gradient-guided integration: n_i damped steps of the Newton flow, each at most
    // INTEGRATION_MAX_STEP seed spacings, to bring the seed near the isolevel.
    let damping = integration_damping(params.n_i);
    for _ in 0..params.n_i {
        p = gradient_step(cell, iso, p, damping, INTEGRATION_MAX_STEP * h)?;
    }
    for _ in 0..params.n_n1 {
        p = gradient_step(cell, iso, p, 1.0, PROJECTION_MAX_STEP * h)?;
        if !cell.shape.contains(p, SEED_INSIDE_TOL) {
            return None;
        }
        if (cell.poly.value(p) - iso).abs() <= tol {
            return Some(p);
        }
    }
    None
}

/// Runs phase 1 for `isos` over the cells of `data` whose ranges contain them, calling
/// `progress` once per active cell (from worker threads).
pub fn run(
    data: &PreparedDataset,
    isos: &Isovalues,
    params: &Params,
    progress: &dyn Progress,
) -> Samples {
    let ds = data.dataset();
    let tol = field_tolerance(params.eps1, ds.field_range);
    // The work list, grouped by cell: (cell, its surfaces).
    let mut cells: Vec<(u32, Vec<u8>)> = Vec::new();
    let pairs = data.pairs(isos);
    for &(c, s) in &pairs {
        match cells.last_mut() {
            Some((last, list)) if *last == c => list.push(s),
            _ => cells.push((c, vec![s])),
        }
    }
    progress.start("phase 1", cells.len() as u64);
    let per_cell: Vec<(usize, Vec<Sample>)> = cells
        .par_iter()
        .map(|(c, surfaces)| {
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
                let seeds = match cell_seeds(data, *c, iso, params) {
                    CellSeeds::Lattice => &lattice,
                    CellSeeds::Subdivided(seeds) => {
                        subdivided = seeds;
                        &subdivided
                    }
                };
                placed += seeds.len();
                for seed in seeds {
                    let h = seed.spacing;
                    if let Some(p) = project(cell, iso, seed.at, h, params, tol) {
                        let (_, g) = cell.poly.value_grad(p);
                        let n = normalize(cell.world_gradient(g));
                        if n.iter().all(|x| x.is_finite()) {
                            out.push(Sample {
                                position: cell.to_world.apply(p),
                                normal: n,
                                half_axes: quad_axes(&cell.to_world, g, params.s_q, h),
                                cell: *c,
                                surface: s,
                            });
                        }
                    }
                }
            }
            (placed, out)
        })
        .inspect(|_| progress.advance(1))
        .collect();
    progress.finish();
    let seeds = per_cell.iter().map(|(n, _)| n).sum();
    Samples {
        samples: per_cell.into_iter().flat_map(|(_, s)| s).collect(),
        pairs: pairs.len(),
        seeds,
    }
}
