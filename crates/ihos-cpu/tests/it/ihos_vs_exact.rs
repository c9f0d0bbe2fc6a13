//! The iHOS pipeline on the CPU against the exact renderer, both through a render session:
//! holes, depth and normal errors at the paper's defaults with s_q = 1.5, on the built-ins and
//! the shared files.

use std::sync::Arc;

use ihos_core::{Camera, DepthMode, PreparedDataset, Projection, metrics};
use ihos_cpu::{CpuBackend, ExactBackend};
use ihos_mesh::Dataset;
use ihos_testkit::frame;

/// The accuracy of iHOS against the exact renderer on `ds` at `iso`, seen by the default
/// framing camera, or by an orthographic one from the same place (whose rays do not share an
/// origin: phase 2's ray–quad tests are set up per ray there).
fn run(ds: &Dataset, iso: f64, size: u32, orthographic: bool) -> metrics::Metrics {
    let data = Arc::new(PreparedDataset::new(ds.clone()));
    let mut camera = Camera::framing(data.bounds());
    if orthographic {
        camera.projection = Projection::Orthographic {
            height: 1.1 * data.diameter(),
        };
    }
    let ihos = frame(CpuBackend, &data, iso, &camera, size, DepthMode::Exact);
    let reference = frame(ExactBackend, &data, iso, &camera, size, DepthMode::Exact);
    metrics::compare(&ihos, &reference, ds.diameter()).unwrap()
}

#[test]
fn ihos_meets_the_accuracy_bounds_against_the_exact_renderer() {
    let sets = ihos_testkit::scenes();
    for ((ds, iso), orthographic) in sets.iter().flat_map(|s| [(s, false), (s, true)]) {
        let m = run(ds, *iso, 128, orthographic);
        let tag = format!("{} (orthographic: {orthographic})", ds.source);
        println!("{tag}: {m}");
        assert!(m.covered > 500, "{tag}");
        // The bounds are 1% holes, 1e-3 median depth error and 2° median normal error;
        // measured far better (0 holes, ≤ 4e-11, 0.00° at 128²), so tightened.
        assert!(m.holes < 0.005, "{tag}: {m}");
        assert!(m.false_hits < 0.005, "{tag}: {m}");
        assert!(m.depth_median < 1e-8 && m.depth_p99 < 1e-3, "{tag}: {m}");
        assert!(
            m.normal_median_deg < 0.5 && m.normal_p99_deg < 2.0,
            "{tag}: {m}"
        );
    }
}
