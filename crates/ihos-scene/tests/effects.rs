//! Every effect against the same scene without it, on the CPU backend: the plan and the passes
//! run hold the effect's pass only when the scene asks for it (counted by the renderer: its
//! record of the passes it ran and what they allocated), and the image changes only where the
//! effect acts.

use std::path::Path;
use std::sync::Arc;

use ihos_core::Method;
use ihos_core::vec3::add_scaled;
use ihos_core::{Camera, DepthMode, Frame, NoProgress, Params, PreparedDataset, RenderSession};
use ihos_cpu::CpuBackend;
use ihos_scene::effects;
use ihos_scene::render::{Job, isovalues};
use ihos_scene::{Colormap, PassKind, Plan, Ran, Scene};

/// A rendered scene: the frame, the plan, the passes run, the camera.
struct Rendered {
    frame: Frame,
    plan: Plan,
    ran: Vec<Ran>,
    camera: Camera,
}

const DATA: &str = "[data]\nbuiltin = \"dg-flow\"\n[image]\nsize = [128, 96]\n";

/// Renders the scene `text` (dg-flow unless it names other data) on the CPU backend.
fn render(text: &str) -> Rendered {
    render_on(CpuBackend, Method::Ihos, text)
}

/// Renders the scene `text` on `backend`, planned for `method`.
fn render_on<B: ihos_core::Backend>(backend: B, method: Method, text: &str) -> Rendered {
    let scene = Scene::parse(text, Path::new("test.toml")).unwrap();
    let data = ihos_scene::data::load(&scene.data).unwrap();
    render_data(backend, method, scene, data, None)
}

/// Renders `scene` of `data` (in place of the scene's) on `backend`, planned for `method`,
/// seen by `camera` (default: framing the data).
fn render_data<B: ihos_core::Backend>(
    backend: B,
    method: Method,
    scene: Scene,
    data: ihos_mesh::Dataset,
    camera: Option<Camera>,
) -> Rendered {
    let data = Arc::new(PreparedDataset::new(data));
    let mut camera = camera.unwrap_or_else(|| Camera::framing(data.bounds()));
    if let Some(h) = scene.camera.ortho {
        camera.projection = ihos_core::Projection::Orthographic { height: h };
    }
    let size = scene.size.unwrap();
    let plan = Plan::new(&scene, method, false, size).unwrap();
    let job = Job {
        scene: &scene,
        data: &data,
        isos: isovalues(&scene, data.dataset().field_range).unwrap(),
        params: Params {
            clip: scene.clip,
            ..Params::default()
        },
        camera,
        size,
        depth: DepthMode::Quad,
        fields: &Default::default(),
    };
    let mut session = RenderSession::new(backend, Arc::clone(&data)).unwrap();
    let (frame, _, ran) =
        ihos_scene::render::render_plan(&job, &plan, &mut session, &NoProgress).unwrap();
    Rendered {
        frame,
        plan,
        ran,
        camera,
    }
}

/// Whether the plan and the passes run hold `kind`, and how many bytes its passes allocated.
fn has(r: &Rendered, kind: PassKind) -> (bool, bool, u64) {
    let bytes = r
        .ran
        .iter()
        .filter(|p| p.kind == kind)
        .flat_map(|p| &p.buffers)
        .map(|b| b.1)
        .sum();
    (
        r.plan.count(kind) > 0,
        r.ran.iter().any(|p| p.kind == kind),
        bytes,
    )
}

/// The pixels whose colour differs.
fn differ(a: &Frame, b: &Frame) -> Vec<usize> {
    (0..a.color.len())
        .filter(|&i| a.color[i] != b.color[i])
        .collect()
}

/// The same surfaces: hits, depths, cells.
fn same_geometry(a: &Frame, b: &Frame) -> bool {
    a.depth == b.depth && a.cell == b.cell && a.surface == b.surface
}

