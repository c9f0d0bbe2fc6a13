//! [`Error`]: what the front door reports, one line naming the file and place where there is
//! one; the backends' and the core's errors are kept whole as sources.

use crate::backend::BackendError;

/// Why a job could not be opened or rendered.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The scene file cannot be read or is invalid (names the file, line and key).
    #[error("{0}")]
    Scene(String),
    /// The data cannot be loaded (the reader's message: the file and the byte or cell).
    #[error("{0}")]
    Data(String),
    /// A setting out of range, a preset that does not exist, a camera that cannot render.
    #[error("{0}")]
    Settings(String),
    /// A render session's error (frame size, isovalues, a backend failure).
    #[error(transparent)]
    Core(#[from] ihos_core::CoreError),
    /// Choosing or opening the backend.
    #[error(transparent)]
    Backend(#[from] BackendError),
    /// The scene's passes (a colour-by field that cannot be read, layers a backend does not
    /// draw).
    #[error("{0}")]
    Render(String),
    /// Writing an image.
    #[error("{0}")]
    Write(String),
}
