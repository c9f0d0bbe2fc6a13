//! [`GpuCore`]: what every phase uses and outlives per-data objects — the device, the bind
//! group layouts, the pipeline cache, the binding limit. The phase modules and the dataset
//! upload build on it; [`crate::GpuRenderer`] wraps it. Nothing here imports a phase module.

use crate::layout::{
    ComposeData, GpuMark, LayeringData, Layouts, RoundData, ShadowsData, SurfaceLookData,
    VIS_MAX_ROUNDS, VIS_STATE_BYTES, ViewData, bind_group, round_entries,
};
use crate::pipelines::{
    Composition, FRAME_DEPTH, FRAME_FORMATS, Pipeline, PipelineCache, PipelineKey, VIS_CHOSEN,
    VIS_FRONT,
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
    /// Which of the core's targets these are (`GpuCore::frame`'s index): the walk's state
    /// for them is made beside them, on the walk's first frame ([`GpuCore::walk_targets`]).
    slot: usize,
    textures: [wgpu::Texture; 3],
    /// Views of the colour targets, in location order.
    pub views: [wgpu::TextureView; 3],
    /// The depth buffer's view.
    pub depth_view: wgpu::TextureView,
    /// Per colour target: the readback buffer and its padded row length in bytes (`None`
    /// for targets never read back: the shadow maps').
    staging: Option<[(wgpu::Buffer, u32); 3]>,
    /// The composition of this frame into a caller's targets (`compose.wgsl`).
    pub compose: ComposeGroup,
}

/// What phase 2's visibility passes (`visibility.wgsl`) keep per pixel of a frame: the front
/// and choice targets, their own depth buffer, the pixels' walk state, and the groups 2 that
/// bind them.
#[derive(Clone)]
pub(crate) struct VisTargets {
    /// The nearest fragment's quad depth and half-diagonal ([`VIS_FRONT`]).
    pub front: wgpu::TextureView,
    /// The fragment each pixel refines in a round ([`VIS_CHOSEN`]).
    pub chosen: wgpu::TextureView,
    /// The depth buffer of the front and choice passes.
    pub depth: wgpu::TextureView,
    /// Group 2 of the choices: the rounds, the state, the front target.
    pub choose: wgpu::BindGroup,
    /// Group 2 of the frame's refinements: the rounds, the state, the choice target.
    pub refine: wgpu::BindGroup,
}

/// The composition's group 0 of a frame: its uniforms, written per frame, over the frame's
/// colour targets.
#[derive(Clone)]
pub(crate) struct ComposeGroup {
    /// `ComposeData`.
    pub uniform: wgpu::Buffer,
    /// The frame's view (`ViewData`), for the shading.
    pub view: wgpu::Buffer,
    /// The group.
    pub bind: wgpu::BindGroup,
}

/// The composition's group 1 and what it holds: the shadow maps (one layer per shadowed
/// light, each the normal-and-distance target of a frame drawn from the light) and their
/// uniform, and the overlay marks. Each part is made for the first frame that needs it and
/// made again only when a frame needs another size.
#[derive(Clone)]
pub(crate) struct Extras {
    /// `ShadowsData`.
    pub shadows: wgpu::Buffer,
    /// The shadow maps, `Rgba32Float`, `(side, side, layers)`.
    pub maps: wgpu::Texture,
    /// The marks (`GpuMark`s).
    pub marks: wgpu::Buffer,
    /// The group.
    pub bind: wgpu::BindGroup,
}

