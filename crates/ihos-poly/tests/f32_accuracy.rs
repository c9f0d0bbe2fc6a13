//! f32 evaluation stays within the standard Horner bound, including adversarial
//! coefficients, and never produces NaN or Inf for finite input.

use ihos_poly::testing::{F32Bounds, Rng, f32_bounds, round_point, round_to_f32, test_polys};
use ihos_poly::{Evaluators, Poly, all_family_degrees, oracle};

/// The worst ratio error/bound seen, per quantity, so a failure message shows how close.
fn check_point(poly64: &Poly, e32: &Evaluators<f32>, c32: &[f32], p: [f64; 3], d: [f64; 3]) -> f64 {
    let (p, d) = (round_point(p), round_point(d));
    let (p32, d32) = (p.map(|x| x as f32), d.map(|x| x as f32));
    let F32Bounds { value, grad, dir } = f32_bounds(poly64, p, d);
    let want = oracle::value(poly64.family(), poly64.degree(), poly64.coeffs(), p);
    let want_grad = oracle::gradient(poly64, p);
    let want_dir: f64 = (0..3).map(|a| want_grad[a] * d[a]).sum();
    let v = (e32.value)(c32, p32);
    let (vd, dd) = (e32.value_dir)(c32, p32, d32);
    let (vg, g) = (e32.value_grad)(c32, p32);
    let name = format!("{}({}) at {p:?}", poly64.family(), poly64.degree());
    let mut worst: f64 = 0.0;
    let mut within = |got: f32, want: f64, bound: f64, what: &str| {
        assert!(got.is_finite(), "{name}: {what} is {got}");
        let err = (f64::from(got) - want).abs();
        assert!(err <= bound, "{name}: {what} error {err:e} > bound {bound:e} (value {want:e})");
        worst = worst.max(err / bound);
    };
    within(v, want, value, "value");
    within(vd, want, value, "value_dir value");
    within(vg, want, value, "value_grad value");
    within(dd, want_dir, dir, "directional derivative");
    for a in 0..3 {
        within(g[a], want_grad[a], grad[a], "gradient");
    }
    worst
}

#[test]
fn f32_error_within_horner_bound_for_adversarial_coefficients() {
    let mut rng = Rng::new(0xF32);
    let mut worst: f64 = 0.0;
    for (family, n) in all_family_degrees() {
        let e32 = Evaluators::<f32>::new(family, n).unwrap();
        for poly in test_polys(&mut rng, family, n) {
            let poly64 = round_to_f32(&poly);
            let c32 = poly.coeffs_f32();
            for _ in 0..60 {
                let (p, d) = (rng.point(1.0), rng.point(1.0));
                worst = worst.max(check_point(&poly64, &e32, &c32, p, d));
            }
            for p in [[1.0, 1.0, 1.0], [-1.0, -1.0, -1.0], [1.0, -1.0, 1.0]] {
                worst = worst.max(check_point(&poly64, &e32, &c32, p, [1.0, 1.0, 1.0]));
            }
        }
    }
    println!("worst f32 error / Horner bound: {worst:.3}");
}

#[test]
fn f32_is_finite_slightly_outside_the_box_and_at_tiny_inputs() {
    // Newton steps overshoot the cell; tiny coordinates produce subnormal powers.
    let mut rng = Rng::new(99);
    for (family, n) in all_family_degrees() {
        let e32 = Evaluators::<f32>::new(family, n).unwrap();
        for poly in test_polys(&mut rng, family, n) {
            let c32 = poly.coeffs_f32();
            for p in [rng.point(1.5), rng.point(1e-20), [1e-30, -1e-38, 1e-45]] {
                let p32 = p.map(|x| x as f32);
                assert!((e32.value)(&c32, p32).is_finite());
                let (v, g) = (e32.value_grad)(&c32, p32);
                assert!(v.is_finite() && g.iter().all(|g| g.is_finite()), "{family}{n} {p:?}");
                let (v, dd) = (e32.value_dir)(&c32, p32, [1.0, -1.0, 0.5]);
                assert!(v.is_finite() && dd.is_finite());
            }
        }
    }
}
