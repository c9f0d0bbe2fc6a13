//! The GPU backend against the CPU backend and the exact renderer, on the built-ins and the
//! shared files (lavapipe in CI): phase-1 samples, frames in both depth modes with the
//! default, an orthographic and a distant camera, and the shading of every hit.

use std::sync::Arc;

use ihos_core::policy::quad_axes;
use ihos_core::shade::{self, shade};
use ihos_core::vec3::dot;
use ihos_core::{
    Backend, Camera, DepthMode, Frame, Isovalues, NoProgress, Params, PreparedDataset, Projection,
    RenderSession, metrics, seed_spacing,
};
use ihos_cpu::{CpuBackend, ExactBackend};
use ihos_gpu::{GpuRenderer, Visibility};

const SIZE: u32 = 96;

/// Phase 1 on both backends, thinned as phase 2 draws it: projected sample counts within 0.5%,
/// kept counts within 2% and the share of shrunk quads within 2 points (f32 keys land on the
/// other side of a voxel boundary now and then), every GPU sample on the surface (f64 oracle,
/// within ε1 plus f32 rounding) and inside its cell, its quad the policy's, whole or shrunk.
#[test]
fn phase1_matches_the_cpu() {
    let Some(ctx) = crate::gpu_context() else {
        return;
    };
    let mut r = GpuRenderer::new(ctx);
    let params = Params::default();
    for (ds, iso) in ihos_testkit::scenes() {
        let prepared = Arc::new(PreparedDataset::new(ds.clone()));
        let isos = Isovalues::new(vec![iso]).unwrap();
        let (cpu, cpu_projected) =
            ihos_cpu::phase1::project_seeds_thinned(&prepared, &isos, &params, &NoProgress);
        let data = r.upload(&prepared).unwrap();
        let surfaces = r.phase1(&data, &isos, &params).unwrap();
        let gpu = r.read_samples(&data, &surfaces).unwrap();
        let gpu_projected = r.sample_count(&surfaces).unwrap();
        let (nc, ng) = (cpu.samples.len(), gpu.samples.len());
        let shrunk = |samples: &ihos_core::Samples| {
            let policy = |x: &ihos_core::Sample| {
                let cell = &ds.cells[x.cell as usize];
                let (_, g) = cell.poly.value_grad(cell.to_local.apply(x.position));
                let h = seed_spacing(cell.shape, params.n_s);
                quad_axes(&cell.to_world, g, params.s_q, h)
            };
            let len = |v: [f64; 3]| dot(v, v).sqrt();
            let n = samples
                .samples
                .iter()
                .filter(|x| len(x.half_axes[0]) < 0.8 * len(policy(x)[0]))
                .count();
            n as f64 / samples.samples.len() as f64
        };
        let (sc, sg) = (shrunk(&cpu), shrunk(&gpu));
        println!(
            "{}: seeds cpu {} gpu {}, projected cpu {cpu_projected} gpu {gpu_projected}, kept cpu {nc} gpu {ng}, shrunk cpu {sc:.3} gpu {sg:.3}",
            ds.source, cpu.seeds, gpu.seeds
        );
        assert_eq!(cpu.seeds, gpu.seeds, "{}", ds.source);
        assert!(nc > 100, "{}", ds.source);
        let near =
            |a: usize, b: usize, within: f64| (a as f64 - b as f64).abs() <= within * a as f64;
        assert!(
            near(cpu_projected, gpu_projected, 0.005),
            "{}: {cpu_projected} CPU samples, {gpu_projected} GPU samples",
            ds.source
        );
        assert!(
            near(nc, ng, 0.02),
            "{}: {nc} CPU samples kept, {ng} GPU samples",
            ds.source
        );
        assert!((sc - sg).abs() <= 0.02, "{}", ds.source);
        let range = ds.field_range[1] - ds.field_range[0];
        for s in &gpu.samples {
            let cell = &ds.cells[s.cell as usize];
            let local = cell.to_local.apply(s.position);
            let off = (cell.poly.value(local) - iso).abs() / range;
            assert!(
                off < 2e-3,
                "{}: sample {s:?} is {off:e} of the range off the surface",
                ds.source
            );
            assert!(
                cell.shape.contains(local, 1e-4),
                "{}: sample {s:?} outside its cell",
                ds.source
            );
            // The quad the CPU's policy gives a sample there (f64 gradient at the GPU's point).
            let (_, g) = cell.poly.value_grad(local);
            let h = seed_spacing(cell.shape, params.n_s);
            let want = quad_axes(&cell.to_world, g, params.s_q, h);
            let len = |v: [f64; 3]| dot(v, v).sqrt();
            // Directions are defined only where the cell stretches the plane unequally.
            let distinct = len(want[0]) > 1.01 * len(want[1]);
            // Thinning draws a quad whole or at THIN_DENSE_SCALE; a subdivided cell's seeds have
            // their leaf's spacing, at most the lattice's: both axes shrink by the same factor.
            let shrink = len(s.half_axes[0]) / len(want[0]);
            let dense = ihos_core::constants::THIN_DENSE_SCALE;
            assert!(
                if prepared.monotone()[s.cell as usize] {
                    (shrink - 1.0).abs() <= 1e-3 || (shrink - dense).abs() <= 1e-3 * dense
                } else {
                    shrink <= 1.0 + 1e-3
                },
                "{}: quad {shrink} times the lattice's",
                ds.source
            );
            for (&got, want) in s.half_axes.iter().zip(want) {
                let (g, w) = (len(got), shrink * len(want));
                assert!(
                    (g - w).abs() <= 1e-3 * w
                        && (!distinct || dot(got, want).abs() >= (1.0 - 1e-4) * g * w),
                    "{}: quad axis {got:?} on the GPU, {want:?} by the policy",
                    ds.source
                );
            }
            let n: f64 = s.normal.iter().map(|x| x * x).sum();
            assert!(
                (n - 1.0).abs() < 1e-5,
                "{}: normal {:?}",
                ds.source,
                s.normal
            );
        }
    }
}

