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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{all_family_degrees, oracle};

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
}
