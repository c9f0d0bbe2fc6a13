//! [`Error`]: what the front door reports, one line naming the file and place where there is
//! one; the backends' and the core's errors are kept whole as sources.

use crate::backend::BackendError;

/// Why a job could not be opened or rendered.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The scene file cannot be read or is invalid (names the file, line and key), its data
    /// cannot be loaded (the reader's error: the file and the byte or cell), or one of its
    /// passes cannot run (a colour field on other cells, translucency on a backend without
    /// layers).
    #[error(transparent)]
    Scene(#[from] ihos_scene::SceneError),
    /// A setting out of range, a preset that does not exist, a camera that cannot render.
    #[error("{0}")]
    Settings(String),
    /// A render session's error (frame size, isovalues, a backend failure).
    #[error(transparent)]
    Core(#[from] ihos_core::CoreError),
    /// Choosing or opening the backend.
    #[error(transparent)]
    Backend(#[from] BackendError),
}
