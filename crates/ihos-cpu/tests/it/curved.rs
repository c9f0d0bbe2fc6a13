//! Curved cells rendered: the exact renderer against the analytic surface, and iHOS on the CPU
//! against the exact renderer, on MFEM's bent shell meshes (`ihos_testkit::curved_shell`),
//! whose isosurface is a sphere cut only by the shell's flat faces, which the curved geometry
//! holds exactly.

use std::sync::Arc;

use ihos_core::{
    Backend, Camera, ClipPlanes, Coverage, DepthMode, Frame, Isovalues, NoProgress, Params,
    PreparedDataset, RenderReport, RenderSession, metrics,
};
use ihos_cpu::bvh::Bvh;
use ihos_cpu::{CertifiedBackend, CpuBackend, ExactBackend, LinearBackend, exact};
use ihos_mesh::Dataset;

const ISO: f64 = ihos_testkit::SHELL_ISO;

fn shell(shape: &str) -> Dataset {
    ihos_testkit::curved_shell(shape)
}

/// The first `t ≥ 0` where the ray meets the sphere `|x|² = ISO` within the shell's flat
/// faces, and whether that point is within `margin` of one of those faces.
fn analytic(o: [f64; 3], d: [f64; 3], margin: f64) -> Option<(f64, bool)> {
    let b: f64 = (0..3).map(|a| o[a] * d[a]).sum();
    let c: f64 = (0..3).map(|a| o[a] * o[a]).sum::<f64>() - ISO;
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    [-b - disc.sqrt(), -b + disc.sqrt()]
        .into_iter()
        .filter(|&t| t >= 0.0)
        .find_map(|t| {
            let p = [0, 1, 2].map(|a| o[a] + t * d[a]);
            let inside = p[0] >= 0.0 && p[1] >= 0.0 && (0.0..=1.0).contains(&p[2]);
            let near = p[0] < margin || p[1] < margin || p[2] < margin || p[2] > 1.0 - margin;
            inside.then_some((t, near))
        })
}

#[test]
fn the_exact_renderer_finds_the_sphere_in_curved_cells() {
    for shape in ["hex", "tet", "prism"] {
        let ds = shell(shape);
        let bvh = Bvh::new(&ds.cells);
        let camera = Camera::framing(ds.bounds());
        let (w, h) = (48, 48);
        let isos = Isovalues::new(vec![ISO]).unwrap();
        let frame = exact::render(
            &ds,
            &bvh,
            &isos,
            &camera,
            (w, h),
            &ClipPlanes::NONE,
            &NoProgress,
        )
        .unwrap();
        let (mut hits, mut checked, mut worst) = (0, 0, 0.0f64);
        for y in 0..h {
            for x in 0..w {
                let i = (y * w + x) as usize;
                let ray = camera.ray(x, y, w, h);
                let want = analytic(ray.origin, ray.dir, 1e-3);
                let got = frame.depth[i].is_finite().then_some(frame.depth[i]);
                match (want, got) {
                    (Some((t, near)), Some(g)) => {
                        hits += 1;
                        if !near {
                            checked += 1;
                            worst = worst.max((g - t).abs());
                        }
                    }
                    // Within a thousandth of a flat face the pixel may fall either way.
                    (None, None) | (Some((_, true)), None) => {}
                    (want, got) => panic!("{shape}: pixel ({x}, {y}): {want:?} vs {got:?}"),
                }
            }
        }
        assert!(
            hits > 100 && checked > 100,
            "{shape}: {hits} hits, {checked} checked"
        );
        eprintln!("{shape}: {hits} hits, {checked} checked, worst depth error {worst:e}");
        // Depths to the polished roots' accuracy, relative to the scene (diameter ~3).
        assert!(worst < 1e-9, "{shape}: depth off by {worst:e}");
    }
}

fn facing() -> Camera {
    ihos_testkit::facing_the_shell()
}

