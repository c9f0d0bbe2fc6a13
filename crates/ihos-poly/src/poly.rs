//! [`Poly`]: one cell's polynomial in f64, with its evaluators.

use crate::{BernsteinBox, Evaluators, Family, LinePoly, is_supported_degree};

/// Errors constructing polynomials.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PolyError {
    /// The degree is outside `1..=10`.
    #[error("unsupported polynomial degree {degree} for family {family} (supported: 1..=10)")]
    UnsupportedDegree {
        /// The family.
        family: Family,
        /// The requested degree.
        degree: u32,
    },
    /// The coefficient count does not match the family and degree.
    #[error("{family}({degree}) needs {expected} coefficients, got {got}")]
    CoefficientCount {
        /// The family.
        family: Family,
        /// The degree.
        degree: u32,
        /// The family's count.
        expected: usize,
        /// The count given.
        got: usize,
    },
    /// A coefficient is NaN or infinite.
    #[error("{family}({degree}) coefficient {index} is not finite ({value})")]
    NonFinite {
        /// The family.
        family: Family,
        /// The degree.
        degree: u32,
        /// The coefficient's position in the shared order.
        index: usize,
        /// The value.
        value: f64,
    },
}

/// A polynomial of one family and degree, with f64 monomial coefficients in local coordinates
/// in the shared order.
#[derive(Clone, Debug)]
pub struct Poly {
    coeffs: Vec<f64>,
    eval: Evaluators<f64>,
}

impl PartialEq for Poly {
    fn eq(&self, other: &Self) -> bool {
        self.family() == other.family()
            && self.degree() == other.degree()
            && self.coeffs == other.coeffs
    }
}

impl Poly {
    /// A polynomial from its coefficients in the shared order.
    ///
    /// # Errors
    /// An unsupported degree, a coefficient count other than `family.count(degree)`, or a
    /// coefficient that is NaN or infinite.
    pub fn new(family: Family, degree: u32, coeffs: Vec<f64>) -> Result<Self, PolyError> {
        let eval = Evaluators::new(family, degree)?;
        if coeffs.len() != eval.count {
            return Err(PolyError::CoefficientCount {
                family,
                degree,
                expected: eval.count,
                got: coeffs.len(),
            });
        }
        if let Some((index, &value)) = coeffs.iter().enumerate().find(|(_, c)| !c.is_finite()) {
            return Err(PolyError::NonFinite {
                family,
                degree,
                index,
                value,
            });
        }
        Ok(Self { coeffs, eval })
    }

    /// The polynomial whose coefficient of `xⁱyʲzᵏ` is `coeff([i, j, k])`.
    ///
    /// # Errors
    /// As [`Poly::new`].
    pub fn from_fn(
        family: Family,
        degree: u32,
        coeff: impl FnMut([u32; 3]) -> f64,
    ) -> Result<Self, PolyError> {
        if !is_supported_degree(degree) {
            return Err(PolyError::UnsupportedDegree { family, degree });
        }
        Self::new(
            family,
            degree,
            crate::exponents(family, degree).map(coeff).collect(),
        )
    }

    /// The family.
    pub fn family(&self) -> Family {
        self.eval.family
    }

    /// The degree.
    pub fn degree(&self) -> u32 {
        self.eval.degree
    }

    /// The coefficients in the shared order.
    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs
    }

    /// The coefficient of `xⁱyʲzᵏ` (zero when the monomial is not in the family).
    pub fn coeff(&self, ijk: [u32; 3]) -> f64 {
        crate::index(self.family(), self.degree(), ijk).map_or(0.0, |i| self.coeffs[i])
    }

    /// The coefficients rounded to f32, as the GPU buffers hold them.
    pub fn coeffs_f32(&self) -> Vec<f32> {
        self.coeffs.iter().map(|&c| c as f32).collect()
    }

    /// `f(p)` by the generated evaluator.
    pub fn value(&self, p: [f64; 3]) -> f64 {
        (self.eval.value)(&self.coeffs, p)
    }

    /// `(f(p), ∇f(p)·d)` by the generated evaluator.
    pub fn value_dir(&self, p: [f64; 3], d: [f64; 3]) -> (f64, f64) {
        (self.eval.value_dir)(&self.coeffs, p, d)
    }

    /// `(f(p), ∇f(p))` by the generated evaluator.
    pub fn value_grad(&self, p: [f64; 3]) -> (f64, [f64; 3]) {
        (self.eval.value_grad)(&self.coeffs, p)
    }

    /// The univariate polynomial `t ↦ f(o + t·d)`; see [`crate::ray`].
    pub fn restrict_to_line(&self, o: [f64; 3], d: [f64; 3]) -> LinePoly {
        crate::ray::restrict(self, o, d)
    }

    /// The tensor Bernstein form over the box `[-1,1]³`; see [`crate::bernstein`].
    pub fn bernstein_box(&self) -> BernsteinBox {
        BernsteinBox::new(self)
    }
}
