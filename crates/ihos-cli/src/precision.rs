//! What `ihos info` says about rounding: the conditioning of a dataset's cells, the basis the
//! GPU evaluates them in, and the cells no backend's arithmetic can be trusted with (the render
//! time warnings are `ihos_core::hazard`'s).

use std::fmt::Write as _;

use ihos_core::PreparedDataset;
use ihos_core::policy::{
    CHEBYSHEV_GAIN, F32_MONOMIAL_LIMIT, PLACEMENT_LIMIT, Precision, f32_basis,
};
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
