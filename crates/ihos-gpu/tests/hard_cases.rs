//! The hard-case suite (`docs/hard-cases.md`): every case of the test kit's catalogue on every
//! method — the exact renderer, iHOS on the CPU and on the GPU (lavapipe in CI), both depth
//! modes — against the analytic first hit of every ray, with the case's bounds; and no NaN or
//! infinity in any output.

use std::sync::Arc;

use ihos_core::{
    Backend, DepthMode, Frame, Isovalues, NoProgress, PreparedDataset, RenderSession, metrics,
};
use ihos_cpu::{CpuBackend, ExactBackend};
use ihos_gpu::GpuRenderer;
use ihos_testkit::hard::{CANCELLATION_DEPTH, CANCELLATION_HOLES, HardCase, hard_cases};

const SIZE: u32 = 96;

/// The frame of `case` on `backend`, and the seconds it took (phase 1 included).
fn frame<B: Backend>(
    backend: B,
    data: &Arc<PreparedDataset>,
    case: &HardCase,
    depth: DepthMode,
) -> (Frame, f64) {
    let started = std::time::Instant::now();
    let isos = Isovalues::new(case.isos.clone()).unwrap();
    let mut session = RenderSession::new(backend, Arc::clone(data)).unwrap();
    let frame = session
        .render(
            &isos,
            &case.params,
            &case.camera,
            (SIZE, SIZE),
            depth,
            &NoProgress,
        )
        .unwrap_or_else(|e| panic!("{}: {e}", case.name))
        .0;
    (frame, started.elapsed().as_secs_f64())
}

/// Every output of a frame is a number: finite depths or +∞ for a miss, finite unit normals,
/// surface ids within the isovalues.
fn check_finite(f: &Frame, case: &HardCase, method: &str) {
    for i in 0..f.depth.len() {
        let d = f.depth[i];
        assert!(
            !d.is_nan() && d != f64::NEG_INFINITY,
            "{} {method}: depth {d} at {i}",
            case.name
        );
        if f.hit(i) {
            let n = f.normal[i];
            let len: f32 = n.iter().map(|c| c * c).sum::<f32>().sqrt();
            assert!(
                n.iter().all(|c| c.is_finite()) && (len - 1.0).abs() < 1e-3,
                "{} {method}: normal {n:?} at {i}",
                case.name
            );
            assert!(
                usize::from(f.surface[i]) < case.isos.len(),
                "{} {method}: surface",
                case.name
            );
        }
    }
}

#[test]
fn every_hard_case_meets_its_bounds_on_every_method() {
    let gpu = ihos_testkit::gpu_context();
    let mut gpu_backend = gpu.map(GpuRenderer::new);
    let mut failures = Vec::new();
    println!(
        "| case | method | holes | false hits | depth median | normal median | surface agreement | time |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for case in hard_cases() {
        let started = std::time::Instant::now();
        let data = Arc::new(PreparedDataset::new(case.dataset.clone()));
        let reference = case.reference(SIZE);
        assert!(
            reference.hits() > 300,
            "{}: {} reference pixels",
            case.name,
            reference.hits()
        );
        let mut runs: Vec<(&str, (Frame, f64), f64)> = vec![
            (
                "exact",
                frame(ExactBackend, &data, &case, DepthMode::Exact),
                case.bounds.depth_f64,
            ),
            (
                "cpu quad",
                frame(CpuBackend, &data, &case, DepthMode::Quad),
                case.bounds.depth_f64,
            ),
            (
                "cpu exact",
                frame(CpuBackend, &data, &case, DepthMode::Exact),
                case.bounds.depth_f64,
            ),
        ];
        if let Some(g) = gpu_backend.as_mut() {
            runs.push((
                "gpu quad",
                frame(&mut *g, &data, &case, DepthMode::Quad),
                case.bounds.depth_f32,
            ));
            runs.push((
                "gpu exact",
                frame(&mut *g, &data, &case, DepthMode::Exact),
                case.bounds.depth_f32,
            ));
        }
        let mut holes = std::collections::HashMap::new();
        for (method, (f, seconds), depth_bound) in &runs {
            check_finite(f, &case, method);
            let m = metrics::compare(f, &reference, data.diameter()).unwrap();
            holes.insert(*method, (m.holes, m.depth_median));
            let both: Vec<usize> = (0..f.depth.len())
                .filter(|&i| f.hit(i) && reference.hit(i))
                .collect();
            let same = both
                .iter()
                .filter(|&&i| f.surface[i] == reference.surface[i])
                .count();
            let agreement = same as f64 / both.len().max(1) as f64;
            println!(
                "| {} | {method} | {:.3}% | {:.3}% | {:.1e} | {:.2}° | {:.2}% | {seconds:.2} s |",
                case.name,
                100.0 * m.holes,
                100.0 * m.false_hits,
                m.depth_median,
                m.normal_median_deg,
                100.0 * agreement
            );
            let b = &case.bounds;
            if !(m.holes <= b.holes
                && m.false_hits <= b.false_hits
                && m.depth_median <= *depth_bound
                && m.normal_median_deg <= b.normal_deg
                && agreement
                    >= if method.ends_with("quad") {
                        b.quad_surfaces
                    } else {
                        0.99
                    })
            {
                failures.push(format!(
                    "{} {method}: {m}, surface ids agree on {agreement}",
                    case.name
                ));
            }
        }
        if case.cancellation {
            // The GPU (f32) within CANCELLATION_HOLES of the f64 CPU path at the same seeds,
            // and with a median depth error of at most CANCELLATION_DEPTH.
            for depth in ["quad", "exact"] {
                let (Some(&(cpu, _)), Some(&(gpu, gpu_depth))) = (
                    holes.get(format!("cpu {depth}").as_str()),
                    holes.get(format!("gpu {depth}").as_str()),
                ) else {
                    continue;
                };
                if gpu > cpu + CANCELLATION_HOLES || gpu_depth > CANCELLATION_DEPTH {
                    failures.push(format!(
                        "{} gpu {depth}: holes {:.3}% against the CPU's {:.3}%, depth median {gpu_depth:.1e}",
                        case.name,
                        100.0 * gpu,
                        100.0 * cpu
                    ));
                }
            }
        }
        let c = data.conditioning()[0];
        println!(
            "{}: κ monomial {:.1e}, Chebyshev {:.1e}, gpu basis {}",
            case.name,
            c.monomial,
            c.chebyshev,
            ihos_core::policy::f32_basis(c)
        );
        println!(
            "{}: {:.1?} for every method; {}",
            case.name,
            started.elapsed(),
            case.known.unwrap_or("strict bounds")
        );
    }
    assert!(
        failures.is_empty(),
        "outside their bounds:\n{}",
        failures.join("\n")
    );
}