/// One frame through a session, at the tests' size.
fn frame<B: Backend>(
    backend: B,
    data: &Arc<PreparedDataset>,
    iso: f64,
    camera: &Camera,
    depth: DepthMode,
) -> Frame {
    ihos_testkit::frame(backend, data, iso, camera, SIZE, depth)
}

/// The frames of `views` (camera and depth mode) from one session of `backend`, at the tests'
/// size: phase 1 once, every frame from its surfaces.
fn frames<B: Backend>(
    backend: B,
    data: &Arc<PreparedDataset>,
    iso: f64,
    views: &[(Camera, DepthMode)],
) -> Vec<Frame> {
    let isos = Isovalues::new(vec![iso]).unwrap();
    let mut session = RenderSession::new(backend, Arc::clone(data)).unwrap();
    let params = Params::default();
    views
        .iter()
        .map(|(camera, depth)| {
            let size = (SIZE, SIZE);
            let r = session.render(&isos, &params, camera, size, *depth, &NoProgress);
            r.unwrap_or_else(|e| panic!("{e}")).0
        })
        .collect()
}

/// The cameras every scene is seen with: the default framing, an orthographic view of the
/// same, and the framing seen from 50 times as far with a field of view 50 times narrower.
fn cameras(data: &PreparedDataset) -> Vec<(&'static str, Camera)> {
    let framing = Camera::framing(data.bounds());
    let mut ortho = framing;
    ortho.projection = Projection::Orthographic {
        height: 1.1 * data.diameter(),
    };
    let mut distant = framing;
    distant.eye =
        [0, 1, 2].map(|a| framing.target[a] + 50.0 * (framing.eye[a] - framing.target[a]));
    distant.projection = Projection::Perspective {
        fov_y: 2.0 * ((15.0f64).to_radians().tan() / 50.0).atan().to_degrees(),
    };
    vec![
        ("framing", framing),
        ("orthographic", ortho),
        ("distant", distant),
    ]
}

