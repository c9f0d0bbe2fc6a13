//! Phase 2 on the device: instanced quads from the phase-1 samples, refined per fragment.

use ihos_render::phase2::DepthMode;
use ihos_render::shade::{BACKGROUND, PALETTE};
use ihos_render::vec3::dot;
use ihos_render::{Camera, Frame, Params, Projection};

use crate::GpuError;
use crate::dataset::GpuDataset;
use crate::layout::{ViewData, bind_group};
use crate::phase1::GpuSurfaces;
use crate::pipelines::{FRAME_DEPTH, FRAME_FORMATS, Pipeline, PipelineKey, Stage, Targets};
use crate::readback::{buffer_with, read_all, staging};
use crate::renderer::GpuRenderer;

/// A caller's render target for [`GpuRenderer::render_into`]: a colour view and a depth view
/// of the same size, whose contents are kept (the isosurfaces are drawn over them, depth
/// tested against the depth buffer).
pub struct EmbedTarget<'a> {
    /// The colour attachment.
    pub color: &'a wgpu::TextureView,
    /// Its format.
    pub color_format: wgpu::TextureFormat,
    /// The depth attachment, holding the depth of the caller's scene drawn with
    /// [`GpuRenderer::clip_from_world`].
    pub depth: &'a wgpu::TextureView,
    /// Its format (a depth format; `Depth32Float` keeps the most precision).
    pub depth_format: wgpu::TextureFormat,
    /// The size of both, in pixels.
    pub size: (u32, u32),
}

/// What a headless phase-2 pass drew.
#[derive(Clone, Debug, Default)]
pub struct DrawInfo {
    /// Quads drawn (instances over all batches).
    pub quads: u64,
    /// Per pixel, which pipeline drew it: `family code · 256 + degree + 1`, 0 where nothing
    /// was drawn (see [`pipeline_code`]).
    pub drawn_by: Vec<u32>,
}

/// The code [`DrawInfo::drawn_by`] reports for the pipeline of `(family, degree)`.
pub fn pipeline_code(family: ihos_poly::Family, degree: u32) -> u32 {
    family.code() * 256 + degree + 1
}

/// The near and far planes (distances along the view direction, normalised units) that
/// enclose the data and every quad.
fn depth_planes(data: &GpuDataset, surfaces: &GpuSurfaces, camera: &Camera) -> (f64, f64) {
    let (forward, _, _) = camera.basis();
    let eye = data.norm.point(camera.eye);
    // The data lies in the sphere of radius 1/2 around the origin; quads reach past it.
    let radius = 0.5 * 1.001 + 2.0 * surfaces.max_half;
    let zc = -dot(eye, forward);
    let far = zc + radius;
    match camera.projection {
        Projection::Perspective { .. } => {
            if far <= 0.0 {
                (1e-6, 1.0)
            } else {
                ((zc - radius).max(far * 1e-5), far)
            }
        }
        Projection::Orthographic { .. } => {
            let near = (zc - radius).max(0.0);
            (near, far.max(near + 1e-6))
        }
    }
}

/// The normalised-world → clip matrix, rows (applied to `[x, y, z, 1]`).
fn clip_rows(
    data: &GpuDataset,
    surfaces: &GpuSurfaces,
    camera: &Camera,
    aspect: f64,
) -> [[f64; 4]; 4] {
    let (f, r, u) = camera.basis();
    let eye = data.norm.point(camera.eye);
    let (near, far) = depth_planes(data, surfaces, camera);
    let row =
        |v: [f64; 3], s: f64, add: f64| [v[0] * s, v[1] * s, v[2] * s, -dot(v, eye) * s + add];
    match camera.projection {
        Projection::Perspective { fov_y } => {
            let hh = (0.5 * fov_y.to_radians()).tan();
            let k = far / (far - near);
            [
                row(r, 1.0 / (hh * aspect), 0.0),
                row(u, 1.0 / hh, 0.0),
                row(f, k, -k * near),
                row(f, 1.0, 0.0),
            ]
        }
        Projection::Orthographic { height } => {
            let hh = 0.5 * height / data.norm.length;
            let k = 1.0 / (far - near);
            [
                row(r, 1.0 / (hh * aspect), 0.0),
                row(u, 1.0 / hh, 0.0),
                row(f, k, -k * near),
                [0.0, 0.0, 0.0, 1.0],
            ]
        }
    }
}