#[test]
fn a_scene_without_effects_runs_phases_1_and_2_only() {
    let r = render(&format!("{DATA}[[surface]]\niso = 0.9\n"));
    let kinds: Vec<PassKind> = r.ran.iter().map(|p| p.kind).collect();
    assert_eq!(kinds, [PassKind::Phase1, PassKind::Phase2]);
    assert_eq!(r.plan.passes.len(), 2);
    assert!(r.ran.iter().all(|p| p.buffers.is_empty()));
    // The backend's own frame, colours included: what `ihos render` draws.
    let data = Arc::new(PreparedDataset::new(
        ihos_mesh::builtin::builtin("dg-flow").unwrap(),
    ));
    let isos = ihos_core::Isovalues::new(vec![0.9]).unwrap();
    let mut session = RenderSession::new(CpuBackend, data).unwrap();
    let (plain, _) = session
        .render(
            &isos,
            &Params::default(),
            &r.camera,
            (128, 96),
            DepthMode::Quad,
            &NoProgress,
        )
        .unwrap();
    assert!(plain.hits() > 500);
    assert!(
        plain == r.frame,
        "a scene without effects draws the plain frame"
    );
}

#[test]
fn shadows_darken_colours_and_keep_coverage() {
    let base = format!(
        "{DATA}[[surface]]\niso = 0.9\n[[surface]]\niso = 1.1\n[[light]]\ndirection = [0.8, 0.5, -1.0]\n"
    );
    let without = render(&base);
    let with = render(&format!("{base}[effects]\nshadows = true\n"));
    assert_eq!(has(&without, PassKind::Shadow), (false, false, 0));
    let (planned, ran, bytes) = has(&with, PassKind::Shadow);
    assert!(planned && ran && bytes == 256 * 256 * 8, "{bytes}");
    assert!(same_geometry(&with.frame, &without.frame));
    let changed = differ(&with.frame, &without.frame);
    assert!(changed.len() > 200, "{} pixels shadowed", changed.len());
    for &i in &changed {
        let (a, b) = (with.frame.color[i], without.frame.color[i]);
        assert!(
            (0..3).all(|c| a[c] <= b[c]),
            "pixel {i}: {a:?} brighter than {b:?}"
        );
    }
}

#[test]
fn a_light_along_the_view_casts_no_shadow_on_what_it_sees() {
    // An orthographic view along the light: every visible point is seen by the light, so a
    // darkened pixel is shadow acne — except next to a silhouette, where the filter's 3×3
    // texels reach the nearer surface.
    let camera = Camera::framing(ihos_mesh::builtin::builtin("dg-flow").unwrap().bounds());
    let d = ihos_core::vec3::normalize(ihos_core::vec3::sub(camera.target, camera.eye));
    let base = format!(
        "{DATA}[camera]\northo = 2.6\n[[surface]]\niso = 0.9\n[[surface]]\niso = 1.1\n[[light]]\ndirection = [{}, {}, {}]\n",
        d[0], d[1], d[2]
    );
    let without = render(&base);
    let with = render(&format!("{base}[effects]\nshadows = true\n"));
    let f = &with.frame;
    let (w, h) = (f.width as usize, f.height as usize);
    let diameter = ihos_mesh::builtin::builtin("dg-flow").unwrap().diameter();
    let smooth = |i: usize| {
        let (x, y) = (i % w, i / w);
        x > 1 && y > 1 && x + 2 < w && y + 2 < h && {
            (-2i64..=2).all(|dy| {
                (-2i64..=2).all(|dx| {
                    let j = ((y as i64 + dy) * w as i64 + x as i64 + dx) as usize;
                    f.hit(j) && (f.depth[j] - f.depth[i]).abs() < 0.02 * diameter
                })
            })
        }
    };
    let acne: Vec<usize> = differ(f, &without.frame)
        .into_iter()
        .filter(|&i| smooth(i))
        .collect();
    assert!(
        acne.is_empty(),
        "{} pixels of acne, e.g. {:?}",
        acne.len(),
        &acne[..acne.len().min(5)]
    );
}

