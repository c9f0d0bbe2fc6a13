//! Adaptive coverage against the fixed lattice on the thin-sheet field: sheets closer than the
//! seed spacing get samples only where the coverage adapts (the exact renderer is the
//! reference).

use std::sync::Arc;

use ihos_core::{
    Backend, Camera, Coverage, DepthMode, Isovalues, NoProgress, Params, PreparedDataset,
    RenderSession, metrics,
};
use ihos_cpu::{CpuBackend, ExactBackend};

fn render<B: Backend>(
    backend: B,
    data: &Arc<PreparedDataset>,
    params: &Params,
) -> ihos_core::Frame {
    let camera = Camera::framing(data.bounds());
    let isos = Isovalues::new(vec![0.0]).unwrap();
    let mut s = RenderSession::new(backend, Arc::clone(data)).unwrap();
    s.render(
        &isos,
        params,
        &camera,
        (128, 128),
        DepthMode::Exact,
        &NoProgress,
    )
    .unwrap()
    .0
}

#[test]
fn adaptive_coverage_resolves_sheets_closer_than_the_seed_spacing() {
    let data = Arc::new(PreparedDataset::new(ihos_testkit::thin_sheets()));
    assert!(!data.monotone()[0], "the thin-sheet cell is subdivided");
    let reference = render(ExactBackend, &data, &Params::default());
    let fixed = Params {
        coverage: Coverage::Fixed,
        ..Params::default()
    };
    // Where a sheet is missed the eye sees the next one behind it (or nothing): wrong pixels
    // are holes and hits more than 1e-4 of the diameter off the reference's depth.
    let wrong = |params: &Params| {
        let f = render(CpuBackend, &data, params);
        let m = metrics::compare(&f, &reference, data.diameter()).unwrap();
        assert!(m.false_hits <= 0.005, "{m}");
        let tol = 1e-4 * data.diameter();
        let hit: Vec<usize> = (0..f.depth.len()).filter(|&i| reference.hit(i)).collect();
        let bad = hit
            .iter()
            .filter(|&&i| !f.hit(i) || (f.depth[i] - reference.depth[i]).abs() > tol)
            .count();
        bad as f64 / hit.len() as f64
    };
    let (lattice, adaptive) = (wrong(&fixed), wrong(&Params::default()));
    println!("wrong pixels: fixed lattice {lattice}, adaptive {adaptive}");
    // The paper's lattice misses sheets; the adaptive seeds, at the same n_s, do not.
    assert!(lattice > 0.02, "fixed lattice: {lattice}");
    assert!(adaptive < 0.01, "adaptive: {adaptive} (fixed {lattice})");
}