/// The largest channel difference between the GPU's colour of each hit of `gpu` and
/// `ihos_core::shade` of the same normal and view ray.
fn worst_shading(gpu: &Frame, camera: &Camera) -> u8 {
    let mut worst = 0;
    for i in (0..gpu.depth.len()).filter(|&i| gpu.hit(i)) {
        let (x, y) = (i as u32 % SIZE, i as u32 / SIZE);
        let dir = camera.ray(x, y, SIZE, SIZE).dir;
        let n = gpu.normal[i].map(f64::from);
        let base = shade::palette_color(usize::from(gpu.surface[i]));
        let cpu = shade(base, n, dir);
        for (a, b) in cpu.iter().zip(gpu.color[i]) {
            worst = worst.max(a.abs_diff(b));
        }
    }
    worst
}

/// Frames of both backends in both depth modes for every camera: hit masks agree on ≥ 99% of
/// the pixels, median depths to 1e-6 of the diameter (f32 against f64) and median normals to
/// 0.1°; against the exact renderer both meet the accuracy bounds (the depth median 1e-8 on
/// the CPU, 1e-6 on the GPU's f32; for the distant camera 1e-5, f32's resolution of a
/// distance 100 diameters long); and the GPU shades every hit as `ihos_core::shade` shades
/// its normal, within one 8-bit level (the palette and the shading constants are shared) —
/// refining every fragment the depth test passes and by the walk (`Visibility`). One session
/// per backend and scene: phase 1 once for every camera and depth mode.
#[test]
fn frames_match_the_cpu_and_the_exact_renderer() {
    let Some(ctx) = crate::gpu_context() else {
        return;
    };
    let mut gpu_backend = GpuRenderer::new(ctx);
    for (ds, iso) in ihos_testkit::scenes() {
        let data = Arc::new(PreparedDataset::new(ds));
        let name = &data.dataset().source;
        let cameras = cameras(&data);
        let exact_views: Vec<_> = cameras
            .iter()
            .map(|&(_, c)| (c, DepthMode::Exact))
            .collect();
        let views: Vec<_> = cameras
            .iter()
            .flat_map(|&(_, c)| [(c, DepthMode::Quad), (c, DepthMode::Exact)])
            .collect();
        let references = frames(ExactBackend, &data, iso, &exact_views);
        let cpu_frames = frames(CpuBackend, &data, iso, &views);
        // Both ways of choosing the fragments to refine: every one the depth test passes,
        // and the CPU's walk — the framing camera in both depth modes and the orthographic one
        // with quad depth (the walk's passes cost lavapipe several times the single pass).
        for (visibility, seen) in [(Visibility::Every, 6), (Visibility::Walk { rounds: 4 }, 3)] {
            gpu_backend.set_visibility(visibility);
            let gpu_frames = frames(&mut gpu_backend, &data, iso, &views[..seen]);
            let name = format!("{name} ({visibility})");
            for (k, ((gpu, cpu), (camera, depth))) in
                gpu_frames.iter().zip(&cpu_frames).zip(&views).enumerate()
            {
                let (view, reference) = (cameras[k / 2].0, &references[k / 2]);
                let f32_depth = if view == "distant" { 1e-5 } else { 1e-6 };
                let m = metrics::compare(gpu, cpu, data.diameter()).unwrap();
                println!("{name} {view} {depth:?}: GPU vs CPU {m}");
                assert!(
                    m.holes + m.false_hits <= 0.01,
                    "{name} {view} {depth:?}: {m}"
                );
                assert!(m.depth_median < f32_depth, "{name} {view} {depth:?}: {m}");
                assert!(m.normal_median_deg < 0.1, "{name} {view} {depth:?}: {m}");
                let worst = worst_shading(gpu, camera);
                assert!(
                    worst <= 1,
                    "{name} {view} {depth:?}: shading {worst} levels off"
                );
                for (which, f, depth_bound) in [("GPU", gpu, f32_depth), ("CPU", cpu, 1e-8)] {
                    let e = metrics::compare(f, reference, data.diameter()).unwrap();
                    println!("{name} {view} {depth:?}: {which} vs exact {e}");
                    let tag = format!("{name} {view} {depth:?} {which}");
                    assert!(e.covered > 500, "{tag}");
                    assert!(e.holes < 0.005 && e.false_hits < 0.005, "{tag}: {e}");
                    assert!(
                        e.depth_median < depth_bound && e.depth_p99 < 1e-3,
                        "{tag}: {e}"
                    );
                    assert!(
                        e.normal_median_deg < 0.5 && e.normal_p99_deg < 2.0,
                        "{tag}: {e}"
                    );
                }
            }
        }
    }
}

