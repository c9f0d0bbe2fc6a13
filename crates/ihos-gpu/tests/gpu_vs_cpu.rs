//! The GPU backend against the CPU backend and the exact renderer, on the built-ins and the
//! shared files (lavapipe in CI): phase-1 samples, frames in both depth modes.

#[path = "../../ihos-render/tests/common/mod.rs"]
mod common;

use ihos_gpu::{GpuContext, GpuRenderer};
use ihos_mesh::Dataset;
use ihos_render::bvh::Bvh;
use ihos_render::phase2::{self, DepthMode};
use ihos_render::{Camera, Frame, Params, exact, metrics, phase1};

const SIZE: u32 = 128;

fn active(ds: &Dataset, iso: f64) -> Vec<u32> {
    ds.range_tree()
        .query(iso)
        .into_iter()
        .map(|c| c as u32)
        .collect()
}

/// Phase 1 on both backends: sample counts within 0.5%, every GPU sample on the surface (f64
/// oracle, within ε1 plus f32 rounding) and inside its cell.
#[test]
fn phase1_matches_the_cpu() {
    let Some(ctx) = GpuContext::for_tests() else {
        return;
    };
    let mut r = GpuRenderer::new(ctx);
    let params = Params::default();
    for (ds, iso) in common::scenes() {
        let cpu = phase1::run(&ds, &active(&ds, iso), &[iso], &params);
        let data = r.upload(&ds).unwrap();
        let surfaces = r.phase1(&data, &[iso], &params).unwrap();
        let gpu = r.read_samples(&data, &surfaces).unwrap();
        let (nc, ng) = (cpu.samples.len(), gpu.samples.len());
        println!(
            "{}: seeds cpu {} gpu {}, samples cpu {nc} gpu {ng}",
            ds.source, cpu.seeds, gpu.seeds
        );
        assert_eq!(cpu.seeds, gpu.seeds, "{}", ds.source);
        assert!(nc > 100, "{}", ds.source);
        assert!(
            (nc as f64 - ng as f64).abs() <= 0.005 * nc as f64,
            "{}: {nc} CPU samples, {ng} GPU samples",
            ds.source
        );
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

fn cpu_frame(ds: &Dataset, iso: f64, params: &Params, depth: DepthMode) -> Frame {
    let samples = phase1::run(ds, &active(ds, iso), &[iso], params);
    let camera = Camera::framing(ds.bounds());
    phase2::render(ds, &samples, &[iso], &camera, (SIZE, SIZE), params, depth).0
}

/// Frames of both backends in both depth modes: hit masks agree on ≥ 99% of the pixels (the
/// issue's bound; measured 100%), median depths to 1e-6 of the diameter (f32 against f64:
/// measured 1–2e-7) and median normals to 0.1° (measured 0.00°); against the exact renderer
/// the GPU meets the CPU pipeline's bounds except the depth median, 1e-6 here for f32 where
/// the CPU's f64 reaches 1e-8.
#[test]
fn frames_match_the_cpu_and_the_exact_renderer() {
    let Some(ctx) = GpuContext::for_tests() else {
        return;
    };
    let mut r = GpuRenderer::new(ctx);
    let params = Params::default();
    for (ds, iso) in common::scenes() {
        let camera = Camera::framing(ds.bounds());
        let data = r.upload(&ds).unwrap();
        let surfaces = r.phase1(&data, &[iso], &params).unwrap();
        let reference = exact::render(
            &ds,
            &Bvh::over(&ds.cells, active(&ds, iso)),
            &[iso],
            &camera,
            SIZE,
            SIZE,
        );
        for depth in [DepthMode::Quad, DepthMode::Exact] {
            let (gpu, _) = r
                .render(&data, &surfaces, &camera, (SIZE, SIZE), &params, depth)
                .unwrap();
            let cpu = cpu_frame(&ds, iso, &params, depth);
            let m = metrics::compare(&gpu, &cpu, ds.diameter());
            println!("{} {depth:?}: GPU vs CPU {m}", ds.source);
            let disagree = m.holes + m.false_hits;
            assert!(
                disagree <= 0.01,
                "{} {depth:?}: hit masks differ: {m}",
                ds.source
            );
            assert!(m.depth_median < 1e-6, "{} {depth:?}: {m}", ds.source);
            assert!(m.normal_median_deg < 0.1, "{} {depth:?}: {m}", ds.source);
            let e = metrics::compare(&gpu, &reference, ds.diameter());
            println!("{} {depth:?}: GPU vs exact {e}", ds.source);
            assert!(e.covered > 500, "{}", ds.source);
            assert!(
                e.holes < 0.005 && e.false_hits < 0.005,
                "{} {depth:?}: {e}",
                ds.source
            );
            assert!(
                e.depth_median < 1e-6 && e.depth_p99 < 1e-3,
                "{} {depth:?}: {e}",
                ds.source
            );
            assert!(
                e.normal_median_deg < 0.5 && e.normal_p99_deg < 2.0,
                "{} {depth:?}: {e}",
                ds.source
            );
        }
    }
}
