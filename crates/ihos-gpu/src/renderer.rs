//! [`GpuRenderer`]: the public face of the GPU backend, and its [`Backend`] implementation.

use std::sync::Arc;

use ihos_core::{
    Backend, Camera, DepthMode, Frame, Isovalues, Layer, Layers, Params, Phase1Stats, Phase2Stats,
    PreparedDataset, Progress, Samples,
};

use crate::color_field::GpuColorFields;
use crate::dataset::GpuDataset;
use crate::device::{GpuCore, Visibility};
use crate::phase1::GpuSurfaces;
use crate::phase2::{DrawInfo, EmbedTarget};
use crate::pipelines::PipelineKey;
use crate::{GpuContext, GpuError};

/// The iHOS pipeline on a wgpu device.
///
/// Per-data and per-isovalue resources live in the objects it makes ([`GpuDataset`],
/// [`GpuSurfaces`], both tagged with their dataset); the renderer keeps what outlives them:
/// the device, the bind group layouts, one pipeline per (family, degree, entry point,
/// targets) actually used (created on first use), and the per-frame targets and buffers,
/// reused from frame to frame while the size stays. A typical session drives it through
/// [`ihos_core::RenderSession`]; directly:
///
/// ```no_run
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// use std::sync::Arc;
/// use ihos_core::{Camera, DepthMode, Isovalues, Params, PreparedDataset};
/// let tangle = ihos_mesh::builtin::builtin("tangle").ok_or("no built-in tangle")?;
/// let ds = Arc::new(PreparedDataset::new(tangle));
/// let mut r = ihos_gpu::GpuRenderer::new(ihos_gpu::GpuContext::new()?);
/// let data = r.upload(&ds)?; // once per dataset
/// let params = Params::default();
/// let surfaces = r.phase1(&data, &Isovalues::new(vec![0.0])?, &params)?; // per isovalue change
/// let camera = Camera::framing(ds.bounds());
/// let (frame, _) = r.render(&data, &surfaces, &camera, (512, 512), &params, DepthMode::Quad)?;
/// frame.write_png("tangle.png".as_ref())?;
/// # Ok(()) }
/// ```
pub struct GpuRenderer {
    core: GpuCore,
}

impl GpuRenderer {
    /// A renderer on `ctx`'s device (from [`GpuContext::new`], or an application's own device
    /// through [`GpuContext::from_device`]).
    pub fn new(ctx: GpuContext) -> Self {
        Self {
            core: GpuCore::new(ctx),
        }
    }

    /// Lowers the bytes allowed in one storage binding below the device's limit, so that
    /// chunking can be exercised (tests) or memory per buffer capped.
    pub fn with_binding_limit(mut self, bytes: u64) -> Self {
        self.core = self.core.with_binding_limit(bytes);
        self
    }

    /// The device.
    pub fn context(&self) -> &GpuContext {
        self.core.context()
    }

    /// Whether headless frames count the fragments they refine ([`DrawInfo::refined`], the
    /// `refined` of their work counts; off by default). Counting makes the fragment shader
    /// write storage, which keeps a GPU from testing depth early and made lavapipe's phase 2
    /// about three times slower (2026-12-25): for measurements, not for interaction.
    pub fn set_count_refined(&mut self, on: bool) {
        self.core.count_refined = on;
    }

    /// How phase 2 chooses the fragments it refines ([`Visibility::default_for`] the adapter
    /// unless set): the frames are the same to the mending's rounding (each the paper's
    /// result), the work differs.
    pub fn set_visibility(&mut self, visibility: Visibility) {
        self.core.visibility = visibility;
    }

    /// How phase 2 chooses the fragments it refines.
    pub fn visibility(&self) -> Visibility {
        self.core.visibility
    }

    /// The most bytes one storage binding holds: the device's `max_storage_buffer_binding_size`
    /// (and `max_buffer_size`), or less after [`GpuRenderer::with_binding_limit`].
    pub fn binding_limit(&self) -> u64 {
        self.core.binding_limit()
    }

    /// The pipelines created so far, in creation order: only those of the (family, degree)
    /// pairs the rendered data contains, and only the entry points used.
    pub fn pipelines(&self) -> &[PipelineKey] {
        self.core.pipelines()
    }

    /// Time spent creating shader modules and pipelines so far (included in the calls that
    /// created them; a driver compiles each on first use).
    pub fn pipeline_time(&self) -> std::time::Duration {
        self.core.pipeline_time()
    }

    /// The number of pipelines created so far: those of [`GpuRenderer::pipelines`] and, once
    /// used, the thinning and draw-order passes.
    pub fn pipeline_count(&self) -> usize {
        self.core.pipeline_count()
    }

