//! f32 evaluation stays within the standard Horner bound, including adversarial
//! coefficients, and never produces NaN or Inf for finite input.

use ihos_poly::{Evaluators, all_family_degrees};
use ihos_testkit::poly::{F32Eval, Rng, check_f32_eval, round_point, round_to_f32, test_polys};

fn eval_f32(e: &Evaluators<f32>, c: &[f32], p: [f64; 3], d: [f64; 3]) -> F32Eval {
    let (p, d) = (p.map(|x| x as f32), d.map(|x| x as f32));
    let (dir_value, dir_deriv) = (e.value_dir)(c, p, d);
    let (grad_value, grad) = (e.value_grad)(c, p);
    F32Eval {
        value: (e.value)(c, p),
        dir_value,
        dir_deriv,
        grad_value,
        grad,
    }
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
            let mut points: Vec<_> = (0..60).map(|_| (rng.point(1.0), rng.point(1.0))).collect();
            points.extend([[1.0; 3], [-1.0; 3], [1.0, -1.0, 1.0]].map(|p| (p, [1.0; 3])));
            for (p, d) in points {
                let (p, d) = (round_point(p), round_point(d));
                let got = eval_f32(&e32, &c32, p, d);
                worst = worst
                    .max(check_f32_eval(&poly64, p, d, &got).unwrap_or_else(|e| panic!("{e}")));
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
                let got = eval_f32(&e32, &c32, p, [1.0, -1.0, 0.5]);
                let all = [got.value, got.dir_value, got.dir_deriv, got.grad_value];
                assert!(
                    all.iter().chain(&got.grad).all(|v| v.is_finite()),
                    "{family}{n} at {p:?}: {got:?}"
                );
            }
        }
    }
}
