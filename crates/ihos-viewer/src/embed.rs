//! [`Embedded`]: the GPU backend's interactive pictures drawn on the window's device through
//! its embedding API ([`ihos_gpu::GpuRenderer::render_into`]) into a texture that the window
//! shows as it is — no read-back, no upload. Used for scenes whose plan is phases 1 and 2 (and
//! a background colour) alone; scenes with host-side effects (surface colours, lights,
//! shadows, translucency, overlays) go through the scene renderer's read-back frame instead.

use ihos_core::{Phase2Stats, Progress, RenderReport, RenderSession};
use ihos_gpu::{EmbedTarget, GpuError, GpuRenderer};
use ihos_scene::{Method, PassKind, Plan};

use crate::worker::{DeviceDraw, Picture, Request};

/// The picture's formats: those of the headless frame's colour and depth, so that the
/// pictures equal `ihos render --backend gpu`'s.
const COLOR: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The picture's targets, kept while the size stays.
#[derive(Default)]
pub struct Embedded {
    targets: Option<(wgpu::Texture, wgpu::Texture)>,
}

impl Embedded {
    fn targets(
        &mut self,
        device: &wgpu::Device,
        (w, h): (u32, u32),
    ) -> (wgpu::Texture, wgpu::Texture) {
        let size = wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        };
        if let Some(t) = self.targets.as_ref().filter(|t| t.0.size() == size) {
            return t.clone();
        }
        let texture = |format, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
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
        let made = (
            texture(COLOR, wgpu::TextureUsages::TEXTURE_BINDING),
            texture(DEPTH, wgpu::TextureUsages::empty()),
        );
        self.targets = Some(made.clone());
        made
    }
}

impl DeviceDraw<GpuRenderer> for Embedded {
    fn draw(
        &mut self,
        session: &mut RenderSession<GpuRenderer>,
        request: &Request,
        progress: &dyn Progress,
    ) -> Result<Option<(Picture, RenderReport)>, String> {
        let plan = Plan::new(&request.scene, Method::Ihos { gpu: true }, request.size)?;
        let plain = plan.passes.iter().all(|p| {
            matches!(
                p.kind,
                PassKind::Phase1 | PassKind::Phase2 | PassKind::Background
            )
        });
        if !plain {
            return Ok(None);
        }
        let ctx = session.backend().context().clone();
        let (color, depth) = self.targets(&ctx.device, request.size);
        let background = request
            .scene
            .background
            .map_or(ihos_core::shade::BACKGROUND, ihos_scene::effects::rgba)
            .map(|c| f64::from(c) / 255.0);
        let color_view = color.create_view(&Default::default());
        let depth_view = depth.create_view(&Default::default());
        let ((), report) = session
            .render_with(
                &request.isos,
                &request.params,
                &request.camera,
                request.size,
                progress,
                |renderer, data, surfaces| {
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
            )
            .map_err(|e| e.to_string())?;
        Ok(Some((Picture::Texture(color), report)))
    }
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
