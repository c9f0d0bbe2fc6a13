//! The certified method equals the exact renderer (holes 0, false hits 0, depth within 1e-9 of
//! the diameter) on every test scene, including one where iHOS itself shows the wrong sheet.

use std::sync::Arc;

use ihos_core::{
    Backend, Camera, Coverage, DepthMode, Frame, Isovalues, NoProgress, Params, PreparedDataset,
    RenderReport, RenderSession, metrics,
};
use ihos_cpu::{CertifiedBackend, ExactBackend};

fn render<B: Backend>(
    backend: B,
    data: &Arc<PreparedDataset>,
    iso: f64,
    params: &Params,
) -> (Frame, RenderReport) {
    let camera = Camera::framing(data.bounds());
    let isos = Isovalues::new(vec![iso]).unwrap();
    let mut s = RenderSession::new(backend, Arc::clone(data)).unwrap();
    s.render(
        &isos,
        params,
        &camera,
        (64, 64),
        DepthMode::Quad,
        &NoProgress,
    )
    .unwrap()
}

fn check(data: &Arc<PreparedDataset>, iso: f64, params: &Params) -> (u64, usize) {
    let (exact, _) = render(ExactBackend, data, iso, params);
    let (certified, report) = render(CertifiedBackend, data, iso, params);
    let m = metrics::compare(&certified, &exact, data.diameter()).unwrap();
    let source = &data.dataset().source;
    assert!(m.holes == 0.0 && m.false_hits == 0.0, "{source}: {m}");
    assert!(m.depth_max <= 1e-9, "{source}: {m}");
    let fallback = (report.phase2.work)
        .get(ihos_cpu::TRACED_EXACTLY.1)
        .expect("the certified method counts");
    println!(
        "{source}: {m}; {fallback} pixels traced exactly, {} hit",
        exact.hits()
    );
    (fallback, exact.hits())
}

#[test]
fn certified_equals_exact_on_every_test_scene() {
    for (ds, iso) in ihos_testkit::scenes() {
        let data = Arc::new(PreparedDataset::new(ds));
        let (fallback, hits) = check(&data, iso, &Params::default());
        // Verification, not a second exact render: iHOS's hits are kept on most pixels
        // (the traced ones are the background and the few hits that fail).
        assert!(
            (fallback as usize) < 64 * 64 - hits / 2,
            "{}: {fallback} traced of {hits} hit",
            data.dataset().source
        );
    }
}

#[test]
fn certified_corrects_a_missed_front_sheet() {
    // On the fixed lattice iHOS misses sheets of the thin-sheet field and shows the ones
    // behind (the coverage test measures 9.9% wrong pixels): verification finds the crossing
    // in front and traces those pixels exactly.
    let data = Arc::new(PreparedDataset::new(ihos_testkit::thin_sheets()));
    let fixed = Params {
        coverage: Coverage::Fixed,
        ..Params::default()
    };
    let (fallback, _) = check(&data, 0.0, &fixed);
    assert!(fallback > 0);
}
