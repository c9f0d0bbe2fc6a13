//! The iHOS pipeline on wgpu: the paper's two phases on the device, with one generated
//! pipeline per (family, degree) the data uses.
//!
//! - [`GpuContext`]: adapter choice (a real GPU if present, else a software device such as
//!   Mesa's lavapipe), device and queue; or an application's own device.
//! - [`GpuRenderer`]: the long-lived renderer owning the bind group layouts and the pipeline
//!   cache keyed by [`PipelineKey`] (family, degree, entry point, targets). It makes
//!   [`GpuDataset`] (the uploaded cells, split into chunks of one storage binding each) and
//!   [`GpuSurfaces`] (phase 1's samples, per isovalue set), and draws them headless
//!   ([`GpuRenderer::render`]: the same [`ihos_render::Frame`] as the CPU backend) or into a
//!   caller's texture ([`GpuRenderer::render_into`], see `examples/embedded.rs`).
//! - [`module_source`]: the generated WGSL module of each (family, degree) (`shaders/generated/`,
//!   written by `cargo xtask codegen` and embedded in the binary).
//! - [`BatchEvaluator`]: runs one module's evaluators over a batch of points (tests).
//!
//! # How the phases map to wgpu
//! wgpu has no geometry shaders or transform feedback, so phase 1 is a compute pass
//! (`phase1_project`): one invocation per (active cell, isovalue, seed) runs the damped
//! gradient flow and the directional Newton projection and appends survivors to the pair's
//! segment of a storage buffer with an atomic counter. Phase 2 is a render pass: an instanced
//! triangle strip per sample (`phase2_vertex` expands the quad in the tangent plane, finding
//! its sample through a per-frame draw order that lists cells front to back), and a fragment
//! shader per (family, degree) that runs the `n_N2` Newton steps along the pixel's ray,
//! discards failures and shades. `DepthMode::Quad` keeps the quad's rasterised depth (early
//! depth rejection); `DepthMode::Exact` writes the refined hit's depth.
//!
//! # Precision
//! The device works in f32 on normalised data (see [`Normalization`]): positions relative to
//! the bounding box, field values relative to the field's range. The frame's depth agrees
//! with the CPU backend's f64 to about 1e-6 of the data's diameter; the fragment tolerance
//! `ε2 = 1e-4` of the range is far above f32's evaluation error for degrees up to 10 (the
//! evaluator tests bound it). Containment tests allow 1e-6 (phase 1) and 1e-5 (phase 2) in
//! local coordinates where the CPU allows 1e-9.
//!
//! # Tests and `IHOS_REQUIRE_GPU`
//! GPU tests call [`GpuContext::for_tests`], which prints the adapter used. With no adapter it
//! prints why and the test returns early (skips), unless `IHOS_REQUIRE_GPU=1`, when it panics
//! so that CI cannot pass without running them.
//!
//! # Debugging
//! `IHOS_SHADER_DUMP=DIR` writes the exact WGSL of every pipeline created to
//! `DIR/<module>-<entry point>.wgsl`.
#![deny(missing_docs)]

mod context;
mod dataset;
mod eval;
#[rustfmt::skip]
mod generated;
mod layout;
mod phase1;
mod phase2;
mod pipelines;
mod readback;
mod renderer;

pub use context::{GpuContext, GpuError};
pub use dataset::{GpuDataset, Normalization};
pub use eval::{BatchEvaluator, EvalPoint, EvalResult};
pub use generated::module_source;
pub use phase1::GpuSurfaces;
pub use phase2::{DrawInfo, EmbedTarget, pipeline_code};
pub use pipelines::{PipelineKey, Stage, Targets};
pub use renderer::{GpuRenderer, Timings, render_dataset};
