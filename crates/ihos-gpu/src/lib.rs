//! The iHOS pipeline on wgpu: the paper's two phases on the device, with one generated
//! pipeline per (family, degree, basis) the data uses. It depends on `ihos-core` for its vocabulary
//! (camera, parameters, samples, frames, shared constants), never on the CPU backend.
//!
//! - [`GpuContext`]: adapter choice (a real GPU if present, else a software device such as
//!   Mesa's lavapipe), device and queue; or an application's own device.
//! - [`GpuRenderer`]: the long-lived renderer — beneath it the crate's `GpuCore` owns the bind
//!   group layouts, the pipeline cache keyed by [`PipelineKey`] (family, degree, basis, entry
//!   point, targets) and the headless frame targets, reused while the size stays. It makes
//!   [`GpuDataset`] (the uploaded cells of a [`ihos_core::PreparedDataset`], split into chunks
//!   of one storage binding each) and [`GpuSurfaces`] (phase 1's samples, per isovalue set,
//!   tagged with their dataset; they keep their per-frame view uniform, draw-order buffers and
//!   bind groups, whose contents each frame rewrites), and draws them headless
//!   ([`GpuRenderer::render`]: the same [`ihos_core::Frame`] as the CPU backend) or into a
//!   caller's texture, viewport and depth buffer ([`GpuRenderer::render_into`], see
//!   `examples/embedded.rs`). It implements [`ihos_core::Backend`], so an
//!   [`ihos_core::RenderSession`] drives it like the CPU backend.
//! - [`module_source`]: the WGSL module of each (family, degree, basis), composed when a
//!   pipeline is created from the parts embedded in the binary: the generated evaluators of
//!   its degree (`shaders/generated/`, written by `cargo xtask codegen`), the constants shared
//!   with the CPU backend ([`ihos_core::constants`]) and the hand-written `shaders/common/`.
//!
//! # How the phases map to wgpu
//! wgpu has no geometry shaders or transform feedback, so phase 1 is a compute pass
//! (`phase1_project`): one invocation per (active cell, isovalue, seed) runs the damped
//! gradient flow and the directional Newton projection and appends survivors to the pair's
//! segment of a storage buffer with an atomic counter. Phase 2 is render passes: an instanced
//! triangle strip per sample (`phase2_vertex` expands the quad in the tangent plane, finding
//! its sample through a per-frame draw order that lists cells front to back), and a fragment
//! shader per (family, degree) that runs the `n_N2` Newton steps along the pixel's ray,
//! discards failures and shades — for every fragment the depth test passes in one pass
//! ([`Visibility::Every`]), or for each pixel's fragments in the CPU's order until the pixel
//! is decided, in rounds of passes ([`Visibility::Walk`]). `DepthMode::Quad` keeps the quad's
//! rasterised depth; `DepthMode::Exact` writes the refined hit's depth.
//!
//! # Precision
//! The device works in f32 on normalised data (see [`Normalization`]): positions relative to
//! the bounding box, field values relative to the field's range. The frame's depth agrees
//! with the CPU backend's f64 to about 1e-6 of the data's diameter; the fragment tolerance
//! `ε2 = 1e-4` of the range is far above f32's evaluation error for degrees up to 10 (the
//! evaluator tests bound it) wherever a cell's monomials do not cancel; cells whose do
//! (conditioning κ above `ihos_core::policy::F32_MONOMIAL_LIMIT`) are uploaded in the
//! Chebyshev basis and drawn by the Clenshaw modules (`ihos_core::policy::f32_basis`). Containment tests allow `SEED_INSIDE_TOL` (1e-6, phase 1) and
//! `FRAGMENT_INSIDE_TOL` (1e-5, phase 2) in local coordinates, the same constants as the CPU.
//! Depth is a distance in normalised units in f32: with the eye `D` diameters away its
//! resolution is about `6e-8·D` of the diameter (about 1e-7 at the default framing, 2
//! diameters away; 6e-6 with the eye 100 diameters away, where the tests allow 1e-6 and 1e-5);
//! past that f32 stops being enough for depth, not for the surface point itself.
//!
//! # Tests and `IHOS_REQUIRE_GPU`
//! GPU tests open their device through `ihos_testkit::device_or_skip`, which prints the
//! adapter used. With no adapter it prints why and the test returns early (skips), unless
//! `IHOS_REQUIRE_GPU=1`, when it panics so that CI cannot pass without running them. The
//! evaluator harness (`eval_batch`) and the layout checks against naga's reflection of the
//! generated WGSL are unit tests of this crate.
//!
//! # Debugging
//! `IHOS_SHADER_DUMP=DIR` writes the exact WGSL of every pipeline created to
//! `DIR/<module>-<entry point>.wgsl`.
#![deny(missing_docs)]

mod color_field;
mod context;
mod dataset;
mod device;
#[cfg(test)]
mod eval;
#[rustfmt::skip]
mod generated;
mod layout;
mod mend;
mod phase1;
mod phase2;
mod pipelines;
mod readback;
mod renderer;
mod shader_source;

pub use color_field::GpuColorFields;
pub use context::{GpuContext, GpuError};
pub use dataset::{GpuDataset, Normalization};
pub use device::Visibility;
pub use mend::Mending;
pub use phase1::GpuSurfaces;
pub use phase2::{
    ColorBy, DrawInfo, EmbedTarget, FieldColors, ShadowLight, Translucency, pipeline_code,
};
pub use pipelines::{PipelineKey, Stage, Targets};
pub use renderer::{GpuRenderer, MAX_PEEL_LAYERS};
pub use shader_source::module_source;
