//! Curved cells on the GPU: MFEM's bent shells (`ihos_testkit::curved_shell`, geometry order 3,
//! `|x|² = 2.5` a sphere) drawn by the curved modules — phase 1's samples on the surface in
//! world coordinates (the f64 map and field as oracle), frames in both depth modes against the
//! exact renderer, and only curved pipelines for curved cells.

use std::sync::Arc;

use ihos_core::vec3::{dot, normalize};
use ihos_core::{DepthMode, Isovalues, NoProgress, Params, PreparedDataset, metrics};
use ihos_cpu::ExactBackend;
use ihos_gpu::{GpuRenderer, Stage};
use ihos_testkit::{SHELL_ISO, curved_shell, facing_the_shell};

const SHAPES: [&str; 3] = ["hex", "tet", "prism"];

/// Every GPU sample lies on the sphere within f32 rounding, inside its curved cell (the f64
/// inverse of its map), with the f64 world normal of the field there; the samples kept are
/// the CPU's (thinned in the tangent maps' local coordinates: counts within 2%); and every
/// pipeline made is a curved one of geometry order 3.
#[test]
fn phase1_samples_lie_on_the_surface_in_world_coordinates() {
    let Some(ctx) = crate::gpu_context() else {
        return;
    };
    let mut r = GpuRenderer::new(ctx);
    let isos = Isovalues::new(vec![SHELL_ISO]).unwrap();
    for shape in SHAPES {
        let prepared = Arc::new(PreparedDataset::new(curved_shell(shape)));
        let ds = prepared.dataset();
        let data = r.upload(&prepared).unwrap();
        let surfaces = r.phase1(&data, &isos, &Params::default()).unwrap();
        let gpu = r.read_samples(&data, &surfaces).unwrap();
        let (cpu, _) = ihos_cpu::phase1::project_seeds_thinned(
            &prepared,
            &isos,
            &Params::default(),
            &NoProgress,
        );
        let (nc, ng) = (cpu.samples.len(), gpu.samples.len());
        assert!(ng > 100, "{shape}: {ng}");
        assert!(
            (nc as f64 - ng as f64).abs() <= 0.02 * nc as f64,
            "{shape}: kept cpu {nc} gpu {ng}"
        );
        let (mut worst_f, mut worst_n) = (0.0f64, 1.0f64);
        for s in &gpu.samples {
            let cell = &ds.cells[s.cell as usize];
            let xi = cell
                .local(s.position)
                .unwrap_or_else(|| panic!("{shape}: sample {s:?} not in its cell's map"));
            assert!(cell.shape.contains(xi, 1e-5), "{shape}: {xi:?} outside");
            let (f, g) = cell.poly.value_grad(xi);
            worst_f = worst_f.max((f - SHELL_ISO).abs());
            // On the sphere |x|² = c the field's world gradient is 2x: the normal is x/|x|.
            let n = normalize(cell.world_gradient_at(xi, g));
            worst_n = worst_n.min(dot(n, s.normal).abs());
            assert!(
                dot(normalize(s.position), s.normal).abs() > 0.9999,
                "{shape}: normal {:?} at {:?}",
                s.normal,
                s.position
            );
        }
        println!(
            "{shape}: {} samples, |f − iso| ≤ {worst_f:e}, normals' cos ≥ {worst_n}",
            gpu.samples.len()
        );
        // ε1 of the field's range (~4) plus f32 rounding of the position.
        assert!(worst_f < 1e-4, "{shape}: |f − iso| {worst_f:e}");
        assert!(worst_n > 0.9999, "{shape}: normal cos {worst_n}");
    }
    let made = r.pipelines();
    assert!(!made.is_empty());
    for k in made {
        assert_eq!(k.geometry, Some(3), "{k:?}");
        assert_eq!(k.stage, Stage::Phase1, "{k:?}");
    }
}

/// The GPU's frames of the sphere in curved cells against the exact renderer's, both depth
/// modes: the curved-cells issue's bounds on holes and false hits (0.05 %), depth to f32's
/// rounding (median 1e-6 of the diameter; measured 6e-8), the normals within 0.1°.
#[test]
fn curved_frames_match_the_exact_renderer() {
    let Some(ctx) = crate::gpu_context() else {
        return;
    };
    let mut gpu = GpuRenderer::new(ctx);
    let camera = facing_the_shell();
    let size = 48;
    for shape in SHAPES {
        let data = Arc::new(PreparedDataset::new(curved_shell(shape)));
        let reference = ihos_testkit::frame(
            ExactBackend,
            &data,
            SHELL_ISO,
            &camera,
            size,
            DepthMode::Exact,
        );
        for depth in [DepthMode::Quad, DepthMode::Exact] {
            let frame = ihos_testkit::frame(&mut gpu, &data, SHELL_ISO, &camera, size, depth);
            let m = metrics::compare(&frame, &reference, data.diameter()).unwrap();
            println!("{shape}, {depth:?}: {m}");
            assert!(m.covered > 700, "{shape}: {m}");
            assert!(
                m.holes <= 5e-4 && m.false_hits <= 5e-4,
                "{shape} {depth:?}: {m}"
            );
            assert!(m.depth_median <= 1e-6, "{shape} {depth:?}: {m}");
            assert!(m.normal_p99_deg <= 0.1, "{shape} {depth:?}: {m}");
        }
    }
    assert!(gpu.pipelines().iter().all(|k| k.geometry == Some(3)));
}
