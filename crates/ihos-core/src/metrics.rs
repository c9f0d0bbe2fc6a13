//! Accuracy of a [`Frame`] against the exact reference frame of the same camera and size.

use crate::{CoreError, Frame};

/// How far a frame is from the reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    /// Pixels the reference covers.
    pub covered: usize,
    /// Reference hit, frame missed: fraction of the covered pixels.
    pub holes: f64,
    /// Frame hit, reference missed: fraction of the covered pixels.
    pub false_hits: f64,
    /// Both hit, but the frame shows another sheet: another surface (isovalue), or a hit
    /// farther than [`WRONG_SHEET_DEPTH`] of the diameter from the reference's (a sheet behind
    /// or in front); fraction of the covered pixels.
    pub wrong_sheet: f64,
    /// Depth error relative to the scene diameter over pixels both hit: median and 99th
    /// percentile.
    pub depth_median: f64,
    /// 99th percentile of the relative depth error.
    pub depth_p99: f64,
    /// Largest relative depth error.
    pub depth_max: f64,
    /// Normal angle error in degrees: median.
    pub normal_median_deg: f64,
    /// 99th percentile of the normal angle error.
    pub normal_p99_deg: f64,
    /// PSNR of the shaded images, in dB (infinite when identical).
    pub psnr_db: f64,
}

/// How far (of the scene diameter) a hit may lie from the reference's and still show the same
/// sheet ([`Metrics::wrong_sheet`]): 10⁴ times the hard cases' strict depth bound in f64 and
/// 100 times the one in f32, far less than the gap between two sheets a picture tells apart.
pub const WRONG_SHEET_DEPTH: f64 = 1e-4;

