//! Pipeline selection and chunking (lavapipe in CI).

use ihos_gpu::{GpuRenderer, PipelineKey, Stage, Targets, pipeline_code};
use ihos_mesh::{Dataset, builtin};

fn prepared(ds: &Dataset) -> std::sync::Arc<PreparedDataset> {
    std::sync::Arc::new(PreparedDataset::new(ds.clone()))
}
use ihos_core::policy::f32_basis;
use ihos_core::{Camera, DepthMode, Isovalues, Params, PreparedDataset};

/// dg-flow without its degree-4 and degree-6 cells: hexahedra, tetrahedra and wedges of
/// degrees 3 and 5.
fn degrees_3_and_5() -> Dataset {
    let mut ds = builtin::builtin("dg-flow").unwrap();
    ds.cells.retain(|c| matches!(c.poly.degree(), 3 | 5));
    ds
}

#[test]
fn only_the_pipelines_of_the_data_are_created_and_each_cell_is_drawn_by_its_own() {
    let Some(ctx) = crate::gpu_context() else {
        return;
    };
    let ds = degrees_3_and_5();
    let mut r = GpuRenderer::new(ctx);
    let prep = prepared(&ds);
    let data = r.upload(&prep).unwrap();
    let kinds = data.kinds();
    println!("kinds: {kinds:?}");
    assert!(
        kinds.len() >= 4,
        "a mixed-shape, mixed-degree dataset: {kinds:?}"
    );
    assert!(kinds.iter().all(|&(_, d, _)| d == 3 || d == 5));
    assert!(r.pipelines().is_empty(), "uploading creates no pipeline");
    // Isovalues across the range, so that every kind has cells crossing one.
    let [lo, hi] = ds.field_range;
    let isos: Vec<f64> = (1..8)
        .map(|k| lo + (hi - lo) * f64::from(k) / 8.0)
        .collect();
    let params = Params::preset("fast").unwrap();
    let surfaces = r
        .phase1(&data, &Isovalues::new(isos).unwrap(), &params)
        .unwrap();
    let camera = Camera::framing(ds.bounds());
    let (frame, info) = r
        .render(
            &data,
            &surfaces,
            &camera,
            (96, 96),
            &params,
            DepthMode::Quad,
        )
        .unwrap();
    let mut created: Vec<PipelineKey> = r.pipelines().to_vec();
    let mut expected: Vec<PipelineKey> = Vec::new();
    for &(family, degree, basis) in &kinds {
        for stage in [
            Stage::Phase1,
            Stage::Phase2 {
                exact_depth: false,
                clipped: false,
                colored: false,
                counted: false,
                targets: Targets::Frame,
            },
            // The mending's refinements: silhouettes of every kind's cells have holes beside
            // their hits.
            Stage::Mend { clipped: false },
        ] {
            expected.push(PipelineKey {
                family,
                degree,
                basis,
                geometry: None,
                stage,
            });
        }
    }
    let order = |k: &PipelineKey| (k.family, k.degree, k.basis, k.stage == Stage::Phase1);
    created.sort_by_key(order);
    expected.sort_by_key(order);
    assert_eq!(created, expected);
    assert!(
        !created.iter().any(|k| k.degree == 4),
        "no degree-4 pipeline"
    );
    // Every hit pixel was drawn by the pipeline of its cell's (family, degree).
    let mut drawn = std::collections::BTreeSet::new();
    for i in 0..frame.depth.len() {
        if !frame.hit(i) {
            assert_eq!(info.drawn_by[i], 0);
            continue;
        }
        let cell = frame.cell[i] as usize;
        let c = &ds.cells[cell];
        let basis = f32_basis(prep.conditioning()[cell]);
        let geometry = c.curved.as_ref().map(|m| m.order());
        let own = pipeline_code(c.poly.family(), c.poly.degree(), basis, geometry);
        assert_eq!(info.drawn_by[i], own, "pixel {i}, cell {}", frame.cell[i]);
        drawn.insert(own);
    }
    assert_eq!(drawn.len(), kinds.len(), "every kind shows in the frame");
    // Rendering again, and the other depth mode, reuse or add only phase-2 pipelines.
    let before = r.pipelines().len();
    r.render(
        &data,
        &surfaces,
        &camera,
        (96, 96),
        &params,
        DepthMode::Quad,
    )
    .unwrap();
    assert_eq!(r.pipelines().len(), before);
    r.render(
        &data,
        &surfaces,
        &camera,
        (96, 96),
        &params,
        DepthMode::Exact,
    )
    .unwrap();
    assert_eq!(r.pipelines().len(), before + kinds.len());
}