#[test]
fn ihos_on_curved_cells_draws_the_exact_renderers_surface() {
    for shape in ["hex", "tet", "prism"] {
        let ds = shell(shape);
        let diameter = ds.diameter();
        let data = Arc::new(PreparedDataset::new(ds));
        let camera = facing();
        let size = 48;
        let reference =
            ihos_testkit::frame(ExactBackend, &data, ISO, &camera, size, DepthMode::Exact);
        for depth in [DepthMode::Quad, DepthMode::Exact] {
            let ihos = ihos_testkit::frame(CpuBackend, &data, ISO, &camera, size, depth);
            let m = metrics::compare(&ihos, &reference, diameter).unwrap();
            println!("{shape}, {depth:?}: {m}");
            assert!(m.covered > 800, "{shape}: {m}");
            // The curved-cells issue's bounds: 0.05 % holes and false hits, median depth
            // error 1e-9 of the diameter.
            assert!(
                m.holes <= 5e-4 && m.false_hits <= 5e-4,
                "{shape} {depth:?}: {m}"
            );
            assert!(m.depth_median <= 1e-9, "{shape} {depth:?}: {m}");
        }
    }
}

/// `backend`'s frame of `isos` with `params`, seen by [`facing`], and its report.
fn render<B: Backend>(
    backend: B,
    data: &Arc<PreparedDataset>,
    isos: &Isovalues,
    params: &Params,
    size: u32,
    depth: DepthMode,
) -> (Frame, RenderReport) {
    let mut s = RenderSession::new(backend, Arc::clone(data)).unwrap();
    s.render(isos, params, &facing(), (size, size), depth, &NoProgress)
        .unwrap()
}

/// The certified method on curved cells: the exact renderer's frame (no hole, no false hit,
/// depths within 1e-9 of the diameter) of two spheres in the shell, from iHOS's frame with
/// most of its hits verified rather than traced — also where sparse samples leave holes in
/// the outer sphere and show the inner one through them, hits that only the search of the
/// curved cells in front of them refuses.
#[test]
fn the_certified_method_draws_the_exact_frame_of_curved_cells() {
    let sparse = Params {
        n_s: 8,
        s_q: 0.3,
        coverage: Coverage::Fixed,
        ..Params::default()
    };
    let isos = Isovalues::new(vec![2.0, ISO]).unwrap();
    for shape in ["hex", "tet", "prism"] {
        let data = Arc::new(PreparedDataset::new(shell(shape)));
        let size = 32;
        let (reference, _) = render(
            ExactBackend,
            &data,
            &isos,
            &Params::default(),
            size,
            DepthMode::Exact,
        );
        for (name, params) in [("default", Params::default()), ("sparse", sparse)] {
            let (ihos, _) = render(CpuBackend, &data, &isos, &params, size, DepthMode::Quad);
            let (certified, report) = render(
                CertifiedBackend,
                &data,
                &isos,
                &params,
                size,
                DepthMode::Quad,
            );
            let behind = metrics::compare(&ihos, &reference, data.diameter()).unwrap();
            let m = metrics::compare(&certified, &reference, data.diameter()).unwrap();
            let traced = (report.phase2.work)
                .get(ihos_cpu::TRACED_EXACTLY.1)
                .expect("the certified method counts");
            println!("{shape} {name}: iHOS {behind}; certified {m}, {traced} traced exactly");
            assert!(m.holes == 0.0 && m.false_hits == 0.0, "{shape} {name}: {m}");
            assert!(m.depth_max <= 1e-9, "{shape} {name}: {m}");
            // Every pixel without a hit is traced; of the hits, most are verified.
            let failed = traced as usize - (ihos.depth.len() - ihos.hits());
            assert!(
                failed < ihos.hits() / 2,
                "{shape} {name}: {failed} of {} hits not verified",
                ihos.hits()
            );
        }
    }
}

