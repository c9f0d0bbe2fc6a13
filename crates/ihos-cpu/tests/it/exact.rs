//! The exact renderer against analytic surfaces: spheres, a torus, planes through cell faces,
//! grazing and tangent rays.

use ihos_core::{Camera, Frame, Isovalues, Projection, Ray};
use ihos_cpu::bvh::Bvh;
use ihos_cpu::exact::{self, trace};
use ihos_mesh::fit::equispaced_nodes;
use ihos_mesh::{Affine, Cell, Dataset, Fitter, Shape};
use ihos_testkit::poly::Rng;

fn isos(v: f64) -> Isovalues {
    Isovalues::new(vec![v]).unwrap()
}

fn render(ds: &Dataset, bvh: &Bvh, iso: &[f64], camera: &Camera, w: u32, h: u32) -> Frame {
    exact::render(
        ds,
        bvh,
        &isos(iso[0]),
        camera,
        (w, h),
        &ihos_core::ClipPlanes::NONE,
        &ihos_core::NoProgress,
    )
    .unwrap()
}

/// A dataset of hexahedra `boxes` (world `[lo, hi]`, local frames rotated by `frame(i)`)
/// carrying the exact polynomial of `f` of degree `n`.
fn dataset(f: &dyn Fn([f64; 3]) -> f64, n: u32, boxes: &[([f64; 3], [f64; 3])]) -> Dataset {
    let nodes = equispaced_nodes(Shape::Hexahedron, n);
    let fitter = Fitter::new(Shape::Hexahedron, n, &nodes).unwrap();
    let cells = boxes
        .iter()
        .enumerate()
        .map(|(i, &(lo, hi))| {
            let mut a = [[0.0; 3]; 3];
            // Half-size on the diagonal, with a reflection on every other cell.
            for d in 0..3 {
                a[d][d] = 0.5 * (hi[d] - lo[d]);
            }
            if i % 2 == 1 {
                a[0][0] = -a[0][0];
            }
            let b = [0, 1, 2].map(|d| 0.5 * (lo[d] + hi[d]));
            let to_world = Affine { a, b };
            let values: Vec<f64> = nodes.iter().map(|&l| f(to_world.apply(l))).collect();
            Cell::new(
                Shape::Hexahedron,
                to_world,
                fitter.fit(&values).unwrap().poly,
            )
            .unwrap()
        })
        .collect();
    Dataset {
        source: "test".into(),
        field: "f".into(),
        cells,
        field_range: [0.0, 1.0],
        fit_residual: 0.0,
        geometry_deviation: 0.0,
        about: Vec::new(),
    }
}

fn octants(h: f64) -> Vec<([f64; 3], [f64; 3])> {
    (0..8)
        .map(|c| {
            let lo = [c & 1, (c >> 1) & 1, c >> 2].map(|b| if b == 1 { 0.0 } else { -h });
            (lo, lo.map(|x| x + h))
        })
        .collect()
}

fn sphere(p: [f64; 3]) -> f64 {
    p[0] * p[0] + p[1] * p[1] + p[2] * p[2]
}

/// The first t ≥ 0 with |o + t d| = r, or None.
fn ray_sphere(ray: &Ray, r: f64) -> Option<f64> {
    let (o, d) = (ray.origin, ray.dir);
    let b = o[0] * d[0] + o[1] * d[1] + o[2] * d[2];
    let c = sphere(o) - r * r;
    let disc = b * b - c;
    (disc >= 0.0).then(|| -b - disc.sqrt())
}

