//! Running a [`Plan`]: phases 1 and 2 through the caller's [`RenderSession`] (any backend,
//! any method), then only the planned passes, each timed and its allocations recorded
//! ([`Ran`]).

use std::sync::Arc;
use std::time::Instant;

use ihos_core::shade::palette_color;
use ihos_core::{
    Backend, Camera, DepthMode, Frame, Isovalues, Params, PreparedDataset, Progress, RenderReport,
    RenderSession,
};

use crate::SceneError;
use crate::data::{ColorField, ColorFields};
use crate::effects::{self, Base, ShadowMap};
use crate::file::{Light, Scene};
use crate::plan::{PassKind, Plan, Ran, lights_of};

/// Crossings of one surface closer than this (relative to the diameter) along a ray are one
/// layer: the same root found from two cells of discontinuous data or from two quads. Two
/// sheets of one isovalue closer than this composite as one.
pub const LAYER_MERGE: f64 = 1e-3;

/// One render of a scene: the loaded data and the settings resolved from the scene and the
/// command line.
pub struct Job<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Its data, prepared.
    pub data: &'a Arc<PreparedDataset>,
    /// The isovalues (the scene's surfaces in order).
    pub isos: Isovalues,
    /// The method's parameters (with the scene's clip planes).
    pub params: Params,
    /// The camera.
    pub camera: Camera,
    /// Image size.
    pub size: (u32, u32),
    /// Depth mode of the iHOS method.
    pub depth: DepthMode,
    /// The colouring fields read so far, kept by the caller from render to render.
    pub fields: &'a ColorFields,
}

/// The isovalues of `scene`'s surfaces, or the middle of `field_range` without surfaces.
///
/// # Errors
/// Invalid isovalues (the core's message).
pub fn isovalues(scene: &Scene, field_range: [f64; 2]) -> Result<Isovalues, SceneError> {
    let values = if scene.surfaces.is_empty() {
        vec![0.5 * (field_range[0] + field_range[1])]
    } else {
        scene.surfaces.iter().map(|s| s.iso).collect()
    };
    Ok(Isovalues::new(values)?)
}

