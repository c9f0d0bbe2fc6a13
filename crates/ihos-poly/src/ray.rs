//! Restriction of a polynomial to a line: the univariate coefficients of `t ↦ f(o + t·d)`.
//!
//! Computed in f64 by the same nested Horner scheme as the evaluators, with polynomials in `t`
//! as the scalars: each Horner step multiplies by a linear polynomial `oₐ + dₐ·t`, which costs
//! `O(degree)`. The result has degree `Family::max_total_degree` (P: `n`, Q: `3n`, W: `2n`;
//! at most 30), and costs `O(n⁴)` flops for `Q(n)` (625 for `Q(4)`). It is exact up to f64
//! rounding: the error of each `t`-coefficient is bounded like a Horner evaluation, by about
//! `2m·2⁻⁵³` times the same sum taken over absolute values.

use crate::Poly;

/// The most coefficients a restricted polynomial can have (`Q(10)`: degree 30).
pub const MAX_LINE_COEFFS: usize = 3 * crate::MAX_DEGREE as usize + 1;

/// A univariate polynomial in the monomial basis of `t`, degree ≤ 30, stored inline.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinePoly {
    coeffs: [f64; MAX_LINE_COEFFS],
    len: usize,
}

impl LinePoly {
    const ZERO: LinePoly = LinePoly {
        coeffs: [0.0; MAX_LINE_COEFFS],
        len: 0,
    };

    /// The coefficients, constant term first; the length is the family's maximal total
    /// degree plus one (trailing coefficients may be zero).
    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs[..self.len]
    }

    /// `Σ cₖ tᵏ` by Horner.
    pub fn value(&self, t: f64) -> f64 {
        self.coeffs().iter().rev().fold(0.0, |acc, &c| acc * t + c)
    }

    /// `self ← self · (o + d·t)`.
    fn mul_linear(&mut self, o: f64, d: f64) {
        if self.len == 0 {
            return;
        }
        let n = self.len;
        self.coeffs[n] = self.coeffs[n - 1] * d;
        for k in (1..n).rev() {
            self.coeffs[k] = self.coeffs[k] * o + self.coeffs[k - 1] * d;
        }
        self.coeffs[0] *= o;
        self.len = n + 1;
    }

    /// `self ← self + other`.
    fn add(&mut self, other: &LinePoly) {
        for (s, o) in self.coeffs.iter_mut().zip(other.coeffs()) {
            *s += o;
        }
        self.len = self.len.max(other.len);
    }

    /// `self ← self + c`.
    fn add_const(&mut self, c: f64) {
        self.coeffs[0] += c;
        self.len = self.len.max(1);
    }

    fn padded(mut self, len: usize) -> Self {
        self.len = self.len.max(len);
        self
    }
}

/// The univariate polynomial `t ↦ f(o + t·d)` of `poly`, with `o` and `d` in local
/// coordinates.
pub fn restrict(poly: &Poly, o: [f64; 3], d: [f64; 3]) -> LinePoly {
    let (family, n) = (poly.family(), poly.degree());
    let c = poly.coeffs();
    // Descending loops over the shared order visit the coefficients last to first.
    let mut next = c.len();
    let mut f = LinePoly::ZERO;
    for k in (0..=n).rev() {
        let mut b = LinePoly::ZERO;
        for j in (0..=family.j_max(n, k)).rev() {
            let mut a = LinePoly::ZERO;
            for _ in (0..=family.i_max(n, j, k)).rev() {
                next -= 1;
                a.mul_linear(o[0], d[0]);
                a.add_const(c[next]);
            }
            b.mul_linear(o[1], d[1]);
            b.add(&a);
        }
        f.mul_linear(o[2], d[2]);
        f.add(&b);
    }
    debug_assert_eq!(next, 0);
    f.padded(family.max_total_degree(n) as usize + 1)
}
