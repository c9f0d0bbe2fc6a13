//! Monomial → Bernstein conversion on the box `[-1,1]³` and the rigorous range enclosure it
//! gives.
//!
//! Every family's monomials have each exponent `≤ n`, so any polynomial is converted in the
//! tensor Bernstein basis of degree `(n, n, n)`:
//! `f = Σ b_{lmq} Bₗⁿ(u) Bₘⁿ(v) B_qⁿ(w)` with `u = (x+1)/2` and so on. By the convex-hull
//! property `min b ≤ f ≤ max b` on the box, and the corner coefficients equal the values at
//! the corners, so the enclosure is exact when the extrema lie at corners.
//!
//! The conversion of `xⁱ` to degree-`n` Bernstein coefficients is the blossom
//! `M[l][i] = Σ_s C(l,s)·C(n−l,i−s)·(−1)^(i−s) / C(n,i)`, an average of `±1` products, so
//! `|M| ≤ 1`. Three passes (one per axis) cost `3(n+1)⁴` multiply-adds.
//!
//! **Rigour.** f64 rounding in the conversion changes each coefficient by at most
//! `γ_{6n+9}·Σ|cᵢⱼₖ|` (three passes of `n+1`-term sums, each entry of `M` itself carrying
//! `≤ (n+2)` roundings, and `|M| ≤ 1`); [`BernsteinBox::range`] widens by twice that, so the
//! returned interval contains every real value of the polynomial on the box.

use crate::Poly;

/// How fast a polynomial can change on `[-1,1]³` ([`BernsteinBox::slope_bound`]): what lets
/// the exact renderer skip a ray's segment without restricting the polynomial to it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SlopeBound {
    /// `|∂f/∂xₐ| ≤ slope[a]` everywhere on the box.
    pub slope: [f64; 3],
    /// A bound on the f64 rounding of one evaluation in the box (Horner's `γ_{6n}·Σ|c|` is
    /// below the Bernstein conversion's margin).
    pub rounding: f64,
}

impl SlopeBound {
    /// Whether `f − c` has no root on the segment `p(t) = m + t·d`, `|t| ≤ half`, inside the
    /// box, given `f(m) − c = offset` computed in f64 to within `slack` (the caller's rounding
    /// of `m` and of the subtraction): `|offset|` exceeds the most the field can change along
    /// the segment, `half · Σ |dₐ|·slope[a]` (widened by a relative 10⁻¹² for its own
    /// rounding), plus the evaluation's rounding and `slack`. A root exactly at the segment's
    /// end, where the bound is tight, is never excluded.
    pub fn excludes(&self, offset: f64, d: [f64; 3], half: f64, slack: f64) -> bool {
        let change: f64 = (0..3).map(|a| d[a].abs() * self.slope[a]).sum();
        offset.abs() > half * change * (1.0 + 1e-12) + 2.0 * self.rounding + slack
    }
}

/// The tensor Bernstein form of a polynomial over `[-1,1]³`.
#[derive(Clone, Debug)]
pub struct BernsteinBox {
    degree: u32,
    coeffs: Vec<f64>,
    margin: f64,
}

fn binomial(n: u32, k: u32) -> f64 {
    if k > n {
        return 0.0;
    }
    (0..k).fold(1.0, |acc, i| acc * f64::from(n - i) / f64::from(i + 1))
}

/// `M[l][i]`: the degree-`n` Bernstein coefficients (index `l`) of `xⁱ` on `[-1,1]`.
fn monomial_to_bernstein(n: u32) -> Vec<f64> {
    let w = n as usize + 1;
    let mut m = vec![0.0; w * w];
    for l in 0..=n {
        for i in 0..=n {
            let mut sum = 0.0;
            for s in i.saturating_sub(n - l)..=l.min(i) {
                let sign = if (i - s) % 2 == 0 { 1.0 } else { -1.0 };
                sum += sign * binomial(l, s) * binomial(n - l, i - s);
            }
            m[l as usize * w + i as usize] = sum / binomial(n, i);
        }
    }
    m
}

/// The coefficients as a dense `(n+1)³` tensor at `i + (n+1)(j + (n+1)k)` (zero where the
/// family has no monomial): every family's exponents are each `≤ n`.
fn dense_tensor(poly: &Poly) -> Vec<f64> {
    let w = poly.degree() as usize + 1;
    let mut dense = vec![0.0; w * w * w];
    for (e, &c) in crate::exponents(poly.family(), poly.degree()).zip(poly.coeffs()) {
        let [i, j, k] = e.map(|e| e as usize);
        dense[i + w * (j + w * k)] = c;
    }
    dense
}