/// The size of [`the_gpu_errs_no_more_than_the_cpu`]'s frames: large enough that `dg-flow`'s
/// grazing rays number in the thousands.
const ERRS_SIZE: u32 = 384;

/// The pixels each of the GPU's error counts may exceed the CPU's by in
/// [`the_gpu_errs_no_more_than_the_cpu`].
const ERRS_SLACK: f64 = 2.0;

/// Against the exact renderer, the GPU's frames of `dg-flow` (at its mid-range isovalue, as
/// `ihos render` draws it) have as few holes, false hits and wrong-sheet pixels as the CPU's,
/// to [`ERRS_SLACK`] pixels each (f32 cannot always tell whether a ray that grazes the surface
/// meets it), in both depth modes (refining every fragment the depth test passes: the walk
/// refines by the same function, and `frames_match_the_cpu_and_the_exact_renderer` checks
/// its frames against the CPU's). Where the field
/// lies within its f32 rounding of the isovalue but the Newton step is long (a grazing ray,
/// the quad's point near the surface but not on the ray's crossing), the refinement takes the
/// point only where a bracket of twice that step proves a crossing: taken as converged, as
/// before, such points put 2.3 times the CPU's wrong-sheet pixels into this frame (14 against 6).
#[test]
fn the_gpu_errs_no_more_than_the_cpu() {
    let Some(ctx) = crate::gpu_context() else {
        return;
    };
    let mut gpu = GpuRenderer::new(ctx);
    let data = Arc::new(PreparedDataset::new(
        ihos_mesh::builtin::builtin("dg-flow").expect("a built-in"),
    ));
    let [f0, f1] = data.dataset().field_range;
    let iso = 0.5 * (f0 + f1);
    let camera = Camera::framing(data.bounds());
    let reference = ihos_testkit::frame(
        ExactBackend,
        &data,
        iso,
        &camera,
        ERRS_SIZE,
        DepthMode::Exact,
    );
    let errs = |f: &Frame| metrics::compare(f, &reference, data.diameter()).unwrap();
    for depth in [DepthMode::Quad, DepthMode::Exact] {
        let c = errs(&ihos_testkit::frame(
            CpuBackend, &data, iso, &camera, ERRS_SIZE, depth,
        ));
        let g = errs(&ihos_testkit::frame(
            &mut gpu, &data, iso, &camera, ERRS_SIZE, depth,
        ));
        println!("dg-flow {depth:?}: GPU {g}; CPU {c}");
        let pixels = |x: f64| x * g.covered as f64;
        for (what, on_gpu, on_cpu) in [
            ("holes", g.holes, c.holes),
            ("false hits", g.false_hits, c.false_hits),
            ("wrong sheet", g.wrong_sheet, c.wrong_sheet),
        ] {
            assert!(
                pixels(on_gpu) <= pixels(on_cpu) + ERRS_SLACK,
                "dg-flow {depth:?}: {what} on the GPU {}, on the CPU {}",
                pixels(on_gpu),
                pixels(on_cpu)
            );
        }
    }
}

