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
    let data = Arc::new(PreparedDataset::new(
        ihos_scene::data::load(&scene.data).unwrap(),
    ));
    let mut camera = Camera::framing(data.bounds());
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
