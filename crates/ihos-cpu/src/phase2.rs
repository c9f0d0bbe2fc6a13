//! Phase 2 on the CPU (image space): every sample's surface-tangent quad is rasterised; each
//! covered pixel's view ray starts at the quad and is refined by `n_N2` directional Newton
//! steps along the ray (Eq. 3) in the cell's local coordinates, and a few steps more where
//! they converge only linearly (a multiple root, see [`refine`]). A fragment is kept when it
//! converged (`|f − iso| ≤ ε2` of the field's range and the next Newton step shorter than
//! `CONVERGED_STEP`, or a sign change that close), lies inside the cell and its gradient is
//! within the angle threshold of the sample's normal (else it jumped to another sheet). Tiles
//! of the image run in parallel; within a tile, samples are taken cell by cell front to back.

use ihos_core::constants::{
    CONVERGED_STEP, FRAGMENT_INSIDE_TOL, GRAZING_COS, MULTIPLE_ROOT_RATIO, MULTIPLE_ROOT_STEPS,
};
use ihos_core::policy::field_tolerance;
use ihos_core::shade::{BACKGROUND, palette_color, shade};
use ihos_core::vec3::{add_scaled, dot, normalize, sub};
use ihos_core::{Camera, CoreError, DepthMode, Frame, Isovalues, Params, Sample, Samples};
use ihos_mesh::Dataset;
use ihos_poly::Poly;
use rayon::prelude::*;

/// Work counts of a phase-2 pass.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Fragments (pixels covered by quads) examined.
    pub fragments: u64,
    /// Fragments that converged and passed every test.
    pub accepted: u64,
}

const TILE: u32 = 32;

/// The multiplicity of the root that Newton steps of ratio `ratio` (this step over the last)
/// approach: `m` steps of `1 − 1/m` ratio at an `m`-fold root; 1 for a ratio below
/// [`MULTIPLE_ROOT_RATIO`]'s window (a simple root, converging faster than linearly), 0
/// above it (no convergence to speak of).
fn multiplicity(ratio: f64) -> f64 {
    if ratio.abs() < MULTIPLE_ROOT_RATIO[0] {
        1.0
    } else if (MULTIPLE_ROOT_RATIO[0]..MULTIPLE_ROOT_RATIO[1]).contains(&ratio) {
        (1.0 / (1.0 - ratio)).round()
    } else {
        0.0
    }
}

/// The directional Newton refinement of one fragment along `d` from the local point `p0`, and
/// its convergence test: the parameter along `d` of the root and the local gradient there, or
/// `None` when it did not converge.
///
/// `n` Newton steps (Eq. 3); then, where the field is already within `tol` of `iso` but the
/// steps shrink only linearly — a root of multiplicity `m` (a flat gradient on the surface),
/// where each step covers `1/m` of the distance — up to [`MULTIPLE_ROOT_STEPS`] steps
/// lengthened by the `m` their ratio shows (`ρ = (m − 1)/m`), which converge quadratically
/// again. The point converged when `|f − iso| ≤ tol` and either the next Newton step is at
/// most [`CONVERGED_STEP`] long, or — at a multiple root, where the gradient is rounding and
/// the next step meaningless — `f − iso` changes sign across `±CONVERGED_STEP` along the ray: a
/// crossing is then proven that close, and the gradient at the bracket's ends gives the normal.
/// A point converged by the step test moves by that last step too, lengthened by the
/// [`multiplicity`] its ratio shows, where this brings the field closer to the isovalue.
fn refine(
    poly: &Poly,
    p0: [f64; 3],
    d: [f64; 3],
    iso: f64,
    n: u32,
    tol: f64,
) -> Option<(f64, [f64; 3])> {
    let (mut u, mut last) = (0.0, f64::NAN);
    for _ in 0..n {
        let (v, dv) = poly.value_dir(add_scaled(p0, u, d), d);
        if dv == 0.0 || !dv.is_finite() {
            break;
        }
        last = (v - iso) / dv;
        u -= last;
    }
    let length = dot(d, d).sqrt();
    for k in 0..=MULTIPLE_ROOT_STEPS {
        let (v, g) = poly.value_grad(add_scaled(p0, u, d));
        if v.is_nan() || (v - iso).abs() > tol {
            return None;
        }
        // The next Newton step: a converged root when short. That step is taken too (it is
        // computed already), lengthened by the multiplicity its ratio to the last shows,
        // where it brings the field closer to the isovalue: at a simple root the hit's error
        // goes from the step's length to about its square (1e-8 → 1e-14 of the diameter on the
        // hard cases), at a triple root from a third of the distance to rounding; where value
        // and gradient are both rounding the step is noise and the check refuses it.
        let step = (v - iso) / dot(g, d);
        let ratio = step / last;
        if step.abs() * length <= CONVERGED_STEP {
            let polished = u - multiplicity(ratio) * step;
            let closer = (poly.value(add_scaled(p0, polished, d)) - iso).abs() < (v - iso).abs();
            return Some((if closer { polished } else { u }, g));
        }
        if k == MULTIPLE_ROOT_STEPS
            || !(MULTIPLE_ROOT_RATIO[0]..MULTIPLE_ROOT_RATIO[1]).contains(&ratio)
        {
            break;
        }
        u -= multiplicity(ratio) * step;
        last = step;
    }
    let h = CONVERGED_STEP / length;
    let (a, ga) = poly.value_grad(add_scaled(p0, u - h, d));
    let (b, gb) = poly.value_grad(add_scaled(p0, u + h, d));
    ((a - iso) * (b - iso) < 0.0).then(|| (u, [0, 1, 2].map(|i| ga[i] + gb[i])))
}