impl FrameTargets {
    /// Records the copies of every colour target into its readback buffer.
    pub fn copy_to_staging(&self, encoder: &mut wgpu::CommandEncoder) {
        for (t, (read, row)) in self.textures.iter().zip(self.staging()) {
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

    /// Per colour target its readback buffer and padded row length in bytes: the frame's
    /// targets ([`GpuCore::frame_targets`]) are always read back, a shadow map's never.
    pub fn staging(&self) -> &[(wgpu::Buffer, u32); 3] {
        self.staging
            .as_ref()
            .expect("only the frame's targets are read back, and they have readback buffers")
    }

    /// Records the copies of the colour targets into `other`'s, of the same size.
    pub fn copy_to(&self, encoder: &mut wgpu::CommandEncoder, other: &FrameTargets) {
        for (from, to) in self.textures.iter().zip(&other.textures) {
            encoder.copy_texture_to_texture(from.as_image_copy(), to.as_image_copy(), from.size());
        }
    }

    /// The targets' size in pixels.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// The normal-and-distance target (the shadow maps copy it).
    pub fn normal_t(&self) -> &wgpu::Texture {
        &self.textures[1]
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
        // Read by the composition of a frame into a caller's targets (`compose.wgsl`);
        // translucency's front layer is copied into its targets.
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::COPY_DST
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
    /// The headless frame's targets, a shadow map's and translucency's front layer's (these
    /// two never read back).
    frame: [Option<FrameTargets>; 3],
    /// The walk's targets and state for each of `frame`'s, of its size: made by the walk's
    /// first frame there, released with it (refining every fragment needs none).
    walk: [Option<VisTargets>; 3],
    /// The composition's group 1, made by the first composition.
    extras: Option<Extras>,
    /// Translucency's per-pixel state, made by the first translucent composition.
    layered: Option<Layered>,
    /// The looks of a composed frame's surfaces (`SurfaceLookData`, room for
    /// [`ihos_core::MAX_SURFACES`]), which every composition group binds.
    compose_looks: wgpu::Buffer,
    /// Whether headless frames count the fragments they refine
    /// ([`crate::GpuRenderer::set_count_refined`]).
    pub count_refined: bool,
    /// The visibility rounds' uniform entries (`layout::round_entries`), bound at dynamic
    /// offsets `round_stride` bytes apart.
    rounds: wgpu::Buffer,
    /// The device's uniform offset alignment: the rounds' entries' spacing.
    pub round_stride: u64,
    /// How phase 2 chooses the fragments it refines.
    pub visibility: Visibility,
}

/// How phase 2 on the device chooses the fragments of a pixel it refines (both give the
/// paper's result: with quad depth the first accepted fragment in quad-depth order, with exact
/// depth the nearest hit).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Visibility {
    /// Every fragment the depth test passes, in one pass over the quads: the depth test
    /// rejects those behind a fragment already accepted (cells drawn front to back), the rest
    /// are refined — several times the CPU's refinements.
    Every,
    /// The CPU's walk (`visibility.wgsl`): the fragment nearest its own sample first, the rest
    /// in quad-depth order only until the pixel is decided, in `rounds` rounds (1 to 8, each
    /// two passes over the quads) before one pass that refines every
    /// fragment still wanted. About the CPU's refinements, for passes over the quads that
    /// refine almost nothing.
    Walk {
        /// The rounds of one refinement per undecided pixel.
        rounds: u32,
    },
}

/// `every`, or `walk:ROUNDS`.
impl std::fmt::Display for Visibility {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Visibility::Every => write!(f, "every"),
            Visibility::Walk { rounds } => write!(f, "walk:{rounds}"),
        }
    }
}

/// `every`, `walk` (of [`Visibility::ROUNDS`]) or `walk:ROUNDS` (1 to 8).
impl std::str::FromStr for Visibility {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let bad =
            || format!("{s}: expected every, walk or walk:ROUNDS (ROUNDS 1 to {VIS_MAX_ROUNDS})");
        match s.split_once(':') {
            None if s == "every" => Ok(Visibility::Every),
            None if s == "walk" => Ok(Visibility::Walk {
                rounds: Self::ROUNDS,
            }),
            Some(("walk", n)) => match n.parse::<u32>() {
                Ok(rounds) if (1..=VIS_MAX_ROUNDS).contains(&rounds) => {
                    Ok(Visibility::Walk { rounds })
                }
                _ => Err(bad()),
            },
            _ => Err(bad()),
        }
    }
}

impl Visibility {
    /// The walk's default rounds (measured on the benchmark scenes: docs/perf-history.md
    /// 12-25).
    pub const ROUNDS: u32 = 4;

    /// The default on an adapter of `kind`: on a software rasteriser (Mesa's lavapipe), whose
    /// every fragment costs about what a refinement does and which shades a fragment shader
    /// that writes storage several times slower, [`Visibility::Every`] (at 1024² on tangle
    /// 2.3 s against the walk's 20 s, 2026-12-25); on a GPU, where a pass over the quads that
    /// refines nothing costs little beside the refinements it saves, the walk.
    pub fn default_for(kind: wgpu::DeviceType) -> Self {
        match kind {
            wgpu::DeviceType::Cpu => Visibility::Every,
            _ => Visibility::Walk {
                rounds: Self::ROUNDS,
            },
        }
    }
}

