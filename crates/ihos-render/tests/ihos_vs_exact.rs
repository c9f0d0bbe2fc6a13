//! The iHOS pipeline on the CPU against the exact renderer: holes, depth and normal errors at
//! the paper's defaults with s_q = 1.5, on the built-ins and the shared files.

mod common;

use ihos_mesh::Dataset;
use ihos_render::bvh::Bvh;
use ihos_render::phase2::{self, DepthMode};
use ihos_render::{Camera, Params, exact, metrics, phase1};

fn run(ds: &Dataset, iso: f64, size: u32) -> metrics::Metrics {
    let params = Params::default();
    let active: Vec<u32> = ds
        .range_tree()
        .query(iso)
        .into_iter()
        .map(|c| c as u32)
        .collect();
    let camera = Camera::framing(ds.bounds());
    let samples = phase1::run(ds, &active, &[iso], &params);
    let (frame, _) = phase2::render(
        ds,
        &samples,
        &[iso],
        &camera,
        (size, size),
        &params,
        DepthMode::Exact,
    );
    let reference = exact::render(
        ds,
        &Bvh::over(&ds.cells, active),
        &[iso],
        &camera,
        size,
        size,
    );
    metrics::compare(&frame, &reference, ds.diameter())
}

#[test]
fn ihos_meets_the_accuracy_bounds_against_the_exact_renderer() {
    let sets = common::scenes();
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