#[test]
fn a_dataset_split_into_chunks_renders_the_frame_of_one_chunk() {
    let Some(ctx) = crate::gpu_context() else {
        return;
    };
    let ds = builtin::builtin("dg-flow").unwrap();
    // 64 seeds per cell: 2 KiB of samples per cell, so that small bindings still hold one. The
    // lattice alone: a subdivided cell's seed list longer than a binding goes in pieces, and
    // each piece's samples are thinned apart (a few more kept), so only there would the
    // samples differ.
    let params = Params {
        n_s: 64,
        coverage: ihos_core::Coverage::Fixed,
        ..Params::default()
    };
    let iso = 0.9;
    let camera = Camera::framing(ds.bounds());
    let render = |r: &mut GpuRenderer| {
        let data = r.upload(&prepared(&ds)).unwrap();
        let surfaces = r
            .phase1(&data, &Isovalues::new(vec![iso]).unwrap(), &params)
            .unwrap();
        let samples = r.read_samples(&data, &surfaces).unwrap();
        let (frame, _) = r
            .render(
                &data,
                &surfaces,
                &camera,
                (128, 128),
                &params,
                DepthMode::Exact,
            )
            .unwrap();
        (data.chunk_count(), surfaces.batch_count(), samples, frame)
    };
    let (one, one_batches, one_samples, one_frame) = render(&mut GpuRenderer::new(ctx.clone()));
    // 8 KiB bindings: a few cells per chunk, four sample segments per batch.
    let mut small = GpuRenderer::new(ctx).with_binding_limit(8 << 10);
    let (many, many_batches, many_samples, many_frame) = render(&mut small);
    println!("chunks {one} → {many}, batches {one_batches} → {many_batches}");
    assert_eq!(one, 1);
    assert!(many > 3, "{many} chunks");
    assert!(many_batches > one_batches);
    // The same samples (in another order) and the same frame.
    let key = |s: &ihos_core::Sample| {
        (
            s.cell,
            s.position.map(f64::to_bits),
            s.normal.map(f64::to_bits),
        )
    };
    let mut a: Vec<_> = one_samples.samples.iter().map(key).collect();
    let mut b: Vec<_> = many_samples.samples.iter().map(key).collect();
    a.sort_unstable();
    b.sort_unstable();
    assert_eq!(a, b);
    // Splitting changes the draw order, so where several fragments reach the same depth-buffer
    // value a different one may win: the same surface point to f32 rounding (seeds on the faces
    // that cells share give both cells' quads there: 1.1% of the hits on tangle).
    let n = one_frame.depth.len();
    let masks = (0..n)
        .filter(|&i| one_frame.hit(i) != many_frame.hit(i))
        .count();
    let differ: Vec<usize> = (0..n)
        .filter(|&i| one_frame.depth[i].to_bits() != many_frame.depth[i].to_bits())
        .collect();
    println!(
        "{masks} hit-mask and {} depth differences of {} hits",
        differ.len(),
        one_frame.hits()
    );
    assert!(one_frame.hits() > 1000);
    assert_eq!(masks, 0);
    assert!(
        differ.len() * 50 <= one_frame.hits(),
        "{} pixels differ",
        differ.len()
    );
    for &i in &differ {
        let dd = (one_frame.depth[i] - many_frame.depth[i]).abs() / ds.diameter();
        let dot: f32 = (0..3)
            .map(|k| one_frame.normal[i][k] * many_frame.normal[i][k])
            .sum();
        assert!(
            dd < 1e-6 && dot > 0.9999,
            "pixel {i}: depth {dd:e}, normal cosine {dot}"
        );
    }
}

#[test]
fn a_binding_smaller_than_a_cell_is_a_clear_error() {
    let Some(ctx) = crate::gpu_context() else {
        return;
    };
    let ds = builtin::builtin("tangle").unwrap();
    let r = GpuRenderer::new(ctx).with_binding_limit(256);
    let err = r
        .upload(&prepared(&ds))
        .err()
        .expect("an error")
        .to_string();
    assert!(err.contains("cell 0") && err.contains("256 bytes"), "{err}");
    // Through a render session the GPU's error is kept whole, as the source.
    let r = GpuRenderer::new(crate::gpu_context().unwrap()).with_binding_limit(256);
    let err = ihos_core::RenderSession::new(r, prepared(&ds))
        .err()
        .expect("an error");
    let ihos_core::CoreError::Backend { source, .. } = &err else {
        panic!("{err}");
    };
    assert!(
        source.downcast_ref::<ihos_gpu::GpuError>().is_some(),
        "{err}"
    );
    assert!(std::error::Error::source(&err).is_some());
}