/// FTLE on the GPU: the quads its phase 1 keeps have the CPU's total area (the scales are the
/// core's, the samples the GPU's own: within 1%), and its frames at quads a third of the seed
/// spacing have fewer pixels wrong — holes or the wrong sheet shown, where quads too small
/// leave a sheet uncovered that the mending cannot reach from its neighbours — than without.
#[test]
fn ftle_sizes_the_gpus_quads_as_the_cpus() {
    let Some(ctx) = crate::gpu_context() else {
        return;
    };
    let mut r = GpuRenderer::new(ctx);
    let area = |s: &ihos_core::Samples| -> f64 {
        let len = |v: [f64; 3]| dot(v, v).sqrt();
        s.samples
            .iter()
            .map(|x| len(x.half_axes[0]) * len(x.half_axes[1]))
            .sum()
    };
    for (ds, iso) in ihos_testkit::scenes().into_iter().take(2) {
        let data = Arc::new(PreparedDataset::new(ds));
        let name = data.dataset().source.clone();
        let isos = Isovalues::new(vec![iso]).unwrap();
        let params = |ftle| Params {
            n_s: 216,
            s_q: 0.3,
            coverage: ihos_core::Coverage::Fixed,
            ftle,
            ..Params::default()
        };
        let (cpu, _) =
            ihos_cpu::phase1::project_seeds_thinned(&data, &isos, &params(true), &NoProgress);
        let uploaded = r.upload(&data).unwrap();
        let surfaces = r.phase1(&uploaded, &isos, &params(true)).unwrap();
        let gpu = r.read_samples(&uploaded, &surfaces).unwrap();
        let (a_cpu, a_gpu) = (area(&cpu), area(&gpu));
        println!("{name}: FTLE quad area CPU {a_cpu:.4e}, GPU {a_gpu:.4e}");
        assert!((a_cpu - a_gpu).abs() <= 0.01 * a_cpu, "{name}");
        let camera = Camera::framing(data.bounds());
        let reference = frame(ExactBackend, &data, iso, &camera, DepthMode::Exact);
        let [without, with] = [false, true].map(|ftle| {
            let (f, _) = ihos_testkit::frame_with(
                &mut r,
                &data,
                iso,
                &camera,
                SIZE,
                DepthMode::Quad,
                &params(ftle),
            );
            metrics::compare(&f, &reference, data.diameter()).unwrap()
        });
        println!("{name}: GPU {without} → with FTLE {with}");
        let wrong = |m: &metrics::Metrics| m.holes + m.wrong_sheet;
        assert!(wrong(&without) > 0.01, "{name}: {without}");
        assert!(wrong(&with) < 0.8 * wrong(&without), "{name}: {with}");
    }
}

/// One quad-depth frame of `iso` with `params`, at the tests' size.
fn frame_with<B: Backend>(
    backend: B,
    data: &Arc<PreparedDataset>,
    iso: f64,
    camera: &Camera,
    params: &Params,
) -> Frame {
    ihos_testkit::frame_with(backend, data, iso, camera, SIZE, DepthMode::Quad, params).0
}

/// The walk's targets and state (96 bytes a pixel) are made by the walk's first frame, not
/// with the frame's targets (76 bytes a pixel): on a device that holds 86 bytes a pixel of a
/// 512² frame in one allocation, every fragment refined draws the frame, and the walk fails in
/// one line naming its state.
#[test]
fn only_the_walk_makes_the_walks_state() {
    let Some(ctx) = crate::gpu_context() else {
        return;
    };
    let size = 512;
    ctx.limit_allocations(86 * u64::from(size * size));
    let mut gpu = GpuRenderer::new(ctx);
    let data = Arc::new(PreparedDataset::new(
        ihos_mesh::builtin::builtin("tangle").expect("a built-in"),
    ));
    let isos = Isovalues::new(vec![0.0]).unwrap();
    let camera = Camera::framing(data.bounds());
    let mut session = RenderSession::new(&mut gpu, Arc::clone(&data)).unwrap();
    let mut render = |visibility| {
        session.backend_mut().set_visibility(visibility);
        let (w, h) = (size, size);
        session
            .render(
                &isos,
                &Params::default(),
                &camera,
                (w, h),
                DepthMode::Quad,
                &NoProgress,
            )
            .map(|(frame, _)| frame)
    };
    let every = render(Visibility::Every).unwrap_or_else(|e| panic!("{e}"));
    assert!(every.depth.iter().any(|d| d.is_finite()));
    let walk = render(Visibility::Walk { rounds: 4 })
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(
        walk.contains("the walk's state for a 512x512 frame") && !walk.contains('\n'),
        "{walk}"
    );
}

