//! The iHOS pipeline on the CPU against the exact renderer, both through a render session:
//! holes, depth and normal errors at the paper's defaults with s_q = 1.5, in both depth modes
//! (quad depth is the default), on the built-ins and the shared files.

use std::sync::Arc;

use ihos_core::{Camera, DepthMode, PreparedDataset, Projection, metrics};
use ihos_cpu::{CpuBackend, ExactBackend};
use ihos_mesh::Dataset;
use ihos_testkit::frame;

/// The accuracy of iHOS against the exact renderer on `ds` at `iso`, seen by the default
/// framing camera, or by an orthographic one from the same place (whose rays do not share an
/// origin: phase 2's ray–quad tests are set up per ray there).
fn run(
    ds: &Dataset,
    iso: f64,
    size: u32,
    orthographic: bool,
    depth: DepthMode,
) -> metrics::Metrics {
    let data = Arc::new(PreparedDataset::new(ds.clone()));
    let mut camera = Camera::framing(data.bounds());
    if orthographic {
        camera.projection = Projection::Orthographic {
            height: 1.1 * data.diameter(),
        };
    }
    let ihos = frame(CpuBackend, &data, iso, &camera, size, depth);
    let reference = frame(ExactBackend, &data, iso, &camera, size, DepthMode::Exact);
    metrics::compare(&ihos, &reference, ds.diameter()).unwrap()
}

#[test]
fn ihos_meets_the_accuracy_bounds_against_the_exact_renderer() {
    let sets = ihos_testkit::scenes();
    let cases = sets
        .iter()
        .flat_map(|s| [(s, false), (s, true)])
        .flat_map(|c| [(c, DepthMode::Quad), (c, DepthMode::Exact)]);
    for (((ds, iso), orthographic), depth) in cases {
        let m = run(ds, *iso, 128, orthographic, depth);
        let tag = format!(
            "{} ({depth:?} depth, orthographic: {orthographic})",
            ds.source
        );
        println!("{tag}: {m}");
        assert!(m.covered > 500, "{tag}");
        // Measured at 128² in both depth modes (2026-12-24): no hole and no wrong sheet
        // anywhere, false hits at most 0.024% (one pixel: NGSolve's prisms, orthographic),
        // depth error median ≤ 2.1e-15 and p99 ≤ 7.0e-12 of the diameter, normal error
        // median 0.00° and p99 0.02°. The bounds: 2× in fractions (a pixel or two where none
        // was measured), 10× in errors.
        assert!(m.holes <= 0.0005 && m.wrong_sheet <= 0.0005, "{tag}: {m}");
        assert!(m.false_hits <= 0.0005, "{tag}: {m}");
        assert!(m.depth_median < 3e-14 && m.depth_p99 < 1e-10, "{tag}: {m}");
        assert!(
            m.normal_median_deg < 0.05 && m.normal_p99_deg < 0.2,
            "{tag}: {m}"
        );
    }
}