    /// The samples phase 1 projected (before thinning), read from its counters on the
    /// device (a wait for the device; phase 2 itself never reads them back).
    ///
    /// # Errors
    /// [`GpuError::Readback`] when the device fails.
    pub fn sample_count(&self, surfaces: &GpuSurfaces) -> Result<usize, GpuError> {
        self.counted(surfaces, |c| &c.projected)
    }

    /// The samples phase 2 draws (those thinning kept), read back as
    /// [`GpuRenderer::sample_count`].
    ///
    /// # Errors
    /// [`GpuError::Readback`] when the device fails.
    pub fn drawn_count(&self, surfaces: &GpuSurfaces) -> Result<usize, GpuError> {
        self.counted(surfaces, |c| &c.drawn)
    }

    /// The sum over every batch's pairs of `which` of its counters, read back.
    fn counted(
        &self,
        surfaces: &GpuSurfaces,
        which: impl Fn(&crate::phase1::Counts) -> &Vec<u32>,
    ) -> Result<usize, GpuError> {
        Ok(total(
            &crate::phase1::read_counts(&self.core, surfaces)?,
            which,
        ))
    }

    /// Uploads a prepared dataset: every cell's coefficients (normalised to the field's range,
    /// f32, one block per cell at a base offset), its affine maps (normalised to the bounding
    /// box) and its (family, degree). Data beyond one storage binding is split into chunks of
    /// whole cells. The interval tree is the prepared dataset's, not rebuilt.
    ///
    /// # Errors
    /// [`GpuError::OutOfMemory`] naming the bytes needed when the device cannot hold the
    /// data; [`GpuError::TooLarge`] for a coefficient beyond f32 range.
    pub fn upload(&self, ds: &Arc<PreparedDataset>) -> Result<GpuDataset, GpuError> {
        GpuDataset::new(&self.core, ds)
    }

    /// Uploads second fields of `data`'s cells for colouring its surfaces
    /// ([`crate::EmbedTarget::color_by`]): each field's polynomials, one per cell in order, in
    /// the cell's local coordinates and of any degree, as their colour-map positions over the
    /// field's range (the values at the map's ends; [`ihos_core::shade::colormap_scale`]), f32
    /// monomials. Once per set of fields and dataset.
    ///
    /// # Errors
    /// [`GpuError::Validation`] for a field of other cells than `data`'s;
    /// [`GpuError::TooLarge`] for a coefficient beyond f32 range once scaled, or a chunk's
    /// fields beyond one storage binding; [`GpuError::OutOfMemory`] when the device cannot
    /// hold them.
    pub fn upload_color_fields(
        &self,
        data: &GpuDataset,
        fields: &[(&[ihos_poly::Poly], [f64; 2])],
    ) -> Result<GpuColorFields, GpuError> {
        GpuColorFields::new(&self.core, data, fields)
    }

    /// Phase 1 for `isos`: one compute dispatch per chunk and (family, degree) over every
    /// (active cell, seed), appending the samples that land on the surface inside their cell
    /// (seeds within [`ihos_core::policy::seed_reach`] of it), then one thinning dispatch per
    /// batch, as the CPU backend's phase 1 (`ihos_cpu::thinning`): the samples phase 2 draws.
    /// Active cells come from the prepared dataset's interval tree. The work is submitted,
    /// not waited for: phase 2 reads the counters on the device. Run it again only when the
    /// isovalues, the data or the phase-1 parameters change.
    ///
    /// # Errors
    /// [`GpuError::OutOfMemory`] when the sample buffers do not fit the device,
    /// [`GpuError::Validation`] when the device rejects a pipeline.
    pub fn phase1(
        &mut self,
        data: &GpuDataset,
        isos: &Isovalues,
        params: &Params,
    ) -> Result<GpuSurfaces, GpuError> {
        crate::phase1::project_seeds(&mut self.core, data, isos, params, &ihos_core::NoProgress)
    }

    /// Reads the samples phase 2 draws back (phase 1's, thinned), in world coordinates (for
    /// checks against the CPU).
    ///
    /// # Errors
    /// [`GpuError::WrongDataset`] for surfaces of another dataset, [`GpuError::Readback`]
    /// when the device fails.
    pub fn read_samples(
        &self,
        data: &GpuDataset,
        surfaces: &GpuSurfaces,
    ) -> Result<Samples, GpuError> {
        crate::phase1::read(&self.core, data, surfaces)
    }