#[test]
fn sphere_across_eight_cells_matches_the_analytic_depth() {
    // x² + y² + z² = 0.36 over eight octant cells (faces at x, y, z = 0 cut through it).
    let ds = dataset(&sphere, 2, &octants(1.0));
    let bvh = Bvh::new(&ds.cells);
    let camera = Camera {
        eye: [2.0, -3.0, 1.5],
        target: [0.0; 3],
        up: [0.0, 0.0, 1.0],
        projection: Projection::Perspective { fov_y: 30.0 },
    };
    let (w, h) = (96, 96);
    let frame = render(&ds, &bvh, &[0.36], &camera, w, h);
    let (mut hits, mut worst) = (0, 0.0f64);
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let ray = camera.ray(x, y, w, h);
            match ray_sphere(&ray, 0.6) {
                Some(t) => {
                    // Grazing pixels (the ray passes within 1e-6 of tangency) may go either way.
                    let b = (0..3).map(|a| ray.origin[a] * ray.dir[a]).sum::<f64>();
                    let disc = b * b - (sphere(ray.origin) - 0.36);
                    if disc < 1e-6 {
                        continue;
                    }
                    assert!(frame.hit(i), "hole at ({x},{y})");
                    worst = worst.max((frame.depth[i] - t).abs());
                    hits += 1;
                }
                None => assert!(!frame.hit(i), "false hit at ({x},{y})"),
            }
        }
    }
    assert!(hits > 1000);
    assert!(worst < 1e-9, "worst depth error {worst:e}");
}

#[test]
fn torus_of_degree_four_matches_an_independent_root_search() {
    let (big, small) = (0.5, 0.2);
    let torus = |p: [f64; 3]| {
        let s = sphere(p) + big * big - small * small;
        s * s - 4.0 * big * big * (p[0] * p[0] + p[1] * p[1])
    };
    let ds = dataset(&torus, 4, &octants(0.8));
    let bvh = Bvh::new(&ds.cells);
    let mut rng = Rng::new(42);
    let mut checked = 0;
    for _ in 0..400 {
        let origin = [rng.uniform(-0.9, 0.9), rng.uniform(-0.9, 0.9), -2.0];
        let ray = Ray {
            origin,
            dir: ihos_core::vec3::normalize([rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), 1.0]),
        };
        // Reference: march the analytic field in steps of 1e-4, then bisect to 1e-15.
        let at = |t: f64| torus([0, 1, 2].map(|a| ray.origin[a] + t * ray.dir[a]));
        let inside = |t: f64| {
            let p = [0, 1, 2].map(|a| ray.origin[a] + t * ray.dir[a]);
            p.iter().all(|x| x.abs() <= 0.8)
        };
        let mut reference = None;
        let mut t = 0.0;
        while t < 4.0 {
            let u = t + 1e-4;
            if inside(t) && inside(u) && (at(t) > 0.0) != (at(u) > 0.0) {
                let (mut a, mut b) = (t, u);
                for _ in 0..60 {
                    let m = 0.5 * (a + b);
                    if (at(m) > 0.0) == (at(a) > 0.0) {
                        a = m
                    } else {
                        b = m
                    }
                }
                reference = Some(0.5 * (a + b));
                break;
            }
            t = u;
        }
        let got = trace(&ds, &bvh, &isos(0.0), &ray, (0.0, 10.0), 1e-13).map(|h| h.t);
        match (reference, got) {
            (Some(r), Some(g)) => {
                assert!((r - g).abs() < 1e-9, "ray {ray:?}: {g} vs {r}");
                checked += 1;
            }
            (None, None) => {}
            (r, g) => panic!("ray {ray:?}: reference {r:?}, exact {g:?}"),
        }
    }
    assert!(checked > 50, "{checked}");
}