/// The GPU's work on a frame counted as the CPU counts its own (`ihos_cpu::phase2::Stats`):
/// its fragments — quads trimmed to their cells as the CPU trims them — are the CPU's within
/// 3% (refining every fragment the depth test passes, its fragments are those it refines); by
/// the walk, which refines a pixel's fragments in the CPU's order only until the pixel is
/// decided, as many as the CPU within [`REFINED_OFF`], and less than a third of refining every
/// fragment. Nothing is counted unasked.
#[test]
fn the_gpu_does_the_cpus_work_by_the_walk() {
    let Some(ctx) = crate::gpu_context() else {
        return;
    };
    let mut r = GpuRenderer::new(ctx);
    let params = Params::default();
    let (size, depth) = ((SIZE, SIZE), DepthMode::Quad);
    // dg-flow's seven kinds of cell would compile seven counting pipelines more.
    let scenes = ihos_testkit::scenes()
        .into_iter()
        .filter(|(ds, _)| ds.source != "builtin:dg-flow");
    for (ds, iso) in scenes {
        let data = Arc::new(PreparedDataset::new(ds));
        let name = data.dataset().source.clone();
        let isos = Isovalues::new(vec![iso]).unwrap();
        let camera = Camera::framing(data.bounds());
        let mut cpu = RenderSession::new(CpuBackend, Arc::clone(&data)).unwrap();
        let (_, report) = cpu
            .render(&isos, &params, &camera, size, depth, &NoProgress)
            .unwrap();
        let work = |unit| report.phase2.work.get(unit).unwrap() as f64;
        let (fragments, refined) = (work("fragments"), work("refined"));
        let uploaded = r.upload(&data).unwrap();
        let surfaces = r.phase1(&uploaded, &isos, &params).unwrap();
        let mut counted = |visibility| {
            r.set_visibility(visibility);
            r.set_count_refined(false);
            let (_, plain) = r
                .render(&uploaded, &surfaces, &camera, size, &params, depth)
                .unwrap();
            assert_eq!(plain.refined, None, "{name}: counted unasked");
            r.set_count_refined(true);
            let (_, info) = r
                .render(&uploaded, &surfaces, &camera, size, &params, depth)
                .unwrap();
            // The CPU counts its mending's refinements among its own.
            let mended = info.mended.as_ref().map_or(0, |m| m.refined);
            (
                info.fragments.unwrap() as f64,
                (info.refined.unwrap() + mended) as f64,
            )
        };
        let (every_fragments, every) = counted(Visibility::Every);
        let (walk_fragments, walk) = counted(Visibility::Walk { rounds: 4 });
        println!(
            "{name}: CPU {fragments} fragments, {refined} refined; GPU {every_fragments} / \
             {walk_fragments} fragments, {every} / {walk} refined (every fragment / the walk)"
        );
        let off = |a: f64, b: f64| (a - b).abs() / b;
        for f in [every_fragments, walk_fragments] {
            assert!(off(f, fragments) <= 0.03, "{name}: {f} against {fragments}");
        }
        assert!(
            off(walk, refined) <= REFINED_OFF,
            "{name}: {walk} against {refined}"
        );
        assert!(
            walk * 3.0 < every,
            "{name}: the walk refined {walk} of {every}"
        );
    }
}

/// How far the walk's refinements may lie from the CPU's
/// ([`the_gpu_does_the_cpus_work_by_the_walk`]): the bound (0.8–4.4% measured at 96²
/// on 2026-12-25; 2–6% at 1024² on the benchmark scenes, docs/performance.md).
const REFINED_OFF: f64 = 0.10;

