//! The generated WGSL evaluators run on the device and match the f64 oracle within the f32
//! Horner bound, for every family and degree (lavapipe in CI).

use ihos_gpu::{BatchEvaluator, EvalPoint, GpuContext};
use ihos_poly::Family;
use ihos_poly::testing::{F32Eval, Rng, check_f32_eval, round_point, round_to_f32, test_polys};

/// Every degree of `family`: random, wide-magnitude, alternating and Chebyshev polynomials
/// side by side in one coefficient buffer, 48 points each (corners included).
fn check_family(family: Family, seed: u64) {
    let Some(ctx) = GpuContext::for_tests() else {
        return;
    };
    let mut rng = Rng::new(seed);
    let mut worst: f64 = 0.0;
    for n in ihos_poly::MIN_DEGREE..=ihos_poly::MAX_DEGREE {
        let eval = BatchEvaluator::new(&ctx, family, n).unwrap();
        let polys = test_polys(&mut rng, family, n);
        let mut coeffs = Vec::new();
        let mut queries = Vec::new();
        for (which, poly) in polys.iter().enumerate() {
            let base = coeffs.len() as u32;
            coeffs.extend(poly.coeffs_f32());
            for q in 0..48 {
                let (p, d) = if q < 3 {
                    ([[1.0; 3], [-1.0; 3], [1.0, -1.0, 0.0]][q], [1.0; 3])
                } else {
                    (round_point(rng.point(1.0)), round_point(rng.point(1.0)))
                };
                queries.push((
                    which,
                    p,
                    d,
                    EvalPoint {
                        p: p.map(|x| x as f32),
                        base,
                        d: d.map(|x| x as f32),
                        pad: 0,
                    },
                ));
            }
        }
        let points: Vec<EvalPoint> = queries.iter().map(|q| q.3).collect();
        let results = eval.run(&coeffs, &points).unwrap();
        assert_eq!(results.len(), points.len());
        for ((which, p, d, _), r) in queries.iter().zip(&results) {
            let got = F32Eval {
                value: r.value,
                dir_value: r.dir_value,
                dir_deriv: r.dir_deriv,
                grad_value: r.grad_value,
                grad: r.grad,
            };
            let poly64 = round_to_f32(&polys[*which]);
            let ratio = check_f32_eval(&poly64, *p, *d, &got)
                .unwrap_or_else(|e| panic!("on {}: {e}", ctx.describe()));
            worst = worst.max(ratio);
        }
    }
    println!("{family}: worst device f32 error / Horner bound: {worst:.3}");
}

#[test]
fn wgsl_p_evaluators_match_oracle_on_the_device() {
    check_family(Family::P, 0x6_9A);
}

#[test]
fn wgsl_q_evaluators_match_oracle_on_the_device() {
    check_family(Family::Q, 0x6_9B);
}

#[test]
fn wgsl_w_evaluators_match_oracle_on_the_device() {
    check_family(Family::W, 0x6_9C);
}

#[test]
fn unsupported_degree_is_an_error() {
    let Some(ctx) = GpuContext::for_tests() else {
        return;
    };
    let err = BatchEvaluator::new(&ctx, Family::P, 11).err().unwrap();
    assert_eq!(
        err.to_string(),
        "no generated WGSL module for P(11) (supported degrees: 1..=10)"
    );
}
