//! [`Embedded`]: the GPU backend's interactive pictures drawn on the window's device through
//! its embedding API ([`ihos_gpu::GpuRenderer::render_into`]) into a texture that the window
//! shows as it is — no read-back, no upload but the overlays' marks (and, once per set of
//! fields, the colouring fields). Used for scenes whose plan is phases 1 and 2, a background
//! colour, surface colours or fields colouring surfaces, the scene's lights and their
//! shadows, translucency, the cell edges, the outline, the axes and the colour bar (which the
//! device draws as the host would) alone, of any number of surfaces; scenes of more than
//! [`MAX_LIGHTS`] lights go through the scene renderer's read-back frame instead.

use std::sync::Arc;

use ihos_core::Method;
use ihos_core::constants::MAX_LIGHTS;
use ihos_core::shade::palette_color;
use ihos_core::{
    DatasetId, Mark, Phase2Stats, PreparedDataset, Progress, RenderReport, RenderSession,
};
use ihos_gpu::{
    ColorBy as DeviceColorBy, EmbedTarget, FieldColors, GpuColorFields, GpuContext, GpuError,
    GpuRenderer, ShadowLight, Translucency,
};
use ihos_scene::data::{ColorField, ColorFields};
use ihos_scene::effects::{self, CELL_EDGE_CONTINUITY};
use ihos_scene::plan::lights_of;
use ihos_scene::{ColorBy, Colormap, Light, PassKind, Plan, Scene};

use crate::worker::{DeviceDraw, Failure, Picture, Request};

/// The picture's formats: those of the headless frame's colour and depth, so that the
/// pictures equal `ihos render --backend gpu`'s.
const COLOR: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The picture's targets, kept while the size stays, and the colouring fields, kept while the
/// data and the fields stay.
#[derive(Default)]
pub struct Embedded {
    targets: Option<(wgpu::Texture, wgpu::Texture)>,
    colouring: Option<Colouring>,
}

/// The colouring fields on the window's device: what they were loaded for, the fields (their
/// names and ranges for the colour bar) and, once uploaded, the device's copy.
struct Colouring {
    data: DatasetId,
    by: Vec<ColorBy>,
    fields: Vec<Arc<ColorField>>,
    on_device: Option<GpuColorFields>,
}

impl Embedded {
    /// The picture's colour and depth textures of `(w, h)`.
    ///
    /// # Errors
    /// [`GpuError::OutOfMemory`] when the device cannot hold them.
    fn targets(
        &mut self,
        ctx: &GpuContext,
        (w, h): (u32, u32),
    ) -> Result<(wgpu::Texture, wgpu::Texture), GpuError> {
        let size = wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        };
        if let Some(t) = self.targets.as_ref().filter(|t| t.0.size() == size) {
            return Ok(t.clone());
        }
        self.targets = None; // release the old size first
        let texture = |format, usage| {
            ctx.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("ihos viewer picture (embedded)"),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | usage,
                view_formats: &[],
            })
        };
        let made = ctx.allocating(
            &format!("the viewer's {w}x{h} picture"),
            u64::from(w) * u64::from(h) * 8,
            || {
                (
                    texture(COLOR, wgpu::TextureUsages::TEXTURE_BINDING),
                    texture(DEPTH, wgpu::TextureUsages::empty()),
                )
            },
        )?;
        self.targets = Some(made.clone());
        Ok(made)
    }
}

