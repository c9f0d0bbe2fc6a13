//! What the ihos backends share and must agree on.
//!
//! - The vocabulary of a render: [`Camera`] (rays, projection), [`Params`] (the paper's
//!   parameters and presets), the [`modes`] ([`Method`], [`BackendChoice`], [`DepthMode`],
//!   [`Coverage`]: one definition each), the phase-1 [`Sample`] layout and its
//!   [`seed_grid`], the per-pixel [`Frame`], [`shade()`](fn@shade) with the palette, and accuracy
//!   [`metrics`] against the exact reference.
//! - The numbers and rules both backends follow: [`constants`] (written once, in
//!   `ihos-family`, and emitted into every generated WGSL module by `cargo xtask codegen`),
//!   the pure [`policy`] functions (tangent frame, integration damping, quad size) and where
//!   phase 1 seeds each cell ([`coverage`]: the lattice, or a Bernstein subdivision's leaves),
//!   how it projects a seed ([`projection`]) and how FTLE sizes its quad ([`ftle`]).
//! - Running the pipeline: a [`PreparedDataset`] (cell ranges and interval tree computed once,
//!   reused by every backend and isovalue), checked [`Isovalues`], the [`Backend`] trait that
//!   the CPU backend (`ihos-cpu`), the exact renderer (also `ihos-cpu`) and the GPU backend
//!   (`ihos-gpu`) implement, and the [`RenderSession`] that drives one dataset on one backend.
//!
//! Dependencies point one way: `ihos-family ← ihos-poly ← ihos-mesh ← ihos-core ← {ihos-cpu,
//! ihos-gpu} ← ihos-cli`; the backends never depend on each other. Nothing here prints or
//! reads the environment.
#![deny(missing_docs)]

pub mod backend;
pub mod camera;
pub mod clip;
pub mod coverage;
mod error;
pub mod frame;
pub mod ftle;
pub mod hazard;
pub mod mend;
pub mod metrics;
pub mod modes;
pub mod orbit;
pub mod params;
#[cfg(feature = "png")]
pub mod png;
pub mod policy;
mod prepared;
pub mod projection;
pub mod sample;
pub mod session;
pub mod shade;

pub use backend::{
    Backend, NoProgress, Phase1Stats, Phase2Stats, Progress, Timings, WorkCount, WorkCounts, units,
};
pub use camera::{Camera, CameraError, PixelRays, Projection, Ray};
pub use clip::{ClipError, ClipPlanes, Plane};
pub use error::CoreError;
pub use frame::{Frame, FrameBand, Layer, Layers, Mark};
pub use ihos_family::constants;
pub use ihos_mesh::vec3;
pub use modes::{BackendChoice, Coverage, DepthMode, Method};
pub use params::{Params, ParamsError, Phase1Params};
#[cfg(feature = "png")]
pub use png::{Animation, Picture, encode_rgba_png, read_png, write_rgba_png};
pub use prepared::{DatasetId, Isovalues, MAX_SURFACES, PreparedDataset};
pub use sample::{Sample, Samples, seed_grid, seed_spacing};
pub use session::{RenderReport, RenderSession};
pub use shade::shade;