    /// Phase 2, headless: draws every kept sample's quad (cells front to back), refines each
    /// fragment along its view ray, reads back the same [`Frame`] as the CPU backend, with
    /// which pipeline drew each pixel, and mends it from each pixel's neighbours as the CPU
    /// backend does (`ihos_core::mend`; the jobs refined on the device, a second read-back:
    /// [`DrawInfo::mended`]).
    ///
    /// # Errors
    /// [`GpuError::WrongDataset`] for surfaces of another dataset, [`GpuError::TooLarge`] for
    /// a frame beyond the device's texture size, [`GpuError::OutOfMemory`],
    /// [`GpuError::Validation`], [`GpuError::Readback`].
    pub fn render(
        &mut self,
        data: &GpuDataset,
        surfaces: &GpuSurfaces,
        camera: &Camera,
        size: (u32, u32),
        params: &Params,
        depth: DepthMode,
    ) -> Result<(Frame, DrawInfo), GpuError> {
        crate::phase2::render(
            &mut self.core,
            data,
            surfaces,
            camera,
            size,
            params,
            depth,
            None,
        )
    }

    /// Phase 2 into a caller's colour and depth targets (or a viewport of them), recorded into
    /// `encoder` (the caller submits it): the draw-order pass, then the draws, with nothing
    /// read back. The existing contents are kept: isosurfaces are depth tested against the
    /// caller's depth buffer, drawn with the same world → clip matrix
    /// ([`EmbedTarget::clip_from_world`], or [`GpuRenderer::clip_from_world`] when the caller
    /// has none).
    ///
    /// The view uniform of `surfaces` is written when this is called: record one
    /// `render_into` of given surfaces per submission.
    ///
    /// # Errors
    /// [`GpuError::WrongDataset`], [`GpuError::Validation`] when the device rejects a pipeline
    /// for these formats.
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
    ) -> Result<(), GpuError> {
        crate::phase2::render_into(
            &mut self.core,
            encoder,
            target,
            data,
            surfaces,
            camera,
            params,
            depth,
        )
    }

    /// The world → clip matrix (column-major, for `clip = M · [x, y, z, 1]`) phase 2 uses for
    /// `camera` at this aspect ratio (width / height) unless the caller gives its own: wgpu's
    /// clip conventions (depth in [0, 1]), near and far planes enclosing the data and its
    /// quads. An application drawing its own geometry into the depth buffer of
    /// [`GpuRenderer::render_into`] can use it so that depths compare.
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

impl Backend for GpuRenderer {
    type Data = GpuDataset;
    type Surfaces = GpuSurfaces;
    type Error = GpuError;

    fn describe(&self) -> String {
        format!("gpu: {}", self.context().describe())
    }

    fn upload(&mut self, data: &Arc<PreparedDataset>) -> Result<GpuDataset, GpuError> {
        self.context().alive()?;
        GpuRenderer::upload(self, data)
    }

