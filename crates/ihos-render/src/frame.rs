//! [`Frame`]: what a renderer produces per pixel.

use std::path::Path;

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
    pub fn new(width: u32, height: u32, background: [u8; 4]) -> Self {
        let n = (width * height) as usize;
        Self {
            width,
            height,
            color: vec![background; n],
            depth: vec![f64::INFINITY; n],
            normal: vec![[0.0; 3]; n],
            cell: vec![u32::MAX; n],
            surface: vec![u8::MAX; n],
        }
    }

    /// Whether pixel `i` (row-major index) shows a surface.
    pub fn hit(&self, i: usize) -> bool {
        self.depth[i].is_finite()
    }

    /// The number of pixels showing a surface.
    pub fn hits(&self) -> usize {
        self.depth.iter().filter(|d| d.is_finite()).count()
    }

    /// Writes the colours as a PNG.
    ///
    /// # Errors
    /// When the file cannot be written.
    pub fn write_png(&self, path: &Path) -> Result<(), String> {
        let bytes: Vec<u8> = self.color.iter().flatten().copied().collect();
        let img = image::RgbaImage::from_raw(self.width, self.height, bytes)
            .ok_or("frame size mismatch")?;
        img.save(path)
            .map_err(|e| format!("{}: {e}", path.display()))
    }
}