/// Translucency's per-pixel state on the device for a viewport of `pixels` pixels, and its
/// groups (`compose.wgsl`'s `Layering`, `beyond`, `accumulated`).
#[derive(Clone)]
pub(crate) struct Layered {
    pixels: u64,
    /// `LayeringData`.
    pub uniform: wgpu::Buffer,
    /// The peel distances.
    pub beyond: wgpu::Buffer,
    /// The layers so far.
    pub accumulated: wgpu::Buffer,
    /// Group 2 of the layers' accumulation and composition.
    pub bind: wgpu::BindGroup,
    /// Group 2 of the peel pipelines, over `beyond`.
    pub peel: wgpu::BindGroup,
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
        let compose_looks = zeroed(
            &ctx,
            "ihos compose looks",
            (ihos_core::MAX_SURFACES * size_of::<SurfaceLookData>()) as u64,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        );
        let round_stride = u64::from(limits.min_uniform_buffer_offset_alignment)
            .max(size_of::<RoundData>() as u64);
        let rounds = crate::readback::buffer_with(
            &ctx,
            "ihos visibility rounds",
            &round_entries(round_stride),
            wgpu::BufferUsages::UNIFORM,
        );
        let visibility = Visibility::default_for(ctx.info.device_type);
        Self {
            layouts: Layouts::new(&ctx.device),
            pipelines: PipelineCache::new(),
            binding_limit,
            frame: [None, None, None],
            walk: [None, None, None],
            extras: None,
            layered: None,
            compose_looks,
            count_refined: false,
            rounds,
            round_stride,
            visibility,
            ctx,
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

    /// The looks of a composed frame's surfaces, which every composition group binds.
    pub(crate) fn compose_looks(&self) -> &wgpu::Buffer {
        &self.compose_looks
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

    /// The composition's group 1 with room for `marks` marks and shadow maps of `maps` —
    /// `(side, layers)`, `None` for none (a 1×1 map that is never read) — keeping the parts
    /// that already fit: the marks' buffer grows to the next power of two, the maps are
    /// made again for another size.
    ///
    /// # Errors
    /// [`GpuError::TooLarge`] beyond one storage binding or the device's texture limits;
    /// [`GpuError::OutOfMemory`] when the device cannot hold them.
    pub(crate) fn extras(
        &mut self,
        marks: usize,
        maps: Option<(u32, u32)>,
    ) -> Result<Extras, GpuError> {
        let bytes = (marks * size_of::<GpuMark>()) as u64;
        if bytes > self.binding_limit {
            return Err(GpuError::TooLarge(format!(
                "{marks} overlay marks need {bytes} bytes, more than one storage binding ({} bytes)",
                self.binding_limit
            )));
        }
        let (side, layers) = maps.unwrap_or((1, 1));
        let limits = self.ctx.device.limits();
        if side > limits.max_texture_dimension_2d || layers > limits.max_texture_array_layers {
            return Err(GpuError::TooLarge(format!(
                "{layers} shadow maps of {side}x{side}: this device holds at most {} of {} a side",
                limits.max_texture_array_layers, limits.max_texture_dimension_2d
            )));
        }
        let maps_size = wgpu::Extent3d {
            width: side,
            height: side,
            depth_or_array_layers: layers,
        };
        let old = self.extras.take();
        let ctx = &self.ctx;
        let keep_marks = old.as_ref().map(|e| &e.marks).filter(|m| m.size() >= bytes);
        let keep_maps = old
            .as_ref()
            .map(|e| &e.maps)
            .filter(|m| m.size() == maps_size);
        if let (Some(_), Some(_), Some(e)) = (keep_marks, keep_maps, &old) {
            self.extras = Some(e.clone());
            return Ok(e.clone());
        }
        let marks_size = bytes
            .next_power_of_two()
            .clamp(256, self.binding_limit.max(256));
        let map_bytes = u64::from(side) * u64::from(side) * u64::from(layers) * 16;
        let layout = &self.layouts.extras;
        let made = ctx.allocating(
            "the shadow maps and overlay marks",
            map_bytes + marks_size,
            || {
                let marks = keep_marks.cloned().unwrap_or_else(|| {
                    zeroed(
                        ctx,
                        "ihos marks",
                        marks_size,
                        wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                    )
                });
                let maps = keep_maps.cloned().unwrap_or_else(|| {
                    ctx.device.create_texture(&wgpu::TextureDescriptor {
                        label: Some("ihos shadow maps"),
                        size: maps_size,
                        mip_level_count: 1,
                        sample_count: 1,
                        dimension: wgpu::TextureDimension::D2,
                        format: FRAME_FORMATS[1],
                        usage: wgpu::TextureUsages::COPY_DST | wgpu::TextureUsages::TEXTURE_BINDING,
                        view_formats: &[],
                    })
                });
                let shadows = old.as_ref().map_or_else(
                    || {
                        zeroed(
                            ctx,
                            "ihos shadows",
                            size_of::<ShadowsData>() as u64,
                            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                        )
                    },
                    |e| e.shadows.clone(),
                );
                let view = maps.create_view(&wgpu::TextureViewDescriptor {
                    dimension: Some(wgpu::TextureViewDimension::D2Array),
                    ..Default::default()
                });
                let bind = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("ihos compose extras"),
                    layout,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: shadows.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: wgpu::BindingResource::TextureView(&view),
                        },
                        wgpu::BindGroupEntry {
                            binding: 2,
                            resource: marks.as_entire_binding(),
                        },
                    ],
                });
                Extras {
                    shadows,
                    maps,
                    marks,
                    bind,
                }
            },
        )?;
        self.extras = Some(made.clone());
        Ok(made)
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
        self.targets(0, size)
    }

    /// The targets a shadow map of `side`² is drawn into, kept apart from the frame's (and
    /// never read back).
    ///
    /// # Errors
    /// [`GpuError::OutOfMemory`] when the device cannot allocate them.
    pub(crate) fn shadow_targets(&mut self, side: u32) -> Result<FrameTargets, GpuError> {
        self.targets(1, (side, side))
    }

    /// The targets translucency's front layer of `size` is kept in (never read back).
    ///
    /// # Errors
    /// [`GpuError::OutOfMemory`] when the device cannot allocate them.
    pub(crate) fn front_targets(&mut self, size: (u32, u32)) -> Result<FrameTargets, GpuError> {
        self.targets(2, size)
    }

    /// Translucency's per-pixel state for `pixels` pixels, kept while the count stays.
    ///
    /// # Errors
    /// [`GpuError::OutOfMemory`] when the device cannot allocate it.
    pub(crate) fn layered(&mut self, pixels: u64) -> Result<Layered, GpuError> {
        if let Some(l) = self.layered.as_ref().filter(|l| l.pixels == pixels) {
            return Ok(l.clone());
        }
        self.layered = None; // release the old size first
        let ctx = &self.ctx;
        let layouts = &self.layouts;
        let made = ctx.allocating("translucency's layers", 20 * pixels, || {
            let storage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
            let uniform = zeroed(
                ctx,
                "ihos layering",
                size_of::<LayeringData>() as u64,
                wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            );
            let beyond = zeroed(ctx, "ihos peel", 4 * pixels, storage);
            let accumulated = zeroed(ctx, "ihos layers", 16 * pixels, storage);
            let bind = bind_group(
                &ctx.device,
                "ihos layers",
                &layouts.layered,
                &[(0, &uniform), (1, &beyond), (2, &accumulated)],
            );
            let peel = bind_group(&ctx.device, "ihos peel", &layouts.peel, &[(0, &beyond)]);
            Layered {
                pixels,
                uniform,
                beyond,
                accumulated,
                bind,
                peel,
            }
        })?;
        self.layered = Some(made.clone());
        Ok(made)
    }

    /// The targets of `slot` (0: the frame's, readable; 1: a shadow map's; 2: translucency's
    /// front layer's) of `size`.
    fn targets(&mut self, slot: usize, size: (u32, u32)) -> Result<FrameTargets, GpuError> {
        if let Some(f) = self.frame[slot].as_ref().filter(|f| f.size == size) {
            return Ok(f.clone());
        }
        // Release the old size first, and the walk's state for it (made again by the walk's
        // next frame).
        self.frame[slot] = None;
        self.walk[slot] = None;
        let (width, height) = size;
        let readable = slot == 0;
        let ctx = &self.ctx;
        let layout = &self.layouts.compose;
        let looks = &self.compose_looks;
        let per_pixel = if readable { 76 } else { 40 };
        let made = ctx.allocating(
            &format!("a {width}x{height} frame"),
            u64::from(width) * u64::from(height) * per_pixel,
            || {
                let textures = FRAME_FORMATS.map(|f| texture(ctx, size, f));
                let depth = texture(ctx, size, FRAME_DEPTH);
                let staging = readable.then(|| {
                    FRAME_BYTES_PER_PIXEL.map(|bpp| {
                        let row =
                            (width * bpp).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
                        (staging(ctx, u64::from(row) * u64::from(height)), row)
                    })
                });
                let views = textures
                    .each_ref()
                    .map(|t| t.create_view(&Default::default()));
                FrameTargets {
                    size,
                    slot,
                    compose: compose_group(ctx, layout, &views, looks),
                    views,
                    depth_view: depth.create_view(&Default::default()),
                    textures,
                    staging,
                }
            },
        )?;
        self.frame[slot] = Some(made.clone());
        Ok(made)
    }

    /// The walk's targets and state for `targets` (the front and choice targets, their depth
    /// buffer, [`VIS_STATE_BYTES`] of state and 4 of `vis_last` per pixel), made on the
    /// walk's first frame of their size and reused after (released with `targets`' size).
    ///
    /// # Errors
    /// [`GpuError::OutOfMemory`] when the device cannot allocate them.
    pub(crate) fn walk_targets(&mut self, targets: &FrameTargets) -> Result<VisTargets, GpuError> {
        let (slot, size) = (targets.slot, targets.size);
        if let Some(v) = &self.walk[slot] {
            return Ok(v.clone());
        }
        let (width, height) = size;
        let made = self.ctx.allocating(
            &format!("the walk's state for a {width}x{height} frame"),
            u64::from(width) * u64::from(height) * (20 + VIS_STATE_BYTES),
            || vis_targets(&self.ctx, &self.layouts, size, &self.rounds),
        )?;
        self.walk[slot] = Some(made.clone());
        Ok(made)
    }
}

