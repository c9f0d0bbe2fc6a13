//! The interactive ihos viewer (`ihos view`): a window (winit) with egui panels over the
//! isosurfaces, which follow the isovalue sliders and the mouse.
//!
//! - [`worker`]: the renders run on their own thread through one
//!   [`ihos_core::RenderSession`] (phase 1 only when the isovalues or its parameters change);
//!   the newest request wins, stale ones are dropped, the picture on screen stays until the
//!   next is ready; when the view stays still for [`worker::REFINE_DELAY`], the exact renderer
//!   redraws it on the CPU row by row (cancelled by the next change).
//! - [`gfx`]: the window's wgpu device and surface; the picture drawn pixel for pixel into
//!   the view's viewport, egui over it; screenshots read back.
//! - [`script`]: `--script` files for tests and demos (the orbiting camera is
//!   [`ihos_core::orbit`]).
//! - the window itself ([`run`]): winit's event loop, the side panel, the mouse and keys and
//!   the help overlay ([`CONTROLS`]), and the script driver.
//!
//! # Backends
//! The window's adapter is the best that can present to it (a hardware GPU, else a software
//! one such as Mesa's lavapipe). iHOS renders on the GPU backend on that same device when it
//! is a hardware GPU (`auto`), and on the CPU backend otherwise — on a software adapter the
//! CPU backend's native code is 8–25 times faster than the same shaders on the same cores
//! (docs/performance.md, "The GPU backend")
//! (`--backend gpu` forces the adapter). The picture reaches the window as a texture either
//! way, with the scene's effects applied exactly as `ihos render` applies them, so a
//! screenshot's view equals `ihos render` of the same view. With no adapter at all, or no
//! display, [`run`] fails with one line saying what to install or use instead.
#![deny(missing_docs)]

mod app;
mod embed;
pub mod gfx;
pub mod script;
pub mod worker;

use std::path::PathBuf;
use std::sync::Arc;

use ihos_core::{BackendChoice, Camera, DepthMode, Method, Params, PreparedDataset};
use ihos_scene::Scene;

pub use app::panel::CONTROLS;
pub use app::run;

/// What the viewer opens with.
pub struct Config {
    /// The scene: data, surfaces (their isovalues, colours, opacity), effects, background.
    pub scene: Scene,
    /// Its data, prepared.
    pub data: Arc<PreparedDataset>,
    /// The starting camera (also the one "reset view" returns to).
    pub camera: Camera,
    /// The iHOS parameters (with the scene's clip planes).
    pub params: Params,
    /// Phase 2's depth mode.
    pub depth: DepthMode,
    /// The view's size in pixels (the window adds the side panel).
    pub size: (u32, u32),
    /// The interactive method (iHOS, exact or certified; the linear baseline is not offered).
    pub method: Method,
    /// Where iHOS renders.
    pub backend: BackendChoice,
    /// Refinement by the exact renderer when the view is idle.
    pub refine: bool,
    /// A script to run, with its path for messages.
    pub script: Option<(PathBuf, script::Script)>,
    /// The series the data is step 0 of (a `.pvd`, a pattern of PyFR solutions), when it has
    /// more than one step: the panel's time slider and play button.
    pub series: Option<ihos_scene::series::Series>,
}

impl Config {
    /// The viewer on `job` (the library's resolved settings and loaded data), refining idle
    /// views, without a script.
    pub fn new(job: ihos::Job) -> Self {
        let s = job.settings;
        Self {
            scene: s.scene,
            data: job.data,
            camera: job.camera,
            params: s.params,
            depth: s.depth,
            size: s.size,
            method: s.method,
            backend: s.backend,
            refine: true,
            script: None,
            series: None,
        }
    }
}
