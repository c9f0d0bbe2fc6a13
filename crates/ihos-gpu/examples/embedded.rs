//! Drawing ihos isosurfaces into an application's own wgpu scene.
//!
//! The application owns the device, a colour texture and a depth buffer, and draws its own
//! geometry (here a translucent-looking grey floor through the middle of the data) with the
//! camera matrix ihos gives it; ihos then draws the isosurfaces of the built-in `tangle` into
//! the same targets, depth tested against the floor. The result is written as a PNG.
//!
//! ```text
//! cargo run --release -p ihos-gpu --example embedded -- [OUT.png]
//! ```

use ihos_core::{Camera, DepthMode, Isovalues, Params, PreparedDataset};
use ihos_gpu::{EmbedTarget, GpuContext, GpuRenderer};

/// The application's colour format.
pub const COLOR: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// The application's depth format.
pub const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// The floor's colour.
pub const FLOOR: [f64; 4] = [0.55, 0.57, 0.6, 1.0];

/// The application's own shader: a horizontal square at height `floor.z`, transformed by
/// ihos's world → clip matrix.
const FLOOR_WGSL: &str = "
struct Floor { clip: mat4x4<f32>, lo: vec4<f32>, hi: vec4<f32>, color: vec4<f32> }
@group(0) @binding(0) var<uniform> floor: Floor;
@vertex fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let x = select(floor.lo.x, floor.hi.x, (i & 1u) == 1u);
    let y = select(floor.lo.y, floor.hi.y, (i >> 1u) == 1u);
    return floor.clip * vec4<f32>(x, y, floor.lo.z, 1.0);
}
@fragment fn fs() -> @location(0) vec4<f32> { return floor.color; }
";

/// The application's floor: a horizontal square over the box `bounds` at height `z`, drawn
/// with ihos's world → clip matrix `clip`.
pub struct Floor {
    /// [`GpuRenderer::clip_from_world`] for the camera.
    pub clip: [[f32; 4]; 4],
    /// The box whose x and y extent the floor covers.
    pub bounds: [[f64; 3]; 2],
    /// Its height.
    pub z: f64,
}

/// The application's targets.
pub struct Scene {
    /// Colour.
    pub color: wgpu::Texture,
    /// Depth.
    pub depth: wgpu::Texture,
}

