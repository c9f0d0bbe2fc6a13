//! Cells of ihos: reference shapes in local coordinates, affine maps between world and local
//! coordinates, the conversion of nodal data to the monomial polynomials of `ihos-poly`, and
//! readers of real high-order files.
//!
//! # Local coordinates
//! Every cell's reference element sits in `[-1,1]³`, at `local = 2·p − 1` of VTK's parametric
//! coordinates `p ∈ [0,1]³`:
//!
//! | shape | reference element (local) | family |
//! |---|---|---|
//! | hexahedron | `[-1,1]³` | `Q(n)` |
//! | tetrahedron | `x, y, z ≥ −1`, `x + y + z ≤ −1` | `P(n)` |
//! | wedge | `x, y ≥ −1`, `x + y ≤ 0`, `−1 ≤ z ≤ 1` | `W(n)` |
//!
//! A cell's geometry is an affine map from local to world coordinates, or, for a curved cell,
//! a polynomial map `x(ξ)` of the same family ([`curved`]); its inverse takes world points
//! into the coordinates its polynomial is written in.
#![deny(missing_docs)]

pub mod affine;
pub mod arrays;
pub mod builtin;
pub mod curved;
mod dataset;
pub mod error;
pub mod fit;
pub mod gmsh;
pub mod interval_tree;
mod lines;
pub mod mfem;
pub mod nodal;
pub mod pyfr;
pub mod shape;
pub mod vec3;
pub mod vtu;

pub use affine::Affine;
pub use curved::CurvedMap;
pub use dataset::{Cell, Dataset};
pub use error::{Location, ReadError};
pub use fit::{FitError, Fitter};
pub use interval_tree::IntervalTree;
pub use shape::{HalfSpace, Shape};
