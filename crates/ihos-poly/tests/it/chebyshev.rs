//! The Chebyshev form: equal to the monomial form, Tₙ's monomials, and the conditioning of a
//! single Chebyshev polynomial.

use ihos_poly::chebyshev::{conditioning, from_monomial, monomials_of, value_grad};
use ihos_poly::{Family, all_family_degrees, exponents, index, oracle};

#[test]
fn chebyshev_form_equals_the_monomial_form() {
    let mut seed = 12345u64;
    let mut r = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    for (family, n) in all_family_degrees() {
        let c: Vec<f64> = (0..family.count(n)).map(|_| r()).collect();
        let d = from_monomial(family, n, &c);
        for _ in 0..5 {
            let p = [r(), r(), r()];
            let want = oracle::value(family, n, &c, p);
            let (got, _) = value_grad(family, n, &d, p);
            assert!((got - want).abs() < 1e-12, "{family}{n}: {got} vs {want}");
        }
    }
}

#[test]
fn monomials_of_matches_the_trigonometric_definition() {
    for n in 0..=10 {
        let c = monomials_of(n);
        for k in 0..=20 {
            let x = -1.0 + 0.1 * f64::from(k);
            let v: f64 = c.iter().rev().fold(0.0, |a, &c| a * x + c);
            let want = (f64::from(n) * x.acos()).cos();
            assert!((v - want).abs() < 1e-9, "T{n}({x}) = {v}, want {want}");
        }
    }
}

#[test]
fn a_chebyshev_polynomial_has_one_coefficient_and_conditioning_one() {
    for n in 1..=10u32 {
        // Tₙ(x) + Tₙ(y) + Tₙ(z) as a Q(n) polynomial in monomials.
        let t = monomials_of(n);
        let mut c = vec![0.0; Family::Q.count(n)];
        for (i, &w) in t.iter().enumerate() {
            for axis in 0..3 {
                let mut e = [0; 3];
                e[axis] = i as u32;
                c[index(Family::Q, n, e).unwrap()] += w;
            }
        }
        let d = from_monomial(Family::Q, n, &c);
        for (e, &w) in exponents(Family::Q, n).zip(&d) {
            let want = if e.iter().filter(|&&x| x == n).count() == 1
                && e.iter().filter(|&&x| x == 0).count() == 2
            {
                1.0
            } else {
                0.0
            };
            assert!((w - want).abs() < 1e-9, "Q{n} {e:?}: {w}");
        }
        let range = [-3.0, 3.0];
        let kc = conditioning(&d, range);
        let km = conditioning(&c, range);
        assert!((kc - 1.0).abs() < 1e-9, "Q{n}: {kc}");
        // Σ|monomial coefficients of Tₙ| grows like (1+√2)ⁿ/2 (beyond a third of it, n ≥ 2).
        if n >= 2 {
            let growth = (1.0 + 2f64.sqrt()).powi(n as i32) / 3.0;
            assert!(km >= growth - 1e-9, "Q{n}: {km}");
        }
    }
}