#[test]
fn colour_by_a_second_field_shows_its_values_through_the_colormap() {
    // Lights of intensity zero leave the ambient term: the colour is 0.12 × the map's colour
    // of the pressure at the hit, which the test evaluates itself.
    let base =
        format!("{DATA}[[light]]\nheadlight = true\nintensity = 0.0\n[[surface]]\niso = 0.9\n");
    let plain = render(&base);
    let by = render(&format!(
        "{base}color_by = \"pressure\"\ncolormap = \"coolwarm\"\nrange = [0.7, 1.1]\n"
    ));
    assert_eq!(has(&plain, PassKind::ColorField), (false, false, 0));
    let (planned, ran, bytes) = has(&by, PassKind::ColorField);
    assert!(planned && ran && bytes > 0);
    assert!(by.plan.count(PassKind::Colorbar) == 1);
    let pressure = ihos_mesh::builtin::builtin_field("dg-flow", "pressure").unwrap();
    let f = &by.frame;
    let mut checked = 0;
    // The colour bar sits at the right edge: check the surface left of it.
    for i in (0..f.color.len()).filter(|&i| f.hit(i) && (i as u32 % f.width) < f.width / 2) {
        let ray = by
            .camera
            .ray(i as u32 % f.width, i as u32 / f.width, f.width, f.height);
        let p = add_scaled(ray.origin, f.depth[i], ray.dir);
        let v = pressure.cells[f.cell[i] as usize].value_at(p).unwrap();
        let c = Colormap::Coolwarm.color((v - 0.7) / 0.4);
        let want = effects::rgba(c.map(|x| ihos_core::constants::SHADE_AMBIENT * x));
        let got = f.color[i];
        assert!(
            (0..3).all(|k| got[k].abs_diff(want[k]) <= 1),
            "pixel {i}: {got:?} for {want:?}"
        );
        checked += 1;
    }
    assert!(checked > 500, "{checked}");
    assert!(same_geometry(&by.frame, &plain.frame));
}

#[test]
fn the_outline_axes_edges_background_and_colour_bar_touch_only_their_pixels() {
    let base = format!("{DATA}[[surface]]\niso = 0.9\ncolor_by = \"pressure\"\n");
    let none = render(&format!("{base}[effects]\ncolorbar = false\n"));
    assert_eq!(none.plan.count(PassKind::Colorbar), 0);
    for (key, kind) in [
        ("outline = true", PassKind::Outline),
        ("axes = true", PassKind::Axes),
        ("cell_edges = true", PassKind::CellEdges),
        ("colorbar = true", PassKind::Colorbar),
    ] {
        let text = if kind == PassKind::Colorbar {
            format!("{base}[effects]\n{key}\n")
        } else {
            format!("{base}[effects]\ncolorbar = false\n{key}\n")
        };
        let with = render(&text);
        assert_eq!(has(&none, kind), (false, false, 0), "{key}");
        let run = with
            .ran
            .iter()
            .find(|p| p.kind == kind)
            .expect("the pass ran");
        assert!(
            with.plan.count(kind) == 1 && run.buffers.is_empty(),
            "{key}"
        );
        assert!(same_geometry(&with.frame, &none.frame), "{key}");
        let changed = differ(&with.frame, &none.frame);
        assert!(
            !changed.is_empty() && changed.len() <= run.pixels,
            "{key}: {} changed, {} drawn",
            changed.len(),
            run.pixels
        );
        if kind == PassKind::CellEdges {
            // Only hit pixels next to a pixel of another cell.
            let f = &with.frame;
            let w = f.width as usize;
            for &i in &changed {
                let other = [i + 1, i + w]
                    .iter()
                    .any(|&j| j < f.cell.len() && f.hit(j) && f.cell[j] != f.cell[i]);
                assert!(f.hit(i) && other, "{key}: pixel {i}");
            }
        }
    }
}

#[test]
fn the_background_changes_only_pixels_without_a_hit() {
    let base = format!("{DATA}[[surface]]\niso = 0.9\n");
    let dark = render(&base);
    let light = render(&base.replace(
        "size = [128, 96]\n",
        "size = [128, 96]\nbackground = [1.0, 1.0, 1.0]\n",
    ));
    assert_eq!(dark.plan.count(PassKind::Background), 0);
    assert_eq!(light.plan.count(PassKind::Background), 1);
    for i in differ(&light.frame, &dark.frame) {
        assert!(!light.frame.hit(i) && light.frame.color[i] == [255, 255, 255, 255]);
    }
    assert!(same_geometry(&light.frame, &dark.frame));
}

#[test]
fn a_clip_plane_keeps_only_the_hits_on_its_side() {
    let base = format!("{DATA}[[surface]]\niso = 0.9\n");
    let cut = render(&format!(
        "{base}[[clip]]\npoint = [1.0, 0.5, 0.5]\nnormal = [1.0, 0.0, 0.0]\n"
    ));
    let whole = render(&base);
    assert!(cut.plan.passes[1].creates.contains("clip test"));
    assert!(!whole.plan.passes[1].creates.contains("clip"));
    let f = &cut.frame;
    for i in (0..f.depth.len()).filter(|&i| f.hit(i)) {
        let ray = cut
            .camera
            .ray(i as u32 % f.width, i as u32 / f.width, f.width, f.height);
        assert!(add_scaled(ray.origin, f.depth[i], ray.dir)[0] >= 1.0 - 1e-12);
    }
    assert!(f.hits() < whole.frame.hits() && f.hits() > 0);
}

