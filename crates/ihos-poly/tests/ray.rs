//! Restriction to a line agrees with direct evaluation along it.

use ihos_poly::all_family_degrees;
use ihos_poly::testing::{Rng, test_polys};

#[test]
fn restriction_agrees_with_evaluation_along_the_ray() {
    let mut rng = Rng::new(0x4A7);
    for (family, n) in all_family_degrees() {
        for poly in test_polys(&mut rng, family, n) {
            for _ in 0..10 {
                let o = rng.point(1.2);
                let d = rng.point(1.0);
                let line = poly.restrict_to_line(o, d);
                assert_eq!(line.coeffs().len(), family.max_total_degree(n) as usize + 1);
                for _ in 0..10 {
                    let t = rng.uniform(-1.0, 1.0);
                    let p = [0, 1, 2].map(|a| o[a] + t * d[a]);
                    let want = poly.value(p);
                    let scale = ihos_poly::oracle::abs_terms(&poly, p)
                        + line.coeffs().iter().map(|c| c.abs()).sum::<f64>();
                    let diff = (line.value(t) - want).abs();
                    assert!(diff <= 1e-12 * scale, "{family}{n}: t={t}: {diff:e}");
                }
                // The derivative at t = 0 is ∇f(o)·d.
                let (_, dd) = poly.value_dir(o, d);
                let c1 = line.coeffs()[1];
                let scale: f64 = ihos_poly::oracle::abs_gradient_terms(&poly, o).iter().sum();
                assert!(
                    (c1 - dd).abs() <= 1e-12 * (scale + 1.0),
                    "{family}{n}: {c1} vs {dd}"
                );
            }
        }
    }
}

#[test]
fn axis_aligned_ray_of_a_monomial_is_a_binomial_expansion() {
    // f = x³y on Q(3), ray o = (1, 2, 0), d = (1, 0, 0): f(t) = 2(1+t)³.
    let poly = ihos_poly::Poly::from_fn(ihos_poly::Family::Q, 3, |e| {
        if e == [3, 1, 0] { 1.0 } else { 0.0 }
    })
    .unwrap();
    let line = poly.restrict_to_line([1.0, 2.0, 0.0], [1.0, 0.0, 0.0]);
    let want = [2.0, 6.0, 6.0, 2.0];
    assert_eq!(&line.coeffs()[..4], &want);
    assert!(line.coeffs()[4..].iter().all(|&c| c == 0.0));
}
