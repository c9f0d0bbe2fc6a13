//! Phase 1's seed projection (the paper's Section 3.3), the one definition both the CPU
//! backend's phase 1 and the FTLE quad sizing ([`crate::ftle`]) follow (the GPU's
//! `shaders/common/phase1.wgsl` implements the same steps with the same constants).

use ihos_mesh::Cell;

use crate::Params;
use crate::constants::{
    INTEGRATION_MAX_STEP, PROJECTED_STEP, PROJECTION_MAX_STEP, SEED_INSIDE_TOL,
};
use crate::policy::integration_damping;
use crate::vec3::{dot, sub};

/// What one step of [`gradient_step`] did.
enum Step {
    /// Moved to this point.
    To([f64; 3]),
    /// Stayed: the point is already within the tolerance of the isovalue.
    Arrived,
}

/// One damped gradient-Newton step towards `f = iso` (Eq. 2 scaled by `damping`), at most
/// `max_len` long in local units, or none where `|f − iso| ≤ stop`; `None` at a critical point
/// (no direction to move in) and where the full Newton step `|f − iso|/|∇f|` is longer than
/// `reach`.
fn gradient_step(
    cell: &Cell,
    iso: f64,
    p: [f64; 3],
    damping: f64,
    max_len: f64,
    stop: f64,
    reach: f64,
) -> Option<Step> {
    let (v, g) = cell.poly.value_grad(p);
    if (v - iso).abs() <= stop {
        return Some(Step::Arrived);
    }
    let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
    if g2.is_nan() || g2 <= 0.0 || g2.is_infinite() || (v - iso).abs() > reach * g2.sqrt() {
        return None;
    }
    let mut s = -(v - iso) / g2 * damping;
    let len = s.abs() * g2.sqrt();
    if len > max_len {
        s *= max_len / len;
    }
    Some(Step::To([0, 1, 2].map(|a| p[a] + s * g[a])))
}

/// Projects one seed (local coordinates, its lattice's spacing `h`) onto `f = iso` in `cell`:
/// up to `n_i` damped steps of the Newton flow, each at most [`INTEGRATION_MAX_STEP`] spacings
/// (a seed stops integrating once within `tol` of the isovalue: work that stops when done), then
/// up to `n_N1` directional Newton steps of at most [`PROJECTION_MAX_STEP`] spacings, accepted
/// once `|f − iso| ≤ tol` after a step of at most [`PROJECTED_STEP`] spacings (near an
/// extremum `tol` alone holds far off the surface). `None` when it leaves the cell, meets a
/// critical point or does not converge, and — where `reach` is finite — when the seed's first
/// Newton step (`|f − iso|/|∇f|`, the distance to the surface to first order) is longer than
/// `reach` local units: a seed that far off only lands where nearer ones do.
pub fn project(
    cell: &Cell,
    iso: f64,
    seed: [f64; 3],
    h: f64,
    params: &Params,
    tol: f64,
    reach: f64,
) -> Option<[f64; 3]> {
    let mut p = seed;
    let damping = integration_damping(params.n_i);
    for i in 0..params.n_i {
        let reach = if i == 0 { reach } else { f64::INFINITY };
        match gradient_step(cell, iso, p, damping, INTEGRATION_MAX_STEP * h, tol, reach)? {
            Step::To(next) => p = next,
            Step::Arrived => break, // done: on to the projection, which accepts it at once
        }
    }
    for _ in 0..params.n_n1 {
        let Step::To(next) = gradient_step(
            cell,
            iso,
            p,
            1.0,
            PROJECTION_MAX_STEP * h,
            -1.0,
            f64::INFINITY,
        )?
        else {
            unreachable!("no stop below 0");
        };
        let moved = dot(sub(next, p), sub(next, p)).sqrt();
        p = next;
        if !cell.shape.contains(p, SEED_INSIDE_TOL) {
            return None;
        }
        if (cell.poly.value(p) - iso).abs() <= tol && moved <= PROJECTED_STEP * h {
            return Some(p);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::policy::field_tolerance;
    use ihos_mesh::{Affine, Shape};
    use ihos_poly::{Family, Poly};

    #[test]
    fn seeds_within_the_tolerance_of_a_small_sphere_still_reach_it() {
        // |p − c|² = r² near the field's minimum, as `near-extremum` has it: ε1 of the field's
        // range (3e-3 of [0, 3]) is more than the isovalue's 4e-4, so every seed within 0.058
        // of c is within ε1 of the isovalue at once, but up to twice the radius off the sphere.
        let (c, r) = ([0.1, -0.2, 0.05], 0.02);
        let poly = Poly::from_fn(Family::Q, 2, |[i, j, k]| match (i, j, k) {
            (0, 0, 0) => c.iter().map(|x| x * x).sum(),
            (1, 0, 0) => -2.0 * c[0],
            (0, 1, 0) => -2.0 * c[1],
            (0, 0, 1) => -2.0 * c[2],
            (2, 0, 0) | (0, 2, 0) | (0, 0, 2) => 1.0,
            _ => 0.0,
        })
        .unwrap();
        let cell = Cell::new(Shape::Hexahedron, Affine::IDENTITY, poly).unwrap();
        let params = Params::default();
        let tol = field_tolerance(params.eps1, [0.0, 3.0]);
        let h = 0.2;
        let mut projected = 0;
        for i in 0..9 * 9 * 9 {
            let seed = [i % 9, i / 9 % 9, i / 81].map(|k| f64::from(k) * 0.015 - 0.06);
            let seed = [0, 1, 2].map(|a| c[a] + seed[a]);
            let Some(p) = project(&cell, r * r, seed, h, &params, tol, f64::INFINITY) else {
                continue;
            };
            let off = (dot(sub(p, c), sub(p, c)).sqrt() - r).abs();
            assert!(
                off <= 0.01 * h,
                "seed {seed:?}: sample {p:?} is {off:.1e} off the sphere"
            );
            projected += 1;
        }
        assert!(projected > 600, "{projected} of 729 seeds projected");
    }
}
