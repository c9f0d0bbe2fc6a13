//! [`Job`]: resolved settings with their data loaded and prepared, the isovalues checked and
//! the camera framed; and the [`FrameRequest`] of one frame.

use std::path::Path;
use std::sync::Arc;

use ihos_core::{Camera, DepthMode, Isovalues, Params, PreparedDataset};
use ihos_mesh::Dataset;

use crate::{Error, Overrides, Scene, Settings};

/// What one frame is: where it is seen from, how big, with which depth test and parameters.
/// Phase 1 runs again only when the isovalues or phase 1's parameters change
/// ([`Params::phase1`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameRequest {
    /// The camera.
    pub camera: Camera,
    /// Width and height in pixels.
    pub size: (u32, u32),
    /// Phase 2's depth test (iHOS).
    pub depth: DepthMode,
    /// The method's parameters.
    pub params: Params,
}

/// Settings with their data: ready to render on any backend ([`crate::Renderer`]).
#[derive(Clone)]
pub struct Job {
    /// The settings.
    pub settings: Settings,
    /// The data, prepared (cell ranges, interval tree).
    pub data: Arc<PreparedDataset>,
    /// The isovalues: the scene's surfaces in order, or the middle of the field's range.
    pub isos: Isovalues,
    /// The camera of the settings, framing the data.
    pub camera: Camera,
}

impl Job {
    /// Resolves `overrides` over the scene file `scene` ([`Settings::resolve`], `size` when
    /// neither gives one) and loads the data.
    ///
    /// # Errors
    /// What [`Settings::resolve`] and [`Job::load`] report.
    pub fn open(
        scene: Option<&Path>,
        overrides: &Overrides,
        size: (u32, u32),
    ) -> Result<Self, Error> {
        Self::load(Settings::resolve(scene, overrides, size)?)
    }

    /// [`Job::open`] over a scene already read ([`Settings::resolve_scene`]).
    ///
    /// # Errors
    /// What [`Settings::resolve_scene`] and [`Job::load`] report.
    pub fn open_scene(
        scene: Scene,
        overrides: &Overrides,
        size: (u32, u32),
    ) -> Result<Self, Error> {
        Self::load(Settings::resolve_scene(scene, overrides, size)?)
    }

    /// Loads the data the settings name (a file or a built-in) and prepares it.
    ///
    /// # Errors
    /// An unreadable file, an unknown field or built-in (one line naming the file and place),
    /// invalid isovalues, a camera that cannot render.
    pub fn load(settings: Settings) -> Result<Self, Error> {
        let ds = ihos_scene::data::load(&settings.scene.data)?;
        Self::with_dataset(settings, ds)
    }

    /// The settings on a dataset already in memory (the settings' data is not read).
    ///
    /// # Errors
    /// Invalid isovalues, a camera that cannot render.
    pub fn with_dataset(settings: Settings, dataset: Dataset) -> Result<Self, Error> {
        Self::with_prepared(settings, Arc::new(PreparedDataset::new(dataset)))
    }

    /// The settings on a dataset already prepared (shared, not prepared again: many jobs of
    /// one dataset, e.g. the Python package's renders with different settings).
    ///
    /// # Errors
    /// Invalid isovalues, a camera that cannot render.
    pub fn with_prepared(settings: Settings, data: Arc<PreparedDataset>) -> Result<Self, Error> {
        let isos = ihos_scene::render::isovalues(&settings.scene, data.dataset().field_range)?;
        let camera = settings.camera(data.bounds())?;
        Ok(Self {
            settings,
            data,
            isos,
            camera,
        })
    }

    /// The frame the settings describe.
    pub fn frame_request(&self) -> FrameRequest {
        FrameRequest {
            camera: self.camera,
            size: self.settings.size,
            depth: self.settings.depth,
            params: self.settings.params,
        }
    }
}
