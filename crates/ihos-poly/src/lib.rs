//! Polynomials of ihos: the three families, their one coefficient order, generated Horner
//! evaluators, a naive oracle, restriction to rays and Bernstein range bounds.
//!
//! # Conventions
//! A cell's polynomial lives in the cell's local coordinates, where the reference element fills
//! `[-1,1]³`, in the monomial basis of its [`Family`] and degree (`1..=10`). The coefficient
//! order is defined once, in [`ihos_family`] (re-exported here as [`index`] and
//! [`exponents`]): `z` slowest, `x` fastest. Rust evaluators, WGSL evaluators and GPU buffers
//! all use it, and it implies the nested Horner scheme
//! `f = Σ_k zᵏ (Σ_j yʲ (Σ_i cᵢⱼₖ xⁱ))` that the generated code unrolls.
//!
//! # Evaluators
//! `cargo xtask codegen` writes, for every (family, degree), three fully unrolled functions:
//! the value; the value and the derivative along a direction (what Newton along a ray needs);
//! the value and the gradient. [`Evaluators::new`] finds them at run time.
//!
//! They are **one generic function per entry point over the small scalar trait [`Real`]**,
//! rather than separate generated functions per scalar type. Generic functions are
//! monomorphised, so `f32` and `f64` get the machine code a hand-specialised copy would. This
//! was measured on the 2-core development machine with criterion on 2026-12-12: `Q(6)` `value_grad` over 256
//! points, the generic `f64` instantiation against a non-generic copy of the same generated
//! source, in two alternating rounds: 31.4 µs vs 31.9 µs and 35.9 µs vs 33.8 µs, within that
//! machine's noise. Generic code keeps one copy of the generated source, and later scalar types
//! (intervals, dual numbers) reuse the same evaluators.
//!
//! Arithmetic is plain `a * b + c` rather than `mul_add`: without a hardware FMA target feature
//! `mul_add` becomes a slow library call, and the WGSL side leaves contraction to the driver.
//!
//! # Accuracy
//! Evaluating with nested Horner in floating point with unit roundoff `u` (`2⁻²⁴` for `f32`)
//! satisfies the standard bound `|fl(f) − f| ≤ γ₂ₘ · Σ|cᵢⱼₖ xⁱ yʲ zᵏ|` with `γ₂ₘ ≈ 2m·u` and
//! `m` the largest total degree (P: `n`, Q: `3n`, W: `2n`): [`oracle::abs_terms`] computes the
//! sum. In `f32` this means about 7 significant digits relative to that sum, so a field whose
//! monomial terms cancel heavily keeps fewer: `T₁₀(x)`, terms up to 1280 summing to ≤ 1,
//! about 4 digits; `T₁₀(x)·T₁₀(y)·T₁₀(z)`, terms up to 1280³ ≈ 2·10⁹, none. Use `f64` (the CPU
//! and exact paths) where that matters; the GPU uploads such cells in the Chebyshev basis.
//! For finite coefficients and points in `[-1,1]³` no evaluation overflows unless
//! `Σ|c|` itself is near `f32::MAX`.
#![deny(missing_docs)]

pub mod bernstein;
pub mod chebyshev;
mod evaluators;
#[rustfmt::skip]
mod generated;
pub mod oracle;
mod poly;
pub mod ray;
pub mod tensor;

pub use bernstein::{BernsteinBox, element_range};
pub use evaluators::{Evaluators, Real, ValueDirFn, ValueFn, ValueGradFn};
pub use ihos_family::{
    Basis, Family, MAX_DEGREE, MIN_DEGREE, all_family_degrees, exponents, index,
    is_supported_degree,
};
pub use poly::{Poly, PolyError};
pub use ray::{LinePoly, RootSearch};