#[test]
fn a_frame_beyond_the_device_is_a_clear_error() {
    let Some(ctx) = crate::gpu_context() else {
        return;
    };
    let max = ctx.device.limits().max_texture_dimension_2d;
    let ds = builtin::builtin("tangle").unwrap();
    let mut r = GpuRenderer::new(ctx);
    let params = Params::preset("fast").unwrap();
    let data = r.upload(&prepared(&ds)).unwrap();
    let surfaces = r
        .phase1(&data, &Isovalues::new(vec![0.0]).unwrap(), &params)
        .unwrap();
    let camera = Camera::framing(ds.bounds());
    let err = r
        .render(
            &data,
            &surfaces,
            &camera,
            (max + 1, 8),
            &params,
            DepthMode::Quad,
        )
        .map(|_| ())
        .expect_err("an error")
        .to_string();
    assert!(
        err.contains(&format!("{}x8", max + 1)) && err.contains(&format!("1..={max}")),
        "{err}"
    );
}

#[test]
fn surfaces_of_one_dataset_are_refused_with_another() {
    let Some(ctx) = crate::gpu_context() else {
        return;
    };
    let mut r = GpuRenderer::new(ctx);
    let tangle = builtin::builtin("tangle").unwrap();
    // The same cells prepared twice are two datasets: identity, not contents, decides.
    let (a, b) = (prepared(&tangle), prepared(&tangle));
    let (da, db) = (r.upload(&a).unwrap(), r.upload(&b).unwrap());
    let params = Params::preset("fast").unwrap();
    let surfaces = r
        .phase1(&da, &Isovalues::new(vec![0.0]).unwrap(), &params)
        .unwrap();
    let camera = Camera::framing(a.bounds());
    let err = r
        .render(&db, &surfaces, &camera, (16, 16), &params, DepthMode::Quad)
        .expect_err("surfaces of another dataset");
    assert!(matches!(err, ihos_gpu::GpuError::WrongDataset), "{err}");
    assert!(r.read_samples(&db, &surfaces).is_err());
    assert!(
        r.render(&da, &surfaces, &camera, (16, 16), &params, DepthMode::Quad)
            .is_ok()
    );
}

/// The draw order is built on the device by one workgroup of PASS_WORKGROUP invocations: on
/// `large` a batch holds thousands of pairs (many per invocation), and the quads the indirect
/// draws issue equal the samples phase 1 counted, the frame the CPU backend's.
#[test]
fn the_device_built_draw_order_covers_every_sample_of_a_large_batch() {
    let Some(ctx) = crate::gpu_context() else {
        return;
    };
    let ds = builtin::builtin("large").unwrap();
    let data = prepared(&ds);
    let iso = 0.5 * (ds.field_range[0] + ds.field_range[1]);
    let isos = Isovalues::new(vec![iso]).unwrap();
    let pairs = data.pairs(&isos).len();
    assert!(
        pairs > 4 * ihos_core::constants::PASS_WORKGROUP as usize,
        "{pairs} pairs"
    );
    let params = Params::preset("fast").unwrap();
    let mut r = GpuRenderer::new(ctx);
    let gpu_data = r.upload(&data).unwrap();
    let surfaces = r.phase1(&gpu_data, &isos, &params).unwrap();
    let camera = Camera::framing(data.bounds());
    let (frame, info) = r
        .render(
            &gpu_data,
            &surfaces,
            &camera,
            (64, 64),
            &params,
            DepthMode::Quad,
        )
        .unwrap();
    let samples = r.sample_count(&surfaces).unwrap();
    let drawn = r.drawn_count(&surfaces).unwrap();
    println!(
        "{pairs} pairs, {samples} samples, {drawn} kept, {} quads drawn",
        info.quads
    );
    assert!(samples > 10_000 && drawn < samples);
    assert_eq!(info.quads, drawn as u64);
    // Where the device counts its fragment shader's invocations, every pixel hit took one at
    // least, and no quad covers more than the frame.
    if let Some(fragments) = info.fragments {
        println!("{fragments} fragments shaded, {} pixels hit", frame.hits());
        assert!(fragments >= frame.hits() as u64 && frame.hits() > 500);
        assert!(fragments <= info.quads * 64 * 64);
    }
    let (cpu_samples, _) =
        ihos_cpu::phase1::project_seeds_thinned(&data, &isos, &params, &ihos_core::NoProgress);
    let (cpu, _) = ihos_cpu::phase2::render(
        &ds,
        &cpu_samples,
        &isos,
        &camera,
        (64, 64),
        &params,
        DepthMode::Quad,
    )
    .unwrap();
    let m = ihos_core::metrics::compare(&frame, &cpu, data.diameter()).unwrap();
    println!("GPU vs CPU: {m}");
    assert!(m.covered > 500 && m.holes + m.false_hits < 0.01, "{m}");
}
