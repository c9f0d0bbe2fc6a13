//! [`Frame`]: what a renderer produces per pixel.

use rayon::prelude::*;

use crate::CoreError;
use crate::shade::{palette_color, shade};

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

/// How far beyond a surface, relative to its distance, an overlay mark still shows
/// ([`Frame::mark`]): a line drawn on the surface is not hidden by its own rounding.
pub const MARK_DEPTH_SLACK: f64 = 1e-9;

/// One pixel of an overlay — a line of the outline or the axes, a label, the colour bar —
/// drawn over a frame by [`Frame::mark`] on the host, or on the device by ihos-gpu's
/// composition (`EmbedTarget::marks`), with the same rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mark {
    /// The pixel's column.
    pub x: u32,
    /// The pixel's row (`y` down).
    pub y: u32,
    /// The mark's distance along the pixel's ray, as [`Frame::depth`] measures it: hidden by
    /// a surface nearer than this; `f64::NEG_INFINITY` for marks never hidden (text, the
    /// colour bar).
    pub t: f64,
    /// Its colour.
    pub color: [u8; 4],
}

impl Frame {
    /// An empty frame (nothing hit) with the given background ([`Frame::from_bands`] with
    /// one band and nothing drawn).
    ///
    /// # Errors
    /// [`CoreError::FrameSize`] unless both sides are in `1..=MAX_FRAME_SIDE`.
    pub fn new(width: u32, height: u32, background: [u8; 4]) -> Result<Self, CoreError> {
        Self::from_bands(width, height, background, height, |_, _| {})
    }

    /// A frame filled band by band in parallel: the image cut into bands of `rows` rows (the
    /// last one shorter), each cleared to `background` and handed to `fill` with its index.
    /// Every pixel is first written by the worker of its band, so the memory of a large frame
    /// is touched (and, fresh from the system, faulted in) by all workers together rather
    /// than by one thread before them (`new` then a serial pass took 30 ms at 1024² on 2026-12-18).
    ///
    /// # Errors
    /// [`CoreError::FrameSize`] unless both sides are in `1..=MAX_FRAME_SIDE`.
    pub fn from_bands(
        width: u32,
        height: u32,
        background: [u8; 4],
        rows: u32,
        fill: impl Fn(usize, &mut FrameBand<'_>) + Sync,
    ) -> Result<Self, CoreError> {
        check_size(width, height)?;
        let n = width as usize * height as usize;
        // Zeros: allocated without being written (the bands write them).
        let mut frame = Self {
            width,
            height,
            color: vec![[0; 4]; n],
            depth: vec![0.0; n],
            normal: vec![[0.0; 3]; n],
            cell: vec![0; n],
            surface: vec![0; n],
        };
        let band = width as usize * rows.max(1) as usize;
        let bands: Vec<FrameBand<'_>> = frame
            .color
            .chunks_mut(band)
            .zip(frame.depth.chunks_mut(band))
            .zip(frame.normal.chunks_mut(band))
            .zip(frame.cell.chunks_mut(band))
            .zip(frame.surface.chunks_mut(band))
            .enumerate()
            .map(
                |(k, ((((color, depth), normal), cell), surface))| FrameBand {
                    first: k * band,
                    color,
                    depth,
                    normal,
                    cell,
                    surface,
                },
            )
            .collect();
        bands.into_par_iter().enumerate().for_each(|(k, mut b)| {
            // What shows nothing (the normals' zeros are the allocation's).
            b.color.fill(background);
            b.depth.fill(f64::INFINITY);
            b.cell.fill(u32::MAX);
            b.surface.fill(u8::MAX);
            fill(k, &mut b);
        });
        Ok(frame)
    }

    /// The whole frame as one band (its first pixel 0): what [`FrameBand::show`] writes into.
    pub fn band(&mut self) -> FrameBand<'_> {
        FrameBand {
            first: 0,
            color: &mut self.color,
            depth: &mut self.depth,
            normal: &mut self.normal,
            cell: &mut self.cell,
            surface: &mut self.surface,
        }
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

    /// Draws overlay `marks` in order (later ones over earlier ones): each where it is not
    /// hidden, i.e. where the pixel shows no surface or the mark lies at most `1e-9` of the
    /// surface's distance beyond it ([`MARK_DEPTH_SLACK`]). Returns the marks drawn.
    pub fn mark(&mut self, marks: &[Mark]) -> usize {
        let mut drawn = 0;
        for m in marks {
            if m.x >= self.width || m.y >= self.height {
                continue;
            }
            let i = m.y as usize * self.width as usize + m.x as usize;
            if m.t <= self.depth[i] * (1.0 + MARK_DEPTH_SLACK) {
                self.color[i] = m.color;
                drawn += 1;
            }
        }
        drawn
    }

    /// Writes the colours as a PNG (feature `png`, on by default), whole or not at all
    /// ([`crate::write_rgba_png`]).
    ///
    /// # Errors
    /// [`CoreError::Png`] when the file cannot be written (naming it, the I/O or encoding
    /// error kept as the source).
    #[cfg(feature = "png")]
    pub fn write_png(&self, path: &std::path::Path) -> Result<(), CoreError> {
        crate::write_rgba_png(path, self.width, self.height, &self.color)
    }
}

/// A band of whole rows of a [`Frame`] ([`Frame::from_bands`]): its pixels' slices of the
/// frame's arrays, indexed from the band's first pixel.
#[derive(Debug)]
pub struct FrameBand<'f> {
    /// The frame's index (row-major) of the band's first pixel.
    pub first: usize,
    /// Shaded colour.
    pub color: &'f mut [[u8; 4]],
    /// Distance along the view ray; infinite where nothing was hit.
    pub depth: &'f mut [f64],
    /// Unit normal facing the viewer; zero where nothing was hit.
    pub normal: &'f mut [[f32; 3]],
    /// The cell hit, `u32::MAX` where nothing was hit.
    pub cell: &'f mut [u32],
    /// The isovalue hit, `u8::MAX` where none.
    pub surface: &'f mut [u8],
}