/// Creates the targets, clears them to `background`, and draws the floor (when given).
pub fn draw_scene(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    size: (u32, u32),
    background: wgpu::Color,
    floor: Option<Floor>,
) -> Scene {
    let texture = |format, usage| {
        device.create_texture(&wgpu::TextureDescriptor {
            label: Some("application target"),
            size: wgpu::Extent3d {
                width: size.0,
                height: size.1,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | usage,
            view_formats: &[],
        })
    };
    let scene = Scene {
        color: texture(COLOR, wgpu::TextureUsages::COPY_SRC),
        depth: texture(DEPTH, wgpu::TextureUsages::empty()),
    };
    let (color, depth) = (
        scene.color.create_view(&Default::default()),
        scene.depth.create_view(&Default::default()),
    );
    let mut encoder = device.create_command_encoder(&Default::default());
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("application scene"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: &color,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(background),
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: &depth,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    if let Some(Floor {
        clip,
        bounds: [lo, hi],
        z,
    }) = floor
    {
        let mut uniform: Vec<f32> = clip.iter().flatten().copied().collect();
        uniform.extend([lo[0] as f32, lo[1] as f32, z as f32, 0.0]);
        uniform.extend([hi[0] as f32, hi[1] as f32, z as f32, 0.0]);
        uniform.extend(FLOOR.map(|c| c as f32));
        let buffer = wgpu::util::DeviceExt::create_buffer_init(
            device,
            &wgpu::util::BufferInitDescriptor {
                label: Some("floor"),
                contents: bytemuck::cast_slice(&uniform),
                usage: wgpu::BufferUsages::UNIFORM,
            },
        );
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("floor"),
            source: wgpu::ShaderSource::Wgsl(FLOOR_WGSL.into()),
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("floor"),
            layout: None,
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleStrip,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs"),
                compilation_options: Default::default(),
                targets: &[Some(COLOR.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("floor"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: buffer.as_entire_binding(),
            }],
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.draw(0..4, 0..1);
    }
    drop(pass);
    queue.submit([encoder.finish()]);
    scene
}

/// Reads an `Rgba8Unorm` texture back, row-major.
pub fn read_color(device: &wgpu::Device, queue: &wgpu::Queue, t: &wgpu::Texture) -> Vec<[u8; 4]> {
    let (w, h) = (t.width(), t.height());
    let row = (w * 4).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: u64::from(row * h),
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    encoder.copy_texture_to_buffer(
        t.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: None,
            },
        },
        t.size(),
    );
    queue.submit([encoder.finish()]);
    buffer
        .slice(..)
        .map_async(wgpu::MapMode::Read, |r| r.expect("mapping"));
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("device");
    let bytes = buffer
        .slice(..)
        .get_mapped_range()
        .expect("mapped")
        .to_vec();
    (0..h as usize)
        .flat_map(|y| {
            bytemuck::pod_collect_to_vec::<u8, [u8; 4]>(
                &bytes[y * row as usize..][..w as usize * 4],
            )
        })
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "embedded.png".into());
    // The application's device (any wgpu device works; here the first adapter).
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle());
    let adapter = pollster::block_on(instance.request_adapter(&Default::default()))?;
    let (device, queue) = pollster::block_on(adapter.request_device(&Default::default()))?;
    println!("adapter: {}", adapter.get_info().name);

    // ihos on the same device: upload once, phase 1 once per isovalue.
    let ds = std::sync::Arc::new(PreparedDataset::new(
        ihos_mesh::builtin::builtin("tangle").ok_or("no built-in tangle")?,
    ));
    let mut ihos = GpuRenderer::new(GpuContext::from_device(
        device.clone(),
        queue.clone(),
        adapter.get_info(),
    ));
    let params = Params::default();
    let data = ihos.upload(&ds)?;
    let surfaces = ihos.phase1(&data, &Isovalues::new(vec![0.0])?, &params)?;

    // The application draws its scene with ihos's camera matrix, then ihos draws into it.
    let size = (512, 512);
    let camera = Camera::framing(ds.bounds());
    let clip = ihos.clip_from_world(&data, &surfaces, &camera, 1.0);
    let bounds = ds.bounds();
    let mid = 0.5 * (bounds[0][2] + bounds[1][2]);
    let background = wgpu::Color {
        r: 0.12,
        g: 0.16,
        b: 0.24,
        a: 1.0,
    };
    let scene = draw_scene(
        &device,
        &queue,
        size,
        background,
        Some(Floor {
            clip,
            bounds,
            z: mid,
        }),
    );
    let (color, depth) = (
        scene.color.create_view(&Default::default()),
        scene.depth.create_view(&Default::default()),
    );
    let target = EmbedTarget {
        color: &color,
        color_format: COLOR,
        depth: &depth,
        depth_format: DEPTH,
        size,
        viewport: None,
        clip_from_world: None,
        colors: &[],
        color_by: None,
        lights: &[],
        cell_edges: None,
        marks: &[],
        shadows: &[],
        translucency: None,
    };
    let mut encoder = device.create_command_encoder(&Default::default());
    ihos.render_into(
        &mut encoder,
        &target,
        &data,
        &surfaces,
        &camera,
        &params,
        DepthMode::Exact,
    )?;
    queue.submit([encoder.finish()]);
    let pixels = read_color(&device, &queue, &scene.color);
    ihos_core::write_rgba_png(std::path::Path::new(&out), size.0, size.1, &pixels)?;
    println!(
        "{} isosurface samples drawn over the application's floor into {out}",
        ihos.sample_count(&surfaces)?
    );
    Ok(())
}
