//! A seeded pseudo-random generator, random and adversarial polynomials, and the f32 Horner
//! error bound (the oracle the f32 evaluator tests check against).
//!
//! Everything here is deterministic for a given seed.

use ihos_poly::{Family, Poly, oracle};

/// SplitMix64: a small, fast, seeded generator (not for cryptography).
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator with the given seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// A point uniform in `[-r, r]³`.
    pub fn point(&mut self, r: f64) -> [f64; 3] {
        [(); 3].map(|()| self.uniform(-r, r))
    }
}

/// Coefficients uniform in `[-1, 1]`.
pub fn random_poly(rng: &mut Rng, family: Family, degree: u32) -> Poly {
    Poly::from_fn(family, degree, |_| rng.uniform(-1.0, 1.0)).expect("supported degree")
}

/// Magnitudes log-uniform in `[1e-6, 1e6]` with random signs.
pub fn wide_magnitude_poly(rng: &mut Rng, family: Family, degree: u32) -> Poly {
    Poly::from_fn(family, degree, |_| {
        let mag = 10f64.powf(rng.uniform(-6.0, 6.0));
        if rng.unit() < 0.5 { -mag } else { mag }
    })
    .expect("supported degree")
}

/// Coefficients `(−1)^(i+j+k)·(1 + r)`, `r ∈ [0,1)`: maximal cancellation at `(1,1,1)`'s
/// neighbours and growth at `(−1,−1,−1)`.
pub fn alternating_poly(rng: &mut Rng, family: Family, degree: u32) -> Poly {
    Poly::from_fn(family, degree, |[i, j, k]| {
        let sign = if (i + j + k) % 2 == 0 { 1.0 } else { -1.0 };
        sign * (1.0 + rng.unit())
    })
    .expect("supported degree")
}

/// `Tₐ(x)·T_b(y)·T_c(z)` in the monomial basis: bounded by 1 on the box, but with monomial
/// terms of size up to `2^(a+b+c)`, so evaluation cancels heavily.
///
/// # Panics
/// When the product is not in the family's degree-`degree` space.
pub fn chebyshev_product(family: Family, degree: u32, [a, b, c]: [u32; 3]) -> Poly {
    assert!(
        family.contains(degree, [a, b, c]),
        "T{a}T{b}T{c} not in {family}({degree})"
    );
    let t = ihos_poly::chebyshev::monomials_of;
    let (ta, tb, tc) = (t(a), t(b), t(c));
    let get = |t: &[f64], e: u32| t.get(e as usize).copied().unwrap_or(0.0);
    Poly::from_fn(family, degree, |[i, j, k]| {
        get(&ta, i) * get(&tb, j) * get(&tc, k)
    })
    .expect("supported degree")
}

/// The Chebyshev products of the highest degrees that fit the family: the hardest cases.
pub fn chebyshev_cases(family: Family, degree: u32) -> Vec<Poly> {
    let n = degree;
    let third = n / 3;
    let candidates = [
        [n, n, n],
        [n, n, 0],
        [n, 0, n],
        [n, 0, 0],
        [0, n, 0],
        [0, 0, n],
        [n - third, third, 0],
        [n - 2 * third, third, third],
    ];
    let mut out: Vec<Poly> = Vec::new();
    for e in candidates {
        if family.contains(n, e) && !out.iter().any(|p| *p == chebyshev_product(family, n, e)) {
            out.push(chebyshev_product(family, n, e));
        }
    }
    out
}

/// Random, wide-magnitude, alternating and Chebyshev polynomials of `(family, degree)`.
pub fn test_polys(rng: &mut Rng, family: Family, degree: u32) -> Vec<Poly> {
    let mut out = vec![
        random_poly(rng, family, degree),
        wide_magnitude_poly(rng, family, degree),
        alternating_poly(rng, family, degree),
    ];
    out.extend(chebyshev_cases(family, degree));
    out
}

/// Bounds on the error of an f32 evaluation (any correctly rounded `a·b + c` or fused
/// multiply-add order) of `poly`'s f32-rounded coefficients at the f32 point `p` and direction
/// `d`, relative to the exact value of those same rounded inputs.
#[derive(Clone, Copy, Debug)]
pub struct F32Bounds {
    /// Bound for the value.
    pub value: f64,
    /// Bounds for the three gradient components.
    pub grad: [f64; 3],
    /// Bound for the directional derivative `∇f·d`.
    pub dir: f64,
}