impl DeviceDraw<GpuRenderer> for Embedded {
    fn draw(
        &mut self,
        session: &mut RenderSession<GpuRenderer>,
        (prepared, cache): (&PreparedDataset, &ColorFields),
        request: &Request,
        progress: &dyn Progress,
    ) -> Result<Option<(Picture, RenderReport)>, Failure> {
        let plan = Plan::new(&request.scene, Method::Ihos, true, request.size)?;
        let Some(look) = device_look(&request.scene, &plan) else {
            return Ok(None);
        };
        let edges = look
            .cell_edges
            .then(|| CELL_EDGE_CONTINUITY * prepared.diameter());
        let ctx = session.backend().context().clone();
        let (color, depth) = self.targets(&ctx, request.size)?;
        let background8 = request
            .scene
            .background
            .map_or(ihos_core::shade::BACKGROUND, effects::rgba);
        let background = background8.map(|c| f64::from(c) / 255.0);
        // The colouring fields, read once per data and fields.
        let kept = self
            .colouring
            .as_ref()
            .is_some_and(|c| c.data == prepared.id() && c.by == look.fields);
        if !kept {
            self.colouring = None; // release the old ones first
            if !look.fields.is_empty() {
                let scene = &request.scene;
                let fields = look
                    .fields
                    .iter()
                    .enumerate()
                    .map(|(f, by)| {
                        // Named, as the scene renderer names it, by the first surface it
                        // colours.
                        let k = look
                            .colored
                            .iter()
                            .position(|c| c.is_some_and(|c| c.0 == f));
                        cache.of_surface(scene, k.unwrap_or(0), by, prepared)
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                self.colouring = Some(Colouring {
                    data: prepared.id(),
                    by: look.fields.clone(),
                    fields,
                    on_device: None,
                });
            }
        }
        // The outline's, the axes' and the colour bar's marks for this view, drawn by the
        // device.
        let overlay = effects::Overlay {
            camera: &request.camera,
            size: request.size,
            bounds: prepared.bounds(),
            ink: effects::contrast(background8),
            // The first coloured surface's field and map, as the scene renderer's.
            legend: look
                .colored
                .iter()
                .flatten()
                .next()
                .zip(self.colouring.as_ref())
                .map(|(&(f, colormap), c)| effects::Legend {
                    colormap,
                    range: c.fields[f].range,
                    name: &c.fields[f].name,
                }),
        };
        let marks: Vec<Mark> = effects::OVERLAYS
            .into_iter()
            .filter(|&k| plan.count(k) > 0)
            .flat_map(|k| effects::overlay(k, &overlay))
            .collect();
        // The shadow maps of the directional lights, as the scene renderer makes them.
        let side = effects::shadow_side(request.size);
        let shadows: Vec<ShadowLight> = if look.shadows {
            look.lights
                .iter()
                .enumerate()
                .filter_map(|(light, l)| match *l {
                    Light::Directional { direction, .. } => Some(ShadowLight {
                        light,
                        camera: effects::light_camera(prepared.bounds(), direction),
                        side,
                    }),
                    Light::Headlight { .. } => None,
                })
                .collect()
        } else {
            Vec::new()
        };
        let color_view = color.create_view(&Default::default());
        let depth_view = depth.create_view(&Default::default());
        let colouring = &mut self.colouring;
        let ((), report) = session.render_with(
            &request.isos,
            &request.params,
            &request.camera,
            request.size,
            progress,
            |renderer, data, surfaces| {
                let colored: Vec<Option<FieldColors<'_>>> = look
                    .colored
                    .iter()
                    .map(|c| {
                        c.map(|(field, map)| FieldColors {
                            field,
                            colormap: map.table(),
                        })
                    })
                    .collect();
                let color_by = match colouring.as_mut() {
                    Some(c) => {
                        if c.on_device.is_none() {
                            let fields: Vec<_> =
                                c.fields.iter().map(|f| (&f.polys[..], f.range)).collect();
                            c.on_device = Some(renderer.upload_color_fields(data, &fields)?);
                        }
                        c.on_device.as_ref().map(|fields| DeviceColorBy {
                            fields,
                            surfaces: &colored,
                        })
                    }
                    None => None,
                };
                let mut encoder = ctx.device.create_command_encoder(&Default::default());
                clear(&mut encoder, &color_view, &depth_view, background);
                renderer.render_into(
                    &mut encoder,
                    &EmbedTarget {
                        color: &color_view,
                        color_format: COLOR,
                        depth: &depth_view,
                        depth_format: DEPTH,
                        size: request.size,
                        viewport: None,
                        clip_from_world: None,
                        colors: &look.colors,
                        color_by,
                        lights: &look.lights,
                        cell_edges: edges,
                        marks: &marks,
                        shadows: &shadows,
                        translucency: look.opacity.as_ref().map(|opacity| Translucency {
                            opacity,
                            merge: ihos_scene::render::LAYER_MERGE * prepared.diameter(),
                        }),
                    },
                    data,
                    surfaces,
                    &request.camera,
                    &request.params,
                    request.depth,
                )?;
                ctx.queue.submit([encoder.finish()]);
                // Phase 2's time is the device's: wait for it.
                ctx.device
                    .poll(wgpu::PollType::wait_indefinitely())
                    .map_err(|e| GpuError::Readback(e.to_string()))?;
                Ok(((), Phase2Stats::default()))
            },
        )?;
        Ok(Some((Picture::Texture(color), report)))
    }
}

/// How the device shades a scene it draws alone: the surfaces' colours and the lights.
#[derive(Clone, Debug, PartialEq)]
pub struct DeviceLook {
    /// Per surface its colour.
    pub colors: Vec<[f64; 3]>,
    /// The fields that colour surfaces, each once (a scene's `color_by` but its colour map,
    /// which is the surface's), in the order surfaces first name them.
    pub fields: Vec<ColorBy>,
    /// Per surface, the field colouring it (its index in `fields`) and its colour map.
    pub colored: Vec<Option<(usize, Colormap)>>,
    /// The scene's lights (one headlight where it names none).
    pub lights: Vec<Light>,
    /// Whether the cell edges are drawn.
    pub cell_edges: bool,
    /// Whether the directional lights cast shadows.
    pub shadows: bool,
    /// Per surface its opacity, where some surface is translucent.
    pub opacity: Option<Vec<f64>>,
}

/// How the device shades `scene` when it can draw its `plan` alone: passes of phases 1 and 2,
/// the colouring field, the shadow maps, the background, the cell edges, the outline, the
/// axes and the colour bar, and shading that gives surfaces their colours or fields' colours,
/// lit by the scene's lights and shadowed, translucent ones composited (at most
/// [`MAX_LIGHTS`] lights); `None` where a host-side effect is needed.
pub fn device_look(scene: &Scene, plan: &Plan) -> Option<DeviceLook> {
    let passes = plan.passes.iter().all(|p| {
        matches!(
            p.kind,
            PassKind::Phase1
                | PassKind::Phase2
                | PassKind::Background
                | PassKind::Shading
                | PassKind::CellEdges
                | PassKind::Outline
                | PassKind::Axes
                | PassKind::Shadow
                | PassKind::ColorField
                | PassKind::Colorbar
        )
    });
    let lights = lights_of(scene);
    let on_device = plan.count(PassKind::Shading) == 0 || lights.len() <= MAX_LIGHTS;
    // A field is its name, component and range; the colour map is the surface's.
    let field_of = |by: &ColorBy| ColorBy {
        colormap: Colormap::default(),
        ..by.clone()
    };
    let mut fields: Vec<ColorBy> = Vec::new();
    let colored = scene
        .surfaces
        .iter()
        .map(|s| {
            let by = s.color_by.as_ref()?;
            let field = field_of(by);
            let f = match fields.iter().position(|f| *f == field) {
                Some(f) => f,
                None => {
                    fields.push(field);
                    fields.len() - 1
                }
            };
            Some((f, by.colormap))
        })
        .collect();
    (passes && on_device).then(|| DeviceLook {
        colors: scene
            .surfaces
            .iter()
            .enumerate()
            .map(|(k, s)| s.color.unwrap_or_else(|| palette_color(k)))
            .collect(),
        fields,
        colored,
        lights,
        cell_edges: plan.count(PassKind::CellEdges) > 0,
        shadows: plan.count(PassKind::Shadow) > 0,
        opacity: scene
            .surfaces
            .iter()
            .any(|s| s.opacity < 1.0)
            .then(|| scene.surfaces.iter().map(|s| s.opacity).collect()),
    })
}

/// Clears the picture to the background and its depth to the far plane.
fn clear(
    encoder: &mut wgpu::CommandEncoder,
    color: &wgpu::TextureView,
    depth: &wgpu::TextureView,
    [r, g, b, _]: [f64; 4],
) {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("ihos viewer clear"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: color,
            resolve_target: None,
            depth_slice: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a: 1.0 }),
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: None,
        }),
        ..Default::default()
    });
}

