//! PNG files (feature `png`, the `png` crate): pictures written whole or not at all, and read
//! back as 8-bit RGBA whatever their colour type and depth.

use std::path::Path;

use crate::CoreError;

fn failed(path: &Path, source: impl std::error::Error + Send + Sync + 'static) -> CoreError {
    CoreError::Png {
        path: path.to_owned(),
        source: Box::new(source),
    }
}

/// Writes 8-bit RGBA pixels (row-major, `y` down) as a PNG at `path`, whole or not at all: the
/// picture is encoded in memory ([`encode_rgba_png`]), written to a temporary file beside
/// `path` and renamed onto it, so a full disk, a missing or read-only directory or a name that
/// is a directory leaves no partial file and any earlier file of that name intact.
///
/// # Errors
/// [`CoreError::FrameSize`] when `rgba` does not hold `width × height` pixels or a side is
/// zero; [`CoreError::Png`] when the picture cannot be encoded or written (naming `path`, the
/// error kept as the source).
pub fn write_rgba_png(
    path: &Path,
    width: u32,
    height: u32,
    rgba: &[[u8; 4]],
) -> Result<(), CoreError> {
    let bytes = encode_rgba_png(width, height, rgba).map_err(|e| match e {
        CoreError::Png { source, .. } => CoreError::Png {
            path: path.to_owned(),
            source,
        },
        other => other,
    })?;
    let mut name = path.file_name().unwrap_or_default().to_owned();
    name.push(format!(".{}.part", std::process::id()));
    let part = path.with_file_name(name);
    let written = std::fs::write(&part, bytes).and_then(|()| std::fs::rename(&part, path));
    written.map_err(|e| {
        // Nothing half-written stays behind (the removal fails too when nothing was created).
        let _ = std::fs::remove_file(&part);
        failed(path, e)
    })
}

/// The PNG file's bytes of 8-bit RGBA pixels (row-major, `y` down).
///
/// # Errors
/// [`CoreError::FrameSize`] when `rgba` does not hold `width × height` pixels or a side is
/// zero; [`CoreError::Png`] (with an empty path) when the encoder fails.
pub fn encode_rgba_png(width: u32, height: u32, rgba: &[[u8; 4]]) -> Result<Vec<u8>, CoreError> {
    if width == 0 || height == 0 || rgba.len() as u64 != u64::from(width) * u64::from(height) {
        return Err(CoreError::FrameSize { width, height });
    }
    let here = Path::new("");
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, width, height);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(|e| failed(here, e))?;
    writer
        .write_image_data(rgba.as_flattened())
        .map_err(|e| failed(here, e))?;
    writer.finish().map_err(|e| failed(here, e))?;
    Ok(bytes)
}

/// An animated PNG (APNG), written frame by frame as the frames come, whole or not at all: to a
/// temporary file beside its path, renamed onto it by [`Animation::finish`] (dropped
/// unfinished, the temporary file is removed). Viewers without APNG show the first frame.
pub struct Animation {
    path: std::path::PathBuf,
    part: std::path::PathBuf,
    writer: Option<png::Writer<std::io::BufWriter<std::fs::File>>>,
    size: (u32, u32),
}

impl Animation {
    /// An animation of `frames` frames of `width × height` at `fps` frames per second, played
    /// in a loop, to be written at `path`.
    ///
    /// # Errors
    /// [`CoreError::FrameSize`] for a side of zero; [`CoreError::Png`] when the file cannot be
    /// created or the header written.
    pub fn create(
        path: &Path,
        (width, height): (u32, u32),
        frames: u32,
        fps: u16,
    ) -> Result<Self, CoreError> {
        if width == 0 || height == 0 {
            return Err(CoreError::FrameSize { width, height });
        }
        let mut name = path.file_name().unwrap_or_default().to_owned();
        name.push(format!(".{}.part", std::process::id()));
        let part = path.with_file_name(name);
        let file = std::fs::File::create(&part).map_err(|e| failed(path, e))?;
        let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), width, height);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        let header = encoder
            .set_animated(frames.max(1), 0)
            .and_then(|()| encoder.set_frame_delay(1, fps.max(1)))
            .and_then(|()| encoder.write_header());
        let writer = header.map_err(|e| {
            let _ = std::fs::remove_file(&part);
            failed(path, e)
        })?;
        Ok(Self {
            path: path.to_owned(),
            part,
            writer: Some(writer),
            size: (width, height),
        })
    }

    /// Adds the next frame (8-bit RGBA, row-major, `y` down, of the animation's size).
    ///
    /// # Errors
    /// [`CoreError::FrameSize`] for pixels of another size; [`CoreError::Png`] when it cannot
    /// be written (more frames than announced included).
    pub fn add(&mut self, rgba: &[[u8; 4]]) -> Result<(), CoreError> {
        let (width, height) = self.size;
        if rgba.len() as u64 != u64::from(width) * u64::from(height) {
            return Err(CoreError::FrameSize { width, height });
        }
        let writer = self.writer.as_mut().expect("an unfinished animation");
        writer
            .write_image_data(rgba.as_flattened())
            .map_err(|e| failed(&self.path, e))
    }

    /// Ends the file and puts it at its path.
    ///
    /// # Errors
    /// [`CoreError::Png`] when fewer frames than announced were added or the file cannot be
    /// finished or moved.
    pub fn finish(mut self) -> Result<(), CoreError> {
        let writer = self.writer.take().expect("an unfinished animation");
        let done = (writer.finish().map_err(|e| failed(&self.path, e))).and_then(|()| {
            std::fs::rename(&self.part, &self.path).map_err(|e| failed(&self.path, e))
        });
        if done.is_err() {
            let _ = std::fs::remove_file(&self.part);
        }
        done
    }
}

impl Drop for Animation {
    fn drop(&mut self) {
        if self.writer.is_some() {
            let _ = std::fs::remove_file(&self.part);
        }
    }
}

/// A picture read from a PNG: its size and 8-bit RGBA pixels, row-major, `y` down.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Picture {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The pixels.
    pub pixels: Vec<[u8; 4]>,
}

/// Reads the PNG at `path` as 8-bit RGBA: palettes expanded, 16-bit channels cut to their high
/// byte, grey and grey-alpha spread to the three colours, a missing alpha made opaque.
///
/// # Errors
/// [`CoreError::Png`] when the file cannot be read or decoded (naming `path`).
pub fn read_png(path: &Path) -> Result<Picture, CoreError> {
    let file = std::fs::File::open(path).map_err(|e| failed(path, e))?;
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().map_err(|e| failed(path, e))?;
    let mut buf = vec![0; reader.output_buffer_size().unwrap_or(0)];
    let info = reader.next_frame(&mut buf).map_err(|e| failed(path, e))?;
    let data = &buf[..info.buffer_size()];
    let pixels = match info.color_type {
        png::ColorType::Rgba => data
            .chunks_exact(4)
            .map(|p| [p[0], p[1], p[2], p[3]])
            .collect(),
        png::ColorType::Rgb => data
            .chunks_exact(3)
            .map(|p| [p[0], p[1], p[2], 255])
            .collect(),
        png::ColorType::GrayscaleAlpha => data
            .chunks_exact(2)
            .map(|p| [p[0], p[0], p[0], p[1]])
            .collect(),
        png::ColorType::Grayscale => data.iter().map(|&g| [g, g, g, 255]).collect(),
        png::ColorType::Indexed => {
            return Err(failed(path, std::io::Error::other("an unexpanded palette")));
        }
    };
    Ok(Picture {
        width: info.width,
        height: info.height,
        pixels,
    })
}
