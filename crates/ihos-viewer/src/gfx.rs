//! The window's graphics: the wgpu surface on the window's device, the picture texture and the
//! pass that draws it into the view's viewport pixel for pixel, egui drawn over it, and
//! screenshots (the same frame drawn into a texture that is read back).

use std::sync::Arc;

use winit::event_loop::OwnedDisplayHandle;
use winit::window::Window;

use crate::worker::{Image, Picture};

/// The picture pass: a triangle covering the viewport, each fragment the picture's texel that
/// its pixel falls on (no filtering: a picture of the view's size appears exactly; one of half
/// the size while moving, enlarged).
const PICTURE_WGSL: &str = "
struct Place { origin: vec2<f32>, scale: vec2<f32> }
@group(0) @binding(0) var picture: texture_2d<f32>;
@group(0) @binding(1) var<uniform> place: Place;
@vertex fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let x = f32(i & 1u) * 4.0 - 1.0;
    let y = f32(i >> 1u) * 4.0 - 1.0;
    return vec4<f32>(x, y, 0.0, 1.0);
}
@fragment fn fs(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let size = vec2<f32>(textureDimensions(picture));
    let texel = min(floor((p.xy - place.origin) * place.scale), size - 1.0);
    return textureLoad(picture, vec2<i32>(texel), 0);
}
";

/// What to do when no adapter can draw into the window.
const NO_ADAPTER: &str = "no graphics adapter can draw into the window: install a Vulkan driver \
     (a software one: apt-get install mesa-vulkan-drivers), or write pictures with `ihos render`";

/// The device, the window's surface and the two passes.
pub struct Gfx {
    /// The window.
    pub window: Arc<Window>,
    /// The window's device, its queue and adapter, watched for a loss
    /// ([`ihos_gpu::GpuContext::lost`]); the GPU backend draws on it.
    pub context: ihos_gpu::GpuContext,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    /// The format drawn in (the surface's, without sRGB encoding: pictures are stored
    /// encoded).
    format: wgpu::TextureFormat,
    /// egui's renderer.
    pub egui: egui_wgpu::Renderer,
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    place: wgpu::Buffer,
    /// The picture shown and its bind group.
    picture: Option<(wgpu::Texture, wgpu::BindGroup)>,
    /// The texture uploaded pictures go to.
    uploads: Option<wgpu::Texture>,
}

/// A rectangle in window pixels: `[x, y, width, height]`.
pub type Rect = [u32; 4];

