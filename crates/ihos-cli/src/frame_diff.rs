//! `ihos frame-diff A.png B.png`: whether two pictures are the same frame, pixel for pixel,
//! or which pixels differ — what "same frames" claims in the docs are checked with.

use std::fmt::Write as _;
use std::path::Path;

/// How many differing pixels the report lists one by one.
const LISTED: usize = 10;

/// The report on `a` against `b`: `Ok` with "same frames …" when every pixel's RGBA is equal,
/// `Err` with the count, the largest channel difference, the box they lie in and the first
/// [`LISTED`] pixels otherwise.
///
/// # Errors
/// The report of the differences; an unreadable file or pictures of different sizes.
pub fn run(a: &Path, b: &Path) -> Result<String, String> {
    let read = |p: &Path| ihos_core::read_png(p).map_err(|e| e.to_string());
    let (x, y) = (read(a)?, read(b)?);
    if (x.width, x.height) != (y.width, y.height) {
        return Err(format!(
            "{} is {}x{}, {} is {}x{}: not the same frame",
            a.display(),
            x.width,
            x.height,
            b.display(),
            y.width,
            y.height
        ));
    }
    let differ: Vec<(u32, u32, u8)> = x
        .pixels
        .iter()
        .zip(&y.pixels)
        .enumerate()
        .filter(|(_, (p, q))| p != q)
        .map(|(k, (p, q))| {
            let d = (0..4).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0);
            (k as u32 % x.width, k as u32 / x.width, d)
        })
        .collect();
    let (w, h) = (x.width, x.height);
    if differ.is_empty() {
        return Ok(format!("same frames ({w}x{h}, every pixel equal)"));
    }
    let max = differ.iter().map(|d| d.2).max().unwrap_or(0);
    let (x0, x1) = (
        differ.iter().map(|d| d.0).min(),
        differ.iter().map(|d| d.0).max(),
    );
    let (y0, y1) = (
        differ.iter().map(|d| d.1).min(),
        differ.iter().map(|d| d.1).max(),
    );
    let mut s = format!(
        "{} of {} pixels differ (largest channel difference {max}/255), within x {}..={}, y {}..={}:",
        differ.len(),
        w * h,
        x0.unwrap_or(0),
        x1.unwrap_or(0),
        y0.unwrap_or(0),
        y1.unwrap_or(0),
    );
    for &(i, j, d) in differ.iter().take(LISTED) {
        let _ = write!(s, " ({i},{j}) by {d}");
    }
    if differ.len() > LISTED {
        let _ = write!(s, " …");
    }
    Err(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_pictures_are_the_same_frame_and_a_changed_pixel_is_named() {
        let dir = std::env::temp_dir().join(format!("ihos-frame-diff-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut img = vec![[10, 20, 30, 255]; 20];
        let save = |path: &Path, w: u32, h: u32, px: &[[u8; 4]]| {
            ihos_core::write_rgba_png(path, w, h, px).unwrap();
        };
        let (a, b, c) = (dir.join("a.png"), dir.join("b.png"), dir.join("c.png"));
        save(&a, 5, 4, &img);
        save(&b, 5, 4, &img);
        assert_eq!(run(&a, &b).unwrap(), "same frames (5x4, every pixel equal)");
        img[2 * 5 + 3] = [10, 27, 30, 255];
        save(&c, 5, 4, &img);
        let e = run(&a, &c).unwrap_err();
        assert!(
            e.starts_with("1 of 20 pixels differ (largest channel difference 7/255)"),
            "{e}"
        );
        assert!(e.contains("(3,2) by 7"), "{e}");
        save(&c, 4, 4, &[[0; 4]; 16]);
        assert!(run(&a, &c).unwrap_err().contains("not the same frame"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
