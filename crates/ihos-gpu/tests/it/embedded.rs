//! Embedded rendering (`examples/embedded.rs`): ihos draws into an application's targets on
//! the application's device, depth tested against the application's own geometry.

#[expect(dead_code, reason = "the example's main is not called here")]
#[path = "../../examples/embedded.rs"]
mod example;

use ihos_core::shade::{BACKGROUND, Light, lit};
use ihos_core::{Camera, DepthMode, Isovalues, Mark, Params, PreparedDataset};
use ihos_gpu::{ColorBy, EmbedTarget, FieldColors, GpuRenderer, ShadowLight, Translucency};
use ihos_scene::PassKind;
use ihos_scene::effects::{Base, Shading, ShadowMap};

const N: u32 = 96;

/// The caller's surface colours, lights, cell edges' continuity and overlay marks.
type Look<'a> = (&'a [[f64; 3]], &'a [Light], Option<f64>, &'a [Mark]);

#[test]
fn embedded_rendering_matches_the_headless_frame_and_respects_the_callers_depth() {
    let Some(ctx) = crate::gpu_context() else {
        return;
    };
    let (device, queue) = (ctx.device.clone(), ctx.queue.clone());
    let ds = std::sync::Arc::new(PreparedDataset::new(
        ihos_mesh::builtin::builtin("tangle").unwrap(),
    ));
    let mut r = GpuRenderer::new(ctx);
    let params = Params::default();
    let data = r.upload(&ds).unwrap();
    let surfaces = r
        .phase1(&data, &Isovalues::new(vec![0.0]).unwrap(), &params)
        .unwrap();
    let camera = Camera::framing(ds.bounds());
    // Quad depth wherever the caller's depth plays no part (lavapipe refines every fragment
    // of an exact-depth draw: at 96², `ihos render --backend gpu` of this view takes 0.95 s
    // in phase 2 against 0.08 s in quad depth); exact depth for the floor, whose comparison
    // needs the refined depths.
    let headless = |r: &mut GpuRenderer, depth| {
        r.render(&data, &surfaces, &camera, (N, N), &params, depth)
            .unwrap()
            .0
    };
    let counted = r.context().read_backs();
    let (frame, info) = r
        .render(&data, &surfaces, &camera, (N, N), &params, DepthMode::Quad)
        .unwrap();
    // The read-backs are counted: a headless frame is one, its mending's refinements another.
    let mending = u64::from(info.mended.as_ref().is_some_and(|m| m.refined > 0));
    assert_eq!(r.context().read_backs(), counted + 1 + mending);
    let exact = headless(&mut r, DepthMode::Exact);
    let bg = BACKGROUND.map(|c| f64::from(c) / 255.0);
    let background = wgpu::Color {
        r: bg[0],
        g: bg[1],
        b: bg[2],
        a: bg[3],
    };
    let clip = r.clip_from_world(&data, &surfaces, &camera, 1.0);
    let bounds = ds.bounds();
    let z = 0.5 * (bounds[0][2] + bounds[1][2]);
    let mut draw_with =
        |floor, size: (u32, u32), viewport, clip_from_world, look: Look<'_>, mode| {
            let scene = example::draw_scene(&device, &queue, size, background, floor);
            let (color, depth) = (
                scene.color.create_view(&Default::default()),
                scene.depth.create_view(&Default::default()),
            );
            let target = EmbedTarget {
                color: &color,
                color_format: example::COLOR,
                depth: &depth,
                depth_format: example::DEPTH,
                size,
                viewport,
                clip_from_world,
                colors: look.0,
                color_by: None,
                lights: look.1,
                cell_edges: look.2,
                marks: look.3,
                shadows: &[],
                translucency: None,
            };
            let mut encoder = device.create_command_encoder(&Default::default());
            let read_backs = r.context().read_backs();
            r.render_into(
                &mut encoder,
                &target,
                &data,
                &surfaces,
                &camera,
                &params,
                mode,
            )
            .unwrap();
            queue.submit([encoder.finish()]);
            // ihos read nothing back (the test reads the caller's texture itself).
            assert_eq!(r.context().read_backs(), read_backs);
            example::read_color(&device, &queue, &scene.color)
        };
    // The caller's surface colours: each hit shaded as the core shades that colour (to 8-bit
    // rounding of f32 against f64), the rest untouched.
    // And with the caller's lights, each hit lit as the scene renderer lights it on the host
    // (`lit`, every light visible): a directional light from above and one from the side,
    // which light the side they face, and a dimmer headlight.
    let blue = [0.2, 0.6, 0.9];
    let unit = |v: [f64; 3]| ihos_core::vec3::normalize(v);
    let lights = [
        Light::Directional {
            direction: unit([0.3, -0.2, -1.0]),
            intensity: 0.7,
        },
        Light::Directional {
            direction: unit([-1.0, 0.5, 0.1]),
            intensity: 0.5,
        },
        Light::Headlight { intensity: 0.3 },
    ];
    let rgba = |c: [f64; 3]| c.map(|x| (x.clamp(0.0, 1.0) * 255.0).round() as u8);
    for (look, lights) in [(&[][..], &[][..]), (&lights[..], &lights[..])] {
        let coloured = draw_with(
            None,
            (N, N),
            None,
            None,
            (&[blue], look, None, &[]),
            DepthMode::Quad,
        );
        let (mut facing, mut away) = (0, 0);
        for (i, (&got, &plain)) in coloured.iter().zip(&frame.color).enumerate() {
            let (x, y) = (i as u32 % N, i as u32 / N);
            if !frame.hit(i) {
                assert_eq!(got, plain, "pixel ({x}, {y}) without a hit");
                continue;
            }
            let n = frame.normal[i].map(f64::from);
            let dir = camera.ray(x, y, N, N).dir;
            let want = match lights {
                [] => ihos_core::shade::shade(blue, n, dir),
                lights => {
                    let c = rgba(lit(blue, n, dir, lights, |_| 1.0));
                    [c[0], c[1], c[2], 255]
                }
            };
            assert!(
                (0..3).all(|c| got[c].abs_diff(want[c]) <= 1),
                "pixel ({x}, {y}): {got:?}, shaded blue {want:?} with {lights:?}"
            );
            let faces = |k: usize| match lights.get(k) {
                Some(Light::Directional { direction, .. }) => {
                    ihos_core::vec3::dot(n, *direction) < 0.0
                }
                _ => false,
            };
            facing += usize::from(faces(0));
            away += usize::from(!lights.is_empty() && !faces(0));
        }
        // The lit scene shows both sides of the first light.
        if !lights.is_empty() {
            println!("{facing} pixels face the first light, {away} face away");
            assert!(facing > 200 && away > 200, "{facing}, {away}");
        }
    }
    // The outline and the axes, as the scene renderer draws them on the headless frame: every
    // pixel the same, marks in front of the surface and behind it among them.
    let overlay = ihos_scene::effects::Overlay {
        camera: &camera,
        size: (N, N),
        bounds,
        ink: ihos_scene::effects::contrast(BACKGROUND),
        legend: None,
    };
    let marks: Vec<Mark> = [PassKind::Outline, PassKind::Axes]
        .into_iter()
        .flat_map(|k| ihos_scene::effects::overlay(k, &overlay))
        .collect();
    let mut marked = frame.clone();
    let drawn = marked.mark(&marks);
    // Marks on pixels that show the surface: in front of it (drawn) and behind it (hidden).
    let (mut in_front, mut hidden) = (0, 0);
    for m in &marks {
        let i = (m.y * N + m.x) as usize;
        if frame.hit(i) {
            if m.t < frame.depth[i] {
                in_front += 1;
            } else {
                hidden += 1;
            }
        }
    }
    println!(
        "{drawn} of {} marks drawn; on the surface's pixels {in_front} in front, {hidden} hidden",
        marks.len()
    );
    assert!(in_front > 20 && hidden > 20, "{in_front}, {hidden}");
    let drawn_marks = draw_with(
        None,
        (N, N),
        None,
        None,
        (&[], &[], None, &marks),
        DepthMode::Quad,
    );
    let differ: Vec<usize> = (0..drawn_marks.len())
        .filter(|&i| drawn_marks[i] != marked.color[i])
        .collect();
    assert!(
        differ.is_empty(),
        "{} pixels differ from the host's marks, the first ({}, {})",
        differ.len(),
        differ.first().map_or(0, |i| i % N as usize),
        differ.first().map_or(0, |i| i / N as usize)
    );
    let mut draw_in = |floor, size, viewport, clip_from_world, edges, mode| {
        draw_with(
            floor,
            size,
            viewport,
            clip_from_world,
            (&[], &[], edges, &[]),
            mode,
        )
    };
    // Over an empty scene: the headless frame's colours, pixel for pixel.
    assert_eq!(
        draw_in(None, (N, N), None, None, None, DepthMode::Quad),
        frame.color
    );
    // Over the floor, in exact depth: `surface`'s colours where the surface is nearer than
    // the floor (to 8-bit rounding), the floor's where not.
    let floor = || Some(example::Floor { clip, bounds, z });
    let floor_color = example::FLOOR.map(|c| (c * 255.0).round() as u8);
    let check_floor = |drawn: &[[u8; 4]], surface: &[[u8; 4]]| {
        let (mut in_front, mut behind) = (0, 0);
        for y in 0..N {
            for x in 0..N {
                let i = (y * N + x) as usize;
                let ray = camera.ray(x, y, N, N);
                let t = (z - ray.origin[2]) / ray.dir[2];
                let p = [0, 1].map(|a| ray.origin[a] + t * ray.dir[a]);
                let on_floor =
                    t > 0.0 && (0..2).all(|a| p[a] > bounds[0][a] && p[a] < bounds[1][a]);
                if !on_floor || !exact.hit(i) {
                    continue;
                }
                let margin = 1e-3 * ds.diameter();
                if exact.depth[i] < t - margin {
                    let (got, want) = (drawn[i], surface[i]);
                    assert!(
                        (0..3).all(|c| got[c].abs_diff(want[c]) <= 1),
                        "pixel ({x}, {y}) in front: {got:?}, want {want:?}"
                    );
                    in_front += 1;
                } else if exact.depth[i] > t + margin {
                    assert_eq!(drawn[i], floor_color, "pixel ({x}, {y}) behind");
                    behind += 1;
                }
            }
        }
        println!("{in_front} surface pixels in front of the floor, {behind} behind it");
        assert!(in_front > 200 && behind > 200);
    };
    check_floor(
        &draw_in(floor(), (N, N), None, None, None, DepthMode::Exact),
        &exact.color,
    );
    // With the cell edges the frame is composed into the caller's targets at its refined
    // depths: in front of the floor, the headless frame with the scene renderer's edges.
    let continuity = ihos_scene::effects::CELL_EDGE_CONTINUITY * ds.diameter();
    let mut edged = exact.clone();
    let edges = ihos_scene::effects::cell_edges(&mut edged, continuity);
    assert!(edges > 20, "{edges} edge pixels");
    check_floor(
        &draw_in(
            floor(),
            (N, N),
            None,
            None,
            Some(continuity),
            DepthMode::Exact,
        ),
        &edged.color,
    );
    // The caller's own world → clip matrix (here the same one, passed explicitly): the same
    // picture, so the composition with ihos's normalised coordinates is right — but for
    // pixels where two quads tie and the composed matrix's f32 rounding picks the other
    // (printed: none of the hit pixels here).
    let with_clip = draw_in(None, (N, N), None, Some(clip), None, DepthMode::Quad);
    let differ = with_clip
        .iter()
        .zip(&frame.color)
        .filter(|(a, b)| a != b)
        .count();
    println!(
        "{differ} of {} hit pixels differ with the caller's matrix",
        frame.hits()
    );
    assert!(differ <= (N * N / 1000) as usize, "{differ} pixels differ");
    // A viewport: the right half of a 2N × N target shows the headless frame, the left half
    // is untouched (the rays follow the viewport, not the target).
    let wide = draw_in(
        None,
        (2 * N, N),
        Some([N, 0, N, N]),
        None,
        None,
        DepthMode::Quad,
    );
    let bg8 = BACKGROUND;
    for y in 0..N as usize {
        for x in 0..N as usize {
            let row = y * 2 * N as usize;
            assert_eq!(wide[row + x], bg8, "left half, pixel ({x}, {y})");
            assert_eq!(
                wide[row + N as usize + x],
                frame.color[y * N as usize + x],
                "viewport pixel ({x}, {y})"
            );
        }
    }
}