impl BernsteinBox {
    /// Converts `poly` (in f64).
    pub fn new(poly: &Poly) -> Self {
        let n = poly.degree();
        let w = n as usize + 1;
        let mut dense = dense_tensor(poly);
        let sum_abs: f64 = poly.coeffs().iter().map(|c| c.abs()).sum();
        let m = monomial_to_bernstein(n);
        for axis in 0..3 {
            crate::tensor::map_lines(&mut dense, w, axis, |line, out| {
                for (l, o) in out.iter_mut().enumerate() {
                    *o = (0..w).map(|i| m[l * w + i] * line[i]).sum();
                }
            });
        }
        let gamma = (6.0 * f64::from(n) + 9.0) * f64::EPSILON / 2.0;
        Self {
            degree: n,
            coeffs: dense,
            margin: 2.0 * gamma * sum_abs,
        }
    }

    /// The Bernstein form of `Σ weights[i]·boxes[i] + constant` (Bernstein coefficients are
    /// linear in the polynomial, and a constant's are all equal), from boxes of one degree: how
    /// a ray-dependent combination of a curved cell's coordinate polynomials is formed without
    /// converting it again. The margin is the weighted margins plus the combination's own
    /// rounding (`(m + 1)·ε` of the largest sum of absolute terms for `m` boxes).
    ///
    /// # Panics
    /// When the boxes differ in degree or the counts differ.
    pub fn combine(boxes: &[&BernsteinBox], weights: &[f64], constant: f64) -> BernsteinBox {
        assert_eq!(boxes.len(), weights.len(), "one weight per box");
        let degree = boxes[0].degree;
        assert!(
            boxes.iter().all(|b| b.degree == degree),
            "boxes of one degree"
        );
        let mut coeffs = vec![constant; boxes[0].coeffs.len()];
        let mut magnitude = 0.0f64;
        for (k, c) in coeffs.iter_mut().enumerate() {
            let mut abs = constant.abs();
            for (b, &w) in boxes.iter().zip(weights) {
                *c += w * b.coeffs[k];
                abs += (w * b.coeffs[k]).abs();
            }
            magnitude = magnitude.max(abs);
        }
        let margin = boxes
            .iter()
            .zip(weights)
            .map(|(b, w)| w.abs() * b.margin)
            .sum::<f64>()
            + (boxes.len() as f64 + 1.0) * f64::EPSILON * magnitude;
        BernsteinBox {
            degree,
            coeffs,
            margin,
        }
    }

    /// The degree `n` in each variable.
    pub fn degree(&self) -> u32 {
        self.degree
    }