/// One tile's winning fragments (pixel index, fragment) and its work counts.
type TileResult = (Vec<(u32, Best)>, Stats);

/// One pixel's best fragment so far.
#[derive(Clone, Copy)]
struct Best {
    test_depth: f64,
    t: f64,
    normal: [f64; 3],
    cell: u32,
    surface: u8,
    dir: [f64; 3],
}

/// Renders the samples of phase 1 (of `ds` and `isos`).
///
/// # Errors
/// [`CoreError::FrameSize`] for an impossible frame size.
pub fn render(
    ds: &Dataset,
    samples: &Samples,
    isos: &Isovalues,
    camera: &Camera,
    (width, height): (u32, u32),
    params: &Params,
    depth: DepthMode,
) -> Result<(Frame, Stats), CoreError> {
    let mut frame = Frame::new(width, height, BACKGROUND)?;
    let tol = field_tolerance(params.eps2, ds.field_range);
    let cos_max = params.max_angle_deg.to_radians().cos();
    // Cells front to back (the paper's order), samples grouped by cell.
    let mut order: Vec<&Sample> = samples.samples.iter().collect();
    let eye = camera.eye;
    let dist = |s: &Sample| {
        let c = sub(ds.cells[s.cell as usize].to_world.b, eye);
        dot(c, c)
    };
    order.sort_by(|a, b| dist(a).total_cmp(&dist(b)).then(a.cell.cmp(&b.cell)));
    // Bin every quad's screen rectangle into tiles.
    let (tx, ty) = (width.div_ceil(TILE), height.div_ceil(TILE));
    let mut bins: Vec<Vec<(u32, [u32; 4])>> = vec![Vec::new(); (tx * ty) as usize];
    for (k, s) in order.iter().enumerate() {
        let [t1, t2] = s.half_axes;
        let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .map(|(a, b)| [0, 1, 2].map(|i| s.position[i] + a * t1[i] + b * t2[i]));
        let Some(px) = corners
            .iter()
            .map(|&c| camera.project(c, width, height))
            .collect::<Option<Vec<_>>>()
        else {
            continue;
        };
        let (x0, x1) = px
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                (l.min(p[0]), h.max(p[0]))
            });
        let (y0, y1) = px
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                (l.min(p[1]), h.max(p[1]))
            });
        if x1 < 0.0 || y1 < 0.0 || x0 >= f64::from(width) || y0 >= f64::from(height) {
            continue;
        }
        let rect = [
            x0.floor().max(0.0) as u32,
            y0.floor().max(0.0) as u32,
            (x1.ceil() as u32).min(width),
            (y1.ceil() as u32).min(height),
        ];
        for by in rect[1] / TILE..rect[3].div_ceil(TILE).min(ty) {
            for bx in rect[0] / TILE..rect[2].div_ceil(TILE).min(tx) {
                bins[(by * tx + bx) as usize].push((k as u32, rect));
            }
        }
    }
    let tiles: Vec<TileResult> = bins
        .par_iter()
        .enumerate()
        .map(|(tile, list)| {
            let (bx, by) = (tile as u32 % tx, tile as u32 / tx);
            let (ox, oy) = (bx * TILE, by * TILE);
            let (tw, th) = (TILE.min(width - ox), TILE.min(height - oy));
            let mut best: Vec<Option<Best>> = vec![None; (tw * th) as usize];
            let mut stats = Stats::default();
            for &(k, rect) in list {
                let s = order[k as usize];
                let cell = &ds.cells[s.cell as usize];
                let iso = isos.values()[usize::from(s.surface)];
                let [t1, t2] = s.half_axes;
                // A quad point q is inside when |q·tᵢ| ≤ |tᵢ|² for both half-axes.
                let (r1, r2) = (dot(t1, t1), dot(t2, t2));
                for y in rect[1].max(oy)..rect[3].min(oy + th) {
                    for x in rect[0].max(ox)..rect[2].min(ox + tw) {
                        let ray = camera.ray(x, y, width, height);
                        let dn = dot(ray.dir, s.normal);
                        if dn.abs() < GRAZING_COS {
                            continue; // the ray grazes the quad
                        }
                        let rel = [0, 1, 2].map(|i| s.position[i] - ray.origin[i]);
                        let t_quad = dot(rel, s.normal) / dn;
                        let q =
                            [0, 1, 2].map(|i| ray.origin[i] + t_quad * ray.dir[i] - s.position[i]);
                        if t_quad <= 0.0 || dot(q, t1).abs() > r1 || dot(q, t2).abs() > r2 {
                            continue;
                        }
                        let slot = ((y - oy) * tw + (x - ox)) as usize;
                        if depth == DepthMode::Quad
                            && best[slot].is_some_and(|b| b.test_depth <= t_quad)
                        {
                            continue; // early depth rejection
                        }
                        stats.fragments += 1;
                        // Directional Newton along the ray (Eq. 3), in local coordinates,
                        // parametrised from the quad point so that no large local coordinate
                        // cancels (as the GPU does).
                        let p0 = cell.to_local.apply(add_scaled(ray.origin, t_quad, ray.dir));
                        let d = cell.to_local.linear(ray.dir);
                        let Some((u, g)) = refine(&cell.poly, p0, d, iso, params.n_n2, tol) else {
                            continue;
                        };
                        let t = t_quad + u;
                        if !t.is_finite()
                            || t <= 0.0
                            || !cell
                                .shape
                                .contains(add_scaled(p0, u, d), FRAGMENT_INSIDE_TOL)
                        {
                            continue;
                        }
                        let gw = normalize(cell.world_gradient(g));
                        let c = dot(gw, s.normal);
                        if c.is_nan() || c < cos_max {
                            continue; // jumped to another sheet (or a critical point)
                        }
                        let test_depth = if depth == DepthMode::Quad { t_quad } else { t };
                        if best[slot].is_some_and(|b| b.test_depth <= test_depth) {
                            continue;
                        }
                        stats.accepted += 1;
                        best[slot] = Some(Best {
                            test_depth,
                            t,
                            normal: gw,
                            cell: s.cell,
                            surface: s.surface,
                            dir: ray.dir,
                        });
                    }
                }
            }
            let pixels = best
                .into_iter()
                .enumerate()
                .filter_map(|(i, b)| {
                    b.map(|b| ((oy + i as u32 / tw) * width + ox + i as u32 % tw, b))
                })
                .collect();
            (pixels, stats)
        })
        .collect();
    let mut stats = Stats::default();
    for (pixels, st) in tiles {
        stats.fragments += st.fragments;
        stats.accepted += st.accepted;
        for (i, b) in pixels {
            let i = i as usize;
            let n = if dot(b.normal, b.dir) > 0.0 {
                b.normal.map(|x| -x)
            } else {
                b.normal
            };
            frame.depth[i] = b.t;
            frame.normal[i] = n.map(|x| x as f32);
            frame.cell[i] = b.cell;
            frame.surface[i] = b.surface;
            frame.color[i] = shade(palette_color(usize::from(b.surface)), n, b.dir);
        }
    }
    Ok((frame, stats))
}