/// The visibility passes' targets and state for a frame of `size`, bound with the `rounds`.
fn vis_targets(
    ctx: &GpuContext,
    layouts: &Layouts,
    size: (u32, u32),
    rounds: &wgpu::Buffer,
) -> VisTargets {
    let view = |format| texture(ctx, size, format).create_view(&Default::default());
    let (front, chosen, depth) = (view(VIS_FRONT), view(VIS_CHOSEN), view(FRAME_DEPTH));
    let pixels = u64::from(size.0) * u64::from(size.1);
    let state = zeroed(
        ctx,
        "ihos visibility state",
        pixels * VIS_STATE_BYTES,
        wgpu::BufferUsages::STORAGE,
    );
    let last = zeroed(
        ctx,
        "ihos visibility last",
        pixels * 4,
        wgpu::BufferUsages::STORAGE,
    );
    let group = |label, layout, binding, target| {
        ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(label),
            layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: rounds,
                        offset: 0,
                        size: std::num::NonZeroU64::new(size_of::<RoundData>() as u64),
                    }),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: state.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: last.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding,
                    resource: wgpu::BindingResource::TextureView(target),
                },
            ],
        })
    };
    VisTargets {
        choose: group("ihos visibility (choice)", &layouts.choose, 3, &front),
        refine: group("ihos visibility (refinement)", &layouts.refine, 4, &chosen),
        front,
        chosen,
        depth,
    }
}