#[test]
fn a_colour_field_on_other_cells_or_unknown_is_refused_in_one_line() {
    let scene = Scene::parse(
        &format!("{DATA}[[surface]]\niso = 0.9\ncolor_by = \"vorticity\"\n"),
        Path::new("t.toml"),
    )
    .unwrap();
    let data = ihos_scene::data::load(&scene.data).unwrap();
    let by = scene.surfaces[0].color_by.as_ref().unwrap();
    let e = ihos_scene::data::load_color_field(&scene.data, by, &data, Path::new(""))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("vorticity") && e.contains("density, pressure") && !e.contains('\n'),
        "{e}"
    );
    let tangle = ihos_mesh::builtin::builtin("tangle").unwrap();
    let by = ihos_scene::ColorBy {
        field: "pressure".into(),
        component: None,
        colormap: Colormap::Viridis,
        range: None,
    };
    let e = ihos_scene::data::load_color_field(&scene.data, &by, &tangle, Path::new(""))
        .unwrap_err()
        .to_string();
    assert!(e.contains("cells"), "{e}");
}

/// The colouring fields are read once per dataset and kept across renders
/// (`ColorFields`): the same field again, in any colour map and for any surface, is the one
/// read first; another dataset reads it anew and lets the first go; a field that cannot be
/// read is one line naming the scene file and the surface.
#[test]
fn a_colouring_field_is_read_once_per_dataset() {
    let scene = Scene::parse(
        &format!(
            "{DATA}[[surface]]\niso = 0.9\ncolor_by = \"pressure\"\n\
             [[surface]]\niso = 1.0\ncolor_by = \"pressure\"\ncolormap = \"coolwarm\"\n"
        ),
        Path::new("t.toml"),
    )
    .unwrap();
    let data = Arc::new(PreparedDataset::new(
        ihos_scene::data::load(&scene.data).unwrap(),
    ));
    let cache = ihos_scene::data::ColorFields::default();
    let by = |k: usize| scene.surfaces[k].color_by.clone().unwrap();
    let first = cache.of_surface(&scene, 0, &by(0), &data).unwrap();
    let again = cache.of_surface(&scene, 1, &by(1), &data).unwrap();
    assert!(Arc::ptr_eq(&first, &again), "read twice");
    assert_eq!(first.name, "pressure");
    let other = Arc::new(PreparedDataset::new(
        ihos_scene::data::load(&scene.data).unwrap(),
    ));
    let anew = cache.of_surface(&scene, 0, &by(0), &other).unwrap();
    assert!(!Arc::ptr_eq(&first, &anew), "kept for another dataset");
    assert_eq!(anew.polys, first.polys);
    let unknown = ihos_scene::ColorBy {
        field: "vorticity".into(),
        ..by(0)
    };
    let e = cache
        .of_surface(&scene, 1, &unknown, &data)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("t.toml: [[surface]] 2 color_by:")
            && e.contains("vorticity")
            && !e.contains('\n'),
        "{e}"
    );
}

#[test]
fn translucent_surfaces_composite_as_the_exact_layers_do() {
    // The upper layer at half opacity over the lower, opaque one: iHOS's layers (every
    // crossing per pixel) against the exact renderer's (each crossing found by root isolation
    // beyond the last), composited alike.
    let text = format!("{DATA}[[surface]]\niso = 1.1\nopacity = 0.5\n[[surface]]\niso = 0.9\n");
    let ihos = render(&text);
    let exact = render_on(ihos_cpu::ExactBackend, Method::Exact, &text);
    assert!(ihos.plan.passes[1].what.contains("every crossing"));
    let layers = ihos.ran[1].buffers.iter().map(|b| b.1).sum::<u64>();
    assert!(layers > 0, "the layers were kept");
    let opaque = render(&text.replace("opacity = 0.5\n", ""));
    assert!(
        opaque.ran[1].buffers.is_empty(),
        "no layers without translucency"
    );
    let (a, b) = (&ihos.frame, &exact.frame);
    let mut far = 0;
    let mut see_through = 0;
    for i in 0..a.color.len() {
        let d = (0..3)
            .map(|c| a.color[i][c].abs_diff(b.color[i][c]))
            .max()
            .unwrap();
        far += usize::from(d > 8);
        // Where the translucent sheet is in front, the opaque render shows only it; the
        // composite also shows what lies behind.
        see_through +=
            usize::from(a.hit(i) && a.surface[i] == 0 && a.color[i] != opaque.frame.color[i]);
    }
    println!("{far} pixels differ by more than 8 levels, {see_through} see through");
    assert!(
        far <= a.color.len() / 100,
        "{far} pixels differ from the exact composite"
    );
    assert!(see_through > 500, "{see_through}");
}

