//! [`GpuRenderer`]: the long-lived owner of the device, the layouts and the pipeline cache.

use ihos_mesh::Dataset;
use ihos_render::phase1::Samples;
use ihos_render::phase2::DepthMode;
use ihos_render::{Camera, Frame, Params};

use crate::dataset::GpuDataset;
use crate::layout::Layouts;
use crate::phase1::GpuSurfaces;
use crate::phase2::{DrawInfo, EmbedTarget};
use crate::pipelines::{Pipeline, PipelineCache, PipelineKey};
use crate::{GpuContext, GpuError};

/// The iHOS pipeline on a wgpu device.
///
/// Per-data and per-isovalue resources live in the objects it makes ([`GpuDataset`],
/// [`GpuSurfaces`]); the renderer keeps what outlives them: the device, the bind group layouts
/// and one pipeline per (family, degree, entry point, targets) actually used, created on first
/// use. A typical session:
///
/// ```no_run
/// # fn main() -> Result<(), ihos_gpu::GpuError> {
/// let ds = ihos_mesh::builtin::builtin("tangle").unwrap();
/// let mut r = ihos_gpu::GpuRenderer::new(ihos_gpu::GpuContext::new()?);
/// let data = r.upload(&ds)?; // once per dataset
/// let params = ihos_render::Params::default();
/// let surfaces = r.phase1(&data, &[0.0], &params)?; // once per isovalue change
/// let camera = ihos_render::Camera::framing(ds.bounds());
/// let (frame, _) = r.render(&data, &surfaces, &camera, (512, 512), &params,
///     ihos_render::phase2::DepthMode::Quad)?; // every frame
/// frame.write_png("tangle.png".as_ref()).unwrap();
/// # Ok(()) }
/// ```
pub struct GpuRenderer {
    ctx: GpuContext,
    layouts: Layouts,
    pipelines: PipelineCache,
    binding_limit: u64,
}

impl GpuRenderer {
    /// A renderer on `ctx`'s device (from [`GpuContext::new`], or an application's own device
    /// through [`GpuContext::from_device`]).
    pub fn new(ctx: GpuContext) -> Self {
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
        }
    }

    /// Lowers the bytes allowed in one storage binding below the device's limit, so that
    /// chunking can be exercised (tests) or memory per buffer capped.
    pub fn with_binding_limit(mut self, bytes: u64) -> Self {
        self.binding_limit = self.binding_limit.min(bytes & !3);
        self
    }

    /// The device.
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// The most bytes one storage binding holds: the device's `max_storage_buffer_binding_size`
    /// (and `max_buffer_size`), or less after [`GpuRenderer::with_binding_limit`].
    pub fn binding_limit(&self) -> u64 {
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
    pub fn pipelines(&self) -> &[PipelineKey] {
        self.pipelines.created()
    }

    /// Time spent creating shader modules and pipelines so far (included in the calls that
    /// created them; a driver compiles each on first use).
    pub fn pipeline_time(&self) -> std::time::Duration {
        self.pipelines.time()
    }

    /// Uploads a dataset: every cell's coefficients (normalised to the field's range, f32,
    /// one block per cell at a base offset), its affine maps (normalised to the bounding box)
    /// and its (family, degree). Data beyond one storage binding is split into chunks of
    /// whole cells.
    ///
    /// # Errors
    /// [`GpuError::OutOfMemory`] naming the bytes needed when the device cannot hold the
    /// data; [`GpuError::TooLarge`] for a coefficient beyond f32 range.
    pub fn upload(&self, ds: &Dataset) -> Result<GpuDataset, GpuError> {
        GpuDataset::new(self, ds)
    }

    /// Phase 1 for `isos`: one compute dispatch per chunk and (family, degree) over every
    /// (active cell, seed), appending the samples that land on the surface inside their cell.
    /// Active cells come from the interval tree over the cells' Bernstein ranges. Run it again
    /// only when the isovalues, the data or the parameters change.
    ///
    /// # Errors
    /// [`GpuError::OutOfMemory`] when the sample buffers do not fit the device,
    /// [`GpuError::Validation`] when the device rejects a pipeline.
    pub fn phase1(
        &mut self,
        data: &GpuDataset,
        isos: &[f64],
        params: &Params,
    ) -> Result<GpuSurfaces, GpuError> {
        crate::phase1::run(self, data, isos, params)
    }

    /// Reads phase 1's samples back, in world coordinates (for checks against the CPU).
    ///
    /// # Errors
    /// [`GpuError::Readback`] when the device fails.
    pub fn read_samples(
        &self,
        data: &GpuDataset,
        surfaces: &GpuSurfaces,
    ) -> Result<Samples, GpuError> {
        crate::phase1::read(self, data, surfaces)
    }

    /// Phase 2, headless: draws every sample's quad (cells front to back), refines each
    /// fragment along its view ray, and reads back the same [`Frame`] as the CPU backend, with
    /// which pipeline drew each pixel.
    ///
    /// # Errors
    /// [`GpuError::TooLarge`] for a frame beyond the device's texture size,
    /// [`GpuError::OutOfMemory`], [`GpuError::Validation`], [`GpuError::Readback`].
    pub fn render(
        &mut self,
        data: &GpuDataset,
        surfaces: &GpuSurfaces,
        camera: &Camera,
        size: (u32, u32),
        params: &Params,
        depth: DepthMode,
    ) -> Result<(Frame, DrawInfo), GpuError> {
        crate::phase2::render(self, data, surfaces, camera, size, params, depth)
    }

    /// Phase 2 into a caller's colour and depth targets, recorded into `encoder` (the caller
    /// submits it). The existing contents are kept: isosurfaces are depth tested against the
    /// caller's depth buffer, which must have been drawn with
    /// [`GpuRenderer::clip_from_world`] for the same camera. Returns the quads drawn.
    ///
    /// # Errors
    /// [`GpuError::Validation`] when the device rejects a pipeline for these formats.
    #[expect(
        clippy::too_many_arguments,
        reason = "render's arguments plus encoder and target"
    )]
    pub fn render_into(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        target: &EmbedTarget<'_>,
        data: &GpuDataset,
        surfaces: &GpuSurfaces,
        camera: &Camera,
        params: &Params,
        depth: DepthMode,
    ) -> Result<u64, GpuError> {
        crate::phase2::render_into(self, encoder, target, data, surfaces, camera, params, depth)
    }

    /// The world → clip matrix (column-major, for `clip = M · [x, y, z, 1]`) phase 2 uses for
    /// `camera` at this aspect ratio (width / height): wgpu's clip conventions (depth in
    /// [0, 1]), near and far planes enclosing the data. An application drawing its own
    /// geometry into the depth buffer of [`GpuRenderer::render_into`] uses it so that depths
    /// compare.
    pub fn clip_from_world(
        &self,
        data: &GpuDataset,
        surfaces: &GpuSurfaces,
        camera: &Camera,
        aspect: f64,
    ) -> [[f32; 4]; 4] {
        crate::phase2::clip_from_world(data, surfaces, camera, aspect)
    }
}