impl Gfx {
    /// Opens the window's surface on the adapter that can present to it (a hardware GPU
    /// first, else a software one such as lavapipe).
    ///
    /// # Errors
    /// One line when no adapter can present to the window or the device fails.
    pub fn new(window: Arc<Window>, display: OwnedDisplayHandle) -> Result<Self, String> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends: wgpu::Backends::PRIMARY,
            ..wgpu::InstanceDescriptor::new_with_display_handle(Box::new(display))
        });
        let surface = instance
            .create_surface(Arc::clone(&window))
            .map_err(|e| format!("{NO_ADAPTER} ({e})"))?;
        let mut adapters: Vec<wgpu::Adapter> =
            pollster::block_on(instance.enumerate_adapters(wgpu::Backends::PRIMARY))
                .into_iter()
                .filter(|a| a.is_surface_supported(&surface))
                .collect();
        adapters.sort_by_key(|a| a.get_info().device_type == wgpu::DeviceType::Cpu);
        let adapter = adapters.into_iter().next().ok_or(NO_ADAPTER)?;
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("ihos viewer"),
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| format!("adapter {} could not create a device: {e}", info.name))?;
        let caps = surface.get_capabilities(&adapter);
        let surface_format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| format!("adapter {} offers no format for the window", info.name))?;
        let format = surface_format.remove_srgb_suffix();
        let size = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format: surface_format,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: wgpu::PresentMode::AutoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps.alpha_modes[0],
            color_space: wgpu::SurfaceColorSpace::Auto,
            view_formats: if format == surface_format {
                vec![]
            } else {
                vec![format]
            },
        };
        surface.configure(&device, &config);
        let egui = egui_wgpu::Renderer::new(
            &device,
            format,
            egui_wgpu::RendererOptions {
                dithering: false,
                ..Default::default()
            },
        );
        let (pipeline, layout) = picture_pipeline(&device, format);
        let place = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("ihos viewer place"),
            size: 16,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Ok(Self {
            window,
            context: ihos_gpu::GpuContext::watching(device, queue, info),
            surface,
            config,
            format,
            egui,
            pipeline,
            layout,
            place,
            picture: None,
            uploads: None,
        })
    }

    /// Follows the window's new size.
    pub fn resize(&mut self, width: u32, height: u32) {
        if width > 0 && height > 0 {
            self.config.width = width;
            self.config.height = height;
            self.surface.configure(&self.context.device, &self.config);
        }
    }

    /// The window's size in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.config.width, self.config.height)
    }

    /// Replaces the picture drawn in the view: pixels are uploaded into the window's own
    /// texture; a texture drawn on this device is shown as it is.
    pub fn set_picture(&mut self, picture: &Picture) {
        let texture = match picture {
            Picture::Texture(t) => t.clone(),
            Picture::Pixels(image) => {
                let texture = self.upload_texture(image.width, image.height);
                self.context.queue.write_texture(
                    texture.as_image_copy(),
                    bytemuck::cast_slice(&image.pixels),
                    wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(4 * image.width),
                        rows_per_image: None,
                    },
                    texture.size(),
                );
                texture
            }
        };
        if self.picture.as_ref().is_some_and(|(t, _)| *t == texture) {
            return;
        }
        let view = texture.create_view(&Default::default());
        let bind = self
            .context
            .device
            .create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("ihos viewer picture"),
                layout: &self.layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::TextureView(&view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: self.place.as_entire_binding(),
                    },
                ],
            });
        self.picture = Some((texture, bind));
    }

    /// The window's texture for uploaded pictures of this size (kept while the size stays).
    fn upload_texture(&mut self, width: u32, height: u32) -> wgpu::Texture {
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        if let Some(t) = self.uploads.as_ref().filter(|t| t.size() == size) {
            return t.clone();
        }
        let t = self
            .context
            .device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some("ihos viewer picture"),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8Unorm,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            });
        self.uploads = Some(t.clone());
        t
    }

    /// Draws the frame: `background`, the picture in `view`, then egui's `paint` over it,
    /// into the window, and, when `shot` is asked for, also into a texture read back as the
    /// window's content (RGBA rows, top to bottom).
    ///
    /// # Errors
    /// When the surface cannot give a frame (it is then reconfigured) or the read-back fails.
    pub fn draw(
        &mut self,
        background: [u8; 4],
        view: Rect,
        paint: &[egui::ClippedPrimitive],
        mut textures: egui::TexturesDelta,
        pixels_per_point: f32,
        shot: bool,
    ) -> Result<Option<Image>, String> {
        for (id, deltas) in &textures.set {
            for delta in deltas {
                self.egui
                    .update_texture(&self.context.device, &self.context.queue, *id, delta);
            }
        }
        // Textures egui frees are used by none of this frame's shapes.
        for id in &textures.free {
            self.egui.free_texture(id);
        }
        textures.clear();
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [self.config.width, self.config.height],
            pixels_per_point,
        };
        let mut encoder = self
            .context
            .device
            .create_command_encoder(&Default::default());
        let extra = self.egui.update_buffers(
            &self.context.device,
            &self.context.queue,
            &mut encoder,
            paint,
            &screen,
        );
        if let Some((t, _)) = &self.picture {
            let scale = [
                t.width() as f32 / view[2].max(1) as f32,
                t.height() as f32 / view[3].max(1) as f32,
            ];
            let place = [view[0] as f32, view[1] as f32, scale[0], scale[1]];
            self.context
                .queue
                .write_buffer(&self.place, 0, bytemuck::cast_slice(&place));
        }
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f)
            | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            other => {
                self.surface.configure(&self.context.device, &self.config);
                return Err(format!("the window gave no frame to draw ({other:?})"));
            }
        };
        let target = frame.texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(self.format),
            ..Default::default()
        });
        self.record(&mut encoder, &target, background, view, paint, &screen);
        let shot = shot.then(|| {
            let texture = self
                .context
                .device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some("ihos viewer screenshot"),
                    size: frame.texture.size(),
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: self.format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                    view_formats: &[],
                });
            let view_of = texture.create_view(&Default::default());
            self.record(&mut encoder, &view_of, background, view, paint, &screen);
            let row = (4 * texture.width()).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
            let buffer = self.context.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("ihos viewer screenshot"),
                size: u64::from(row) * u64::from(texture.height()),
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            });
            encoder.copy_texture_to_buffer(
                texture.as_image_copy(),
                wgpu::TexelCopyBufferInfo {
                    buffer: &buffer,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(row),
                        rows_per_image: None,
                    },
                },
                texture.size(),
            );
            (buffer, row, texture.width(), texture.height())
        });
        self.context
            .queue
            .submit(extra.into_iter().chain([encoder.finish()]));
        self.window.pre_present_notify();
        self.context.queue.present(frame);
        match shot {
            Some((buffer, row, width, height)) => self.read(&buffer, row, width, height).map(Some),
            None => Ok(None),
        }
    }

    /// Records the picture pass and egui's into `target`.
    fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        background: [u8; 4],
        view: Rect,
        paint: &[egui::ClippedPrimitive],
        screen: &egui_wgpu::ScreenDescriptor,
    ) {
        let [r, g, b, _] = background.map(|c| f64::from(c) / 255.0);
        let mut pass = encoder
            .begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("ihos viewer"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target,
                    resolve_target: None,
                    depth_slice: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a: 1.0 }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                ..Default::default()
            })
            .forget_lifetime();
        let [x, y, w, h] = view;
        if let Some((_, bind)) = &self.picture {
            if w > 0 && h > 0 {
                pass.set_viewport(x as f32, y as f32, w as f32, h as f32, 0.0, 1.0);
                pass.set_scissor_rect(x, y, w, h);
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, bind, &[]);
                pass.draw(0..3, 0..1);
                pass.set_viewport(
                    0.0,
                    0.0,
                    self.config.width as f32,
                    self.config.height as f32,
                    0.0,
                    1.0,
                );
                pass.set_scissor_rect(0, 0, self.config.width, self.config.height);
            }
        }
        self.egui.render(&mut pass, paint, screen);
    }

    /// Reads a screenshot buffer back as RGBA.
    fn read(
        &self,
        buffer: &wgpu::Buffer,
        row: u32,
        width: u32,
        height: u32,
    ) -> Result<Image, String> {
        let slice = buffer.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.context
            .device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| format!("screenshot: {e}"))?;
        rx.recv()
            .map_err(|e| format!("screenshot: {e}"))?
            .map_err(|e| format!("screenshot: {e}"))?;
        let bytes = slice
            .get_mapped_range()
            .map_err(|e| format!("screenshot: {e}"))?;
        let bgra = matches!(self.format, wgpu::TextureFormat::Bgra8Unorm);
        let mut pixels = Vec::with_capacity((width * height) as usize);
        for y in 0..height as usize {
            let line = &bytes[y * row as usize..][..4 * width as usize];
            pixels.extend(line.chunks_exact(4).map(|p| {
                if bgra {
                    [p[2], p[1], p[0], 255]
                } else {
                    [p[0], p[1], p[2], 255]
                }
            }));
        }
        Ok(Image {
            width,
            height,
            pixels,
        })
    }
}

/// The picture pass's pipeline and bind group layout.
fn picture_pipeline(
    device: &wgpu::Device,
    format: wgpu::TextureFormat,
) -> (wgpu::RenderPipeline, wgpu::BindGroupLayout) {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("ihos viewer picture"),
        source: wgpu::ShaderSource::Wgsl(PICTURE_WGSL.into()),
    });
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("ihos viewer picture"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            },
        ],
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("ihos viewer picture"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("ihos viewer picture"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs"),
            compilation_options: Default::default(),
            targets: &[Some(format.into())],
        }),
        primitive: Default::default(),
        depth_stencil: None,
        multisample: Default::default(),
        multiview_mask: None,
        cache: None,
    });
    (pipeline, layout)
}