#[test]
fn plane_on_a_shared_face_has_no_holes_and_exact_depth() {
    // f = x over two cells meeting at x = 0; the isosurface x = 0 is their shared face.
    let ds = dataset(
        &|p| p[0],
        1,
        &[
            ([-1.0, -1.0, -1.0], [0.0, 1.0, 1.0]),
            ([0.0, -1.0, -1.0], [1.0, 1.0, 1.0]),
        ],
    );
    let bvh = Bvh::new(&ds.cells);
    let camera = Camera {
        eye: [3.0, 0.4, 0.3],
        target: [0.0; 3],
        up: [0.0, 0.0, 1.0],
        projection: Projection::Orthographic { height: 1.5 },
    };
    let frame = render(&ds, &bvh, &[0.0], &camera, 64, 64);
    for y in 0..64 {
        for x in 0..64 {
            let ray = camera.ray(x, y, 64, 64);
            let t = -ray.origin[0] / ray.dir[0];
            let p = [0, 1, 2].map(|a| ray.origin[a] + t * ray.dir[a]);
            let i = (y * 64 + x) as usize;
            if p[1].abs() < 0.999 && p[2].abs() < 0.999 {
                assert!(
                    frame.hit(i) && (frame.depth[i] - t).abs() < 1e-12,
                    "({x},{y}): {}",
                    frame.depth[i]
                );
                assert!((f64::from(frame.normal[i][0]).abs() - 1.0).abs() < 1e-6);
            }
        }
    }
}

#[test]
fn a_tangent_ray_touches_the_sphere() {
    let ds = dataset(&sphere, 2, &octants(1.0));
    let bvh = Bvh::new(&ds.cells);
    // Along z at x = 0.6: tangent to the sphere of radius 0.6 at (0.6, 0, 0), a double root
    // that also lies on the cells' shared faces y = 0 and z = 0.
    let ray = Ray {
        origin: [0.6, 0.0, -2.0],
        dir: [0.0, 0.0, 1.0],
    };
    let hit = trace(&ds, &bvh, &isos(0.36), &ray, (0.0, 10.0), 1e-13).expect("a tangent hit");
    assert!((hit.t - 2.0).abs() < 1e-6, "{}", hit.t);
    // Just outside: a miss.
    let ray = Ray {
        origin: [0.6 + 1e-4, 0.0, -2.0],
        dir: [0.0, 0.0, 1.0],
    };
    assert!(trace(&ds, &bvh, &isos(0.36), &ray, (0.0, 10.0), 1e-13).is_none());
}

#[test]
fn far_away_rays_keep_full_accuracy() {
    // Regression: roots are sought from each cell's entry point, so a distant eye (here 1000
    // scene sizes away) neither blurs the root nor reports spurious roots at cell faces.
    let ds = dataset(&sphere, 2, &octants(1.0));
    let bvh = Bvh::new(&ds.cells);
    let mut rng = Rng::new(9);
    for _ in 0..300 {
        let ray = Ray {
            origin: [rng.uniform(-0.8, 0.8), rng.uniform(-0.8, 0.8), -1000.0],
            dir: [0.0, 0.0, 1.0],
        };
        let got = trace(&ds, &bvh, &isos(0.36), &ray, (0.0, 2000.0), 1e-12).map(|h| h.t);
        match ray_sphere(&ray, 0.6) {
            Some(t) if t.is_finite() => {
                let g = got.unwrap_or_else(|| panic!("{ray:?} missed"));
                assert!((g - t).abs() < 1e-9, "{ray:?}: {g} vs {t}");
            }
            _ => assert!(got.is_none(), "{ray:?}: false hit at {got:?}"),
        }
    }
}

/// Reports cancellation once `after` rows are done, counting the rows it sees.
struct CancelAfter {
    after: u64,
    done: std::sync::atomic::AtomicU64,
}

