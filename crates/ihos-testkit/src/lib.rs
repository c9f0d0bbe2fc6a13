//! Test support for the ihos workspace (`publish = false`): what tests and benchmarks share,
//! kept out of the libraries' public APIs.
//!
//! - [`Rng`] and the random and adversarial polynomials of [`poly`], with the f32 Horner
//!   error bound the evaluator tests check against.
//! - [`scenes`]: the test scenes (built-ins and the files in `tests/data`) with an isovalue
//!   crossing each, and [`data`] for a file's path; [`curved_shell`], curved cells whose
//!   isosurface is a known sphere.
//! - [`device_or_skip`]: the device for a GPU test, named in the log, or a skip.
//! - [`frame`]: one frame of a backend through a render session.
#![deny(missing_docs)]

mod gpu;
pub mod poly;
mod scenes;

pub use gpu::device_or_skip;
pub use poly::Rng;
pub use scenes::{SHELL_ISO, curved_shell, data, facing_the_shell, scenes, thin_sheets, unit_cube};

use std::sync::Arc;

use ihos_core::{
    Backend, Camera, DepthMode, Frame, Isovalues, NoProgress, Params, PreparedDataset,
    RenderReport, RenderSession,
};

/// One frame of `iso` on `backend` through a fresh render session: the paper's default
/// parameters, `size × size` pixels.
///
/// # Panics
/// When the backend fails (a test failure).
pub fn frame<B: Backend>(
    backend: B,
    data: &Arc<PreparedDataset>,
    iso: f64,
    camera: &Camera,
    size: u32,
    depth: DepthMode,
) -> Frame {
    frame_with(backend, data, iso, camera, size, depth, &Params::default()).0
}

/// [`frame`] with `params`, and the session's report.
///
/// # Panics
/// When the backend fails (a test failure).
pub fn frame_with<B: Backend>(
    backend: B,
    data: &Arc<PreparedDataset>,
    iso: f64,
    camera: &Camera,
    size: u32,
    depth: DepthMode,
    params: &Params,
) -> (Frame, RenderReport) {
    let isos = Isovalues::new(vec![iso]).expect("a finite isovalue");
    let mut session = RenderSession::new(backend, Arc::clone(data)).expect("an upload");
    session
        .render(&isos, params, camera, (size, size), depth, &NoProgress)
        .unwrap_or_else(|e| panic!("{e}"))
}