/// Renders `ds` at `isos` in one call: upload, phase 1 and phase 2, timed.
///
/// # Errors
/// As [`GpuRenderer::upload`], [`GpuRenderer::phase1`] and [`GpuRenderer::render`].
pub fn render_dataset(
    renderer: &mut GpuRenderer,
    ds: &Dataset,
    isos: &[f64],
    camera: &Camera,
    size: (u32, u32),
    params: &Params,
    depth: DepthMode,
) -> Result<(Frame, DrawInfo, Timings), GpuError> {
    let compile = |r: &GpuRenderer| r.pipeline_time();
    let t = std::time::Instant::now();
    let data = renderer.upload(ds)?;
    let upload = t.elapsed();
    let (t, c) = (std::time::Instant::now(), compile(renderer));
    let surfaces = renderer.phase1(&data, isos, params)?;
    let phase1_compile = compile(renderer) - c;
    let phase1 = t.elapsed() - phase1_compile;
    let (t, c) = (std::time::Instant::now(), compile(renderer));
    let (frame, info) = renderer.render(&data, &surfaces, camera, size, params, depth)?;
    let phase2_compile = compile(renderer) - c;
    let phase2 = t.elapsed() - phase2_compile;
    Ok((
        frame,
        info,
        Timings {
            upload,
            phase1,
            phase2,
            pipelines: phase1_compile + phase2_compile,
            seeds: surfaces.seeds,
            samples: surfaces.samples,
        },
    ))
}

/// What [`render_dataset`] measured. Phase times include waiting for the device (phase 1
/// reads back its counters; phase 2 reads back the frame) but not pipeline creation, which is
/// reported apart: it happens once per (family, degree, entry point) in a renderer's life.
#[derive(Clone, Copy, Debug, Default)]
pub struct Timings {
    /// Uploading the dataset.
    pub upload: std::time::Duration,
    /// Phase 1.
    pub phase1: std::time::Duration,
    /// Phase 2 and the frame's readback.
    pub phase2: std::time::Duration,
    /// Creating the shader modules and pipelines the render needed.
    pub pipelines: std::time::Duration,
    /// Seeds placed.
    pub seeds: usize,
    /// Samples found.
    pub samples: usize,
}
