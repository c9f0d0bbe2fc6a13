//! Phase 1's near seeds and thinned samples (what the CPU backend draws) against every sample
//! projected from every seed: far fewer fragments, the same holes and false hits against the
//! exact renderer.

use std::sync::Arc;

use ihos_core::{Camera, DepthMode, Isovalues, NoProgress, Params, PreparedDataset, metrics};
use ihos_cpu::{ExactBackend, phase1, phase2};

#[test]
fn thinned_samples_draw_the_same_surfaces_from_far_fewer_fragments() {
    let size = 160;
    for (ds, iso) in ihos_testkit::scenes().into_iter().take(3) {
        let data = Arc::new(PreparedDataset::new(ds));
        let isos = Isovalues::new(vec![iso]).unwrap();
        let params = Params::default();
        let camera = Camera::framing(data.bounds());
        let ds = data.dataset();
        let reference =
            ihos_testkit::frame(ExactBackend, &data, iso, &camera, size, DepthMode::Exact);
        let all = phase1::project_seeds(&data, &isos, &params, &NoProgress);
        let (thinned, projected) =
            phase1::project_seeds_thinned(&data, &isos, &params, &NoProgress);
        // Only the seeds within reach of the surface are projected (a fifth to a third of the
        // samples here), and the thinning keeps fewer again.
        println!(
            "{}: {projected} of {} seeds' samples projected",
            ds.source,
            all.samples.len()
        );
        assert!(thinned.samples.len() < projected, "{}", ds.source);
        assert!(
            projected * 3 < all.samples.len() * 2,
            "{}: {projected} of {} samples projected",
            ds.source,
            all.samples.len()
        );
        for depth in [DepthMode::Quad, DepthMode::Exact] {
            let draw = |s| phase2::render(ds, s, &isos, &camera, (size, size), &params, depth);
            let (before, b) = draw(&all).unwrap();
            let (after, a) = draw(&thinned).unwrap();
            let mb = metrics::compare(&before, &reference, ds.diameter()).unwrap();
            let ma = metrics::compare(&after, &reference, ds.diameter()).unwrap();
            let tag = format!("{} {depth:?}", ds.source);
            println!(
                "{tag}: {} → {} samples, {} → {} fragments; {mb}; {ma}",
                all.samples.len(),
                thinned.samples.len(),
                b.fragments,
                a.fragments
            );
            assert!(a.fragments * 3 < b.fragments * 2, "{tag}");
            assert!(ma.holes <= mb.holes + 5e-4, "{tag}: {mb} → {ma}");
            assert!(ma.false_hits <= mb.false_hits + 5e-4, "{tag}: {mb} → {ma}");
            assert!(
                ma.depth_median < 1e-8 && ma.normal_median_deg < 0.5,
                "{tag}: {ma}"
            );
        }
    }
}