impl ihos_core::Progress for CancelAfter {
    fn start(&self, _: &'static str, _: u64) {}
    fn advance(&self, n: u64) {
        self.done.fetch_add(n, std::sync::atomic::Ordering::SeqCst);
    }
    fn finish(&self) {}
    fn cancelled(&self) -> bool {
        self.done.load(std::sync::atomic::Ordering::SeqCst) >= self.after
    }
}

#[test]
fn a_cancelled_render_stops_early_and_says_so() {
    let tangle = ihos_mesh::builtin::builtin("tangle").unwrap();
    let active: Vec<u32> = (0..tangle.cells.len() as u32).collect();
    let bvh = Bvh::over(&tangle.cells, active);
    let camera = Camera::framing(tangle.bounds());
    let progress = CancelAfter {
        after: 4,
        done: 0.into(),
    };
    let run = |p: &dyn ihos_core::Progress| {
        exact::render(
            &tangle,
            &bvh,
            &isos(0.0),
            &camera,
            (48, 48),
            &ihos_core::ClipPlanes::NONE,
            p,
        )
    };
    let err = run(&progress).unwrap_err();
    assert!(matches!(err, ihos_core::CoreError::Cancelled), "{err}");
    // Rows not started when it was cancelled were skipped, and not counted as done: only the
    // four and those already in flight on other threads were traced.
    let done = progress.done.load(std::sync::atomic::Ordering::SeqCst);
    assert!((4..48).contains(&done), "{done} rows done");
    // Never cancelled: the whole frame.
    let frame = run(&ihos_core::NoProgress).unwrap();
    assert!(frame.hits() > 100);
}

/// `T₈(x)·T₈(y)·T₈(z) = 0.3` on one Q(8) hexahedron, its monomials cancelling (terms up to
/// 256³ ≈ 1.7·10⁷, their magnitudes summing to 577³ ≈ 1.9·10⁸, for values in `[-1, 1]`): every hit of the exact renderer is a root of the field (evaluated
/// directly, not through the restriction), the nearest along its ray, which a fine scan of the
/// field confirms. Restricted over the whole segment, the form rounded by more than the
/// field's values and the search took the cell's face for a root on a tenth of the pixels.
#[test]
fn cancelling_monomials_give_true_roots_and_no_faces() {
    let t8 = ihos_poly::chebyshev::monomials_of(8);
    let poly = ihos_poly::Poly::from_fn(ihos_poly::Family::Q, 8, |[i, j, k]| {
        t8[i as usize] * t8[j as usize] * t8[k as usize]
    })
    .unwrap();
    let ds = ihos_testkit::unit_cube(poly, "T8(x) T8(y) T8(z)", [-1.0, 1.0]);
    let bvh = Bvh::new(&ds.cells);
    let iso = 0.3;
    let series = |p: [f64; 3]| {
        let t = |x: f64| (8.0 * x.clamp(-1.0, 1.0).acos()).cos();
        t(p[0]) * t(p[1]) * t(p[2]) - iso
    };
    let camera = Camera::framing(ds.bounds());
    let (w, h) = (48, 48);
    let (mut hits, mut checked) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let ray = camera.ray(x, y, w, h);
            let Some(hit) = trace(&ds, &bvh, &isos(iso), &ray, (0.0, 100.0), 1e-12) else {
                continue;
            };
            hits += 1;
            let at = |t: f64| series(ihos_core::vec3::add_scaled(ray.origin, t, ray.dir));
            // Within the monomials' own rounding (Σ|cᵢ|·u ≈ 1.9·10⁸ · 1.1e-16 ≈ 2e-8).
            assert!(
                at(hit.t).abs() < 1e-7,
                "pixel ({x}, {y}): f − iso = {:.2e} at the hit",
                at(hit.t)
            );
            // No sign change before it (a scan from the cell's entry, 1e-3 apart).
            let [t0, _] = ds.cells[0].shape.clip_line(ray.origin, ray.dir).unwrap();
            let n = ((hit.t - t0) / 1e-3) as usize;
            let s0 = at(t0).signum();
            if let Some(k) = (1..n).find(|&k| at(t0 + k as f64 * 1e-3).signum() != s0) {
                panic!(
                    "pixel ({x}, {y}): a root near {} before the hit at {}",
                    t0 + k as f64 * 1e-3,
                    hit.t
                );
            }
            checked += 1;
        }
    }
    assert!(hits > 800 && checked == hits, "{hits} hits");
}
