//! One fragment's refinement: directional Newton steps along its ray (Eq. 3) in the cell's
//! local coordinates, the steps for multiple roots, the settled-step stop, the exit margin,
//! and the convergence test.

pub(super) use ihos_core::constants::EXIT_MARGIN;
use ihos_core::constants::{
    CONVERGED_STEP, FRAGMENT_INSIDE_TOL, MULTIPLE_ROOT_RATIO, MULTIPLE_ROOT_STEPS,
};
use ihos_core::vec3::{add_scaled, dot};
use ihos_mesh::Shape;
use ihos_poly::Poly;

/// How far outside its cell a Newton iterate may land before its refinement ends, after a
/// step `len` long (local units) that is `ratio` times the one before: [`EXIT_MARGIN`], or,
/// where the steps shrink faster than [`MULTIPLE_ROOT_RATIO`]'s window (a simple root, Newton
/// converging superlinearly, each step a fraction of the last), the inside tolerance plus
/// this step's length, more than all the steps still to come cover: the root lies outside the
/// cell, and the test after convergence would refuse it. Counted on the PyFR scene at s_q 1.5
/// (2026-12-20), a third of the refinements that converged were refused there, most of them 0.01–0.05
/// outside their cell, each after two evaluations more.
fn exit_margin(ratio: f64, len: f64) -> f64 {
    if ratio.abs() < MULTIPLE_ROOT_RATIO[0] {
        (FRAGMENT_INSIDE_TOL + len).min(EXIT_MARGIN)
    } else {
        EXIT_MARGIN
    }
}

/// The largest predicted error (local units) of a root taken after a Newton step without
/// the convergence test at the point it reaches ([`settled`]): far below the hard cases'
/// depth bounds (10⁻⁸ of the diameter), far above the rounding of the polynomial's values.
const SETTLED: f64 = 1e-10;

/// Whether a Newton step `len` long (local units), `ratio` times the one before, brings the
/// iterate to within [`SETTLED`] of a simple root: the steps shrinking quadratically
/// (`ratio` below [`MULTIPLE_ROOT_RATIO`]'s window), the error after it, `ratio²·len`, is at
/// most that (and the step no longer than [`CONVERGED_STEP`]). Such a step needs no
/// evaluation at its end: on the PyFR scene at s_q 1.5 (counted 2026-12-20), 31% of the refinements that converge
/// end so, each one `value_grad` and one `value` sooner.
fn settled(ratio: f64, len: f64) -> bool {
    ratio.abs() < MULTIPLE_ROOT_RATIO[0] && len <= CONVERGED_STEP && ratio * ratio * len <= SETTLED
}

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

/// Why a fragment's refinement gave no hit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Failure {
    /// A Newton iterate left the cell by more than [`exit_margin`]: the root it was heading
    /// for lies outside the cell.
    Left,
    /// The convergence test refused the last iterate.
    Unconverged,
    /// It converged to a root outside the cell, behind the eye or beyond a clip plane.
    Outside,
    /// It converged to a root whose normal lies beyond the angle threshold of the sample's (of
    /// another sheet).
    Turned,
}

impl Failure {
    /// Whether the refinements of the fragments like this one's ([`Phase2::fails_like`]) fail
    /// too: where the ray's root near the quads lies outside the cell (the iterate left it, or
    /// converged there). Counted on 2026-12-20: on the PyFR scene at s_q 1.5, 19 of 68 000 such fragments passed after
    /// the central one had failed so (74 of 12 000 after it had not converged; in
    /// `cancel-product-q8`, 162 of 39 000 against 1 600 of 49 000 and, after a root of another
    /// sheet, 580 of 1 900).
    pub(super) fn shared(self) -> bool {
        matches!(self, Self::Left | Self::Outside)
    }
}

