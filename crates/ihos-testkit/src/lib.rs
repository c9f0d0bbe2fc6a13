//! Test support for the ihos workspace (`publish = false`): what tests and benchmarks share,
//! kept out of the libraries' public APIs.
//!
//! - [`Rng`] and the random and adversarial polynomials of [`poly`], with the f32 Horner
//!   error bound the evaluator tests check against.
//! - [`scenes`]: the test scenes (built-ins and the files in `tests/data`) with an isovalue
//!   crossing each, and [`data`] for a file's path.
//! - [`gpu_context`]: the device for a GPU test, named in the log, or a skip.
#![deny(missing_docs)]

mod gpu;
pub mod poly;
mod scenes;

pub use gpu::{device_or_skip, gpu_context};
pub use poly::Rng;
pub use scenes::{data, scenes};