#[test]
fn the_certified_and_linear_methods_refuse_translucency_in_one_line() {
    let text = format!("{DATA}[[surface]]\niso = 1.1\nopacity = 0.5\n");
    let scene = Scene::parse(&text, Path::new("glass.toml")).unwrap();
    for method in [Method::Linear, Method::Certified] {
        let e = Plan::new(&scene, method, false, (8, 8))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("glass.toml") && e.contains("[[surface]] 1 opacity") && !e.contains('\n'),
            "{e}"
        );
    }
}

/// A sphere of radius `R` centred `C` above the plane `z = PLANE`, both the zero set of one
/// Q(3) polynomial `(z − PLANE)·(|x − C|² − R²)` on the hexahedron `[-1, 1]³`.
const C: [f64; 3] = [0.0, 0.0, 0.2];
const R: f64 = 0.35;
const PLANE: f64 = -0.7;

fn sphere_over_plane() -> ihos_mesh::Dataset {
    let a = -PLANE;
    let (c, r2) = (C[2], R * R);
    let poly = ihos_poly::Poly::from_fn(ihos_poly::Family::Q, 3, |e| match e {
        [2, 0, 1] | [0, 2, 1] | [0, 0, 3] => 1.0,
        [0, 0, 2] => a - 2.0 * c,
        [0, 0, 1] => c * c - r2 - 2.0 * a * c,
        [2, 0, 0] | [0, 2, 0] => a,
        [0, 0, 0] => a * (c * c - r2),
        _ => 0.0,
    })
    .unwrap();
    let ds = ihos_testkit::unit_cube(poly, "(z + 0.7)(|x - c|^2 - r^2)", [-1.0, 6.0]);
    let f =
        |p: [f64; 3]| (p[2] - PLANE) * (p[0].powi(2) + p[1].powi(2) + (p[2] - C[2]).powi(2) - r2);
    for p in [[0.3, -0.2, PLANE], [C[0] + R, C[1], C[2]], [0.1, 0.4, 0.9]] {
        let v = ds.cells[0].value_at(p).unwrap();
        assert!(
            (v - f(p)).abs() < 1e-12,
            "the polynomial is the product at {p:?}"
        );
    }
    ds
}