/// The GPU renderer of the tests below, with tangle uploaded and its surfaces at `isos`.
fn tangle_on_the_gpu(
    isos: impl FnOnce([f64; 2]) -> Vec<f64>,
) -> Option<(
    std::sync::Arc<PreparedDataset>,
    GpuRenderer,
    ihos_gpu::GpuDataset,
    ihos_gpu::GpuSurfaces,
)> {
    let ctx = crate::gpu_context()?;
    let ds = std::sync::Arc::new(PreparedDataset::new(
        ihos_mesh::builtin::builtin("tangle").unwrap(),
    ));
    let mut r = GpuRenderer::new(ctx);
    let data = r.upload(&ds).unwrap();
    let isos = Isovalues::new(isos(ds.dataset().field_range)).unwrap();
    let surfaces = r.phase1(&data, &isos, &Params::default()).unwrap();
    Some((ds, r, data, surfaces))
}

/// An empty scene of the example's background, N × N, and views of its targets.
struct Canvas {
    scene: example::Scene,
    color: wgpu::TextureView,
    depth: wgpu::TextureView,
}

impl Canvas {
    fn new(r: &GpuRenderer) -> Self {
        let (device, queue) = (&r.context().device, &r.context().queue);
        let bg = BACKGROUND.map(|c| f64::from(c) / 255.0);
        let background = wgpu::Color {
            r: bg[0],
            g: bg[1],
            b: bg[2],
            a: bg[3],
        };
        let scene = example::draw_scene(device, queue, (N, N), background, None);
        Self {
            color: scene.color.create_view(&Default::default()),
            depth: scene.depth.create_view(&Default::default()),
            scene,
        }
    }