#[cfg(test)]
mod tests {
    use super::*;
    use ihos_poly::Family;

    /// `Σ c_k z^k` on a Q(n) polynomial (z the third local coordinate).
    fn in_z(coeffs: &[f64]) -> Poly {
        let n = coeffs.len() as u32 - 1;
        Poly::from_fn(Family::Q, n, |[i, j, k]| {
            if i == 0 && j == 0 {
                coeffs[k as usize]
            } else {
                0.0
            }
        })
        .unwrap()
    }

    #[test]
    fn a_triple_root_is_reached_and_proven_by_its_bracket() {
        // (z − 0.3)³ = z³ − 0.9 z² + 0.27 z − 0.027; a ray along z from 0.05 above the root.
        let poly = in_z(&[-0.027, 0.27, -0.9, 1.0]);
        let d = normalize([0.2, 0.1, -1.0]);
        let p0 = add_scaled([0.1, 0.2, 0.3], -0.05, d);
        let (u, g) = refine(&poly, p0, d, 0.0, 3, 1e-4).expect("converged");
        let z = add_scaled(p0, u, d)[2];
        assert!((z - 0.3).abs() < 1e-9, "z = {z}");
        assert!(g[2] > 0.0 && g[0] == 0.0 && g[1] == 0.0, "{g:?}");
        // Three plain Newton steps alone leave it 0.05·(2/3)³ away, far beyond the test.
        let plain = refine(&poly, p0, d, 0.0, 3, 0.0);
        assert!(plain.is_none());
    }

    #[test]
    fn a_ray_passing_a_minimum_within_tolerance_is_not_a_root() {
        // z² + 1e-6 along z: within 1e-5 of 0 near z = 0, but never 0 (no bracket either).
        let poly = in_z(&[1e-6, 0.0, 1.0]);
        let d = [0.0, 0.0, 1.0];
        assert!(refine(&poly, [0.0, 0.0, -0.01], d, 0.0, 3, 1e-5).is_none());
        // A simple root converges as before, with the gradient at the root.
        let (u, g) = refine(&poly, [0.0, 0.0, 0.45], d, 0.25 + 1e-6, 3, 1e-5).unwrap();
        assert!((u - 0.05).abs() < 1e-9 && (g[2] - 1.0).abs() < 1e-9);
    }
}