/// [`GpuRenderer::clip_from_world`].
pub(crate) fn clip_from_world(
    data: &GpuDataset,
    surfaces: &GpuSurfaces,
    camera: &Camera,
    aspect: f64,
) -> [[f32; 4]; 4] {
    let m = clip_rows(data, surfaces, camera, aspect);
    let n = &data.norm;
    // Compose with world → normalised: x' = (x − c) / L.
    let mut cols = [[0.0f32; 4]; 4];
    for (i, row) in m.iter().enumerate() {
        for j in 0..3 {
            cols[j][i] = (row[j] / n.length) as f32;
        }
        cols[3][i] = (row[3] - (0..3).map(|j| row[j] * n.center[j] / n.length).sum::<f64>()) as f32;
    }
    cols
}

fn view_data(
    data: &GpuDataset,
    surfaces: &GpuSurfaces,
    camera: &Camera,
    (width, height): (u32, u32),
    params: &Params,
) -> ViewData {
    let aspect = f64::from(width) / f64::from(height);
    let m = clip_rows(data, surfaces, camera, aspect);
    let mut clip = [[0.0f32; 4]; 4];
    for (i, row) in m.iter().enumerate() {
        for (j, &x) in row.iter().enumerate() {
            clip[j][i] = x as f32;
        }
    }
    let (f, r, u) = camera.basis();
    let (ortho, half_height) = match camera.projection {
        Projection::Perspective { fov_y } => (0, (0.5 * fov_y.to_radians()).tan()),
        Projection::Orthographic { height } => (1, 0.5 * height / data.norm.length),
    };
    let v3 = |v: [f64; 3]| v.map(|x| x as f32);
    ViewData {
        clip,
        eye: v3(data.norm.point(camera.eye)),
        ortho,
        forward: v3(f),
        half_height: half_height as f32,
        right: v3(r),
        aspect: aspect as f32,
        up: v3(u),
        tol: data.norm.tolerance(params.eps2) as f32,
        size: [width as f32, height as f32],
        cos_max: params.max_angle_deg.to_radians().cos() as f32,
        n_n2: params.n_n2,
        palette: PALETTE.map(|c| [c[0] as f32, c[1] as f32, c[2] as f32, 1.0]),
    }
}

/// One batch's draw: its bind group and instance count.
struct Draw {
    batch: usize,
    bind: wgpu::BindGroup,
    instances: u32,
}

