//! The ihos algorithm on the CPU. So far: the camera, the per-pixel [`Frame`], Blinn–Phong
//! shading, a bounding-volume hierarchy over cells, and the exact reference renderer
//! ([`exact::render`]): for every pixel, the nearest intersection of the view ray with the
//! isosurfaces over all cells, in f64, with robust root isolation. It is the ground truth for
//! accuracy figures and a "final quality" mode. Phase 1 of the iHOS pipeline
//! ([`phase1::run`]: seeds, gradient-guided integration, directional Newton, samples) and the
//! paper's [`Params`] are here too, and phase 2 on the CPU ([`phase2::render`]: quad
//! refinement along view rays). The GPU backend (ihos-gpu) mirrors both phases and is checked
//! against them.
#![deny(missing_docs)]

pub mod bvh;
pub mod camera;
pub mod exact;
pub mod frame;
pub mod metrics;
pub mod params;
pub mod phase1;
pub mod phase2;
pub mod shade;
pub mod vec3;

pub use camera::{Camera, Projection, Ray};
pub use frame::Frame;
pub use params::Params;