/// The linearised baseline on curved cells: sub-cells mapped through the curved geometry, so
/// its depth error against the exact renderer shrinks with the sub-cells to far below what
/// the cells' affine fits would leave (printed: one sub-cell per cell, the corners' affine
/// map, leaves a median depth error of 4e-2 of the diameter, eight per axis 6e-4).
#[test]
fn the_linearised_baseline_follows_the_curved_geometry() {
    for shape in ["hex", "tet", "prism"] {
        let data = Arc::new(PreparedDataset::new(shell(shape)));
        let camera = facing();
        let reference =
            ihos_testkit::frame(ExactBackend, &data, ISO, &camera, 48, DepthMode::Exact);
        let errors: Vec<f64> = [1, 2, 4, 8]
            .into_iter()
            .map(|subdiv| {
                let f = ihos_testkit::frame(
                    LinearBackend { subdiv },
                    &data,
                    ISO,
                    &camera,
                    48,
                    DepthMode::Quad,
                );
                let m = metrics::compare(&f, &reference, data.diameter()).unwrap();
                println!("{shape} K = {subdiv}: {m}");
                m.depth_median
            })
            .collect();
        assert!(
            errors.windows(2).all(|w| w[1] < w[0]),
            "{shape}: {errors:?}"
        );
        assert!(errors[3] < 1e-3, "{shape}: {errors:?}");
    }
}

/// Every surface translucent: the layers of `backend`'s render, crossings `merge` apart.
fn layers<B: Backend>(
    backend: B,
    data: &Arc<PreparedDataset>,
    isos: &Isovalues,
    camera: &Camera,
    size: u32,
    merge: f64,
) -> ihos_core::Layers {
    let mut s = RenderSession::new(backend, Arc::clone(data)).unwrap();
    let size = (size, size);
    s.render_layers(
        isos,
        &Params::default(),
        camera,
        size,
        &vec![false; isos.values().len()],
        merge,
        &NoProgress,
    )
    .unwrap()
    .expect("the CPU backends draw layers")
    .0
}

/// Translucent layers of curved cells: every crossing along each ray, the exact renderer's
/// and iHOS's on the CPU, of two spheres in the shell — the nearer first, as the opaque
/// frame shows it, then the one behind.
#[test]
fn translucent_layers_of_curved_cells_are_the_crossings_front_to_back() {
    let data = Arc::new(PreparedDataset::new(shell("hex")));
    let camera = facing();
    let size = 32;
    let isos = Isovalues::new(vec![2.0, ISO]).unwrap();
    let mut exact = RenderSession::new(ExactBackend, Arc::clone(&data)).unwrap();
    let (reference, _) = exact
        .render(
            &isos,
            &Params::default(),
            &camera,
            (size, size),
            DepthMode::Exact,
            &NoProgress,
        )
        .unwrap();
    let merge = 1e-3 * data.diameter();
    let exact = layers(ExactBackend, &data, &isos, &camera, size, merge);
    let ihos = layers(CpuBackend, &data, &isos, &camera, size, merge);
    for (name, l) in [("exact", exact), ("ihos", ihos)] {
        let (mut pixels, mut both) = (0, 0);
        for i in 0..(size * size) as usize {
            let px = l.pixel(i);
            if !reference.hit(i) {
                continue;
            }
            pixels += 1;
            let first = px
                .first()
                .unwrap_or_else(|| panic!("{name}: no layer at {i}"));
            assert!(
                (first.t - reference.depth[i]).abs() <= 1e-6 * data.diameter()
                    && first.surface == reference.surface[i],
                "{name}: pixel {i}: {first:?} against the frame's {}",
                reference.depth[i]
            );
            assert!(
                px.windows(2).all(|w| w[0].t < w[1].t),
                "{name}: pixel {i} out of order"
            );
            // Behind the outer sphere (surface 1), the inner one (surface 0).
            both += usize::from(px.len() == 2 && px[0].surface == 1 && px[1].surface == 0);
        }
        println!("{name}: {both} of {pixels} pixels show both spheres");
        assert!(
            pixels > 100 && both > pixels / 4,
            "{name}: {both} of {pixels}"
        );
    }
}