#[test]
fn a_sphere_shadows_the_plane_below_it_exactly_where_its_light_is_blocked() {
    let d = ihos_core::vec3::normalize([0.35, 0.25, -1.0]);
    let base = format!(
        "[data]\nbuiltin = \"tangle\"\n[image]\nsize = [160, 120]\n[[surface]]\niso = 0.0\n[[light]]\ndirection = [{}, {}, {}]\n",
        d[0], d[1], d[2]
    );
    let camera = Camera {
        eye: [2.2, -2.8, 3.2],
        target: [0.0, 0.0, -0.4],
        up: [0.0, 0.0, 1.0],
        projection: ihos_core::Projection::Perspective { fov_y: 40.0 },
    };
    let render = |text: &str| {
        let scene = Scene::parse(text, Path::new("test.toml")).unwrap();
        render_data(
            CpuBackend,
            Method::Ihos,
            scene,
            sphere_over_plane(),
            Some(camera),
        )
    };
    let without = render(&base);
    let with = render(&format!("{base}[effects]\nshadows = true\n"));
    assert!(same_geometry(&with.frame, &without.frame));
    // The shadow map's texel: the light's view holds the whole cell.
    let side = f64::from(effects::shadow_side((160, 120)));
    let light = effects::light_camera([[-1.0; 3], [1.0; 3]], d);
    let ihos_core::Projection::Orthographic { height } = light.projection else {
        panic!("a directional light's camera is orthographic");
    };
    let margin = 4.0 * height / side;
    let f = &with.frame;
    let (mut dark, mut lit) = (0, 0);
    for i in (0..f.color.len()).filter(|&i| f.hit(i)) {
        let ray = camera.ray(i as u32 % f.width, i as u32 / f.width, f.width, f.height);
        let p = add_scaled(ray.origin, f.depth[i], ray.dir);
        if (p[2] - PLANE).abs() > 1e-6 {
            continue; // the sphere
        }
        // The distance from the sphere's centre to the ray from p towards the light.
        let v = ihos_core::vec3::sub(C, p);
        let along = -ihos_core::vec3::dot(v, d);
        let miss = (ihos_core::vec3::dot(v, v) - along * along).sqrt();
        let (a, b) = (f.color[i], without.frame.color[i]);
        if miss < R - margin {
            dark += 1;
            assert!(
                (0..3).all(|c| a[c] < b[c])
                    && (0..3).map(|c| u32::from(b[c] - a[c])).sum::<u32>() > 30,
                "pixel {i} at {p:?} in the shadow: {a:?}, unshadowed {b:?}"
            );
        } else if miss > R + margin {
            lit += 1;
            assert_eq!(a, b, "pixel {i} at {p:?} in the light");
        }
    }
    println!("{dark} shadowed and {lit} lit plane pixels checked");
    assert!(dark > 150 && lit > 1500, "{dark} {lit}");
}

/// The distance from the point `p` to the segment `a`–`b` (image coordinates).
fn to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

/// The pixels whose centre lies within 0.3 pixels of the world segment `a`–`b` at
/// fractions `from..to`, seen by `camera`, where no surface of `frame` hides it.
fn visible_points(
    frame: &Frame,
    camera: &Camera,
    [a, b]: [[f64; 3]; 2],
    (from, to): (f64, f64),
) -> Vec<usize> {
    let (w, h) = (frame.width, frame.height);
    let mut out: Vec<usize> = (0..=400)
        .filter_map(|k| {
            let s = from + (to - from) * f64::from(k) / 400.0;
            let p = add_scaled(a, s, ihos_core::vec3::sub(b, a));
            let [x, y] = camera.project(p, w, h)?;
            let (x, y) = (x.floor(), y.floor());
            if x < 0.0 || y < 0.0 || x >= f64::from(w) || y >= f64::from(h) {
                return None;
            }
            let [pa, pb] = [a, b].map(|q| camera.project(q, w, h).unwrap());
            let i = y as usize * w as usize + x as usize;
            let t = ihos_mesh::affine::dist(p, camera.eye);
            (t < frame.depth[i] * (1.0 - 1e-6) && to_segment([x + 0.5, y + 0.5], pa, pb) <= 0.3)
                .then_some(i)
        })
        .collect();
    out.dedup();
    out
}

/// The box's twelve edges, from its corners.
fn edges([lo, hi]: [[f64; 3]; 2]) -> Vec<[[f64; 3]; 2]> {
    let corner = |k: usize| [0, 1, 2].map(|a| if k >> a & 1 == 1 { hi[a] } else { lo[a] });
    let mut out = Vec::new();
    for k in 0..8usize {
        for j in 0..8usize {
            // Corners one axis apart.
            if k < j && (k ^ j).count_ones() == 1 {
                out.push([corner(k), corner(j)]);
            }
        }
    }
    out
}

#[test]
fn the_outline_draws_the_data_s_box_where_no_surface_hides_it_and_nothing_else() {
    let base = format!("{DATA}[[surface]]\niso = 0.9\n[effects]\ncolorbar = false\n");
    let none = render(&base);
    let with = render(&format!("{base}outline = true\n"));
    let bounds = ihos_mesh::builtin::builtin("dg-flow").unwrap().bounds();
    let ink = effects::contrast(ihos_core::shade::BACKGROUND);
    let (w, h) = (with.frame.width, with.frame.height);
    let projected: Vec<[[f64; 2]; 2]> = edges(bounds)
        .iter()
        .map(|e| e.map(|p| with.camera.project(p, w, h).unwrap()))
        .collect();
    let changed = differ(&with.frame, &none.frame);
    assert!(changed.len() > 200, "{}", changed.len());
    for &i in &changed {
        let centre = [(i as u32 % w) as f64 + 0.5, (i as u32 / w) as f64 + 0.5];
        let near = projected
            .iter()
            .map(|&[a, b]| to_segment(centre, a, b))
            .fold(f64::INFINITY, f64::min);
        assert!(near <= 0.75, "pixel {i}: {near} pixels from every edge");
        assert_eq!(with.frame.color[i], ink);
    }
    let mut seen = 0;
    for e in edges(bounds) {
        for i in visible_points(&none.frame, &none.camera, e, (0.0, 1.0)) {
            assert_eq!(with.frame.color[i], ink, "pixel {i} of a visible edge");
            seen += 1;
        }
    }
    assert!(seen > 150, "{seen}");
}