/// The GPU mends its frames from each pixel's neighbours as the CPU does (`ihos_core::mend`):
/// with quads a third of the seed spacing, which leave holes between them, it fills holes and
/// brings sheets behind forward, in both depth modes. Every pixel it mended shows a root of
/// its cell's polynomial (the f64 evaluator) on the pixel's ray, inside the cell, and nearly
/// all of them the crossing the exact renderer finds there (depth within f32's 1e-5 of the
/// diameter; the others a sheet behind the nearest, in discontinuous data where the
/// neighbour's cell is not the front one); the counts are its pixels', and a mended pixel is
/// drawn by its cell's pipeline.
#[test]
fn the_gpu_mends_its_frames_with_the_exact_renderers_roots() {
    let Some(ctx) = crate::gpu_context() else {
        return;
    };
    let mut r = GpuRenderer::new(ctx);
    let params = Params {
        s_q: 0.3,
        ..Params::default()
    };
    let (mut mended, mut exactly) = (0, 0);
    let mut filled = 0;
    for (ds, iso) in ihos_testkit::scenes().into_iter().take(3) {
        let data = Arc::new(PreparedDataset::new(ds));
        let name = data.dataset().source.clone();
        let cells = &data.dataset().cells;
        let range = data.dataset().field_range[1] - data.dataset().field_range[0];
        let isos = Isovalues::new(vec![iso]).unwrap();
        let camera = Camera::framing(data.bounds());
        let exact = frame(ExactBackend, &data, iso, &camera, DepthMode::Exact);
        let uploaded = r.upload(&data).unwrap();
        let surfaces = r.phase1(&uploaded, &isos, &params).unwrap();
        for depth in [DepthMode::Quad, DepthMode::Exact] {
            let (gpu, info) = r
                .render(&uploaded, &surfaces, &camera, (SIZE, SIZE), &params, depth)
                .unwrap();
            let m = info.mended.expect("a frame is mended");
            println!(
                "{name} {depth:?}: {} refined, {} holes filled, {} brought forward",
                m.refined, m.filled, m.nearer
            );
            assert_eq!(m.pixels.len() as u64, m.filled + m.nearer, "{name}");
            assert!(m.refined >= m.filled + m.nearer, "{name}");
            filled += m.filled;
            for &i in &m.pixels {
                let i = i as usize;
                let tag = format!("{name} {depth:?}: pixel {i}");
                let ray = camera.ray(i as u32 % SIZE, i as u32 / SIZE, SIZE, SIZE);
                let cell = &cells[gpu.cell[i] as usize];
                let local = cell
                    .local(ihos_core::vec3::add_scaled(
                        ray.origin,
                        gpu.depth[i],
                        ray.dir,
                    ))
                    .unwrap_or_else(|| panic!("{tag}: no local point"));
                let off = (cell.poly.value(local) - iso).abs() / range;
                assert!(off < 2e-3, "{tag}: {off:e} of the range off the isovalue");
                assert!(cell.shape.contains(local, 1e-4), "{tag}: outside its cell");
                assert_ne!(info.drawn_by[i], 0, "{tag}");
                mended += 1;
                let same =
                    exact.hit(i) && (gpu.depth[i] - exact.depth[i]).abs() <= 1e-5 * data.diameter();
                exactly += usize::from(same);
            }
        }
    }
    println!("{exactly} of {mended} mended pixels at the exact renderer's depth");
    assert!(filled > 10, "{filled} holes filled");
    assert!(
        exactly as f64 >= 0.9 * mended as f64,
        "{exactly} of {mended}"
    );
}