#[cfg(test)]
mod tests {
    use ihos_scene::Surface;

    use super::*;

    fn colors(scene: &Scene) -> Option<Vec<[f64; 3]>> {
        let plan = Plan::new(scene, Method::Ihos, true, (64, 64)).unwrap();
        device_look(scene, &plan).map(|l| l.colors)
    }

    #[test]
    fn the_device_draws_plain_coloured_and_lit_scenes_and_nothing_that_needs_the_host() {
        let two = Scene {
            surfaces: vec![Surface::plain(0.1), Surface::plain(0.2)],
            ..Scene::default()
        };
        assert_eq!(colors(&two), Some(vec![palette_color(0), palette_color(1)]));
        let mut coloured = two.clone();
        coloured.surfaces[1].color = Some([0.1, 0.2, 0.3]);
        coloured.background = Some([1.0, 1.0, 1.0]);
        assert_eq!(
            colors(&coloured),
            Some(vec![palette_color(0), [0.1, 0.2, 0.3]])
        );
        // The outline and the axes are drawn by the device too.
        let mut framed = coloured.clone();
        framed.effects.outline = true;
        framed.effects.axes = true;
        assert_eq!(colors(&framed), colors(&coloured));
        // The scene's lights, up to the device's count, go with it.
        let lit = |n| Scene {
            lights: (0..n)
                .map(|k| Light::Directional {
                    direction: [0.0, 0.0, -1.0],
                    intensity: 1.0 / f64::from(k + 1),
                })
                .collect(),
            ..coloured.clone()
        };
        let most = lit(MAX_LIGHTS as u32);
        let plan = Plan::new(&most, Method::Ihos, true, (64, 64)).unwrap();
        assert_eq!(device_look(&most, &plan).unwrap().lights, most.lights);
        let plan = Plan::new(&two, Method::Ihos, true, (64, 64)).unwrap();
        assert_eq!(
            device_look(&two, &plan).unwrap().lights,
            [Light::Headlight { intensity: 1.0 }]
        );
        // Shadows too.
        let mut shadowed = lit(2);
        shadowed.effects.shadows = true;
        let plan = Plan::new(&shadowed, Method::Ihos, true, (64, 64)).unwrap();
        assert!(device_look(&shadowed, &plan).unwrap().shadows);
        // And translucency, with every surface's opacity.
        let translucent = Scene {
            surfaces: vec![
                Surface {
                    opacity: 0.5,
                    ..Surface::plain(0.1)
                },
                Surface::plain(0.2),
            ],
            ..coloured.clone()
        };
        let plan = Plan::new(&translucent, Method::Ihos, true, (64, 64)).unwrap();
        assert_eq!(
            device_look(&translucent, &plan).unwrap().opacity,
            Some(vec![0.5, 1.0])
        );
        let plan = Plan::new(&framed, Method::Ihos, true, (64, 64)).unwrap();
        assert_eq!(device_look(&framed, &plan).unwrap().opacity, None);
        // Colour by fields (and the colour bar): each field once, whatever map a surface
        // shows it in.
        let by = |field: &str, colormap| ColorBy {
            field: field.into(),
            component: None,
            colormap,
            range: None,
        };
        let (viridis, coolwarm) = (Colormap::Viridis, Colormap::Coolwarm);
        let mut by_field = framed.clone();
        by_field.effects.colorbar = true;
        by_field.surfaces[1].color = None;
        by_field.surfaces[1].color_by = Some(by("f", coolwarm));
        let plan = Plan::new(&by_field, Method::Ihos, true, (64, 64)).unwrap();
        assert!(plan.count(PassKind::Colorbar) > 0);
        let look = device_look(&by_field, &plan).unwrap();
        assert_eq!(look.fields, [by("f", viridis)]);
        assert_eq!(look.colored, [None, Some((0, coolwarm))]);
        let mut three = by_field.clone();
        three.surfaces[0].color_by = Some(by("g", viridis));
        three.surfaces.push(Surface {
            color_by: Some(by("g", coolwarm)),
            ..Surface::plain(0.3)
        });
        let plan = Plan::new(&three, Method::Ihos, true, (64, 64)).unwrap();
        let look = device_look(&three, &plan).unwrap();
        assert_eq!(look.fields, [by("g", viridis), by("f", viridis)]);
        assert_eq!(
            look.colored,
            [Some((0, viridis)), Some((1, coolwarm)), Some((0, coolwarm))]
        );
        // Any number of surfaces, each with its colour; more lights than the device shades
        // with go to the host.
        let many = Scene {
            surfaces: (0..12)
                .map(|k| Surface {
                    color: (k % 2 == 0).then_some([0.5, 0.1 * k as f64, 0.2]),
                    ..Surface::plain(k as f64)
                })
                .collect(),
            ..Scene::default()
        };
        let want: Vec<[f64; 3]> = (0..12)
            .map(|k| match k % 2 {
                0 => [0.5, 0.1 * k as f64, 0.2],
                _ => palette_color(k),
            })
            .collect();
        assert_eq!(colors(&many), Some(want));
        let bright = lit(MAX_LIGHTS as u32 + 1);
        assert_eq!(colors(&bright), None, "{bright:?}");
    }
}
