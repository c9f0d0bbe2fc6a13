//! Phase 1 (object space): seeds in every active cell, moved towards the isolevel along the
//! gradient, projected by directional Newton, kept when they land on the surface inside their
//! cell. Runs per isovalue (and when data or parameters change), not per frame.

use ihos_mesh::{Cell, Dataset, Shape};
use rayon::prelude::*;

use crate::Params;

/// One surface sample: where a seed landed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// World position on the isosurface.
    pub position: [f64; 3],
    /// Unit world normal (the normalised gradient).
    pub normal: [f64; 3],
    /// Half the side of the sample's surface-tangent quad, in world units (`s_q` × the seed
    /// spacing).
    pub half_size: f64,
    /// The cell.
    pub cell: u32,
    /// Which isovalue.
    pub surface: u8,
}

/// What phase 1 produced and how much work it did.
#[derive(Clone, Debug, Default)]
pub struct Samples {
    /// The samples.
    pub samples: Vec<Sample>,
    /// Seeds placed: the seeds of every (cell, isovalue) pair whose value range contains the
    /// isovalue.
    pub seeds: usize,
}

/// The seed grid of `shape` with about `n_s` points inside: a regular lattice over `[-1,1]³`
/// whose density gives `n_s` points in the element (the tetrahedron fills 1/6 of the cube, the
/// wedge 1/2), cell-centred, and its local spacing.
pub fn seed_grid(shape: Shape, n_s: u32) -> (Vec<[f64; 3]>, f64) {
    let fill = match shape {
        Shape::Hexahedron => 1.0,
        Shape::Tetrahedron => 1.0 / 6.0,
        Shape::Wedge => 0.5,
    };
    let k = ((f64::from(n_s) / fill).cbrt().round() as usize).max(1);
    let h = 2.0 / k as f64;
    let mut out = Vec::new();
    for c in 0..k {
        for b in 0..k {
            for a in 0..k {
                let p = [a, b, c].map(|i| -1.0 + (i as f64 + 0.5) * h);
                if shape.contains(p, 0.0) {
                    out.push(p);
                }
            }
        }
    }
    (out, h)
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
    let step = |p: [f64; 3], damping: f64, max_len: f64| -> Option<[f64; 3]> {
        let (v, g) = cell.poly.value_grad(p);
        let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
        if g2.is_nan() || g2 <= 0.0 || g2.is_infinite() {
            return None; // a critical point: no direction to move in
        }
        // The Newton step along the gradient (Eq. 2), damped and bounded in length.
        let mut s = -(v - iso) / g2 * damping;
        let len = s.abs() * g2.sqrt();
        if len > max_len {
            s *= max_len / len;
        }
        Some([0, 1, 2].map(|a| p[a] + s * g[a]))
    };
    // Gradient-guided integration: n_i damped steps (the Newton flow over unit time), each at
    // most one seed spacing long, to bring the seed near the isolevel.
    let dt = 1.0 / f64::from(params.n_i.max(1));
    for _ in 0..params.n_i {
        p = step(p, dt * 4.0, h)?;
    }
    for _ in 0..params.n_n1 {
        p = step(p, 1.0, 2.0 * h)?;
        if !cell.shape.contains(p, 1e-9) {
            return None;
        }
        if (cell.poly.value(p) - iso).abs() <= tol {
            return Some(p);
        }
    }
    None
}

/// Runs phase 1 for the isovalues `isos` over the cells `active` of `ds`.
pub fn run(ds: &Dataset, active: &[u32], isos: &[f64], params: &Params) -> Samples {
    run_with_progress(ds, active, isos, params, &|| {})
}

/// [`run`], calling `cell_done` after each active cell (from worker threads), for progress
/// reports.
pub fn run_with_progress(
    ds: &Dataset,
    active: &[u32],
    isos: &[f64],
    params: &Params,
    cell_done: &(dyn Fn() + Sync),
) -> Samples {
    let scale = (ds.field_range[1] - ds.field_range[0])
        .abs()
        .max(f64::MIN_POSITIVE);
    let tol = params.eps1 * scale;
    let per_cell: Vec<(usize, Vec<Sample>)> = active
        .par_iter()
        .map(|&c| {
            let cell = &ds.cells[c as usize];
            let (seeds, h) = seed_grid(cell.shape, params.n_s);
            // World spacing: the local spacing times the cell's mean linear scale.
            let world_h = h * cell.to_world.det().abs().cbrt();
            let range = ihos_poly::element_range(&cell.poly);
            let mut out = Vec::new();
            let mut placed = 0;
            for (s, &iso) in isos.iter().enumerate() {
                if iso < range[0] || iso > range[1] {
                    continue;
                }
                placed += seeds.len();
                for &seed in &seeds {
                    if let Some(p) = project(cell, iso, seed, h, params, tol) {
                        let (_, g) = cell.poly.value_grad(p);
                        let n = crate::vec3::normalize(cell.world_gradient(g));
                        out.push(Sample {
                            position: cell.to_world.apply(p),
                            normal: n,
                            half_size: params.s_q * world_h,
                            cell: c,
                            surface: s as u8,
                        });
                    }
                }
            }
            (placed, out)
        })
        .inspect(|_| cell_done())
        .collect();
    let seeds = per_cell.iter().map(|(n, _)| n).sum();
    Samples {
        samples: per_cell.into_iter().flat_map(|(_, s)| s).collect(),
        seeds,
    }
}
