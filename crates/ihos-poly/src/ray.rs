//! Restriction of a polynomial to a line, the univariate coefficients of `t ↦ f(o + t·d)`,
//! and the robust isolation of its first root on a segment ([`LinePoly::first_root`]).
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

/// What [`LinePoly::first_root_within`] found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RootSearch {
    /// The first root.
    Root(f64),
    /// No root on the interval.
    NoRoot,
    /// The Bernstein form on the interval rounds too much to search it.
    TooRounded,
}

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

    /// The polynomial with these coefficients (constant term first), or `None` beyond degree 30.
    pub fn from_coeffs(c: &[f64]) -> Option<Self> {
        let mut p = Self::ZERO;
        p.coeffs.get_mut(..c.len())?.copy_from_slice(c);
        p.len = c.len();
        Some(p)
    }

    /// `p − c`: the polynomial whose roots are where `p` takes the value `c` (an isovalue).
    pub fn minus(&self, c: f64) -> Self {
        let mut p = *self;
        p.add_const(-c);
        p
    }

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

impl LinePoly {
    /// The coefficients of `s ↦ p(a + s·(b − a))`, `s ∈ [0, 1]`, in the degree-`m` Bernstein
    /// basis (`m = coeffs().len() − 1`), with a bound on their f64 rounding error.
    fn bernstein_on(&self, a: f64, b: f64) -> (Vec<f64>, f64) {
        let c = self.coeffs();
        let m = c.len() - 1;
        // Taylor shift to a, then scale by h = b − a: q(s) = Σ q_k s^k.
        let h = b - a;
        let mut q = c.to_vec();
        for i in 0..m {
            for k in (i..m).rev() {
                q[k] += a * q[k + 1];
            }
        }
        let mut scale = 1.0;
        for qk in q.iter_mut() {
            *qk *= scale;
            scale *= h;
        }
        // Monomial → Bernstein on [0, 1]: b_k = Σ_{i ≤ k} C(k,i)/C(m,i) q_i, with q_i/C(m,i)
        // formed once and C(k,·) as Pascal's rows.
        let mut scaled = q;
        let mut choose_m = 1.0;
        for (i, x) in scaled.iter_mut().enumerate() {
            *x /= choose_m;
            choose_m *= (m - i) as f64 / (i + 1) as f64;
        }
        let mut row = [0.0; MAX_LINE_COEFFS];
        row[0] = 1.0;
        let mut bern = Vec::with_capacity(m + 1);
        for k in 0..=m {
            bern.push((0..=k).map(|i| row[i] * scaled[i]).sum());
            if k < m {
                for i in (1..=k + 1).rev() {
                    row[i] += row[i - 1];
                }
            }
        }
        // Every intermediate of the shift, the scaling and the conversion is bounded by
        // Σ|cᵢ|(|a| + |h|)ⁱ, and each passes through at most 2m + 4 roundings.
        let mag: f64 = c
            .iter()
            .enumerate()
            .map(|(i, x)| x.abs() * (a.abs() + h.abs()).powi(i as i32))
            .sum();
        (bern, (2 * m + 4) as f64 * f64::EPSILON * mag)
    }

    /// [`LinePoly::first_root`], unless the Bernstein form on `[t0, t1]` rounds by more than
    /// `limit` times its largest coefficient: then [`RootSearch::TooRounded`], without a
    /// search (the caller restricts shorter pieces, whose forms round less).
    pub fn first_root_within(&self, t0: f64, t1: f64, tol: f64, limit: f64) -> RootSearch {
        if t0.is_nan() || t1.is_nan() || t0 > t1 || self.coeffs().is_empty() {
            return RootSearch::NoRoot;
        }
        let (bern, margin) = self.bernstein_on(t0, t1);
        let largest = bern.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if margin > limit * largest {
            return RootSearch::TooRounded;
        }
        match self.isolate(t0, t1, tol, bern, margin) {
            Some(t) => RootSearch::Root(t),
            None => RootSearch::NoRoot,
        }
    }