    /// An embedding target of the example's formats over the canvas, nothing asked for but
    /// the lights (the tests set the other fields).
    fn target<'t>(&'t self, lights: &'t [Light]) -> EmbedTarget<'t> {
        EmbedTarget {
            color: &self.color,
            color_format: example::COLOR,
            depth: &self.depth,
            depth_format: example::DEPTH,
            size: (N, N),
            viewport: None,
            clip_from_world: None,
            colors: &[],
            color_by: None,
            lights,
            cell_edges: None,
            marks: &[],
            shadows: &[],
            translucency: None,
        }
    }

    /// The colours `render_into` draws into `target` (over this canvas), which must read
    /// nothing back.
    fn drawn(
        &self,
        r: &mut GpuRenderer,
        (data, surfaces): (&ihos_gpu::GpuDataset, &ihos_gpu::GpuSurfaces),
        camera: &Camera,
        depth_mode: DepthMode,
        target: &EmbedTarget<'_>,
    ) -> Vec<[u8; 4]> {
        let (device, queue) = (r.context().device.clone(), r.context().queue.clone());
        let mut encoder = device.create_command_encoder(&Default::default());
        let read_backs = r.context().read_backs();
        r.render_into(
            &mut encoder,
            target,
            data,
            surfaces,
            camera,
            &Params::default(),
            depth_mode,
        )
        .unwrap();
        queue.submit([encoder.finish()]);
        assert_eq!(r.context().read_backs(), read_backs, "ihos read back");
        example::read_color(&device, &queue, &self.scene.color)
    }
}