/// The directional Newton refinement of one fragment along `d` from the local point `p0`, and
/// its convergence test: the parameter along `d` of the root and the local gradient there, or
/// why it did not converge.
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
/// Where a step of the `n` is [`settled`] — it lands within [`SETTLED`] of a simple root, as
/// the quadratic shrinking of the steps shows — at a point where `|f − iso| ≤ tol`, the point
/// it lands on is the root, with the gradient where the step was computed (a step of at most
/// [`CONVERGED_STEP`] away).
///
/// A Newton iterate that lands outside `shape` by more than [`exit_margin`] ends the
/// refinement ([`Failure::Left`]): the root it is heading for lies outside the cell, and the test that
/// follows convergence would refuse it.
pub(super) fn refine(
    poly: &Poly,
    shape: Shape,
    p0: [f64; 3],
    d: [f64; 3],
    iso: f64,
    n: u32,
    tol: f64,
) -> Result<(f64, [f64; 3]), Failure> {
    let (mut u, mut last) = (0.0, f64::NAN);
    let length = dot(d, d).sqrt();
    for _ in 0..n {
        // value_grad and a dot product: cheaper than the generated value_dir (which computes
        // the whole gradient too, with one more argument's registers).
        let (v, g) = poly.value_grad(add_scaled(p0, u, d));
        let dv = dot(g, d);
        if dv == 0.0 || !dv.is_finite() {
            break;
        }
        let step = (v - iso) / dv;
        let ratio = step / last;
        let margin = exit_margin(ratio, step.abs() * length);
        last = step;
        u -= last;
        if !shape.contains(add_scaled(p0, u, d), margin) {
            return Err(Failure::Left);
        }
        if settled(ratio, step.abs() * length) && (v - iso).abs() <= tol {
            return Ok((u, g));
        }
        if last.abs() * length <= CONVERGED_STEP {
            break; // converging: the test below takes the next step
        }
    }
    for k in 0..=MULTIPLE_ROOT_STEPS {
        let (v, g) = poly.value_grad(add_scaled(p0, u, d));
        if v.is_nan() || (v - iso).abs() > tol {
            return Err(Failure::Unconverged);
        }
        // The next Newton step: a converged root when short. That step is taken too (it is
        // computed already), lengthened by the multiplicity its ratio to the last shows,
        // where it brings the field closer to the isovalue: at a simple root the hit's error
        // goes from the step's length to about its square (1e-8 → 1e-14 of the diameter on the
        // hard cases, 2026-12-14), at a triple root from a third of the distance to rounding; where value
        // and gradient are both rounding the step is noise and the check refuses it.
        let step = (v - iso) / dot(g, d);
        let ratio = step / last;
        if step.abs() * length <= CONVERGED_STEP {
            let polished = u - multiplicity(ratio) * step;
            let closer = (poly.value(add_scaled(p0, polished, d)) - iso).abs() < (v - iso).abs();
            return Ok((if closer { polished } else { u }, g));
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
    if (a - iso) * (b - iso) < 0.0 {
        Ok((u, [0, 1, 2].map(|i| ga[i] + gb[i])))
    } else {
        Err(Failure::Unconverged)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ihos_core::vec3::normalize;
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
    fn a_settled_step_lands_within_its_predicted_error_of_the_root() {
        // Newton's method on (z − r)·((z − r − δ)² + ε), a simple root r with a near-double
        // one δ away (seeded): the curvature over the slope is large, the steps shrink slowly
        // at first. Wherever a step is `settled`, it lands within `SETTLED` of r; many short,
        // quadratically shrinking steps land farther (the predicted error refuses them).
        let mut rng = ihos_testkit::Rng::new(7);
        let (mut taken, mut refused) = (0, 0);
        for _ in 0..500 {
            let r = rng.uniform(-0.5, 0.5);
            let side = if rng.uniform(-1.0, 1.0) < 0.0 {
                -1.0
            } else {
                1.0
            };
            let (delta, eps) = (side * rng.uniform(0.03, 0.1), rng.uniform(1e-3, 1e-2));
            let m = r + delta;
            let f = |z: f64| (z - r) * ((z - m) * (z - m) + eps);
            let df = |z: f64| (z - m) * (z - m) + eps + 2.0 * (z - r) * (z - m);
            let (mut z, mut last) = (r + rng.uniform(-0.02, 0.02), f64::NAN);
            for _ in 0..8 {
                let step = f(z) / df(z);
                let ratio = step / last;
                z -= step;
                last = step;
                let error = (z - r).abs();
                if settled(ratio, step.abs()) {
                    taken += 1;
                    assert!(error <= SETTLED, "r {r}, δ {delta}, ε {eps}: {error:e} off");
                } else if ratio.abs() < MULTIPLE_ROOT_RATIO[0]
                    && step.abs() <= CONVERGED_STEP
                    && error > SETTLED
                {
                    refused += 1;
                }
            }
        }
        // The premise: settled steps are common, and so are short ones farther off.
        assert!(
            taken > 300 && refused > 50,
            "{taken} settled, {refused} refused"
        );
    }

    #[test]
    fn a_triple_root_is_reached_and_proven_by_its_bracket() {
        // (z − 0.3)³ = z³ − 0.9 z² + 0.27 z − 0.027; a ray along z from 0.05 above the root.
        let poly = in_z(&[-0.027, 0.27, -0.9, 1.0]);
        let d = normalize([0.2, 0.1, -1.0]);
        let p0 = add_scaled([0.1, 0.2, 0.3], -0.05, d);
        let (u, g) = refine(&poly, Shape::Hexahedron, p0, d, 0.0, 3, 1e-4).expect("converged");
        let z = add_scaled(p0, u, d)[2];
        assert!((z - 0.3).abs() < 1e-9, "z = {z}");
        assert!(g[2] > 0.0 && g[0] == 0.0 && g[1] == 0.0, "{g:?}");
        // Three plain Newton steps alone leave it 0.05·(2/3)³ away, far beyond the test.
        let plain = refine(&poly, Shape::Hexahedron, p0, d, 0.0, 3, 0.0);
        assert_eq!(plain.err(), Some(Failure::Unconverged));
    }

    #[test]
    fn a_ray_passing_a_minimum_within_tolerance_is_not_a_root() {
        // z² + 1e-6 along z: within 1e-5 of 0 near z = 0, but never 0 (no bracket either).
        let poly = in_z(&[1e-6, 0.0, 1.0]);
        let d = [0.0, 0.0, 1.0];
        let hit = refine(&poly, Shape::Hexahedron, [0.0, 0.0, -0.01], d, 0.0, 3, 1e-5);
        assert_eq!(hit.err(), Some(Failure::Unconverged));
        // A simple root converges as before, with the gradient where the last step was
        // computed, that step (here 8e-6) from the root.
        let (u, g) = refine(
            &poly,
            Shape::Hexahedron,
            [0.0, 0.0, 0.45],
            d,
            0.25 + 1e-6,
            3,
            1e-5,
        )
        .unwrap();
        assert!((u - 0.05).abs() < 1e-9 && (g[2] - 1.0).abs() < 1e-4);
    }

    #[test]
    fn a_refinement_heading_out_of_its_cell_ends_at_the_first_step_beyond_the_margin() {
        // z − r along z from z = 0.9: the root r just inside the cell, within the inside
        // tolerance of its face, within the margin (where the second step, zero at this
        // linear field's root, shows Newton converged: the root lies outside), and beyond it.
        let d = [0.0, 0.0, 1.0];
        let p0 = [0.2, -0.3, 0.9];
        for (root, inside) in [
            (0.999, true),
            (1.0 + 0.5 * FRAGMENT_INSIDE_TOL, true),
            (1.0 + 0.5 * EXIT_MARGIN, false),
            (1.2, false),
        ] {
            let poly = in_z(&[-root, 1.0]);
            let hit = refine(&poly, Shape::Hexahedron, p0, d, 0.0, 3, 1e-9);
            assert_eq!(
                hit.err(),
                (!inside).then_some(Failure::Left),
                "root at z = {root}"
            );
            if let Ok((u, _)) = hit {
                assert!(
                    (p0[2] + u - root).abs() < 1e-12,
                    "root at z = {root}: u = {u}"
                );
            }
        }
        // The same in a tetrahedron (x + y + z ≤ −1 is its slanted face): from z = −0.5, the
        // root at z = 0 lies 0.2 beyond it.
        let poly = in_z(&[0.0, 1.0]);
        let tet = refine(
            &poly,
            Shape::Tetrahedron,
            [-0.4, -0.4, -0.5],
            d,
            0.0,
            3,
            1e-9,
        );
        assert_eq!(tet.err(), Some(Failure::Left));
    }
}