    /// The smallest `t ∈ [t0, t1]` with `p(t) = 0`, found robustly, or `None`.
    ///
    /// The interval is converted to Bernstein form and subdivided (left half first): a piece
    /// whose coefficients all have one sign, beyond their rounding bound, holds no root (convex
    /// hull property); a piece whose end values differ in sign and whose coefficients change
    /// sign once holds exactly one, polished by safeguarded Newton–bisection to `tol` in `t`;
    /// a piece narrower than `tol` whose coefficients straddle zero is a tangential (double)
    /// root or a graze within rounding, reported at its midpoint. A simple root where the slope
    /// `|p'|` is small is thus located to about `rounding / |p'|` (roots closer together than
    /// `√ε` of the scale act as one tangent). Costs `O(m²)` per piece for
    /// degree `m`; the number of pieces grows with the number of roots and near-roots, not with
    /// the degree.
    pub fn first_root(&self, t0: f64, t1: f64, tol: f64) -> Option<f64> {
        if t0.is_nan() || t1.is_nan() || t0 > t1 || self.coeffs().is_empty() {
            return None;
        }
        let (bern, margin) = self.bernstein_on(t0, t1);
        self.isolate(t0, t1, tol, bern, margin)
    }

    /// The subdivision of [`LinePoly::first_root`] from the Bernstein form `bern` on
    /// `[t0, t1]` and its rounding `margin`.
    fn isolate(&self, t0: f64, t1: f64, tol: f64, bern: Vec<f64>, margin: f64) -> Option<f64> {
        // Pieces as (s0, s1, Bernstein coefficients on [s0, s1]); a stack, left piece on top.
        let mut stack = vec![(0.0f64, 1.0f64, bern)];
        let h = t1 - t0;
        let at = |s: f64| t0 + s * h;
        while let Some((s0, s1, b)) = stack.pop() {
            let (lo, hi) = b
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, u), &x| {
                    (l.min(x), u.max(x))
                });
            if lo > margin || hi < -margin {
                continue; // no root in this piece
            }
            let (fa, fb) = (b[0], b[b.len() - 1]);
            if fa.abs() <= margin {
                return Some(at(s0)); // a root at the left end
            }
            let sign_changes = b
                .windows(2)
                .filter(|w| (w[0] < 0.0) != (w[1] < 0.0))
                .count();
            if sign_changes == 1 && (fa < 0.0) != (fb < 0.0) {
                return Some(self.polish(at(s0), at(s1), tol));
            }
            if (s1 - s0) * h <= tol {
                return Some(at(0.5 * (s0 + s1)));
            }
            // de Casteljau at the midpoint.
            let mut left = Vec::with_capacity(b.len());
            let mut right = Vec::with_capacity(b.len());
            let mut work = b;
            for level in 0..work.len() {
                left.push(work[0]);
                right.push(work[work.len() - 1 - level]);
                for k in 0..work.len() - 1 - level {
                    work[k] = 0.5 * (work[k] + work[k + 1]);
                }
            }
            right.reverse();
            let mid = 0.5 * (s0 + s1);
            stack.push((mid, s1, right));
            stack.push((s0, mid, left));
        }
        None
    }

    /// The root in `[a, b]`, where `p(a)` and `p(b)` differ in sign, to `tol`: Newton steps
    /// kept inside the bracket, bisection when a step would leave it.
    fn polish(&self, mut a: f64, mut b: f64, tol: f64) -> f64 {
        let fa = self.value(a);
        let mut t = 0.5 * (a + b);
        for _ in 0..200 {
            let (f, d) = self.value_and_derivative(t);
            if f == 0.0 {
                return t;
            }
            if (f < 0.0) == (fa < 0.0) {
                a = t;
            } else {
                b = t;
            }
            let newton = t - f / d;
            let next = if d != 0.0 && newton > a && newton < b {
                newton
            } else {
                0.5 * (a + b)
            };
            if (next - t).abs() <= tol || b - a <= tol {
                return next;
            }
            t = next;
        }
        t
    }

    /// `(p(t), p'(t))` by Horner.
    pub fn value_and_derivative(&self, t: f64) -> (f64, f64) {
        self.coeffs()
            .iter()
            .rev()
            .fold((0.0, 0.0), |(v, d), &c| (v * t + c, d * t + v))
    }
}