    /// The coefficients `b_{lmq}`, at index `l + (n+1)(m + (n+1)q)`.
    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs
    }

    /// The bound on the f64 rounding error of every coefficient.
    pub fn margin(&self) -> f64 {
        self.margin
    }

    /// `[lo, hi]` containing every value of the polynomial on `[-1,1]³`: the extreme
    /// coefficients widened by [`BernsteinBox::margin`].
    pub fn range(&self) -> [f64; 2] {
        let lo = self.coeffs.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = self
            .coeffs
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        [lo - self.margin, hi + self.margin]
    }

    /// Bounds of the polynomial's first derivatives over the box, with the rounding of its
    /// evaluation there ([`SlopeBound`]): `|∂f/∂xₐ| ≤ n/2 · max |Δₐb|` (the derivative's
    /// Bernstein coefficients on `[-1,1]`), widened by the coefficients' rounding.
    pub fn slope_bound(&self) -> SlopeBound {
        let n = f64::from(self.degree);
        let slope = [0, 1, 2].map(|axis| {
            let most = self
                .differences(axis)
                .fold(0.0f64, |m, (_, d)| m.max(d.abs()));
            0.5 * n * (most + 2.0 * self.margin)
        });
        SlopeBound {
            slope,
            rounding: self.margin,
        }
    }

    /// Whether `value` may be taken on the box: it lies within [`BernsteinBox::range`].
    pub fn may_take(&self, value: f64) -> bool {
        let [lo, hi] = self.range();
        lo <= value && value <= hi
    }

    /// The two halves of the box split at the midpoint of `axis` (0 = `x`), by de Casteljau
    /// subdivision of every line along it: each half's coefficients are the Bernstein form of
    /// the same polynomial on that half, mapped to `[-1,1]³` again. The margin grows by the
    /// rounding of the `n` averaging levels (`n·ε·max|b|`).
    ///
    /// # Panics
    /// When `axis > 2`.
    pub fn split(&self, axis: usize) -> [BernsteinBox; 2] {
        let w = self.degree as usize + 1;
        let (mut low, mut high) = (self.coeffs.clone(), self.coeffs.clone());
        let halve = |line: &[f64], keep_low: bool, out: &mut [f64]| {
            // Degrees are at most MAX_DEGREE: the triangle on the stack.
            let mut tri = [0.0f64; crate::MAX_DEGREE as usize + 1];
            let tri = &mut tri[..w];
            tri.copy_from_slice(line);
            for level in 0..w {
                if level > 0 {
                    for l in 0..w - level {
                        tri[l] = 0.5 * (tri[l] + tri[l + 1]);
                    }
                }
                // The low half takes each level's first entry, the high half its last.
                if keep_low {
                    out[level] = tri[0];
                } else {
                    out[w - 1 - level] = tri[w - 1 - level];
                }
            }
        };
        crate::tensor::map_lines(&mut low, w, axis, |line, out| halve(line, true, out));
        crate::tensor::map_lines(&mut high, w, axis, |line, out| halve(line, false, out));
        let max_abs = self.coeffs.iter().fold(0.0f64, |m, c| m.max(c.abs()));
        let margin = self.margin + f64::from(self.degree) * f64::EPSILON * max_abs;
        [low, high].map(|coeffs| BernsteinBox {
            degree: self.degree,
            coeffs,
            margin,
        })
    }

    /// The differences of consecutive coefficients along `axis`, line by line: the Bernstein
    /// coefficients (times `1/n`) of the derivative along it.
    fn differences(&self, axis: usize) -> impl Iterator<Item = (bool, f64)> + '_ {
        let w = self.degree as usize + 1;
        let stride = w.pow(axis as u32);
        (0..self.coeffs.len())
            .filter(move |start| (start / stride).is_multiple_of(w))
            .flat_map(move |start| {
                (0..w - 1).map(move |l| {
                    let at = start + l * stride;
                    (l == 0, self.coeffs[at + stride] - self.coeffs[at])
                })
            })
    }

    /// An axis along which the polynomial is strictly monotone on the whole box, proven by
    /// the derivative's Bernstein coefficients all having one sign beyond twice the margin:
    /// every line along that axis then meets each level set at most once, so each isosurface
    /// in the box is one sheet, a graph over the other two axes.
    pub fn monotone_axis(&self) -> Option<usize> {
        let eps = 2.0 * self.margin;
        (0..3).find(|&axis| {
            let mut d = self.differences(axis).map(|(_, d)| d);
            match d.next() {
                Some(first) if first > eps => d.all(|d| d > eps),
                Some(first) if first < -eps => d.all(|d| d < -eps),
                _ => false,
            }
        })
    }

    /// The most sign changes of the derivative's coefficients along `axis` on any one line
    /// (differences within twice the margin do not count): a measure of how far the
    /// polynomial is from monotone along `axis`, which bounds the number of the line's
    /// critical points (Descartes' rule of signs for the Bernstein basis).
    pub fn sign_changes(&self, axis: usize) -> usize {
        let eps = 2.0 * self.margin;
        let (mut most, mut count, mut last) = (0, 0, 0i8);
        for (first, d) in self.differences(axis) {
            if first {
                most = most.max(count);
                (count, last) = (0, 0);
            }
            let sign = if d > eps {
                1
            } else if d < -eps {
                -1
            } else {
                0
            };
            if sign != 0 {
                if last != 0 && sign != last {
                    count += 1;
                }
                last = sign;
            }
        }
        most.max(count)
    }

    /// The value at `p ∈ [-1,1]³` by de Casteljau's algorithm on the Bernstein form: an
    /// evaluation independent of the monomial coefficients.
    pub fn value(&self, p: [f64; 3]) -> f64 {
        let w = self.degree as usize + 1;
        let mut cur = self.coeffs.clone();
        for (axis, &x) in p.iter().enumerate().rev() {
            let u = (x + 1.0) / 2.0;
            let lines = w.pow(axis as u32);
            // `cur` holds lines^... values indexed [rest][axis]: reduce the slowest axis.
            let mut next = vec![0.0; lines];
            for (r, out) in next.iter_mut().enumerate() {
                let mut line: Vec<f64> = (0..w).map(|l| cur[r + lines * l]).collect();
                for level in 1..w {
                    for l in 0..w - level {
                        line[l] = line[l] * (1.0 - u) + line[l + 1] * u;
                    }
                }
                *out = line[0];
            }
            cur = next;
        }
        cur[0]
    }
}

/// `C(n, k)` as f64 (exact for the small arguments used here).
fn choose(n: u32, k: u32) -> f64 {
    binomial(n, k)
}