/// Clip planes on the GPU: the clip-test pipelines are created only for a render with planes
/// (`Stage::Phase2 { clipped }`), every hit lies on the kept side (within f32 rounding), and
/// the frame matches the exact renderer cut by the same plane.
#[test]
fn clip_planes_cut_the_gpus_frame_as_the_exact_renderers() {
    use ihos_core::vec3::add_scaled;
    use ihos_core::{ClipPlanes, Plane};
    use ihos_gpu::Stage;
    let Some(ctx) = crate::gpu_context() else {
        return;
    };
    let mut gpu = GpuRenderer::new(ctx);
    let clipped_pipelines = |g: &GpuRenderer| {
        let clipped =
            |k: &&ihos_gpu::PipelineKey| matches!(k.stage, Stage::Phase2 { clipped: true, .. });
        g.pipelines().iter().filter(clipped).count()
    };
    for (ds, iso) in ihos_testkit::scenes().into_iter().take(3) {
        let data = Arc::new(PreparedDataset::new(ds));
        let name = data.dataset().source.clone();
        let [lo, hi] = data.bounds();
        let clip = ClipPlanes::new(&[Plane {
            point: [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a])),
            normal: [0.3, -1.0, 0.5],
        }])
        .unwrap();
        let camera = Camera::framing(data.bounds());
        let cut = Params {
            clip,
            ..Params::default()
        };
        frame_with(&mut gpu, &data, iso, &camera, &Params::default());
        assert_eq!(
            clipped_pipelines(&gpu),
            0,
            "{name}: no planes, no clip pipelines"
        );
        let frame = frame_with(&mut gpu, &data, iso, &camera, &cut);
        assert!(clipped_pipelines(&gpu) > 0, "{name}");
        let exact = frame_with(ExactBackend, &data, iso, &camera, &cut);
        let d = data.diameter();
        for i in (0..frame.depth.len()).filter(|&i| frame.hit(i)) {
            let ray = camera.ray(i as u32 % SIZE, i as u32 / SIZE, SIZE, SIZE);
            let m = clip.margin(add_scaled(ray.origin, frame.depth[i], ray.dir));
            assert!(m >= -1e-5 * d, "{name}: pixel {i} is {m} beyond the plane");
        }
        let m = metrics::compare(&frame, &exact, d).unwrap();
        println!("{name} clipped: GPU vs exact {m}");
        assert!(m.covered > 300, "{name}: {m}");
        assert!(m.holes < 0.01 && m.false_hits < 0.01, "{name}: {m}");
        assert!(m.depth_median < 1e-6, "{name}: {m}");
        // Later renders of this renderer reuse the clip pipelines: count them per scene.
        gpu = GpuRenderer::new(crate::gpu_context().unwrap());
    }
}

/// Depth peeling on the GPU against the CPU's layers: a translucent surface over an opaque
/// one, the same crossings per pixel (count and depth) on almost every pixel.
#[test]
fn the_gpus_peeled_layers_are_the_cpus() {
    let Some(ctx) = crate::gpu_context() else {
        return;
    };
    let mut gpu = GpuRenderer::new(ctx);
    let data = Arc::new(PreparedDataset::new(
        ihos_mesh::builtin::builtin("dg-flow").unwrap(),
    ));
    let camera = Camera::framing(data.bounds());
    let isos = Isovalues::new(vec![1.1, 0.9]).unwrap();
    let (opaque, merge) = ([false, true], 1e-3 * data.diameter());
    let params = Params::default();
    let peels = |g: &GpuRenderer| {
        let peel = |k: &&ihos_gpu::PipelineKey| matches!(k.stage, ihos_gpu::Stage::Peel { .. });
        g.pipelines().iter().filter(peel).count()
    };
    ihos_testkit::frame_with(
        &mut gpu,
        &data,
        0.9,
        &camera,
        SIZE,
        DepthMode::Quad,
        &params,
    );
    assert_eq!(peels(&gpu), 0, "an opaque render creates no peel pipeline");
    let mut layers = Vec::new();
    for backend in [true, false] {
        let size = (SIZE, SIZE);
        let got = if backend {
            let mut s = RenderSession::new(&mut gpu, Arc::clone(&data)).unwrap();
            s.render_layers(&isos, &params, &camera, size, &opaque, merge, &NoProgress)
        } else {
            let mut s = RenderSession::new(CpuBackend, Arc::clone(&data)).unwrap();
            s.render_layers(&isos, &params, &camera, size, &opaque, merge, &NoProgress)
        };
        layers.push(got.unwrap().expect("both backends draw layers").0);
    }
    assert!(peels(&gpu) > 0);
    let (g, c) = (&layers[0], &layers[1]);
    let n = (SIZE * SIZE) as usize;
    let d = data.diameter();
    let mut differ = 0;
    let mut deep = 0;
    for i in 0..n {
        let (a, b) = (g.pixel(i), c.pixel(i));
        deep += usize::from(b.len() > 1);
        let same = a.len() == b.len()
            && a.iter()
                .zip(b)
                .all(|(x, y)| x.surface == y.surface && (x.t - y.t).abs() < 1e-4 * d);
        differ += usize::from(!same);
    }
    println!("{differ} of {n} pixels differ, {deep} with more than one layer");
    assert!(deep > 500, "{deep}");
    assert!(differ <= n / 50, "{differ} of {n} pixels differ");
}
