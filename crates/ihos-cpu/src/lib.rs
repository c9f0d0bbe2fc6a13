//! The ihos CPU backend (rayon) and the exact reference renderer.
//!
//! - [`CpuBackend`]: the paper's two phases with the generated Rust evaluators in f64 —
//!   [`phase1::project_seeds`] (seeds, gradient-guided integration, directional Newton, samples),
//!   [`thinning::thin`] (at most a few samples per quad-sized voxel, smaller quads where
//!   they are dense) and [`phase2::render`] (quad rasterisation in tiles, then each pixel's
//!   fragments refined by Newton steps along its view ray until it is decided: the most
//!   central first, the others in quad-depth order where needed).
//! - [`ExactBackend`]: [`exact::render`], for every pixel the nearest intersection of the view
//!   ray with the isosurfaces over all cells, in f64, with robust root isolation (over a
//!   [`bvh::Bvh`] of the active cells; segments that cannot reach an isovalue skipped by a
//!   slope bound). The ground truth for accuracy figures and a "final
//!   quality" mode.
//!
//! - [`CertifiedBackend`]: [`certified`], the iHOS frame with every hit verified (no
//!   crossing before it, a sign change at it) and every other pixel traced exactly: the exact
//!   renderer's picture.
//! - [`LinearBackend`]: [`linear`], the linearised baseline — each cell cut into `K³`
//!   sub-cells, marching tetrahedra, the triangles ray cast — what today's tools show, for
//!   comparison.
//!
//! [`CpuBackend`] and [`ExactBackend`] also draw curved cells ([`curved`]); the others refuse
//! them.
//!
//! All implement [`ihos_core::Backend`]; the shared vocabulary (camera, parameters, samples,
//! frames, shading, constants) is `ihos-core`'s, and the GPU backend (`ihos-gpu`) follows the
//! same rules. Nothing here depends on the GPU backend.
#![deny(missing_docs)]

mod backend;
pub mod bvh;
pub mod certified;
pub mod curved;
pub mod exact;
pub mod linear;
pub mod phase1;
pub mod phase2;
pub mod thinning;

pub use backend::{
    CertifiedBackend, CertifiedSurfaces, CpuBackend, CpuError, CpuSurfaces, ExactBackend,
    ExactSurfaces, LinearBackend, LinearSurfaces, TRACED_EXACTLY,
};