/// The standard Horner bound `γ₂ₘ·Σ|c·xⁱyʲzᵏ|` (`m` the family's maximal total degree,
/// `u = 2⁻²⁴`) and its analogue for derivatives, plus an absolute term for flushed subnormals.
///
/// `poly` must hold the f32-rounded coefficients (see [`round_to_f32`]) and `p`, `d` the
/// f32-rounded point and direction: the bound covers the arithmetic, not the input rounding.
pub fn f32_bounds(poly: &Poly, p: [f64; 3], d: [f64; 3]) -> F32Bounds {
    let u = f64::from(f32::EPSILON) / 2.0;
    let m = f64::from(poly.family().max_total_degree(poly.degree()));
    let gamma = |k: f64| k * u / (1.0 - k * u);
    // Every operation may flush a subnormal result to zero (GPUs may): at most one absolute
    // error of f32::MIN_POSITIVE per operation, scaled by at most max|c|-free factors ≤ 1.
    let ops = 4.0 * poly.coeffs().len() as f64;
    let tiny = ops * f64::from(f32::MIN_POSITIVE);
    let s = oracle::abs_terms(poly, p);
    let g = oracle::abs_gradient_terms(poly, p);
    let grad = g.map(|g| gamma(2.0 * m + 2.0) * g + tiny);
    let dir_scale: f64 = g.iter().zip(d).map(|(g, d)| g * d.abs()).sum();
    F32Bounds {
        value: gamma(2.0 * m) * s + tiny,
        grad,
        dir: gamma(2.0 * m + 5.0) * dir_scale + tiny,
    }
}

/// `poly` with its coefficients rounded to f32 (and back to f64, exactly).
pub fn round_to_f32(poly: &Poly) -> Poly {
    Poly::new(
        poly.family(),
        poly.degree(),
        poly.coeffs().iter().map(|&c| f64::from(c as f32)).collect(),
    )
    .expect("rounding keeps the shape")
}

/// `p` rounded to f32 (and back, exactly).
pub fn round_point(p: [f64; 3]) -> [f64; 3] {
    p.map(|x| f64::from(x as f32))
}

/// The outputs of the three f32 evaluators at one point, from any backend.
#[derive(Clone, Copy, Debug)]
pub struct F32Eval {
    /// `value(p)`.
    pub value: f32,
    /// The value from `value_dir(p, d)`.
    pub dir_value: f32,
    /// The derivative from `value_dir(p, d)`.
    pub dir_deriv: f32,
    /// The value from `value_grad(p)`.
    pub grad_value: f32,
    /// The gradient from `value_grad(p)`.
    pub grad: [f32; 3],
}

/// Checks f32 results against the f64 oracle within [`f32_bounds`].
///
/// `poly` holds the f32-rounded coefficients and `p`, `d` are f32-representable. Returns the
/// largest ratio error/bound (≤ 1), or a message naming the first quantity that is not finite
/// or exceeds its bound.
pub fn check_f32_eval(poly: &Poly, p: [f64; 3], d: [f64; 3], got: &F32Eval) -> Result<f64, String> {
    let b = f32_bounds(poly, p, d);
    let want = oracle::value(poly.family(), poly.degree(), poly.coeffs(), p);
    let want_grad = oracle::gradient(poly, p);
    let want_dir: f64 = (0..3).map(|a| want_grad[a] * d[a]).sum();
    let checks = [
        ("value", got.value, want, b.value),
        ("value_dir value", got.dir_value, want, b.value),
        ("value_grad value", got.grad_value, want, b.value),
        ("directional derivative", got.dir_deriv, want_dir, b.dir),
        ("∂f/∂x", got.grad[0], want_grad[0], b.grad[0]),
        ("∂f/∂y", got.grad[1], want_grad[1], b.grad[1]),
        ("∂f/∂z", got.grad[2], want_grad[2], b.grad[2]),
    ];
    let mut worst: f64 = 0.0;
    for (what, got, want, bound) in checks {
        let name = format!("{}({}) {what} at {p:?}", poly.family(), poly.degree());
        if !got.is_finite() {
            return Err(format!("{name} is {got}"));
        }
        let err = (f64::from(got) - want).abs();
        if err > bound {
            return Err(format!(
                "{name}: error {err:e} > bound {bound:e} (exact {want:e})"
            ));
        }
        worst = worst.max(err / bound);
    }
    Ok(worst)
}