/// Runs `plan` for `job` on `session`: the frame with every planned effect, phase 2's report,
/// and what each pass did.
///
/// # Errors
/// Backend failures, and a colour-by field that cannot be read or lives on other cells.
pub fn render_plan<B: Backend>(
    job: &Job<'_>,
    plan: &Plan,
    session: &mut RenderSession<B>,
    progress: &dyn Progress,
) -> Result<(Frame, RenderReport, Vec<Ran>), SceneError> {
    let scene = job.scene;
    let mut ran = Vec::new();
    let background = scene
        .background
        .map_or(ihos_core::shade::BACKGROUND, effects::rgba);
    let opacity: Vec<f64> = (0..job.isos.values().len())
        .map(|k| scene.surfaces.get(k).map_or(1.0, |s| s.opacity))
        .collect();
    let (mut frame, report, layers) = if opacity.iter().any(|&a| a < 1.0) {
        let opaque: Vec<bool> = opacity.iter().map(|&a| a >= 1.0).collect();
        let merge = LAYER_MERGE * job.data.diameter();
        let (layers, report) = session
            .render_layers(&job.isos, &job.params, &job.camera, job.size, &opaque, merge, progress)
            ?
            .ok_or_else(|| {
                SceneError::Invalid(format!(
                    "{}: translucent surfaces: {} does not draw layers (the CPU backend and the exact method do)",
                    scene.path.display(),
                    session.backend().describe()
                ))
            })?;
        let frame = layers.front(background)?;
        (frame, report, Some(layers))
    } else {
        let (frame, report) = session.render(
            &job.isos,
            &job.params,
            &job.camera,
            job.size,
            job.depth,
            progress,
        )?;
        (frame, report, None)
    };
    let (w, h) = job.size;
    ran.push(Ran {
        kind: PassKind::Phase1,
        time: report.timings.phase1,
        buffers: Vec::new(),
        pixels: 0,
    });
    let layer_bytes = |l: &ihos_core::Layers| {
        (l.layers.len() * size_of::<ihos_core::Layer>() + 4 * l.start.len()) as u64
    };
    ran.push(Ran {
        kind: PassKind::Phase2,
        time: report.timings.phase2,
        buffers: layers
            .iter()
            .map(|l| ("layers".to_owned(), layer_bytes(l)))
            .collect(),
        pixels: frame.hits(),
    });
    // The second fields, per surface (read once per dataset: `job.fields`).
    let mut fields: Vec<Option<Arc<ColorField>>> = vec![None; scene.surfaces.len()];
    if plan.count(PassKind::ColorField) > 0 {
        for (k, s) in scene.surfaces.iter().enumerate() {
            if let Some(by) = &s.color_by {
                let t = Instant::now();
                let f = job.fields.of_surface(scene, k, by, job.data)?;
                ran.push(Ran {
                    kind: PassKind::ColorField,
                    time: t.elapsed(),
                    buffers: vec![(format!("field {}", f.name), f.bytes())],
                    pixels: 0,
                });
                fields[k] = Some(f);
            }
        }
    }
    let lights = lights_of(scene);
    let mut shadows: Vec<Option<ShadowMap>> = lights.iter().map(|_| None).collect();
    if plan.count(PassKind::Shadow) > 0 {
        let side = effects::shadow_side(job.size);
        for (k, light) in lights.iter().enumerate() {
            let Light::Directional { direction, .. } = *light else {
                continue;
            };
            let t = Instant::now();
            let camera = effects::light_camera(job.data.bounds(), direction);
            // Quad depth: the front surface's refined depth, at quad depth's cost.
            let (map, _) = session.render(
                &job.isos,
                &job.params,
                &camera,
                (side, side),
                DepthMode::Quad,
                progress,
            )?;
            let texels = map.hits();
            let map = ShadowMap::new(camera, &map);
            ran.push(Ran {
                kind: PassKind::Shadow,
                time: t.elapsed(),
                buffers: vec![(format!("shadow map {}", k + 1), 8 * map.depth.len() as u64)],
                pixels: texels,
            });
            shadows[k] = Some(map);
        }
    }
    let timed = |ran: &mut Vec<Ran>, kind: PassKind, f: &mut dyn FnMut() -> usize| {
        let t = Instant::now();
        let pixels = f();
        ran.push(Ran {
            kind,
            time: t.elapsed(),
            buffers: Vec::new(),
            pixels,
        });
    };
    if plan.count(PassKind::Shading) > 0 {
        let bases: Vec<Base<'_>> = (0..job.isos.values().len())
            .map(|k| {
                let s = scene.surfaces.get(k);
                match (
                    s.and_then(|s| s.color_by.as_ref()),
                    fields.get(k).and_then(Option::as_ref),
                ) {
                    (Some(by), Some(field)) => Base::Field {
                        colormap: by.colormap,
                        field,
                    },
                    _ => Base::Color(s.and_then(|s| s.color).unwrap_or_else(|| palette_color(k))),
                }
            })
            .collect();
        let shading = effects::Shading {
            cells: &job.data.dataset().cells,
            bases: &bases,
            lights: &lights,
            shadows: &shadows,
        };
        timed(&mut ran, PassKind::Shading, &mut || {
            match &layers {
                Some(l) => {
                    effects::composite(&mut frame, &job.camera, &shading, l, &opacity, background);
                }
                None => effects::shade(&mut frame, &job.camera, &shading),
            }
            frame.hits()
        });
    }
    if plan.count(PassKind::Background) > 0 {
        timed(&mut ran, PassKind::Background, &mut || {
            effects::background(&mut frame, background);
            (w * h) as usize - frame.hits()
        });
    }
    let ink = effects::contrast(background);
    if plan.count(PassKind::CellEdges) > 0 {
        let continuity = effects::CELL_EDGE_CONTINUITY * job.data.diameter();
        timed(&mut ran, PassKind::CellEdges, &mut || {
            effects::cell_edges(&mut frame, continuity)
        });
    }
    let legend = scene
        .surfaces
        .iter()
        .zip(&fields)
        .find_map(|(s, f)| Some((s.color_by.as_ref()?, f.as_ref()?)))
        .map(|(by, field)| effects::Legend {
            colormap: by.colormap,
            range: field.range,
            name: &field.name,
        });
    let overlay = effects::Overlay {
        camera: &job.camera,
        size: job.size,
        bounds: job.data.bounds(),
        ink,
        legend,
    };
    for kind in effects::OVERLAYS {
        if plan.count(kind) > 0 {
            timed(&mut ran, kind, &mut || {
                frame.mark(&effects::overlay(kind, &overlay))
            });
        }
    }
    Ok((frame, report, ran))
}
