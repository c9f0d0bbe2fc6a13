//! The scalar trait of the generated evaluators and the run-time lookup of them.

use std::fmt;
use std::ops::{Add, Mul};

use crate::{Family, PolyError, generated};

/// The scalar type the generated evaluators are generic over: what nested Horner needs.
pub trait Real: Copy + Add<Output = Self> + Mul<Output = Self> {
    /// The additive identity.
    const ZERO: Self;
    /// The multiplicative identity.
    const ONE: Self;
}

impl Real for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
}

impl Real for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
}

/// `f(p)` from coefficients and a point.
pub type ValueFn<T> = fn(&[T], [T; 3]) -> T;
/// `(f(p), ∇f(p)·d)` from coefficients, a point and a direction.
pub type ValueDirFn<T> = fn(&[T], [T; 3], [T; 3]) -> (T, T);
/// `(f(p), ∇f(p))` from coefficients and a point.
pub type ValueGradFn<T> = fn(&[T], [T; 3]) -> (T, [T; 3]);

/// The generated evaluators of one (family, degree), for scalar type `T`.
///
/// Each function takes the polynomial's coefficients (at least [`Evaluators::count`] of them,
/// in the shared order) and a point in local coordinates. They panic when the slice is short.
pub struct Evaluators<T> {
    /// The family.
    pub family: Family,
    /// The degree.
    pub degree: u32,
    /// The number of coefficients.
    pub count: usize,
    /// `f(p)`.
    pub value: ValueFn<T>,
    /// `(f(p), ∇f(p)·d)`.
    pub value_dir: ValueDirFn<T>,
    /// `(f(p), ∇f(p))`.
    pub value_grad: ValueGradFn<T>,
}

// Manual impls: derives would demand `T: Clone`/`T: Copy` although only fn pointers are held.
impl<T> Clone for Evaluators<T> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<T> Copy for Evaluators<T> {}

impl<T> fmt::Debug for Evaluators<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Evaluators({}({}))", self.family, self.degree)
    }
}

impl<T: Real> Evaluators<T> {
    /// The generated evaluators of `(family, degree)`.
    ///
    /// # Errors
    /// [`PolyError::UnsupportedDegree`] unless `1 ≤ degree ≤ 10`.
    pub fn new(family: Family, degree: u32) -> Result<Self, PolyError> {
        generated::evaluators(family, degree).ok_or(PolyError::UnsupportedDegree { family, degree })
    }
}