/// The per-frame draws: every batch's non-empty pairs ordered front to back by cell (the
/// paper's order, for early depth rejection), batches ordered by their nearest cell.
fn draws(
    renderer: &GpuRenderer,
    data: &GpuDataset,
    surfaces: &GpuSurfaces,
    camera: &Camera,
    view: &wgpu::Buffer,
) -> Vec<Draw> {
    let ctx = renderer.context();
    let eye = camera.eye;
    let dist = |cell: u32| {
        let c = data.centers[cell as usize];
        let d = [0, 1, 2].map(|i| c[i] - eye[i]);
        dot(d, d)
    };
    let mut out: Vec<(f64, Draw)> = Vec::new();
    for (k, b) in surfaces.batches.iter().enumerate() {
        let first = data.chunks[b.chunk].first;
        let mut pairs: Vec<(f64, u32)> = (0..b.pairs.len() as u32)
            .filter(|&p| b.counts[p as usize] > 0)
            .map(|p| (dist(first + b.pairs[p as usize].0), p))
            .collect();
        if pairs.is_empty() {
            continue;
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut order = Vec::with_capacity(pairs.len());
        let mut next = 0u32;
        for &(_, p) in &pairs {
            order.push([next, p]);
            next += b.counts[p as usize];
        }
        let order_buf = buffer_with(
            ctx,
            "ihos draw order",
            bytemuck::cast_slice(&order),
            wgpu::BufferUsages::STORAGE,
        );
        let bind = bind_group(
            &ctx.device,
            "ihos phase 2",
            &renderer.layouts().phase2,
            &[
                (5, view),
                (6, &b.params),
                (7, &b.pairs_buf),
                (8, &b.samples),
                (9, &order_buf),
            ],
        );
        out.push((
            pairs[0].0,
            Draw {
                batch: k,
                bind,
                instances: next,
            },
        ));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out.into_iter().map(|(_, d)| d).collect()
}

/// Records the draws of every batch into `pass`, creating their pipelines as needed.
fn record(
    renderer: &mut GpuRenderer,
    data: &GpuDataset,
    surfaces: &GpuSurfaces,
    draws: &[Draw],
    pass: &mut wgpu::RenderPass<'_>,
    exact_depth: bool,
    targets: Targets,
) -> Result<u64, GpuError> {
    let mut quads = 0;
    for d in draws {
        let b = &surfaces.batches[d.batch];
        let key = PipelineKey {
            family: b.family,
            degree: b.degree,
            stage: Stage::Phase2 {
                exact_depth,
                targets,
            },
        };
        let Pipeline::Render(pipeline) = renderer.pipeline(key)? else {
            unreachable!("phase 2 keys give render pipelines");
        };
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &data.chunks[b.chunk].bind, &[]);
        pass.set_bind_group(1, &d.bind, &[]);
        pass.draw(0..4, 0..d.instances);
        quads += u64::from(d.instances);
    }
    Ok(quads)
}

/// Begins phase 2's render pass over `colors` (each with its load operation) and `depth`.
fn begin_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    label: &str,
    colors: &[(&wgpu::TextureView, wgpu::LoadOp<wgpu::Color>)],
    depth: &wgpu::TextureView,
    depth_load: wgpu::LoadOp<f32>,
) -> wgpu::RenderPass<'e> {
    let attachments: Vec<Option<wgpu::RenderPassColorAttachment<'_>>> = colors
        .iter()
        .map(|&(view, load)| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load,
                    store: wgpu::StoreOp::Store,
                },
            })
        })
        .collect();
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &attachments,
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: Some(wgpu::Operations {
                load: depth_load,
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// The view uniform and the draws of one frame.
fn prepare(
    renderer: &GpuRenderer,
    data: &GpuDataset,
    surfaces: &GpuSurfaces,
    camera: &Camera,
    size: (u32, u32),
    params: &Params,
) -> Vec<Draw> {
    let view = buffer_with(
        renderer.context(),
        "ihos view",
        bytemuck::bytes_of(&view_data(data, surfaces, camera, size, params)),
        wgpu::BufferUsages::UNIFORM,
    );
    draws(renderer, data, surfaces, camera, &view)
}

fn texture(
    renderer: &GpuRenderer,
    (w, h): (u32, u32),
    format: wgpu::TextureFormat,
) -> wgpu::Texture {
    renderer
        .context()
        .device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("ihos frame"),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        })
}

