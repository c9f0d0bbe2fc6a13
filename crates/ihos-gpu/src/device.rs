//! [`GpuCore`]: what every phase uses and outlives per-data objects — the device, the bind
//! group layouts, the pipeline cache, the binding limit. The phase modules and the dataset
//! upload build on it; [`crate::GpuRenderer`] wraps it. Nothing here imports a phase module.

use crate::layout::{ComposeData, GpuMark, Layouts};
use crate::pipelines::{
    Composition, FRAME_DEPTH, FRAME_FORMATS, Pipeline, PipelineCache, PipelineKey,
};
use crate::readback::{staging, zeroed};
use crate::{GpuContext, GpuError};

/// Bytes per pixel of each headless colour target ([`FRAME_FORMATS`]).
const FRAME_BYTES_PER_PIXEL: [u32; 3] = [4, 16, 16];

/// The headless frame's targets and their readback buffers, kept while the frame size stays
/// (wgpu handles: cloning shares them).
#[derive(Clone)]
pub(crate) struct FrameTargets {
    size: (u32, u32),
    textures: [wgpu::Texture; 3],
    /// Views of the colour targets, in location order.
    pub views: [wgpu::TextureView; 3],
    /// The depth buffer's view.
    pub depth_view: wgpu::TextureView,
    /// Per colour target: the readback buffer and its padded row length in bytes.
    pub staging: [(wgpu::Buffer, u32); 3],
    /// The composition of this frame into a caller's targets (`compose.wgsl`): its uniform
    /// (`ComposeData`, written per frame) and its group 0 over the colour targets.
    pub compose: (wgpu::Buffer, wgpu::BindGroup),
}

impl FrameTargets {
    /// Records the copies of every colour target into its readback buffer.
    pub fn copy_to_staging(&self, encoder: &mut wgpu::CommandEncoder) {
        for (t, (read, row)) in self.textures.iter().zip(&self.staging) {
            encoder.copy_texture_to_buffer(
                t.as_image_copy(),
                wgpu::TexelCopyBufferInfo {
                    buffer: read,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(*row),
                        rows_per_image: None,
                    },
                },
                t.size(),
            );
        }
    }
}

fn texture(ctx: &GpuContext, (w, h): (u32, u32), format: wgpu::TextureFormat) -> wgpu::Texture {
    ctx.device.create_texture(&wgpu::TextureDescriptor {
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
        // Read by the composition of a frame into a caller's targets (`compose.wgsl`).
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    })
}

/// The device, layouts and pipeline cache.
pub(crate) struct GpuCore {
    ctx: GpuContext,
    layouts: Layouts,
    pipelines: PipelineCache,
    binding_limit: u64,
    frame: Option<FrameTargets>,
    /// The overlay marks' buffer and its group 1, made by the first frame with marks.
    marks: Option<(wgpu::Buffer, wgpu::BindGroup)>,
}

