//! [`SceneError`]: what reading a scene, loading its data, planning and rendering it report;
//! one line naming the file and the place, the readers' and the core's errors kept whole.

use std::path::PathBuf;

/// Why a scene could not be read, loaded, planned or rendered.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The scene file cannot be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The scene file is invalid, or asks for what its method cannot draw: one line naming
    /// the file, the line and the key.
    #[error("{0}")]
    Invalid(String),
    /// A data file that a reader refused (the reader's error names the file and the byte or
    /// cell), with what would accept it where there is such a setting.
    #[error("{source}{hint}")]
    Read {
        /// The reader's error.
        source: ihos_mesh::ReadError,
        /// Empty, or the setting that accepts such data, as ` (…)`.
        hint: &'static str,
    },
    /// Data named that does not exist or cannot be read as named: an unknown built-in or
    /// field, no data at all, an MFEM mesh without its field, a file type ihos does not read,
    /// a colour field on other cells.
    #[error("{0}")]
    Data(String),
    /// A render session's error (isovalues, frame size, parameters, a backend failure).
    #[error(transparent)]
    Core(#[from] ihos_core::CoreError),
}
