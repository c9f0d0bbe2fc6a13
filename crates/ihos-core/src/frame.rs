//! [`Frame`]: what a renderer produces per pixel.

use crate::CoreError;

/// The largest frame side, in pixels (a 16384² frame holds about 8 GiB of per-pixel data).
pub const MAX_FRAME_SIDE: u32 = 16384;

/// Per-pixel results, row-major, `y` down.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Shaded colour.
    pub color: Vec<[u8; 4]>,
    /// Distance along the (unit) view ray to the surface; infinite where nothing was hit.
    pub depth: Vec<f64>,
    /// Unit surface normal in world space, facing the viewer; zero where nothing was hit.
    pub normal: Vec<[f32; 3]>,
    /// The cell hit, `u32::MAX` where nothing was hit.
    pub cell: Vec<u32>,
    /// Which isovalue (index into the render's list) was hit, `u8::MAX` where none.
    pub surface: Vec<u8>,
}

impl Frame {
    /// An empty frame (nothing hit) with the given background.
    ///
    /// # Errors
    /// [`CoreError::FrameSize`] unless both sides are in `1..=MAX_FRAME_SIDE`.
    pub fn new(width: u32, height: u32, background: [u8; 4]) -> Result<Self, CoreError> {
        check_size(width, height)?;
        let n = width as usize * height as usize;
        Ok(Self {
            width,
            height,
            color: vec![background; n],
            depth: vec![f64::INFINITY; n],
            normal: vec![[0.0; 3]; n],
            cell: vec![u32::MAX; n],
            surface: vec![u8::MAX; n],
        })
    }

    /// Makes pixel `i` show nothing: `background`, infinite depth, no normal, cell or surface.
    pub fn clear(&mut self, i: usize, background: [u8; 4]) {
        self.color[i] = background;
        self.depth[i] = f64::INFINITY;
        self.normal[i] = [0.0; 3];
        self.cell[i] = u32::MAX;
        self.surface[i] = u8::MAX;
    }

    /// Whether pixel `i` (row-major index) shows a surface.
    pub fn hit(&self, i: usize) -> bool {
        self.depth[i].is_finite()
    }

    /// The number of pixels showing a surface.
    pub fn hits(&self) -> usize {
        self.depth.iter().filter(|d| d.is_finite()).count()
    }

    /// Writes the colours as a PNG (feature `png`, on by default).
    ///
    /// # Errors
    /// When the file cannot be written.
    #[cfg(feature = "png")]
    pub fn write_png(&self, path: &std::path::Path) -> Result<(), String> {
        let bytes: Vec<u8> = self.color.iter().flatten().copied().collect();
        let img = image::RgbaImage::from_raw(self.width, self.height, bytes).ok_or_else(|| {
            format!(
                "{}: the frame's colours do not fill {}x{}",
                path.display(),
                self.width,
                self.height
            )
        })?;
        img.save(path)
            .map_err(|e| format!("{}: {e}", path.display()))
    }
}

/// Checks a frame size: both sides in `1..=MAX_FRAME_SIDE`.
///
/// # Errors
/// [`CoreError::FrameSize`] otherwise.
pub fn check_size(width: u32, height: u32) -> Result<(), CoreError> {
    if (1..=MAX_FRAME_SIDE).contains(&width) && (1..=MAX_FRAME_SIDE).contains(&height) {
        Ok(())
    } else {
        Err(CoreError::FrameSize { width, height })
    }
}
