//! FTLE quad sizing on the test scenes against the exact renderer: it never opens a hole
//! (it only enlarges quads) and closes most of those that quads too small for the seed
//! spacing leave.

use std::sync::Arc;

use ihos_core::{Camera, Coverage, DepthMode, Params, PreparedDataset, metrics};
use ihos_cpu::{CpuBackend, ExactBackend};
use ihos_testkit::frame_with;

#[test]
fn ftle_never_adds_holes_and_removes_a_fifth_or_more_at_small_quads() {
    for (ds, iso) in ihos_testkit::scenes() {
        let data = Arc::new(PreparedDataset::new(ds));
        let name = &data.dataset().source;
        let camera = Camera::framing(data.bounds());
        let at = |backend, params: &Params| {
            frame_with(backend, &data, iso, &camera, 128, DepthMode::Quad, params)
        };
        let reference =
            ihos_testkit::frame(ExactBackend, &data, iso, &camera, 128, DepthMode::Exact);
        for coverage in [Coverage::Fixed, Coverage::Adaptive] {
            for s_q in [0.3, 0.75] {
                let [without, with] = [false, true].map(|ftle| {
                    let params = Params {
                        n_s: 216,
                        s_q,
                        coverage,
                        ftle,
                        ..Params::default()
                    };
                    let (f, report) = at(CpuBackend, &params);
                    let m = metrics::compare(&f, &reference, data.diameter()).unwrap();
                    (m, report.phase2.work.get("fragments").unwrap())
                });
                let tag = format!("{name}, {coverage:?} coverage, s_q {s_q}");
                println!(
                    "{tag}: holes {:.3}% → {:.3}% with FTLE, fragments {} → {}",
                    100.0 * without.0.holes,
                    100.0 * with.0.holes,
                    without.1,
                    with.1
                );
                assert!(with.0.holes <= without.0.holes, "{tag}");
                assert!(with.0.false_hits <= 0.005, "{tag}: {}", with.0);
                // Larger quads: at least as many fragments.
                assert!(with.1 >= without.1, "{tag}");
                if coverage == Coverage::Fixed && s_q == 0.3 {
                    // The paper's setting: quads a third of the spacing leave holes wherever
                    // the seeds spread (0.2–2% of the pixels here, after phase 2 has filled
                    // those between hit neighbours), and FTLE closes 26% (NGSolve's tets) to
                    // all of them (tangle), measured 2026-12-24.
                    assert!(without.0.holes > 0.001, "{tag}: {}", without.0);
                    assert!(with.0.holes < 0.8 * without.0.holes, "{tag}");
                }
            }
        }
    }
}