/// The shadow maps the scene renderer would shade with, per light of `count`: those of
/// `shadows` drawn headless by the GPU backend from their lights.
fn host_shadow_maps(
    r: &mut GpuRenderer,
    (data, surfaces): (&ihos_gpu::GpuDataset, &ihos_gpu::GpuSurfaces),
    shadows: &[ShadowLight],
    count: usize,
) -> Vec<Option<ShadowMap>> {
    (0..count)
        .map(|k| {
            let s = shadows.iter().find(|s| s.light == k)?;
            let (map, _) = r
                .render(
                    data,
                    surfaces,
                    &s.camera,
                    (s.side, s.side),
                    &Params::default(),
                    DepthMode::Quad,
                )
                .unwrap();
            Some(ShadowMap::new(s.camera, &map))
        })
        .collect()
}

/// The hits of `want` whose colour in `got` differs by more than 1/255; the pixels without a
/// hit must be equal.
fn hits_differing(got: &[[u8; 4]], want: &ihos_core::Frame) -> usize {
    let mut differ = 0;
    for (i, (g, w)) in got.iter().zip(&want.color).enumerate() {
        if want.hit(i) {
            differ += usize::from((0..3).any(|c| g[c].abs_diff(w[c]) > 1));
        } else {
            assert_eq!(g, w, "pixel {i} without a hit");
        }
    }
    differ
}

