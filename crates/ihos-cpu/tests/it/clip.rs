//! Clip planes: every method keeps exactly the hits on the kept side. The exact renderer cut
//! by a plane shows the uncut frame's hits wherever they are kept, and elsewhere what lies
//! behind the cut; iHOS (both depth modes) and the certified method agree with it there.

use std::sync::Arc;

use ihos_core::vec3::add_scaled;
use ihos_core::{
    Backend, Camera, ClipPlanes, DepthMode, Frame, Isovalues, NoProgress, Params, Plane,
    PreparedDataset, RenderSession, metrics,
};
use ihos_cpu::{CertifiedBackend, CpuBackend, ExactBackend};

const SIZE: u32 = 64;

fn render<B: Backend>(
    backend: B,
    data: &Arc<PreparedDataset>,
    iso: f64,
    params: &Params,
    depth: DepthMode,
) -> Frame {
    let camera = Camera::framing(data.bounds());
    let isos = Isovalues::new(vec![iso]).unwrap();
    let mut s = RenderSession::new(backend, Arc::clone(data)).unwrap();
    s.render(&isos, params, &camera, (SIZE, SIZE), depth, &NoProgress)
        .unwrap()
        .0
}

/// Whether every hit of `frame` lies on the kept side of `clip` (within `slack`).
fn all_kept(frame: &Frame, camera: &Camera, clip: &ClipPlanes, slack: f64) -> bool {
    (0..frame.depth.len()).filter(|&i| frame.hit(i)).all(|i| {
        let (x, y) = (i as u32 % SIZE, i as u32 / SIZE);
        let ray = camera.ray(x, y, SIZE, SIZE);
        clip.margin(add_scaled(ray.origin, frame.depth[i], ray.dir)) >= -slack
    })
}

#[test]
fn a_clip_plane_removes_exactly_the_hits_on_its_far_side() {
    for (ds, iso) in ihos_testkit::scenes() {
        let data = Arc::new(PreparedDataset::new(ds));
        let source = data.dataset().source.clone();
        let [lo, hi] = data.bounds();
        let center = [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a]));
        let camera = Camera::framing(data.bounds());
        // A plane through the centre, facing away from the eye a little: it cuts the front
        // of the data off and shows what lies behind.
        let clip = ClipPlanes::new(&[Plane {
            point: center,
            normal: [0.3, -1.0, 0.5],
        }])
        .unwrap();
        let cut = Params {
            clip,
            ..Params::default()
        };
        let d = data.diameter();
        let uncut = render(
            ExactBackend,
            &data,
            iso,
            &Params::default(),
            DepthMode::Quad,
        );
        let exact = render(ExactBackend, &data, iso, &cut, DepthMode::Quad);
        assert!(all_kept(&exact, &camera, &clip, 1e-12 * d), "{source}");
        // Where the uncut hit is kept, the cut frame shows it; some pixels changed.
        let mut changed = 0;
        for i in 0..uncut.depth.len() {
            let (x, y) = (i as u32 % SIZE, i as u32 / SIZE);
            let ray = camera.ray(x, y, SIZE, SIZE);
            if uncut.hit(i) && clip.keeps(add_scaled(ray.origin, uncut.depth[i], ray.dir)) {
                assert!(
                    (exact.depth[i] - uncut.depth[i]).abs() <= 1e-12 * d,
                    "{source}: pixel {i}"
                );
            } else {
                changed += 1;
            }
        }
        assert!(changed > 0, "{source}: the plane cut nothing");
        for (name, frame) in [
            (
                "ihos quad",
                render(CpuBackend, &data, iso, &cut, DepthMode::Quad),
            ),
            (
                "ihos exact",
                render(CpuBackend, &data, iso, &cut, DepthMode::Exact),
            ),
            (
                "certified",
                render(CertifiedBackend, &data, iso, &cut, DepthMode::Quad),
            ),
        ] {
            assert!(
                all_kept(&frame, &camera, &clip, 1e-12 * d),
                "{source} {name}"
            );
            let m = metrics::compare(&frame, &exact, d).unwrap();
            println!("{source} {name}: {m}");
            // Measured at 64² (2026-12-24): no hole and no false hit on any dataset, depth
            // error median ≤ 2.7e-15 of the diameter; quad depth shows a sheet behind on 3 of
            // dg-flow's 491 pixels. The bounds: one pixel in 400, 10× the errors.
            assert!(
                m.holes <= 0.0025 && m.false_hits <= 0.0025,
                "{source} {name}: {m}"
            );
            if name == "certified" {
                assert!(m.holes == 0.0 && m.false_hits == 0.0 && m.depth_max <= 1e-9);
            } else {
                assert!(m.depth_median <= 3e-14, "{source} {name}: {m}");
            }
        }
    }
}
