//! The generated f64 evaluators against the naive oracle, for every family and degree.

use ihos_poly::{Evaluators, Family, Poly, PolyError, all_family_degrees, oracle};
use ihos_testkit::poly::{Rng, random_poly, test_polys};

fn close(got: f64, want: f64, scale: f64, what: &str) {
    let tol = 1e-12 * scale.max(f64::MIN_POSITIVE);
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got:e}, oracle {want:e}, |diff| {:e} > {tol:e}",
        (got - want).abs()
    );
}

fn check(poly: &Poly, p: [f64; 3], d: [f64; 3]) {
    let name = format!("{}({})", poly.family(), poly.degree());
    let want = oracle::value(poly.family(), poly.degree(), poly.coeffs(), p);
    let scale = oracle::abs_terms(poly, p);
    let want_grad = oracle::gradient(poly, p);
    let grad_scale = oracle::abs_gradient_terms(poly, p);
    close(
        poly.value(p),
        want,
        scale,
        &format!("{name} value at {p:?}"),
    );
    let (v, g) = poly.value_grad(p);
    close(v, want, scale, &format!("{name} value_grad value"));
    for a in 0..3 {
        close(
            g[a],
            want_grad[a],
            grad_scale[a],
            &format!("{name} ∂{a} at {p:?}"),
        );
    }
    let (v, dd) = poly.value_dir(p, d);
    close(v, want, scale, &format!("{name} value_dir value"));
    let want_dd: f64 = (0..3).map(|a| want_grad[a] * d[a]).sum();
    let dd_scale: f64 = (0..3).map(|a| grad_scale[a] * d[a].abs()).sum();
    close(
        dd,
        want_dd,
        dd_scale,
        &format!("{name} ∇f·d at {p:?} along {d:?}"),
    );
}

#[test]
fn generated_f64_matches_oracle_for_every_family_and_degree() {
    let mut rng = Rng::new(0x1405);
    for (family, n) in all_family_degrees() {
        for poly in test_polys(&mut rng, family, n) {
            for _ in 0..40 {
                let (p, d) = (rng.point(1.0), rng.point(1.0));
                check(&poly, p, d);
            }
            // Corners, the centre and the axes, where powers are exactly 0 or ±1.
            for p in [
                [1.0, 1.0, 1.0],
                [-1.0, -1.0, -1.0],
                [0.0, 0.0, 0.0],
                [0.0, -1.0, 1.0],
            ] {
                check(&poly, p, [0.3, -0.5, 0.8]);
            }
        }
    }
}

#[test]
fn each_coefficient_reaches_its_own_monomial() {
    // A polynomial with a single nonzero coefficient must evaluate to that monomial: catches
    // any permutation of the coefficient order between generator and family definition.
    let p: [f64; 3] = [0.7, -0.4, 0.9];
    for (family, n) in all_family_degrees() {
        for (pos, [i, j, k]) in ihos_poly::exponents(family, n).enumerate() {
            let mut c = vec![0.0; family.count(n)];
            c[pos] = 1.0;
            let poly = Poly::new(family, n, c).unwrap();
            let want = p[0].powi(i as i32) * p[1].powi(j as i32) * p[2].powi(k as i32);
            assert!(
                (poly.value(p) - want).abs() <= 1e-15,
                "{family}{n} x^{i}y^{j}z^{k}"
            );
        }
    }
}

#[test]
fn f32_instantiation_runs_the_same_program() {
    let mut rng = Rng::new(7);
    for (family, n) in all_family_degrees() {
        let poly = random_poly(&mut rng, family, n);
        let c32 = poly.coeffs_f32();
        let e32 = Evaluators::<f32>::new(family, n).unwrap();
        let p = rng.point(1.0);
        let v32 = (e32.value)(&c32, p.map(|x| x as f32));
        let v64 = poly.value(p);
        assert!(
            (f64::from(v32) - v64).abs() <= 1e-4 * oracle::abs_terms(&poly, p),
            "{family}{n}"
        );
    }
}

#[test]
fn unsupported_degrees_and_bad_coefficients_are_errors() {
    assert_eq!(
        Evaluators::<f64>::new(Family::Q, 11).unwrap_err(),
        PolyError::UnsupportedDegree {
            family: Family::Q,
            degree: 11
        }
    );
    assert!(Poly::new(Family::P, 0, vec![1.0]).is_err());
    let err = Poly::new(Family::W, 2, vec![0.0; 17]).unwrap_err();
    assert_eq!(err.to_string(), "W(2) needs 18 coefficients, got 17");
    let mut c = vec![0.0; 8];
    c[3] = f64::NAN;
    let err = Poly::new(Family::Q, 1, c).unwrap_err();
    assert_eq!(err.to_string(), "Q(1) coefficient 3 is not finite (NaN)");
}
