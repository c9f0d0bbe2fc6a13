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

/// One surface crossing along a pixel's ray, for translucency ([`Layers`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layer {
    /// Distance along the unit view ray.
    pub t: f64,
    /// Unit normal facing the viewer.
    pub normal: [f32; 3],
    /// The cell.
    pub cell: u32,
    /// Which isovalue.
    pub surface: u8,
}

/// Every surface crossing along each pixel's ray, front to back, through the first one of an
/// opaque surface: what translucent surfaces are composited from. Crossings of one surface
/// closer together than the renderer's merge distance are one crossing (the same root found
/// from two cells or quads).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Layers {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Pixel `i`'s layers are `layers[start[i]..start[i + 1]]` (row-major pixels).
    pub start: Vec<u32>,
    /// The layers, pixel by pixel, each pixel's front to back.
    pub layers: Vec<Layer>,
}

impl Layers {
    /// Layers from each pixel's list (row-major, each front to back).
    pub fn from_pixels(width: u32, height: u32, pixels: Vec<Vec<Layer>>) -> Self {
        let mut start = Vec::with_capacity(pixels.len() + 1);
        let mut layers = Vec::new();
        start.push(0);
        for p in pixels {
            layers.extend(p);
            start.push(layers.len() as u32);
        }
        Self {
            width,
            height,
            start,
            layers,
        }
    }

    /// Whether `surface` is opaque by the list `opaque` (one entry per surface; a surface
    /// beyond the list is opaque, so a short list never lets a ray run on).
    pub fn is_opaque(opaque: &[bool], surface: u8) -> bool {
        opaque.get(usize::from(surface)).copied().unwrap_or(true)
    }

    /// The number of pixels with at least one layer.
    pub fn hits(&self) -> usize {
        self.start.windows(2).filter(|w| w[1] > w[0]).count()
    }

    /// Pixel `i`'s layers, front to back.
    pub fn pixel(&self, i: usize) -> &[Layer] {
        &self.layers[self.start[i] as usize..self.start[i + 1] as usize]
    }

    /// The frame of the front layers (what an opaque render shows), colours `background`
    /// where nothing is hit and black elsewhere (the compositor paints them).
    pub fn front(&self, background: [u8; 4]) -> Result<Frame, CoreError> {
        let mut f = Frame::new(self.width, self.height, background)?;
        for i in 0..self.start.len() - 1 {
            if let Some(l) = self.pixel(i).first() {
                f.depth[i] = l.t;
                f.normal[i] = l.normal;
                f.cell[i] = l.cell;
                f.surface[i] = l.surface;
                f.color[i] = [0, 0, 0, 255];
            }
        }
        Ok(f)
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
