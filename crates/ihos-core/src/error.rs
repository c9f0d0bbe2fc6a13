//! [`CoreError`]: what the shared types refuse.

/// Errors of the shared types and of a render session.
#[derive(Debug, thiserror::Error)]
pub enum CoreError {
    /// A frame size outside `1..=MAX_FRAME_SIDE` per side.
    #[error(
        "a {width}x{height} frame: each side must be 1..={max} pixels",
        max = crate::frame::MAX_FRAME_SIDE
    )]
    FrameSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
    },
    /// Two frames compared that differ in size.
    #[error("frames of different sizes: {}x{} against a {}x{} reference", frame.0, frame.1, reference.0, reference.1)]
    SizeMismatch {
        /// The frame's size.
        frame: (u32, u32),
        /// The reference's size.
        reference: (u32, u32),
    },
    /// A NaN or infinite isovalue.
    #[error("isovalue {0}: isovalues must be finite")]
    Isovalue(f64),
    /// More isovalues than a frame can name.
    #[error("{0} isovalues: at most {max} surfaces per render", max = crate::MAX_SURFACES)]
    TooManyIsovalues(usize),
    /// Invalid parameters.
    #[error(transparent)]
    Params(#[from] crate::params::ParamsError),
    /// A camera that cannot render.
    #[error(transparent)]
    Camera(#[from] crate::camera::CameraError),
    /// Another setting out of range (the message names it).
    #[error("{0}")]
    Invalid(String),
    /// The caller cancelled the work through [`crate::Progress::cancelled`].
    #[error("cancelled")]
    Cancelled,
    /// A PNG could not be written.
    #[cfg(feature = "png")]
    #[error("{}: {source}", path.display())]
    Png {
        /// The file.
        path: std::path::PathBuf,
        /// What failed: I/O, encoding or decoding.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A backend failed: its own error, kept whole.
    #[error("{backend}: {source}")]
    Backend {
        /// The backend, as it describes itself.
        backend: String,
        /// What went wrong (the backend's error type: `ihos_cpu::CpuError`,
        /// `ihos_gpu::GpuError`, …).
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}
