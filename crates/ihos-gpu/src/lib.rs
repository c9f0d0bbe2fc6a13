//! The ihos algorithm on wgpu. This crate starts as the device harness of the foundation:
//!
//! - [`GpuContext`]: adapter choice (a real GPU if present, else a software device such as
//!   Mesa's lavapipe), device and queue;
//! - [`module_source`]: the generated WGSL module of each (family, degree) (`shaders/generated/`,
//!   written by `cargo xtask codegen` and embedded in the binary);
//! - [`BatchEvaluator`]: a compute pipeline that runs one module's generated evaluators over a
//!   batch of points and reads the results back, so the generated shaders are shown to run on a
//!   device, not only to validate.
//!
//! # Tests and `IHOS_REQUIRE_GPU`
//! GPU tests call [`GpuContext::for_tests`], which prints the adapter used. With no adapter it
//! prints why and the test returns early (skips), unless `IHOS_REQUIRE_GPU=1`, when it panics
//! so that CI cannot pass without running them.
#![deny(missing_docs)]

mod context;
mod eval;
#[rustfmt::skip]
mod generated;

pub use context::{GpuContext, GpuError};
pub use eval::{BatchEvaluator, EvalPoint, EvalResult};
pub use generated::module_source;