/// Shadows drawn on the device: each hit shaded anew with the device's shadow maps, as the
/// scene renderer shades the headless frame with the host's (`ShadowMap::visibility`, maps
/// drawn by the GPU backend from the lights): every pixel within 1/255 but where the 3×3
/// filter's f32 and f64 decisions part (printed; at most 1 in 500 of the hits), both lit and
/// shadowed hits among them.
#[test]
fn shadows_on_the_device_are_the_scene_renderers() {
    let Some((ds, mut r, data, surfaces)) = tangle_on_the_gpu(|_| vec![0.0]) else {
        return;
    };
    let params = Params::default();
    let mut orbit = ihos_core::orbit::Orbit::new(&Camera::framing(ds.bounds()));
    orbit.rotate(30.0, 20.0);
    let camera = orbit.camera();
    let unit = ihos_core::vec3::normalize;
    let lights = [
        Light::Directional {
            direction: unit([0.4, -0.3, -1.0]),
            intensity: 0.8,
        },
        Light::Headlight { intensity: 0.3 },
        Light::Directional {
            direction: unit([-1.0, 0.2, -0.2]),
            intensity: 0.5,
        },
    ];
    let side = ihos_scene::effects::shadow_side((N, N));
    let shadows: Vec<ShadowLight> = [0, 2]
        .into_iter()
        .map(|light| {
            let Light::Directional { direction, .. } = lights[light] else {
                unreachable!()
            };
            ShadowLight {
                light,
                camera: ihos_scene::effects::light_camera(ds.bounds(), direction),
                side,
            }
        })
        .collect();
    // The host's: the headless frame shaded with maps the GPU backend drew from the lights.
    let (mut want, _) = r
        .render(&data, &surfaces, &camera, (N, N), &params, DepthMode::Quad)
        .unwrap();
    let maps = host_shadow_maps(&mut r, (&data, &surfaces), &shadows, lights.len());
    let bases = [Base::Color(ihos_core::shade::palette_color(0))];
    let shading = Shading {
        cells: &ds.dataset().cells,
        bases: &bases,
        lights: &lights,
        shadows: &maps,
    };
    let mut unshadowed = want.clone();
    let none: Vec<Option<ShadowMap>> = lights.iter().map(|_| None).collect();
    let plain = Shading {
        shadows: &none,
        ..shading
    };
    ihos_scene::effects::shade(&mut unshadowed, &camera, &plain);
    ihos_scene::effects::shade(&mut want, &camera, &shading);
    // The device's.
    let canvas = Canvas::new(&r);
    let target = EmbedTarget {
        shadows: &shadows,
        ..canvas.target(&lights)
    };
    let got = canvas.drawn(
        &mut r,
        (&data, &surfaces),
        &camera,
        DepthMode::Quad,
        &target,
    );
    let differ = hits_differing(&got, &want);
    let shadowed = (0..got.len())
        .filter(|&i| want.hit(i) && want.color[i] != unshadowed.color[i])
        .count();
    println!(
        "{differ} of {} hits differ from the host's shading; {shadowed} in a shadow",
        want.hits()
    );
    assert!(
        shadowed > 100 && shadowed + 100 < want.hits(),
        "{shadowed} shadowed"
    );
    assert!(differ * 500 <= want.hits(), "{differ} pixels differ");
}

/// Translucency on the device: the layers peeled and composited there equal the scene
/// renderer's composite of the GPU backend's peeled layers (`effects::composite`, within
/// 1/255 but at most 1 in 500 of the hits), hundreds of pixels showing a layer behind another,
/// with the front layer's cell edges and each sheet coloured by a field of its own.
#[test]
fn translucent_layers_on_the_device_are_the_scene_renderers() {
    use ihos_core::Backend;
    let Some((ds, mut r, data, surfaces)) =
        tangle_on_the_gpu(|[f0, f1]| vec![f0 + 0.45 * (f1 - f0), f0 + 0.55 * (f1 - f0)])
    else {
        return;
    };
    let params = Params::default();
    let camera = Camera::framing(ds.bounds());
    let opacity = [0.45, 1.0];
    let merge = ihos_scene::render::LAYER_MERGE * ds.diameter();
    let continuity = ihos_scene::effects::CELL_EDGE_CONTINUITY * ds.diameter();
    let lights = [Light::Headlight { intensity: 1.0 }];
    // The host's: the GPU backend's layers, composited and edged by the scene renderer.
    let (layers, _) = r
        .phase2_layers(
            &data,
            &surfaces,
            &camera,
            (N, N),
            &params,
            &[false, true],
            merge,
        )
        .unwrap()
        .unwrap();
    let mut want = layers.front(BACKGROUND).unwrap();
    // Each sheet coloured by a field of its own, in a map of its own (the peeled layers
    // evaluate them).
    let fields = [world_product(&ds, [0, 1]), world_product(&ds, [1, 2])];
    let on_device = r
        .upload_color_fields(&data, &fields.each_ref().map(|f| (&f.polys[..], f.range)))
        .unwrap();
    let colormaps = [
        ihos_scene::Colormap::Viridis,
        ihos_scene::Colormap::Coolwarm,
    ];
    let bases = [0, 1].map(|k| Base::Field {
        colormap: colormaps[k],
        field: &fields[k],
    });
    let shading = Shading {
        cells: &ds.dataset().cells,
        bases: &bases,
        lights: &lights,
        shadows: &[None],
    };
    ihos_scene::effects::composite(&mut want, &camera, &shading, &layers, &opacity, BACKGROUND);
    let mut opaque = want.clone();
    ihos_scene::effects::shade(&mut opaque, &camera, &shading);
    let edges = ihos_scene::effects::cell_edges(&mut want, continuity);
    // The device's.
    let canvas = Canvas::new(&r);
    let target = EmbedTarget {
        cell_edges: Some(continuity),
        color_by: Some(ColorBy {
            fields: &on_device,
            surfaces: &[0, 1].map(|field| {
                Some(FieldColors {
                    field,
                    colormap: colormaps[field].table(),
                })
            }),
        }),
        translucency: Some(Translucency {
            opacity: &opacity,
            merge,
        }),
        ..canvas.target(&lights)
    };
    let got = canvas.drawn(
        &mut r,
        (&data, &surfaces),
        &camera,
        DepthMode::Exact,
        &target,
    );
    let differ = hits_differing(&got, &want);
    let see_through = (0..got.len())
        .filter(|&i| layers.pixel(i).len() > 1 && want.color[i] != opaque.color[i])
        .count();
    println!(
        "{differ} of {} hits differ from the host's composite; {see_through} show a layer behind, {edges} edge pixels",
        want.hits()
    );
    assert!(see_through > 200, "{see_through} see through");
    assert!(differ * 500 <= want.hits(), "{differ} pixels differ");
}