#[test]
fn the_axes_start_at_the_box_s_lowest_corner_in_their_colours() {
    let base = format!("{DATA}[[surface]]\niso = 1.3\n[effects]\ncolorbar = false\n")
        .replace("[128, 96]", "[320, 240]");
    let none = render(&base);
    let with = render(&format!("{base}axes = true\n"));
    let [lo, hi] = ihos_mesh::builtin::builtin("dg-flow").unwrap().bounds();
    let len = 0.25 * (0..3).map(|a| hi[a] - lo[a]).fold(0.0, f64::max);
    let colors = [[230, 60, 50, 255], [60, 190, 70, 255], [70, 120, 240, 255]];
    for (a, color) in colors.into_iter().enumerate() {
        let mut end = lo;
        end[a] += len;
        // Beyond the first fifth, where the other axes cross it.
        let points = visible_points(&none.frame, &none.camera, [lo, end], (0.2, 1.0));
        let right = points
            .iter()
            .filter(|&&i| with.frame.color[i] == color)
            .count();
        assert!(
            points.len() > 12 && right == points.len(),
            "axis {a}: {right} of {} visible points in its colour",
            points.len()
        );
    }
    let [x, y] = with
        .camera
        .project(lo, with.frame.width, with.frame.height)
        .unwrap();
    let at = y.floor() as usize * with.frame.width as usize + x.floor() as usize;
    assert!(colors.contains(&with.frame.color[at]), "the origin's pixel");
}

#[test]
fn the_colour_bar_shows_the_colormap_from_low_to_high_with_ticks_at_the_quarters() {
    let text = format!(
        "{DATA}[[surface]]\niso = 0.9\ncolor_by = \"pressure\"\ncolormap = \"coolwarm\"\nrange = [0.7, 1.1]\n"
    );
    let r = render(&text);
    let f = &r.frame;
    let (w, h) = (f.width as usize, f.height as usize);
    let ink = effects::contrast(ihos_core::shade::BACKGROUND);
    // The bar spans the middle half of the height at the right edge: each row holds a run of
    // the map's colour at the row's height, low at the bottom.
    let (y0, y1) = (h / 4, 3 * h / 4);
    let mut bar_end = None;
    for y in y0..=y1 {
        let want = effects::rgba(Colormap::Coolwarm.color((y1 - y) as f64 / (y1 - y0) as f64));
        let run: Vec<usize> = (w / 2..w).filter(|&x| f.color[y * w + x] == want).collect();
        assert!(run.len() >= 6, "row {y}: {} pixels of {want:?}", run.len());
        assert!(run.windows(2).all(|p| p[1] == p[0] + 1), "row {y}: one run");
        let end = *run.last().unwrap();
        assert_eq!(
            *bar_end.get_or_insert(end),
            end,
            "row {y}: the bar's right side"
        );
    }
    let end = bar_end.unwrap();
    // A tick beside the bar at each quarter's row, none half-way between.
    for k in 0..5 {
        let y = y1 - (y1 - y0) * k / 4;
        assert_eq!(f.color[y * w + end + 1], ink, "tick {k} at row {y}");
        let between = y1 - (y1 - y0) * (2 * k + 1) / 8;
        if k < 4 {
            assert_ne!(f.color[between * w + end + 1], ink, "row {between}");
        }
    }
    // The labels name the quarters' values.
    let labels: Vec<String> = (0..5)
        .map(|k| effects::tick_label(0.7 + 0.1 * f64::from(k), 0.1))
        .collect();
    assert_eq!(labels, ["0.70", "0.80", "0.90", "1.00", "1.10"]);
}
