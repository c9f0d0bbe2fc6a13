//! The iHOS pipeline on the CPU against the exact renderer, both through a render session:
//! holes, depth and normal errors at the paper's defaults with s_q = 1.5, on the built-ins and
//! the shared files.

use std::sync::Arc;

use ihos_core::{Camera, DepthMode, PreparedDataset, metrics};
use ihos_cpu::{CpuBackend, ExactBackend};
use ihos_mesh::Dataset;
use ihos_testkit::frame;

fn run(ds: &Dataset, iso: f64, size: u32) -> metrics::Metrics {
    let data = Arc::new(PreparedDataset::new(ds.clone()));
    let camera = Camera::framing(data.bounds());
    let ihos = frame(CpuBackend, &data, iso, &camera, size, DepthMode::Exact);
    let reference = frame(ExactBackend, &data, iso, &camera, size, DepthMode::Exact);
    metrics::compare(&ihos, &reference, ds.diameter()).unwrap()
}

#[test]
fn ihos_meets_the_accuracy_bounds_against_the_exact_renderer() {
    let sets = ihos_testkit::scenes();
    for (ds, iso) in &sets {
        let m = run(ds, *iso, 128);
        println!("{}: {m}", ds.source);
        assert!(m.covered > 500, "{}", ds.source);
        // The bounds are 1% holes, 1e-3 median depth error and 2° median normal error;
        // measured far better (0 holes, ≤ 4e-11, 0.00° at 128²), so tightened.
        assert!(m.holes < 0.005, "{}: {m}", ds.source);
        assert!(m.false_hits < 0.005, "{}: {m}", ds.source);
        assert!(
            m.depth_median < 1e-8 && m.depth_p99 < 1e-3,
            "{}: {m}",
            ds.source
        );
        assert!(
            m.normal_median_deg < 0.5 && m.normal_p99_deg < 2.0,
            "{}: {m}",
            ds.source
        );
    }
}