/// The composition's group 0 over the frame's colour targets `views`, with its uniforms and
/// the surfaces' `looks`.
fn compose_group(
    ctx: &GpuContext,
    layout: &wgpu::BindGroupLayout,
    views: &[wgpu::TextureView; 3],
    looks: &wgpu::Buffer,
) -> ComposeGroup {
    let uniform = |label, size| {
        zeroed(
            ctx,
            label,
            size,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        )
    };
    let compose = uniform("ihos compose", size_of::<ComposeData>() as u64);
    let view = uniform("ihos compose view", size_of::<ViewData>() as u64);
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
                resource: compose.as_entire_binding(),
            },
            texture(1, color),
            texture(2, normal_t),
            texture(3, ids),
            wgpu::BindGroupEntry {
                binding: 4,
                resource: view.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 5,
                resource: looks.as_entire_binding(),
            },
        ],
    });
    ComposeGroup {
        uniform: compose,
        view,
        bind,
    }
}

#[cfg(test)]
mod tests {
    use super::Visibility;

    /// `--gpu-visibility` reads what the summary line prints, and refuses the rest in one line.
    #[test]
    fn a_visibility_reads_as_it_prints() {
        for v in [
            Visibility::Every,
            Visibility::Walk { rounds: 1 },
            Visibility::Walk { rounds: 8 },
        ] {
            assert_eq!(v.to_string().parse::<Visibility>(), Ok(v));
        }
        assert_eq!(
            "walk".parse::<Visibility>(),
            Ok(Visibility::Walk {
                rounds: Visibility::ROUNDS
            })
        );
        for bad in ["", "all", "walk:0", "walk:9", "walk:x", "every:2"] {
            let e = bad.parse::<Visibility>().unwrap_err();
            assert!(e.starts_with(&format!("{bad}: expected")), "{e}");
        }
    }
}