/// Renders the headless frame and reads it back (see [`GpuRenderer::render`]).
pub(crate) fn render(
    renderer: &mut GpuRenderer,
    data: &GpuDataset,
    surfaces: &GpuSurfaces,
    camera: &Camera,
    size: (u32, u32),
    params: &Params,
    depth: DepthMode,
) -> Result<(Frame, DrawInfo), GpuError> {
    let (width, height) = size;
    let max = renderer.context().device.limits().max_texture_dimension_2d;
    if width == 0 || height == 0 || width > max || height > max {
        return Err(GpuError::TooLarge(format!(
            "a {width}x{height} frame: this device renders 1..={max} pixels per side"
        )));
    }
    let ctx = renderer.context().clone();
    let draws = prepare(renderer, data, surfaces, camera, size, params);
    let bytes_per_pixel = [4u32, 16, 16];
    let (targets, depth_tex) = ctx.allocating(
        &format!("a {width}x{height} frame"),
        u64::from(width) * u64::from(height) * 40,
        || {
            (
                FRAME_FORMATS.map(|f| texture(renderer, size, f)),
                texture(renderer, size, FRAME_DEPTH),
            )
        },
    )?;
    let views = targets
        .each_ref()
        .map(|t| t.create_view(&Default::default()));
    let depth_view = depth_tex.create_view(&Default::default());
    let bg = BACKGROUND.map(|c| f64::from(c) / 255.0);
    let clears = [
        wgpu::Color {
            r: bg[0],
            g: bg[1],
            b: bg[2],
            a: bg[3],
        },
        wgpu::Color::TRANSPARENT,
        wgpu::Color::TRANSPARENT,
    ];
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    let quads = {
        let colors: Vec<_> = views
            .iter()
            .zip(clears)
            .map(|(v, clear)| (v, wgpu::LoadOp::Clear(clear)))
            .collect();
        let mut pass = begin_pass(
            &mut encoder,
            "ihos phase 2",
            &colors,
            &depth_view,
            wgpu::LoadOp::Clear(1.0),
        );
        record(
            renderer,
            data,
            surfaces,
            &draws,
            &mut pass,
            depth == DepthMode::Exact,
            Targets::Frame,
        )?
    };
    let mut reads = Vec::new();
    for (t, bpp) in targets.iter().zip(bytes_per_pixel) {
        let row = (width * bpp).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        let read = staging(&ctx, u64::from(row) * u64::from(height));
        encoder.copy_texture_to_buffer(
            t.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &read,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: None,
                },
            },
            t.size(),
        );
        reads.push((read, row));
    }
    ctx.queue.submit([encoder.finish()]);
    let refs: Vec<&wgpu::Buffer> = reads.iter().map(|(b, _)| b).collect();
    let bytes = read_all(&ctx, &refs)?;
    // Unpads a target's rows into one value per pixel.
    fn pixels<T: bytemuck::Pod>(bytes: &[u8], row: u32, width: u32, height: u32) -> Vec<T> {
        let px = size_of::<T>();
        (0..height as usize)
            .flat_map(|y| {
                let start = y * row as usize;
                bytemuck::pod_collect_to_vec::<u8, T>(&bytes[start..start + width as usize * px])
            })
            .collect()
    }
    let color: Vec<[u8; 4]> = pixels(&bytes[0], reads[0].1, width, height);
    let normal_t: Vec<[f32; 4]> = pixels(&bytes[1], reads[1].1, width, height);
    let ids: Vec<[u32; 4]> = pixels(&bytes[2], reads[2].1, width, height);
    let mut frame = Frame::new(width, height, BACKGROUND);
    for i in 0..(width * height) as usize {
        if ids[i][2] == 0 {
            continue;
        }
        let nt = normal_t[i];
        frame.color[i] = color[i];
        frame.normal[i] = [nt[0], nt[1], nt[2]];
        frame.depth[i] = f64::from(nt[3]) * data.norm.length;
        frame.cell[i] = ids[i][0];
        frame.surface[i] = ids[i][1] as u8;
    }
    Ok((
        frame,
        DrawInfo {
            quads,
            drawn_by: ids.iter().map(|p| p[2]).collect(),
        },
    ))
}

/// Draws into the caller's target (see [`GpuRenderer::render_into`]).
#[expect(
    clippy::too_many_arguments,
    reason = "mirrors render, plus the encoder and target"
)]
pub(crate) fn render_into(
    renderer: &mut GpuRenderer,
    encoder: &mut wgpu::CommandEncoder,
    target: &EmbedTarget<'_>,
    data: &GpuDataset,
    surfaces: &GpuSurfaces,
    camera: &Camera,
    params: &Params,
    depth: DepthMode,
) -> Result<u64, GpuError> {
    let draws = prepare(renderer, data, surfaces, camera, target.size, params);
    let mut pass = begin_pass(
        encoder,
        "ihos phase 2 (embedded)",
        &[(target.color, wgpu::LoadOp::Load)],
        target.depth,
        wgpu::LoadOp::Load,
    );
    record(
        renderer,
        data,
        surfaces,
        &draws,
        &mut pass,
        depth == DepthMode::Exact,
        Targets::Color {
            color: target.color_format,
            depth: target.depth_format,
        },
    )
}
