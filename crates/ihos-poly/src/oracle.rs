//! The naive oracle: direct sums of `c·xⁱyʲzᵏ` over the family's monomials, independent of
//! the generated Horner code. For tests and benchmarks; the generated evaluators are faster.
//!
//! Powers are built by repeated multiplication, so the oracle runs for any [`Real`].

use crate::{Family, Poly, Real, exponents};

fn powers<T: Real>(x: T, n: u32) -> Vec<T> {
    let mut out = Vec::with_capacity(n as usize + 1);
    let mut p = T::ONE;
    for _ in 0..=n {
        out.push(p);
        p = p * x;
    }
    out
}

/// `Σ c·xⁱyʲzᵏ` for coefficients `c` of `(family, degree)` in the shared order.
///
/// # Panics
/// When `c` holds fewer coefficients than the family has.
pub fn value<T: Real>(family: Family, degree: u32, c: &[T], p: [T; 3]) -> T {
    let [px, py, pz] = p.map(|x| powers(x, degree));
    let mut sum = T::ZERO;
    for ([i, j, k], &c) in exponents(family, degree).zip(c.iter()) {
        sum = sum + c * px[i as usize] * py[j as usize] * pz[k as usize];
    }
    sum
}

/// Evaluates `term(c, [i,j,k], p)` for every monomial and sums `map` of the results: the
/// shared loop of the f64 oracle functions below.
fn sum_terms<const N: usize>(
    poly: &Poly,
    p: [f64; 3],
    term: impl Fn(f64, [i32; 3], [f64; 3]) -> [f64; N],
) -> [f64; N] {
    let mut sum = [0.0; N];
    for (e, &c) in exponents(poly.family(), poly.degree()).zip(poly.coeffs()) {
        let t = term(c, e.map(|e| e as i32), p);
        for (s, t) in sum.iter_mut().zip(t) {
            *s += t;
        }
    }
    sum
}

/// `x^e` with `x^(-1) = 0` for the derivative formulas (the factor `e` is then zero anyway).
fn pw(x: f64, e: i32) -> f64 {
    if e < 0 { 0.0 } else { x.powi(e) }
}

/// The analytic gradient `Σ c·(i xⁱ⁻¹yʲzᵏ, j xⁱyʲ⁻¹zᵏ, k xⁱyʲzᵏ⁻¹)` in f64.
pub fn gradient(poly: &Poly, p: [f64; 3]) -> [f64; 3] {
    sum_terms(poly, p, |c, [i, j, k], [x, y, z]| {
        [
            c * f64::from(i) * pw(x, i - 1) * pw(y, j) * pw(z, k),
            c * f64::from(j) * pw(x, i) * pw(y, j - 1) * pw(z, k),
            c * f64::from(k) * pw(x, i) * pw(y, j) * pw(z, k - 1),
        ]
    })
}

/// `Σ |c·xⁱyʲzᵏ|`: the scale in the Horner error bound of a value.
pub fn abs_terms(poly: &Poly, p: [f64; 3]) -> f64 {
    sum_terms(poly, p, |c, [i, j, k], [x, y, z]| {
        [(c * pw(x, i) * pw(y, j) * pw(z, k)).abs()]
    })[0]
}

/// The scales in the Horner error bounds of the three gradient components:
/// `Σ |c·i xⁱ⁻¹yʲzᵏ|` and so on.
pub fn abs_gradient_terms(poly: &Poly, p: [f64; 3]) -> [f64; 3] {
    sum_terms(poly, p, |c, [i, j, k], [x, y, z]| {
        [
            (c * f64::from(i) * pw(x, i - 1) * pw(y, j) * pw(z, k)).abs(),
            (c * f64::from(j) * pw(x, i) * pw(y, j - 1) * pw(z, k)).abs(),
            (c * f64::from(k) * pw(x, i) * pw(y, j) * pw(z, k - 1)).abs(),
        ]
    })
}