    fn phase1(
        &mut self,
        data: &GpuDataset,
        isos: &Isovalues,
        params: &Params,
        progress: &dyn Progress,
    ) -> Result<GpuSurfaces, GpuError> {
        self.context().alive()?;
        let surfaces = crate::phase1::project_seeds(&mut self.core, data, isos, params, progress)?;
        // A session times phase 1 apart from phase 2: wait for the device here.
        self.context()
            .device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Readback(e.to_string()))?;
        self.context().alive()?;
        Ok(surfaces)
    }

    fn phase1_stats(&mut self, s: &GpuSurfaces) -> Result<Phase1Stats, GpuError> {
        self.context().alive()?;
        Ok(stats_of(s, self.sample_count(s)?))
    }

    fn request_phase1_stats(&mut self, s: &GpuSurfaces) -> Result<(), GpuError> {
        self.context().alive()?;
        crate::phase1::request_counts(&self.core, s);
        Ok(())
    }

    fn phase1_stats_ready(&mut self, s: &GpuSurfaces) -> Result<Option<Phase1Stats>, GpuError> {
        self.context().alive()?;
        let Some(counts) = crate::phase1::ready_counts(&self.core, s) else {
            return Ok(None);
        };
        Ok(Some(stats_of(s, total(&counts?, |c| &c.projected))))
    }

    fn phase2(
        &mut self,
        data: &GpuDataset,
        surfaces: &GpuSurfaces,
        camera: &Camera,
        size: (u32, u32),
        params: &Params,
        depth: DepthMode,
        _: &dyn Progress,
    ) -> Result<(Frame, Phase2Stats), GpuError> {
        self.context().alive()?;
        let (frame, info) = self.render(data, surfaces, camera, size, params, depth)?;
        let hits = frame.hits();
        Ok((
            frame,
            Phase2Stats {
                quads: info.quads,
                hits,
                work: shaded(info.fragments, info.refined, info.mended.as_ref()),
            },
        ))
    }

    /// Depth peeling: up to [`MAX_PEEL_LAYERS`] headless passes, each the nearest hit beyond
    /// the last layer's (plus `merge`) per pixel, a pixel done at its first opaque crossing
    /// or its first pass without a hit.
    fn phase2_layers(
        &mut self,
        data: &GpuDataset,
        surfaces: &GpuSurfaces,
        camera: &Camera,
        (width, height): (u32, u32),
        params: &Params,
        opaque: &[bool],
        merge: f64,
    ) -> Result<Option<(Layers, Phase2Stats)>, GpuError> {
        self.context().alive()?;
        let n = width as usize * height as usize;
        let ctx = self.context().clone();
        let mut beyond = vec![-1.0f32; n];
        let buffer = crate::readback::zeroed(
            &ctx,
            "ihos peel",
            4 * n as u64,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        );
        let bind = crate::layout::bind_group(
            &ctx.device,
            "ihos peel",
            &self.core.layouts().peel,
            &[(0, &buffer)],
        );
        let mut pixels: Vec<Vec<Layer>> = vec![Vec::new(); n];
        let mut quads = 0;
        let mut fragments = Some(0);
        let mut refined = Some(0);
        let length = data.norm.length;
        for _ in 0..MAX_PEEL_LAYERS {
            ctx.queue
                .write_buffer(&buffer, 0, bytemuck::cast_slice(&beyond));
            let (frame, info) = crate::phase2::render(
                &mut self.core,
                data,
                surfaces,
                camera,
                (width, height),
                params,
                DepthMode::Exact,
                Some(&bind),
            )?;
            quads += info.quads;
            refined = refined.zip(info.refined).map(|(a, b)| a + b);
            fragments = match (fragments, info.fragments) {
                (Some(a), Some(b)) => Some(a + b),
                _ => None,
            };
            let mut open = false;
            for i in 0..n {
                if !frame.hit(i) {
                    beyond[i] = f32::INFINITY;
                    continue;
                }
                let surface = frame.surface[i];
                pixels[i].push(Layer {
                    t: frame.depth[i],
                    normal: frame.normal[i],
                    cell: frame.cell[i],
                    surface,
                });
                if Layers::is_opaque(opaque, surface) {
                    beyond[i] = f32::INFINITY;
                } else {
                    beyond[i] = ((frame.depth[i] + merge) / length) as f32;
                    open = true;
                }
            }
            if !open {
                break;
            }
        }
        let layers = Layers::from_pixels(width, height, pixels);
        let hits = layers.hits();
        Ok(Some((
            layers,
            Phase2Stats {
                quads,
                hits,
                work: shaded(fragments, refined, None),
            },
        )))
    }

    fn pipeline_time(&self) -> std::time::Duration {
        GpuRenderer::pipeline_time(self)
    }
}

/// A frame's work counts: its fragments shaded (`fragments`, where the device counts them),
/// those `refined` with the mending's refinements (where the renderer counted them), and the
/// holes filled and hits brought forward where the frame was `mended` (a peeled layer is not).
fn shaded(
    fragments: Option<u64>,
    refined: Option<u64>,
    mended: Option<&crate::Mending>,
) -> ihos_core::WorkCounts {
    use ihos_core::units;
    let mut work = ihos_core::WorkCounts::default();
    let (again, filled, nearer) = mended.map_or((0, 0, 0), |m| (m.refined, m.filled, m.nearer));
    if let Some(n) = fragments {
        work.set(n, units::FRAGMENTS.0, units::FRAGMENTS.1);
    }
    if let Some(n) = refined {
        work.set(n + again, units::REFINED.0, units::REFINED.1);
    }
    if mended.is_some() {
        for (k, (one, many)) in [(filled, units::FILLED), (nearer, units::NEARER)] {
            work.set(k, one, many);
        }
    }
    work
}

/// The most layers depth peeling draws per pixel: a pixel with more translucent crossings
/// before its first opaque one composites only the first this many.
pub const MAX_PEEL_LAYERS: usize = 8;

/// Phase 1's statistics of `s` with its `samples` counted.
fn stats_of(s: &GpuSurfaces, samples: usize) -> Phase1Stats {
    Phase1Stats {
        pairs: s.pairs,
        seeds: s.seeds,
        samples,
    }
}

/// The sum over every batch's pairs of `which` of its counters.
fn total(
    counts: &[crate::phase1::Counts],
    which: impl Fn(&crate::phase1::Counts) -> &Vec<u32>,
) -> usize {
    counts.iter().flat_map(which).map(|&c| c as usize).sum()
}
