//! What `ihos` says about rounding: the conditioning of a dataset's cells (`ihos info`), and the
//! warnings `ihos render` prints when an active cell is beyond what the backend's arithmetic can
//! place a surface in, or the eye so far away that the GPU's f32 depths lose resolution.

use std::fmt::Write as _;

use ihos_core::policy::{
    CHEBYSHEV_GAIN, F32_MONOMIAL_LIMIT, PLACEMENT_LIMIT, Precision, f32_basis,
};
use ihos_core::{Camera, PreparedDataset};
use ihos_poly::Basis;

/// `n cell` or `n cells`.
fn cells(n: usize) -> String {
    if n == 1 {
        "1 cell".to_owned()
    } else {
        format!("{n} cells")
    }
}

/// The median and the worst (with its cell) of `values`.
fn median_and_worst(values: &[f64]) -> (f64, f64, usize) {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let (worst, cell) =
        values.iter().enumerate().fold(
            (0.0, 0),
            |(w, c), (i, &v)| if v > w { (v, i) } else { (w, c) },
        );
    (
        sorted.get(sorted.len() / 2).copied().unwrap_or(0.0),
        worst,
        cell,
    )
}

/// The `ihos info` lines on conditioning.
pub fn summary(data: &PreparedDataset) -> String {
    let cond = data.conditioning();
    let n = cond.len();
    let mut s = String::new();
    if n == 0 {
        return s;
    }
    let mono: Vec<f64> = cond.iter().map(|c| c.monomial).collect();
    let (median, worst, cell) = median_and_worst(&mono);
    let _ = writeln!(
        s,
        "conditioning κ (Σ|coefficients| / half the cell's range; rounding u moves a surface by up to about κ·u of the cell): median {median:.3}, worst {worst:.3e} (cell {cell})"
    );
    let stable: Vec<f64> = cond
        .iter()
        .filter(|c| f32_basis(**c) == Basis::Chebyshev)
        .filter_map(|c| c.chebyshev)
        .collect();
    if stable.is_empty() {
        let _ = writeln!(s, "gpu: every cell in monomials (nested Horner in f32)");
    } else {
        let (_, worst, _) = median_and_worst(&stable);
        let _ = writeln!(
            s,
            "gpu: {} ({:.1}%) have monomial κ > {F32_MONOMIAL_LIMIT} and a Chebyshev κ {CHEBYSHEV_GAIN}× smaller: evaluated in the Chebyshev basis (Clenshaw in f32; worst κ there {worst:.3})",
            cells(stable.len()),
            100.0 * stable.len() as f64 / n as f64
        );
    }
    let all: Vec<u32> = (0..n as u32).collect();
    for (precision, name) in [
        (Precision::F32, "f32 (gpu)"),
        (Precision::F64, "f64 (cpu, exact)"),
    ] {
        let bad = data.untrusted(&all, precision);
        if !bad.is_empty() {
            let _ = writeln!(
                s,
                "warning: {} (first: cell {}) too ill-conditioned for {name}: rounding may move their surfaces by more than {PLACEMENT_LIMIT:e} of the cell",
                cells(bad.len()),
                bad[0]
            );
        }
    }
    s
}

/// The warning for active cells that `precision` cannot place surfaces in, if any.
pub fn warning(data: &PreparedDataset, active: &[u32], precision: Precision) -> Option<String> {
    let bad = data.untrusted(active, precision);
    let first = *bad.first()?;
    let (what, advice) = match precision {
        Precision::F32 => (
            "f32 on the GPU, even in the Chebyshev basis",
            "--backend cpu evaluates in f64",
        ),
        Precision::F64 => (
            "f64",
            "the data's polynomials cancel beyond what any floating-point evaluation resolves",
        ),
    };
    Some(format!(
        "warning: {} of the {} active cells (first: cell {first}, κ = {:.2e}) are too ill-conditioned for {what}: rounding may move the surface there by more than {PLACEMENT_LIMIT:e} of the cell ({advice}; `ihos info` lists the conditioning)",
        bad.len(),
        active.len(),
        precision.kappa(data.conditioning()[first as usize]),
    ))
}

/// Depth resolution, as a fraction of the data's diameter, beyond which the GPU's f32 depths
/// (distances from the eye) earn a warning.
const DEPTH_RESOLUTION_LIMIT: f64 = 1e-5;

/// The warning for a GPU render whose eye is so far from the data that f32 distances from it
/// resolve depth worse than [`DEPTH_RESOLUTION_LIMIT`] of the diameter (measured on the
/// hard case `fov-near-zero`: 2·10⁴ diameters away, depths right to 2e-4), if so.
pub fn distant_eye_warning(data: &PreparedDataset, camera: &Camera) -> Option<String> {
    let [lo, hi] = data.bounds();
    let center = [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a]));
    let diameter = data.diameter();
    if diameter.is_nan() || diameter <= 0.0 {
        return None;
    }
    let distance = ihos_mesh::affine::dist(camera.eye, center) / diameter + 0.5;
    let resolution = distance * Precision::F32.unit_roundoff();
    (resolution > DEPTH_RESOLUTION_LIMIT).then(|| {
        format!(
            "warning: the eye is {distance:.1e} diameters from the data: the GPU measures depth in f32 from the eye, which resolves it to about {resolution:.0e} of the diameter here (surfaces closer than that may be drawn out of order; --backend cpu measures in f64)"
        )
    })
}
