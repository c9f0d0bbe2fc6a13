//! Restriction to a line agrees with direct evaluation along it.

use ihos_poly::all_family_degrees;
use ihos_testkit::poly::{Rng, test_polys};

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
    let poly = Poly::from_fn(Family::Q, 3, |e| if e == [3, 1, 0] { 1.0 } else { 0.0 }).unwrap();
    let line = poly.restrict_to_line([1.0, 2.0, 0.0], [1.0, 0.0, 0.0]);
    let want = [2.0, 6.0, 6.0, 2.0];
    assert_eq!(&line.coeffs()[..4], &want);
    assert!(line.coeffs()[4..].iter().all(|&c| c == 0.0));
}

/// The line polynomial `scale · Π (t − rᵢ) · (t² + q)`.
fn line_poly_with_roots(
    roots: &[f64],
    extra_quadratic: Option<f64>,
    scale: f64,
) -> ihos_poly::LinePoly {
    let mut c = vec![scale];
    let mut mul = |a: f64, b: f64| {
        // c ← c · (a + b t)
        let mut next = vec![0.0; c.len() + 1];
        for (k, &x) in c.iter().enumerate() {
            next[k] += a * x;
            next[k + 1] += b * x;
        }
        c = next;
    };
    for &r in roots {
        mul(-r, 1.0);
    }
    if let Some(q) = extra_quadratic {
        // (t² + q) = (t + i√q)(t − i√q): multiply by t² + q directly.
        let mut next = vec![0.0; c.len() + 2];
        for (k, &x) in c.iter().enumerate() {
            next[k] += q * x;
            next[k + 2] += x;
        }
        c = next;
    }
    ihos_poly::LinePoly::from_coeffs(&c).expect("degree ≤ 30")
}

use ihos_poly::{Family, Poly};

#[test]
fn first_root_finds_the_smallest_root_in_the_interval() {
    let mut rng = Rng::new(0x2007);
    for _ in 0..300 {
        let k = 1 + (rng.unit() * 8.0) as usize;
        let roots: Vec<f64> = (0..k).map(|_| rng.uniform(-1.0, 2.0)).collect();
        let scale = 10f64.powf(rng.uniform(-3.0, 3.0));
        let line = line_poly_with_roots(&roots, Some(rng.uniform(0.01, 1.0)), scale);
        let want = roots
            .iter()
            .copied()
            .filter(|r| (0.0..=1.0).contains(r))
            .fold(f64::INFINITY, f64::min);
        match line.first_root(0.0, 1.0, 1e-12) {
            Some(t) => assert!(
                (t - want).abs() < 1e-9,
                "roots {roots:?}: got {t}, want {want}"
            ),
            None => assert!(want.is_infinite(), "roots {roots:?}: missed {want}"),
        }
    }
}

#[test]
fn first_root_handles_tangents_clusters_ends_and_misses() {
    let root =
        |r: &[f64], q: Option<f64>| line_poly_with_roots(r, q, 1.0).first_root(0.0, 1.0, 1e-12);
    // Tangential (double) root: no sign change at all.
    let t = root(&[0.37, 0.37], None).unwrap();
    assert!((t - 0.37).abs() < 1e-6, "{t}");
    // A double root after a simple one: the simple one first.
    assert!((root(&[0.6, 0.6, 0.2], None).unwrap() - 0.2).abs() < 1e-12);
    // Clustered simple roots 1e-4 apart: the left one (slope 1e-4 there: located to 4e-11).
    let near = (root(&[0.5 + 1e-4, 0.5], None).unwrap() - 0.5).abs();
    // Roots closer than √ε are a tangent within rounding: found, to 8e-9.
    let touching = (root(&[0.5 + 1e-9, 0.5], None).unwrap() - 0.5).abs();
    println!("roots 1e-4 apart: error {near:.1e}; 1e-9 apart: {touching:.1e}");
    assert!(near < 1e-10 && touching < 1e-7, "{near:e}, {touching:e}");
    // Roots exactly at the ends.
    assert!(root(&[0.0, 3.0], None).unwrap().abs() < 1e-12);
    assert!((root(&[1.0, -3.0], None).unwrap() - 1.0).abs() < 1e-9);
    // A near miss: min of (t − 0.5)² + 1e-6 is 1e-6 > 0, far above rounding.
    assert_eq!(root(&[], Some(1e-6)).map(|_| ()), None);
    // Degree 30 (the most a Q(10) restriction has): (t − 0.3)(t − 0.8)(t² + 0.2)¹⁴.
    let mut c = vec![0.24, -1.1, 1.0];
    for _ in 0..14 {
        let mut next = vec![0.0; c.len() + 2];
        for (k, &x) in c.iter().enumerate() {
            next[k] += 0.2 * x;
            next[k + 2] += x;
        }
        c = next;
    }
    let line = ihos_poly::LinePoly::from_coeffs(&c).unwrap();
    assert_eq!(line.coeffs().len(), 31);
    let t = line.first_root(0.0, 1.0, 1e-13).unwrap();
    assert!((t - 0.3).abs() < 1e-12, "{t}");
    assert!((line.first_root(0.31, 1.0, 1e-13).unwrap() - 0.8).abs() < 1e-12);
}

#[test]
fn ray_through_a_sphere_polynomial_hits_at_the_analytic_depth() {
    // f = x² + y² + z² − 0.25 in Q(2); rays from z = −2 towards +z at offset (ox, oy).
    let sphere = Poly::from_fn(Family::Q, 2, |e| match e {
        [0, 0, 0] => -0.25,
        [2, 0, 0] | [0, 2, 0] | [0, 0, 2] => 1.0,
        _ => 0.0,
    })
    .unwrap();
    let mut rng = Rng::new(5);
    for _ in 0..200 {
        let (ox, oy) = (rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6));
        let line = sphere.restrict_to_line([ox, oy, -2.0], [0.0, 0.0, 1.0]);
        let r2 = 0.25 - ox * ox - oy * oy;
        match line.first_root(0.0, 4.0, 1e-13) {
            Some(t) => assert!(
                r2 >= -1e-12 && (t - (2.0 - r2.max(0.0).sqrt())).abs() < 1e-9,
                "({ox},{oy}): {t}"
            ),
            None => assert!(r2 < 1e-12, "({ox},{oy}) missed the sphere"),
        }
    }
    // The grazing ray x = 0.5 touches the sphere at z = 0 (a double root).
    let t = sphere
        .restrict_to_line([0.5, 0.0, -2.0], [0.0, 0.0, 1.0])
        .first_root(0.0, 4.0, 1e-12)
        .unwrap();
    assert!((t - 2.0).abs() < 1e-5, "{t}");
}
