//! Curved cells rendered: the exact renderer against the analytic surface, and iHOS on the CPU
//! against the exact renderer. MFEM's bent shell meshes (`tests/data/curved/`) carry `|x|²`
//! exactly, so the isosurface `|x|² = 2.5` is a sphere, which lies inside the shell
//! (`1.22 ≤ r ≤ 1.58` against `1 ≤ r ≤ 2`) and is cut only by its flat faces `x = 0`, `y = 0`,
//! `z = 0`, `z = 1`, which the curved geometry holds exactly.

use std::path::PathBuf;
use std::sync::Arc;

use ihos_core::{Camera, ClipPlanes, DepthMode, Isovalues, NoProgress, PreparedDataset, metrics};
use ihos_cpu::bvh::Bvh;
use ihos_cpu::{CpuBackend, ExactBackend, exact};
use ihos_mesh::Dataset;

const ISO: f64 = 2.5;

fn shell(shape: &str) -> Dataset {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/curved");
    ihos_mesh::mfem::read(
        &dir.join(format!("shell-{shape}-g3.mesh")),
        &dir.join(format!("shell-{shape}-g3.gf")),
        0,
        false,
    )
    .unwrap()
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

/// A camera facing the sphere's patch from outside the shell.
fn facing() -> Camera {
    Camera {
        eye: [4.2, 3.6, 2.0],
        target: [1.0, 1.0, 0.5],
        ..Camera::framing([[0.0; 3], [2.0, 2.0, 1.0]])
    }
}

#[test]
fn ihos_on_curved_cells_draws_the_exact_renderers_surface() {
    for shape in ["hex", "tet", "prism"] {
        let ds = shell(shape);
        let diameter = ds.diameter();
        let data = Arc::new(PreparedDataset::new(ds));
        let camera = facing();
        let size = 64;
        let reference =
            ihos_testkit::frame(ExactBackend, &data, ISO, &camera, size, DepthMode::Exact);
        for depth in [DepthMode::Quad, DepthMode::Exact] {
            let ihos = ihos_testkit::frame(CpuBackend, &data, ISO, &camera, size, depth);
            let m = metrics::compare(&ihos, &reference, diameter).unwrap();
            println!("{shape}, {depth:?}: {m}");
            assert!(m.covered > 1000, "{shape}: {m}");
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