/// A second field on `ds`'s cells: the product of world coordinates `a` and `b` (each scaled
/// to [0, 1] over the data's box), degree 2 in each cell's local coordinates, whatever the
/// data's degree.
fn world_product(ds: &PreparedDataset, [a, b]: [usize; 2]) -> ihos_scene::data::ColorField {
    let [lo, hi] = ds.bounds();
    let polys = ds
        .dataset()
        .cells
        .iter()
        .map(|c| {
            let family = c.poly.family();
            // Each world coordinate, affine in ξ and scaled to [0, 1] over the data's box:
            // (constant, ∂/∂ξ).
            let coord = |a: usize| {
                let s = 1.0 / (hi[a] - lo[a]);
                (
                    (c.to_world.b[a] - lo[a]) * s,
                    c.to_world.a[a].map(|x| x * s),
                )
            };
            let ((x0, xd), (y0, yd)) = (coord(a), coord(b));
            let mut coeffs = vec![0.0; family.count(2)];
            let mut add = |e: [u32; 3], v: f64| {
                coeffs[ihos_poly::index(family, 2, e).unwrap()] += v;
            };
            add([0, 0, 0], x0 * y0);
            for i in 0..3 {
                let mut e = [0; 3];
                e[i] = 1;
                add(e, x0 * yd[i] + y0 * xd[i]);
                for j in 0..3 {
                    let mut e = e;
                    e[j] += 1;
                    add(e, xd[i] * yd[j]);
                }
            }
            ihos_poly::Poly::new(family, 2, coeffs).unwrap()
        })
        .collect();
    ihos_scene::data::ColorField {
        name: format!("{}·{}", ["x", "y", "z"][a], ["x", "y", "z"][b]),
        polys,
        range: [0.1, 0.7],
    }
}

/// The shading tests' lights: a directional one from the side (the shadowed one) and a
/// headlight.
fn two_lights() -> [Light; 2] {
    [
        Light::Directional {
            direction: ihos_core::vec3::normalize([0.4, -0.3, -1.0]),
            intensity: 0.8,
        },
        Light::Headlight { intensity: 0.3 },
    ]
}