/// The `q`-quantile of `v`: its element of rank `round((len − 1)·q)` in increasing order (the
/// upper of two middles for the median of an even count); 0 for an empty set (no pixel both
/// hit: nothing to measure, and the holes or false hits say why).
fn percentile(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// Compares `frame` with `reference` (same size), depths relative to `diameter`.
///
/// # Errors
/// [`CoreError::SizeMismatch`] when the frames differ in size.
pub fn compare(frame: &Frame, reference: &Frame, diameter: f64) -> Result<Metrics, CoreError> {
    same_size(frame, reference)?;
    let (mut covered, mut holes, mut false_hits, mut wrong) = (0, 0, 0, 0);
    let (mut depth, mut angle) = (Vec::new(), Vec::new());
    let mut sq = 0.0;
    for i in 0..frame.depth.len() {
        let (a, b) = (frame.hit(i), reference.hit(i));
        covered += usize::from(b);
        holes += usize::from(b && !a);
        false_hits += usize::from(a && !b);
        if a && b {
            let e = (frame.depth[i] - reference.depth[i]).abs() / diameter;
            wrong += usize::from(frame.surface[i] != reference.surface[i] || e > WRONG_SHEET_DEPTH);
            depth.push(e);
            let (n, m) = (frame.normal[i], reference.normal[i]);
            let c = (0..3)
                .map(|k| f64::from(n[k]) * f64::from(m[k]))
                .sum::<f64>()
                .clamp(-1.0, 1.0);
            angle.push(c.acos().to_degrees());
        }
        for k in 0..3 {
            sq += (f64::from(frame.color[i][k]) - f64::from(reference.color[i][k])).powi(2);
        }
    }
    let mse = sq / (3 * frame.depth.len()) as f64;
    let frac = |n: usize| n as f64 / covered.max(1) as f64;
    Ok(Metrics {
        covered,
        holes: frac(holes),
        false_hits: frac(false_hits),
        wrong_sheet: frac(wrong),
        depth_median: percentile(&mut depth, 0.5),
        depth_p99: percentile(&mut depth, 0.99),
        depth_max: depth.iter().copied().fold(0.0, f64::max),
        normal_median_deg: percentile(&mut angle, 0.5),
        normal_p99_deg: percentile(&mut angle, 0.99),
        psnr_db: if mse == 0.0 {
            f64::INFINITY
        } else {
            10.0 * (255.0f64 * 255.0 / mse).log10()
        },
    })
}

fn same_size(frame: &Frame, reference: &Frame) -> Result<(), CoreError> {
    let (a, b) = (
        (frame.width, frame.height),
        (reference.width, reference.height),
    );
    if a == b && frame.depth.len() == reference.depth.len() {
        Ok(())
    } else {
        Err(CoreError::SizeMismatch {
            frame: a,
            reference: b,
        })
    }
}

/// An image of where `frame` differs from `reference`: holes red, false hits blue, the rest the
/// frame's own colours darkened by their depth error (brighter = larger, saturating at 1e-3 of
/// the diameter).
///
/// # Errors
/// [`CoreError::SizeMismatch`] when the frames differ in size.
pub fn error_image(frame: &Frame, reference: &Frame, diameter: f64) -> Result<Frame, CoreError> {
    same_size(frame, reference)?;
    let mut out = frame.clone();
    for i in 0..frame.depth.len() {
        out.color[i] = match (frame.hit(i), reference.hit(i)) {
            (false, true) => [255, 40, 40, 255],
            (true, false) => [40, 80, 255, 255],
            (true, true) => {
                let e = ((frame.depth[i] - reference.depth[i]).abs() / diameter / 1e-3).min(1.0);
                let g = (40.0 + 215.0 * e) as u8;
                [g, g, g, 255]
            }
            (false, false) => frame.color[i],
        };
    }
    Ok(out)
}

impl std::fmt::Display for Metrics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "holes {:.3}%, false hits {:.3}%, wrong sheet {:.3}%, depth error median {:.1e} p99 {:.1e} (of the scene diameter), normal error median {:.2}° p99 {:.2}°, PSNR {:.1} dB ({} reference pixels)",
            100.0 * self.holes,
            100.0 * self.false_hits,
            100.0 * self.wrong_sheet,
            self.depth_median,
            self.depth_p99,
            self.normal_median_deg,
            self.normal_p99_deg,
            self.psnr_db,
            self.covered
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4×1 frame hitting the pixels `hits` at `depth`, of surface 0.
    fn frame(hits: &[usize], depth: f64) -> Frame {
        let mut f = Frame::new(4, 1, [0; 4]).unwrap();
        for &i in hits {
            f.depth[i] = depth;
            f.normal[i] = [0.0, 0.0, 1.0];
            f.color[i] = [200, 200, 200, 255];
        }
        f
    }

    #[test]
    fn holes_false_hits_and_wrong_sheets_are_fractions_of_the_reference_s_pixels() {
        let reference = frame(&[0, 1, 2], 1.0);
        let mut f = frame(&[1, 2, 3], 1.0);
        f.depth[2] = 1.0 + 2.0 * WRONG_SHEET_DEPTH; // a sheet behind, diameter 1
        let m = compare(&f, &reference, 1.0).unwrap();
        assert_eq!(m.covered, 3);
        assert_eq!(
            (m.holes, m.false_hits, m.wrong_sheet),
            (1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0)
        );
        f.depth[2] = 1.0;
        f.surface[1] = 1;
        assert_eq!(compare(&f, &reference, 1.0).unwrap().wrong_sheet, 1.0 / 3.0);
        let same = compare(&reference, &reference, 1.0).unwrap();
        assert_eq!(
            (same.holes, same.false_hits, same.wrong_sheet),
            (0.0, 0.0, 0.0)
        );
        assert_eq!((same.depth_max, same.psnr_db), (0.0, f64::INFINITY));
        // Nothing covered: zero fractions, not NaN.
        let empty = frame(&[], 1.0);
        let m = compare(&empty, &empty, 1.0).unwrap();
        assert_eq!((m.covered, m.holes, m.depth_p99), (0, 0.0, 0.0));
        assert!(compare(&empty, &Frame::new(2, 2, [0; 4]).unwrap(), 1.0).is_err());
    }

    #[test]
    fn percentiles_of_small_sets_are_the_elements_of_their_rank() {
        assert_eq!(percentile(&mut [], 0.5), 0.0);
        for q in [0.0, 0.5, 0.99, 1.0] {
            assert_eq!(percentile(&mut [7.0], q), 7.0);
        }
        // Unsorted input; the median of an even count is the upper middle.
        let mut four = [4.0, 1.0, 3.0, 2.0];
        assert_eq!(percentile(&mut four, 0.5), 3.0);
        assert_eq!(percentile(&mut four, 0.0), 1.0);
        assert_eq!(percentile(&mut four, 0.99), 4.0);
        let mut hundred: Vec<f64> = (1..=100).rev().map(f64::from).collect();
        assert_eq!(percentile(&mut hundred, 0.99), 99.0);
        assert_eq!(percentile(&mut hundred, 0.5), 51.0);
    }

    #[test]
    fn depth_normal_and_colour_errors_are_the_known_ones() {
        let reference = frame(&[0, 1, 2, 3], 1.0);
        let mut f = reference.clone();
        // Depths off by 0, 1, 2 and 3 µm in a scene 2 long: relative errors 0 to 1.5e-6.
        for (i, d) in [0.0, 1e-6, 2e-6, 3e-6].into_iter().enumerate() {
            f.depth[i] = 1.0 + d;
        }
        // One normal turned by a right angle, one colour channel 10 levels off.
        f.normal[3] = [1.0, 0.0, 0.0];
        f.color[0][1] = 210;
        let m = compare(&f, &reference, 2.0).unwrap();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
        assert!(close(m.depth_median, 1e-6), "{m}");
        assert!(
            close(m.depth_p99, 1.5e-6) && close(m.depth_max, 1.5e-6),
            "{m}"
        );
        assert_eq!(m.normal_median_deg, 0.0);
        assert!(close(m.normal_p99_deg, 90.0), "{m}");
        // One channel of twelve off by 10: MSE 100/12.
        let psnr = 10.0 * (255.0f64 * 255.0 / (100.0 / 12.0)).log10();
        assert!(close(m.psnr_db, psnr), "{m}");
        assert_eq!((m.holes, m.false_hits, m.wrong_sheet), (0.0, 0.0, 0.0));
    }

    #[test]
    fn the_error_image_paints_holes_false_hits_and_depth_errors_and_keeps_the_rest() {
        // Pixel 0 a hole, 1 a false hit, 2 a depth error of 5e-4 of the diameter (half the
        // saturation), 3 missed by both; a 4-long diameter.
        let reference = frame(&[0, 2], 1.0);
        let mut f = frame(&[1, 2], 1.0);
        f.depth[2] = 1.0 + 4.0 * 5e-4;
        f.color[3] = [1, 2, 3, 4];
        let img = error_image(&f, &reference, 4.0).unwrap();
        assert_eq!(img.color[0], [255, 40, 40, 255], "a hole is red");
        assert_eq!(img.color[1], [40, 80, 255, 255], "a false hit is blue");
        let g = (40.0 + 215.0 * 0.5) as u8;
        assert_eq!(img.color[2], [g, g, g, 255], "grey by the depth error");
        assert_eq!(
            img.color[3],
            [1, 2, 3, 4],
            "the frame's own colour where neither hits"
        );
        // No error: the darkest grey; beyond 1e-3 of the diameter: saturated.
        assert_eq!(
            error_image(&reference, &reference, 4.0).unwrap().color[2],
            [40, 40, 40, 255]
        );
        f.depth[2] = 2.0;
        assert_eq!(
            error_image(&f, &reference, 4.0).unwrap().color[2],
            [255, 255, 255, 255]
        );
        assert!(error_image(&f, &Frame::new(2, 2, [0; 4]).unwrap(), 4.0).is_err());
    }
}