impl GpuCore {
    /// A renderer on `ctx`'s device (from [`GpuContext::new`], or an application's own device
    /// through [`GpuContext::from_device`]).
    pub(crate) fn new(ctx: GpuContext) -> Self {
        let limits = ctx.device.limits();
        let binding_limit = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size)
            & !3;
        Self {
            layouts: Layouts::new(&ctx.device),
            pipelines: PipelineCache::new(),
            binding_limit,
            ctx,
            frame: None,
            marks: None,
        }
    }

    /// Lowers the bytes allowed in one storage binding below the device's limit, so that
    /// chunking can be exercised (tests) or memory per buffer capped.
    pub(crate) fn with_binding_limit(mut self, bytes: u64) -> Self {
        self.binding_limit = self.binding_limit.min(bytes & !3);
        self
    }

    /// The device.
    pub(crate) fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// The most bytes one storage binding holds: the device's `max_storage_buffer_binding_size`
    /// (and `max_buffer_size`), or less after [`GpuCore::with_binding_limit`].
    pub(crate) fn binding_limit(&self) -> u64 {
        self.binding_limit
    }

    pub(crate) fn layouts(&self) -> &Layouts {
        &self.layouts
    }

    pub(crate) fn pipeline(&mut self, key: PipelineKey) -> Result<Pipeline, GpuError> {
        self.pipelines.get(&self.ctx, &self.layouts, key).cloned()
    }

    /// The pipelines created so far, in creation order: only those of the (family, degree)
    /// pairs the rendered data contains, and only the entry points used.
    pub(crate) fn pipelines(&self) -> &[PipelineKey] {
        self.pipelines.created()
    }

    /// Pipelines created so far, the pass modules' included.
    pub(crate) fn pipeline_count(&self) -> usize {
        self.pipelines.count()
    }

    /// The composition's pipeline drawing `what` for a caller's colour and depth formats,
    /// created on first use.
    pub(crate) fn compose_pipeline(
        &mut self,
        what: Composition,
        color: wgpu::TextureFormat,
        depth: wgpu::TextureFormat,
    ) -> Result<wgpu::RenderPipeline, GpuError> {
        self.pipelines
            .compose(&self.ctx, &self.layouts, what, color, depth)
    }

    /// The marks' group 1 holding `marks`, written into the marks buffer, which is kept and
    /// grown (to the next power of two) only when `marks` do not fit.
    ///
    /// # Errors
    /// [`GpuError::TooLarge`] beyond one storage binding; [`GpuError::OutOfMemory`] when the
    /// device cannot hold them.
    pub(crate) fn marks_group(&mut self, marks: &[GpuMark]) -> Result<wgpu::BindGroup, GpuError> {
        let bytes = size_of_val(marks) as u64;
        if bytes > self.binding_limit {
            return Err(GpuError::TooLarge(format!(
                "{} overlay marks need {bytes} bytes, more than one storage binding ({} bytes)",
                marks.len(),
                self.binding_limit
            )));
        }
        if self.marks.as_ref().is_none_or(|(b, _)| b.size() < bytes) {
            self.marks = None; // release the smaller one first
            let size = bytes
                .next_power_of_two()
                .clamp(256, self.binding_limit.max(256));
            let ctx = &self.ctx;
            let layout = &self.layouts.marks;
            self.marks = Some(ctx.allocating("the overlay marks", size, || {
                let buffer = zeroed(
                    ctx,
                    "ihos marks",
                    size,
                    wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                );
                let bind = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("ihos marks"),
                    layout,
                    entries: &[wgpu::BindGroupEntry {
                        binding: 0,
                        resource: buffer.as_entire_binding(),
                    }],
                });
                (buffer, bind)
            })?);
        }
        let (buffer, bind) = self.marks.as_ref().expect("made above");
        self.ctx
            .queue
            .write_buffer(buffer, 0, bytemuck::cast_slice(marks));
        Ok(bind.clone())
    }

    /// The pipeline of pass module `m` (phase 2's draw order, thinning), created on first use.
    pub(crate) fn pass_pipeline(
        &mut self,
        m: ihos_family::wgsl::PassModule,
    ) -> Result<wgpu::ComputePipeline, GpuError> {
        self.pipelines.pass(&self.ctx, &self.layouts, m)
    }

    /// Time spent creating shader modules and pipelines so far (included in the calls that
    /// created them; a driver compiles each on first use).
    pub(crate) fn pipeline_time(&self) -> std::time::Duration {
        self.pipelines.time()
    }

    /// The headless frame targets of `size`, made on the first frame of that size and reused
    /// after.
    ///
    /// # Errors
    /// [`GpuError::OutOfMemory`] when the device cannot allocate them.
    pub(crate) fn frame_targets(&mut self, size: (u32, u32)) -> Result<FrameTargets, GpuError> {
        if let Some(f) = self.frame.as_ref().filter(|f| f.size == size) {
            return Ok(f.clone());
        }
        self.frame = None; // release the old size first
        let (width, height) = size;
        let ctx = &self.ctx;
        let layout = &self.layouts.compose;
        let made = ctx.allocating(
            &format!("a {width}x{height} frame"),
            u64::from(width) * u64::from(height) * 76,
            || {
                let textures = FRAME_FORMATS.map(|f| texture(ctx, size, f));
                let depth = texture(ctx, size, FRAME_DEPTH);
                let staging = FRAME_BYTES_PER_PIXEL.map(|bpp| {
                    let row = (width * bpp).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
                    (staging(ctx, u64::from(row) * u64::from(height)), row)
                });
                let views = textures
                    .each_ref()
                    .map(|t| t.create_view(&Default::default()));
                FrameTargets {
                    size,
                    compose: compose_group(ctx, layout, &views),
                    views,
                    depth_view: depth.create_view(&Default::default()),
                    textures,
                    staging,
                }
            },
        )?;
        self.frame = Some(made.clone());
        Ok(made)
    }
}

/// The composition's uniform and its group 0 over the frame's colour targets `views`.
fn compose_group(
    ctx: &GpuContext,
    layout: &wgpu::BindGroupLayout,
    views: &[wgpu::TextureView; 3],
) -> (wgpu::Buffer, wgpu::BindGroup) {
    let uniform = zeroed(
        ctx,
        "ihos compose",
        size_of::<ComposeData>() as u64,
        wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
    );
    let [color, normal_t, ids] = views;
    let texture = |binding, view| wgpu::BindGroupEntry {
        binding,
        resource: wgpu::BindingResource::TextureView(view),
    };
    let bind = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("ihos compose"),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform.as_entire_binding(),
            },
            texture(1, color),
            texture(2, normal_t),
            texture(3, ids),
        ],
    });
    (uniform, bind)
}