/// The scene renderer's shading of tangle's headless frame (exact depth, framing camera)
/// with `bases` and `lights`, against the device's, for the unshadowed pass and the pass with
/// the shadow map of light `lights.0[lights.1]` (directional): `render_into` draws all but at
/// most 1 in 500 hits within 1/255 of it (asserted). Returns the host's shaded frames. The
/// target has the surfaces' `colors` and `color_by`.
fn against_the_host(
    r: &mut GpuRenderer,
    ds: &PreparedDataset,
    (data, surfaces): (&ihos_gpu::GpuDataset, &ihos_gpu::GpuSurfaces),
    (bases, lights): (&[Base<'_>], (&[Light], usize)),
    (colors, color_by): (&[[f64; 3]], Option<ColorBy<'_>>),
) -> Vec<ihos_core::Frame> {
    let camera = Camera::framing(ds.bounds());
    let (frame, _) = r
        .render(
            data,
            surfaces,
            &camera,
            (N, N),
            &Params::default(),
            DepthMode::Exact,
        )
        .unwrap();
    let (lights, shadowing) = lights;
    let Light::Directional { direction, .. } = lights[shadowing] else {
        panic!("light {shadowing} casts no shadow map: not directional");
    };
    let shadows = [ShadowLight {
        light: shadowing,
        camera: ihos_scene::effects::light_camera(ds.bounds(), direction),
        side: ihos_scene::effects::shadow_side((N, N)),
    }];
    let maps = host_shadow_maps(r, (data, surfaces), &shadows, lights.len());
    let none: Vec<Option<ShadowMap>> = (0..lights.len()).map(|_| None).collect();
    [false, true]
        .into_iter()
        .map(|shadowed| {
            let canvas = Canvas::new(r);
            let shading = Shading {
                cells: &ds.dataset().cells,
                bases,
                lights,
                shadows: if shadowed { &maps } else { &none },
            };
            let mut want = frame.clone();
            ihos_scene::effects::shade(&mut want, &camera, &shading);
            let target = EmbedTarget {
                colors,
                color_by,
                shadows: if shadowed { &shadows } else { &[] },
                ..canvas.target(lights)
            };
            let got = canvas.drawn(r, (data, surfaces), &camera, DepthMode::Exact, &target);
            let differ = hits_differing(&got, &want);
            println!(
                "shadowed {shadowed}: {differ} of {} hits differ from the host's shading",
                want.hits()
            );
            assert!(differ * 500 <= want.hits(), "{differ} pixels differ");
            want
        })
        .collect()
}

/// Colour by a field on the device: each hit's colour from the field's own polynomial at the
/// hit, through the colour map, as the scene renderer's shading colours the headless frame
/// (`Base::Field`) — drawn straight into the caller's target, and composed with a shadowed
/// light (each hit shaded anew from its ids) — within 1/255 on all but at most 1 in 500 hits,
/// the field's colours spread over the map.
#[test]
fn colour_by_a_field_on_the_device_is_the_scene_renderers() {
    let Some((ds, mut r, data, surfaces)) = tangle_on_the_gpu(|_| vec![0.0]) else {
        return;
    };
    let field = world_product(&ds, [0, 1]);
    let on_device = r
        .upload_color_fields(&data, &[(&field.polys, field.range)])
        .unwrap();
    let colormap = ihos_scene::Colormap::Coolwarm;
    let bases = [Base::Field {
        colormap,
        field: &field,
    }];
    let by_field = [Some(FieldColors {
        field: 0,
        colormap: colormap.table(),
    })];
    let by = ColorBy {
        fields: &on_device,
        surfaces: &by_field,
    };
    let lights = two_lights();
    let passes = against_the_host(
        &mut r,
        &ds,
        (&data, &surfaces),
        (&bases, (&lights, 0)),
        (&[], Some(by)),
    );
    for want in passes {
        let mut colours: Vec<[u8; 4]> = (0..want.color.len())
            .filter(|&i| want.hit(i))
            .map(|i| want.color[i])
            .collect();
        colours.sort_unstable();
        colours.dedup();
        assert!(colours.len() > 500, "{} colours", colours.len());
    }
}

/// More surfaces than the palette holds, on the device: nine nested sheets of tangle, eight
/// with colours of their own (the ninth the palette's of its index), the eighth coloured by a
/// field instead, drawn straight into the caller's target and composed with a shadowed
/// light, each equal to the scene renderer's shading of the headless frame within 1/255 on
/// all but at most 1 in 500 hits, the sheets past the palette's six in the frame.
#[test]
fn surfaces_past_the_palette_have_their_own_looks_on_the_device() {
    let Some((ds, mut r, data, surfaces)) = tangle_on_the_gpu(|[lo, hi]| {
        (1..=9)
            .map(|k| lo + (hi - lo) * f64::from(k) / 10.0)
            .collect()
    }) else {
        return;
    };
    let field = world_product(&ds, [1, 2]);
    let on_device = r
        .upload_color_fields(&data, &[(&field.polys, field.range)])
        .unwrap();
    let colormap = ihos_scene::Colormap::Viridis;
    let colors: Vec<[f64; 3]> = (0..8)
        .map(|k| {
            let x = f64::from(k) / 7.0;
            [0.2 + 0.7 * x, 0.9 - 0.6 * x, 0.4 + 0.3 * (x - 0.5).abs()]
        })
        .collect();
    let bases: Vec<Base<'_>> = (0..9)
        .map(|k| match k {
            7 => Base::Field {
                colormap,
                field: &field,
            },
            8 => Base::Color(ihos_core::shade::palette_color(8)),
            _ => Base::Color(colors[k]),
        })
        .collect();
    let mut by_field = vec![None; 9];
    by_field[7] = Some(FieldColors {
        field: 0,
        colormap: colormap.table(),
    });
    let by = ColorBy {
        fields: &on_device,
        surfaces: &by_field,
    };
    let lights = two_lights();
    let passes = against_the_host(
        &mut r,
        &ds,
        (&data, &surfaces),
        (&bases, (&lights, 0)),
        (&colors, Some(by)),
    );
    for want in passes {
        let shown: std::collections::BTreeSet<u8> = (0..want.depth.len())
            .filter(|&i| want.hit(i))
            .map(|i| want.surface[i])
            .collect();
        // The surfaces past the palette show (the inner sheets, 0 and 1, are hidden).
        assert!(
            [6, 7, 8].iter().all(|k| shown.contains(k)),
            "sheets shown: {shown:?}"
        );
    }
}

/// More lights than eight on the device: twelve, eleven directional ones from around the data
/// and a headlight, the eleventh shadowed, as the scene renderer shades the headless frame
/// with them, drawn straight and composed, within 1/255 on all but at most 1 in 500 hits.
#[test]
fn a_dozen_lights_shade_on_the_device_as_on_the_host() {
    let Some((ds, mut r, data, surfaces)) = tangle_on_the_gpu(|_| vec![0.0]) else {
        return;
    };
    let mut lights: Vec<Light> = (0..11)
        .map(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / 11.0;
            Light::Directional {
                direction: ihos_core::vec3::normalize([a.cos(), a.sin(), -0.8]),
                intensity: 0.05 + 0.01 * f64::from(k),
            }
        })
        .collect();
    lights.push(Light::Headlight { intensity: 0.2 });
    let bases = [Base::Color([0.8, 0.5, 0.3])];
    against_the_host(
        &mut r,
        &ds,
        (&data, &surfaces),
        (&bases, (&lights, 10)),
        (&[[0.8, 0.5, 0.3]], None),
    );
}

/// By the walk (`Visibility::Walk`, the default on a GPU), the device's frames — headless,
/// composed into a caller's target (as a GPU's viewer draws every scene then) and drawn from
/// a light for its shadow map — are shaded as the scene renderer shades the walk's headless
/// frame, within 1/255 on all but at most 1 in 500 hits, shadowed and not.
#[test]
fn the_walks_frames_shade_on_the_device_as_on_the_host() {
    let Some((ds, mut r, data, surfaces)) = tangle_on_the_gpu(|_| vec![0.0]) else {
        return;
    };
    r.set_visibility(ihos_gpu::Visibility::Walk { rounds: 4 });
    let lights = two_lights();
    let bases = [Base::Color([0.3, 0.7, 0.5])];
    against_the_host(
        &mut r,
        &ds,
        (&data, &surfaces),
        (&bases, (&lights, 0)),
        (&[[0.3, 0.7, 0.5]], None),
    );
}

/// A render through `RenderSession::render_with` whose phase 2 waits for the device (as the
/// viewer's does, to time it) gets phase 1's sample count for its report with that wait: no
/// read-back of its own, and the count the blocking read gives.
#[test]
fn render_with_counts_phase_1_samples_without_a_read_back() {
    let Some((ds, r, data, surfaces)) = tangle_on_the_gpu(|_| vec![0.0]) else {
        return;
    };
    let want = r.sample_count(&surfaces).unwrap();
    let ctx = r.context().clone();
    let mut session = ihos_core::RenderSession::new(r, std::sync::Arc::clone(&ds)).unwrap();
    drop((data, surfaces));
    let before = ctx.read_backs();
    let ((), report) = session
        .render_with(
            &Isovalues::new(vec![0.0]).unwrap(),
            &Params::default(),
            &Camera::framing(ds.bounds()),
            (N, N),
            &ihos_core::NoProgress,
            |r, _, _| {
                r.context()
                    .device
                    .poll(wgpu::PollType::wait_indefinitely())
                    .unwrap();
                Ok(((), ihos_core::Phase2Stats::default()))
            },
        )
        .unwrap();
    assert_eq!(ctx.read_backs(), before, "the count was read back");
    assert!(want > 1000, "{want} samples");
    assert_eq!(report.phase1.samples, want);
}
