//! The Chebyshev basis: the change of basis from the monomials, a naive oracle, and the
//! conditioning of a cell's polynomial in either basis.
//!
//! A polynomial `Σ cᵢⱼₖ xⁱyʲzᵏ` equals `Σ dₐᵦ꜀ Tₐ(x)Tᵦ(y)T꜀(z)` with the same exponent set
//! and the same coefficient order: `xⁱ` expands into `T₀..Tᵢ`, so the change of basis is
//! triangular along each axis and every family keeps its shape. On `[-1,1]³` every `|Tₐ| ≤ 1`,
//! and the Chebyshev coefficients of a polynomial bounded by `M` there are bounded by a small
//! multiple of `M` (`|dₐ| ≤ 2M` in one variable), whereas its monomial coefficients can reach
//! `(1+√2)ⁿ·M`: the sum `Σ|coefficients|`, which bounds the rounding error of evaluating in
//! either basis, stays near `M` in the Chebyshev basis for any polynomial.

use crate::{Family, exponents, index};

/// `M[i][a]`: `xⁱ = Σₐ M[i][a] Tₐ(x)`, for `i ≤ n`.
fn power_to_chebyshev(n: u32) -> Vec<Vec<f64>> {
    let n = n as usize;
    let mut m = vec![vec![1.0]];
    for i in 0..n {
        // x·T₀ = T₁, x·Tₐ = (Tₐ₊₁ + Tₐ₋₁)/2.
        let mut next = vec![0.0; i + 2];
        for (a, &c) in m[i].iter().enumerate() {
            if a == 0 {
                next[1] += c;
            } else {
                next[a + 1] += 0.5 * c;
                next[a - 1] += 0.5 * c;
            }
        }
        m.push(next);
    }
    m
}

/// The Chebyshev coefficients of the `(family, n)` polynomial with monomial coefficients `c`,
/// in the shared order, computed in `f64`: `O(count · n)`.
///
/// # Panics
/// When `c` holds fewer coefficients than the family has.
pub fn from_monomial(family: Family, n: u32, c: &[f64]) -> Vec<f64> {
    let m = power_to_chebyshev(n);
    let mut cur = c[..family.count(n)].to_vec();
    for axis in 0..3 {
        let mut next = vec![0.0; cur.len()];
        for (pos, e) in exponents(family, n).enumerate() {
            // The power e[axis] spreads over the Chebyshev indices a ≤ e[axis] of that axis.
            for (a, &w) in m[e[axis] as usize].iter().enumerate() {
                if w != 0.0 {
                    let mut t = e;
                    t[axis] = a as u32;
                    next[index(family, n, t).expect("a lower exponent is in the family")] +=
                        w * cur[pos];
                }
            }
        }
        cur = next;
    }
    cur
}

/// The monomial coefficients of `Tₙ`, constant term first (`T₃ = 4x³ − 3x`: `[0, −3, 0, 4]`).
pub fn monomials_of(n: u32) -> Vec<f64> {
    let (mut prev, mut cur) = (vec![1.0], vec![0.0, 1.0]);
    if n == 0 {
        return prev;
    }
    for _ in 1..n {
        let mut next = vec![0.0; cur.len() + 1];
        for (i, &c) in cur.iter().enumerate() {
            next[i + 1] += 2.0 * c;
        }
        for (i, &c) in prev.iter().enumerate() {
            next[i] -= c;
        }
        (prev, cur) = (cur, next);
    }
    cur
}

/// `(T₀(u)..Tₙ(u), T₀′(u)..Tₙ′(u))`.
fn chebyshev_values(n: u32, u: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut t, mut dt) = (vec![1.0, u], vec![0.0, 1.0]);
    for m in 2..=n as usize {
        t.push(2.0 * u * t[m - 1] - t[m - 2]);
        dt.push(2.0 * t[m - 1] + 2.0 * u * dt[m - 1] - dt[m - 2]);
    }
    t.truncate(n as usize + 1);
    dt.truncate(n as usize + 1);
    (t, dt)
}

/// The naive oracle in the Chebyshev basis: `(f(p), ∇f(p))` of `Σ d Tₐ(x)Tᵦ(y)T꜀(z)`, by
/// direct summation in `f64`.
///
/// # Panics
/// When `d` holds fewer coefficients than the family has.
pub fn value_grad(family: Family, n: u32, d: &[f64], p: [f64; 3]) -> (f64, [f64; 3]) {
    let [(tx, dx), (ty, dy), (tz, dz)] = p.map(|u| chebyshev_values(n, u));
    let (mut f, mut g) = (0.0, [0.0; 3]);
    for ([a, b, c], &w) in exponents(family, n).zip(d) {
        let [a, b, c] = [a, b, c].map(|e| e as usize);
        f += w * tx[a] * ty[b] * tz[c];
        g[0] += w * dx[a] * ty[b] * tz[c];
        g[1] += w * tx[a] * dy[b] * tz[c];
        g[2] += w * tx[a] * ty[b] * dz[c];
    }
    (f, g)
}

/// How ill-conditioned a cell's polynomial is in one basis: `Σ|coefficients|` (with the
/// constant term taken relative to the middle of the cell's value range, so that an offset
/// common to the whole cell does not count) over the half-width of that range. It bounds
/// `Σ|terms|` on `[-1,1]³` relative to the variation the isosurface is located by, so an
/// evaluation with unit roundoff `u` places the surface to about `κ·m·u` of the cell (`m` the
/// total degree). `1` is perfect (`f = x`); a constant cell gets `1`.
///
/// `coeffs` are in either basis (the constant term is the first in both: `T₀ = x⁰ = 1`),
/// `range` is the cell's value range (an estimate: a wider one understates `κ`).
pub fn conditioning(coeffs: &[f64], range: [f64; 2]) -> f64 {
    let mid = 0.5 * (range[0] + range[1]);
    let half = 0.5 * (range[1] - range[0]);
    let sum: f64 = coeffs
        .iter()
        .enumerate()
        .map(|(k, &c)| if k == 0 { (c - mid).abs() } else { c.abs() })
        .sum();
    if half > 0.0 && half.is_finite() && sum.is_finite() {
        (sum / half).max(1.0)
    } else {
        1.0
    }
}