/// The dense `w³` tensor of `poly`'s coefficients in the variables `u = (x+1)/2`,
/// `v = (y+1)/2`, `w = (z+1)/2`, and the same computed from absolute values (a bound on the
/// magnitude of every term, for the rounding margin).
fn unit_coordinates(poly: &Poly) -> (Vec<f64>, Vec<f64>) {
    let w = poly.degree() as usize + 1;
    let mut dense = dense_tensor(poly);
    let mut abs: Vec<f64> = dense.iter().map(|c| c.abs()).collect();
    // x = 2u − 1: xⁱ = Σ_a C(i,a) 2ᵃ (−1)^(i−a) uᵃ.
    let s = |a: usize, i: usize| {
        if a > i {
            0.0
        } else {
            let sign = if (i - a).is_multiple_of(2) { 1.0 } else { -1.0 };
            sign * choose(i as u32, a as u32) * 2f64.powi(a as i32)
        }
    };
    for axis in 0..3 {
        crate::tensor::map_lines(&mut dense, w, axis, |line, out| {
            for (a, o) in out.iter_mut().enumerate() {
                *o = (0..w).map(|i| s(a, i) * line[i]).sum();
            }
        });
        crate::tensor::map_lines(&mut abs, w, axis, |line, out| {
            for (a, o) in out.iter_mut().enumerate() {
                *o = (0..w).map(|i| s(a, i).abs() * line[i]).sum();
            }
        });
    }
    (dense, abs)
}

/// `[lo, hi]` containing every value of `poly` on its family's reference element: the box
/// `[-1,1]³` for `Q`, the tetrahedron `x, y, z ≥ −1, x + y + z ≤ −1` for `P`, the prism
/// `x, y ≥ −1, x + y ≤ 0, −1 ≤ z ≤ 1` for `W`.
///
/// For `P` and `W` this uses the Bernstein form on the element itself (simplex Bernstein
/// coefficients for the tetrahedron, triangle × interval for the prism): a polynomial fitted on
/// a tetrahedron can be far larger elsewhere in the box, so the box enclosure would be loose.
/// The conversion `u^β = Σ_{α ≥ β} [C(α,β) / C(n,β)] B_α` (multi-index binomials) is applied
/// to the coefficients in unit coordinates. The result is widened by a rounding margin
/// computed from the same conversion on absolute values.
pub fn element_range(poly: &Poly) -> [f64; 2] {
    let n = poly.degree();
    if poly.family() == crate::Family::Q {
        return BernsteinBox::new(poly).range();
    }
    let w = n as usize + 1;
    let (e, abs) = unit_coordinates(poly);
    let at = |t: &[f64], i: u32, j: u32, k: u32| t[i as usize + w * (j as usize + w * k as usize)];
    let fact = |m: u32| (1..=m).fold(1.0, |a, x| a * f64::from(x));
    // C(n, β) for a simplex multi-index β of |β| ≤ n.
    let multinomial = |b: &[u32]| {
        fact(n) / (b.iter().map(|&x| fact(x)).product::<f64>() * fact(n - b.iter().sum::<u32>()))
    };
    let (mut lo, mut hi, mut mag) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    let mut push = |b: f64, m: f64| {
        lo = lo.min(b);
        hi = hi.max(b);
        mag = mag.max(m);
    };
    match poly.family() {
        crate::Family::P => {
            for a1 in 0..=n {
                for a2 in 0..=n - a1 {
                    for a3 in 0..=n - a1 - a2 {
                        let (mut b, mut m) = (0.0, 0.0);
                        for b1 in 0..=a1 {
                            for b2 in 0..=a2 {
                                for b3 in 0..=a3 {
                                    let f = choose(a1, b1) * choose(a2, b2) * choose(a3, b3)
                                        / multinomial(&[b1, b2, b3]);
                                    b += f * at(&e, b1, b2, b3);
                                    m += f * at(&abs, b1, b2, b3);
                                }
                            }
                        }
                        push(b, m);
                    }
                }
            }
        }
        crate::Family::W => {
            for a1 in 0..=n {
                for a2 in 0..=n - a1 {
                    for k in 0..=n {
                        let (mut b, mut m) = (0.0, 0.0);
                        for b1 in 0..=a1 {
                            for b2 in 0..=a2 {
                                for c in 0..=k {
                                    let f = choose(a1, b1) * choose(a2, b2)
                                        / multinomial(&[b1, b2])
                                        * choose(k, c)
                                        / choose(n, c);
                                    b += f * at(&e, b1, b2, c);
                                    m += f * at(&abs, b1, b2, c);
                                }
                            }
                        }
                        push(b, m);
                    }
                }
            }
        }
        crate::Family::Q => unreachable!("handled above"),
    }
    let margin = (8.0 * f64::from(n) + 20.0) * f64::EPSILON * mag;
    [lo - margin, hi + margin]
}