impl FrameBand<'_> {
    /// Shows a hit at pixel `j` of the band (counted from its first): depth `t`, the normal
    /// `n` (facing the viewer), the cell and surface, and the colour of the surface's palette
    /// entry shaded for a view along `dir`.
    pub fn show(&mut self, j: usize, t: f64, n: [f64; 3], cell: u32, surface: u8, dir: [f64; 3]) {
        self.depth[j] = t;
        self.normal[j] = n.map(|x| x as f32);
        self.cell[j] = cell;
        self.surface[j] = surface;
        self.color[j] = shade(palette_color(usize::from(surface)), n, dir);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Bands of 4 rows over 7 rows (the last band shorter), each writing its own pixels: an
    /// empty frame and the same writes give, each band told its first pixel; `new` is empty.
    #[test]
    fn bands_cover_the_frame_and_start_where_they_say() {
        let (width, height, bg) = (5, 7, [1, 2, 3, 255]);
        let hit = |i: usize| i.is_multiple_of(3);
        let banded = Frame::from_bands(width, height, bg, 4, |k, band| {
            assert_eq!(band.first, k * 4 * width as usize);
            for j in 0..band.depth.len() {
                let i = band.first + j;
                if hit(i) {
                    band.depth[j] = i as f64;
                    band.cell[j] = i as u32;
                    band.surface[j] = 0;
                    band.normal[j] = [0.0, 0.0, 1.0];
                    band.color[j] = [9, 9, 9, 255];
                }
            }
        })
        .unwrap();
        // What an empty frame holds, written out (not `new`, itself a frame of one band).
        let mut plain = Frame {
            width,
            height,
            color: vec![bg; 35],
            depth: vec![f64::INFINITY; 35],
            normal: vec![[0.0; 3]; 35],
            cell: vec![u32::MAX; 35],
            surface: vec![u8::MAX; 35],
        };
        for i in (0..35).filter(|&i| hit(i)) {
            plain.depth[i] = i as f64;
            plain.cell[i] = i as u32;
            plain.surface[i] = 0;
            plain.normal[i] = [0.0, 0.0, 1.0];
            plain.color[i] = [9, 9, 9, 255];
        }
        assert_eq!(banded, plain);
        let empty = Frame::new(width, height, bg).unwrap();
        assert!(empty.color.iter().all(|&c| c == bg) && empty.hits() == 0);
        assert!(
            empty.cell.iter().all(|&c| c == u32::MAX)
                && empty.normal.iter().all(|n| *n == [0.0; 3])
        );
        assert!(Frame::from_bands(0, 7, bg, 4, |_, _| {}).is_err());
    }

    /// A PNG is written whole or not at all: a written one reads back pixel for pixel; where
    /// the name is a directory or the directory is missing, the error names the file and no
    /// temporary file stays behind.
    #[cfg(feature = "png")]
    #[test]
    fn a_png_is_written_whole_or_not_at_all() {
        let dir = std::env::temp_dir().join(format!("ihos-png-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut f = Frame::new(3, 2, [10, 20, 30, 255]).unwrap();
        f.color[4] = [200, 100, 0, 128];
        let good = dir.join("frame.png");
        f.write_png(&good).unwrap();
        let back = crate::read_png(&good).unwrap();
        assert_eq!((back.width, back.height), (3, 2));
        assert_eq!(back.pixels, f.color);
        let onto_a_directory = dir.join("taken.png");
        std::fs::create_dir(&onto_a_directory).unwrap();
        let missing = dir.join("no-such-dir").join("frame.png");
        for path in [&onto_a_directory, &missing] {
            let e = f.write_png(path).unwrap_err().to_string();
            assert!(e.starts_with(&path.display().to_string()), "{e}");
        }
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(left.len(), 2, "{left:?}");
        assert!(onto_a_directory.is_dir());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
