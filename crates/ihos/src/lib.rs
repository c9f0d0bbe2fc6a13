//! ihos: the exact isosurfaces of high-order finite-element data (one polynomial per cell),
//! rendered on the CPU or a GPU. This crate is the library's front door, and holds the sweep
//! of what accuracy costs ([`sweep`]); the command line, the viewer, the Python package and
//! the hard-case suite are its clients.
//!
//! 1. **Settings** ([`Settings::resolve`]): a parameter preset, then a scene file (optional;
//!    the schema is in `docs/guide.md`, "Scene files"), then the caller's [`Overrides`].
//! 2. **Data** ([`Job`]): a file (`.vtu`, `.pvtu`, `.pvd`, an MFEM `.mesh` with its `.gf`), a
//!    built-in ([`DataSpec::builtin`]), or cells already in memory ([`Job::with_dataset`]).
//! 3. **Render** ([`Renderer`]): the [`Method`] on the backend a [`BackendChoice`] picks at run
//!    time ([`AnyBackend`]); one [`FrameRequest`] per frame (camera, size, depth test,
//!    parameters), phase 1 reused while the isovalues and phase 1's parameters stay. Each
//!    frame comes [`Rendered`]: the [`Frame`] (colour, depth, normal, cell and surface per
//!    pixel), the [`RenderReport`] and the hazard warnings.
//!
//! A file to a PNG on the best backend there is:
//!
//! ```
//! use ihos::{DataSpec, Job, NoProgress, Overrides, Renderer};
//!
//! fn main() -> Result<(), ihos::Error> {
//!     let data = Some(DataSpec::builtin("tangle")); // or DataSpec::file("run.vtu")
//!     let overrides = Overrides { data, iso: vec![0.0], ..Overrides::default() };
//!     let job = Job::open(None, &overrides, (256, 256))?;
//!     let request = job.frame_request();
//!     let mut renderer = Renderer::new(job)?; // auto: a hardware GPU, else the CPU
//!     let out = renderer.render(&request, &NoProgress)?;
//!     for warning in &out.warnings {
//!         eprintln!("{warning}");
//!     }
//!     out.write_png(&std::env::temp_dir().join("tangle.png"))
//! }
//! ```
//!
//! A scene file with its surfaces, lights and effects, seen from nearer and nearer: phase 1
//! runs once, each further frame is phase 2 alone.
//!
//! ```
//! use ihos::{Job, NoProgress, Overrides, Renderer};
//!
//! # fn main() -> Result<(), ihos::Error> {
//! let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/scenes/tangle.toml");
//! let overrides = Overrides { size: Some((64, 64)), ..Overrides::default() };
//! let job = Job::open(Some(scene.as_ref()), &overrides, (512, 512))?;
//! let mut request = job.frame_request();
//! let mut renderer = Renderer::new(job)?;
//! let (eye, target) = (request.camera.eye, request.camera.target);
//! for zoom in [1.0, 0.8, 0.6] {
//!     request.camera.eye = std::array::from_fn(|i| target[i] + zoom * (eye[i] - target[i]));
//!     let out = renderer.render(&request, &NoProgress)?;
//!     assert!(out.report.phase2.hits > 0);
//!     assert_eq!(out.report.timings.phase1.is_zero(), zoom < 1.0);
//! }
//! # Ok(())
//! # }
//! ```
#![deny(missing_docs)]

pub mod backend;
mod error;
mod job;
mod plot;
pub mod probe;
mod renderer;
pub mod settings;
pub mod sweep;

pub use backend::{AnyBackend, BackendError, Fallback};
pub use error::Error;
pub use ihos_core::encode_rgba_png;
pub use ihos_core::hazard::Hazard;
pub use ihos_core::orbit::Orbit;
pub use ihos_core::{
    BackendChoice, Camera, Coverage, DepthMode, Frame, Isovalues, Method, NoProgress, Params,
    PreparedDataset, Progress, Projection, RenderReport, metrics,
};
pub use ihos_gpu::{GpuContext, Visibility as GpuVisibility};
pub use ihos_mesh::arrays::{LagrangeBlock, from_lagrange};
pub use ihos_mesh::{Dataset, ReadError, Shape};
pub use ihos_scene::file::{CameraSpec, ComponentSpec};
pub use ihos_scene::series::{Series, Step, TimeSelection};
pub use ihos_scene::{DataSpec, Scene};
pub use job::{FrameRequest, Job};
pub use renderer::{Rendered, Renderer};
pub use settings::{Overrides, Settings};

impl Rendered {
    /// Writes the frame's colours as a PNG.
    ///
    /// # Errors
    /// The file cannot be written (naming it).
    pub fn write_png(&self, path: &std::path::Path) -> Result<(), Error> {
        Ok(self.frame.write_png(path)?)
    }
}

// The README's library example, compiled and run by `cargo test`'s doctests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
struct ReadmeExample;
