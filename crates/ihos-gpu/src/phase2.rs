//! Phase 2 on the device: instanced quads from the phase-1 samples, refined per fragment.

use ihos_core::constants::{COLORMAP_SAMPLES, MAX_CLIP_PLANES, MAX_LIGHTS, REFINED_COUNTERS};
use ihos_core::frame::MARK_DEPTH_SLACK;
use ihos_core::shade::{BACKGROUND, Light, palette_color};
use ihos_core::vec3::{dot, sub};
use ihos_core::{Camera, DepthMode, Frame, Mark, Params, Projection};

use crate::GpuError;
use crate::color_field::GpuColorFields;
use crate::dataset::GpuDataset;
use crate::device::GpuCore;
use crate::device::Visibility;
use crate::layout::{
    ComposeData, GpuMark, LayeringData, ShadowLightData, ShadowsData, SurfaceLookData, VIS_ALL,
    VIS_MAX_ROUNDS, ViewData, bind_group, round_offset,
};
use crate::mend::Mending;
use crate::phase1::{DrawResources, DrawSlot, GpuSurfaces};
use crate::pipelines::{Composition, Pipeline, PipelineKey, Stage, Targets};
use crate::readback::{buffer_with, read_all, staging, zeroed};

/// A caller's render target for [`crate::GpuRenderer::render_into`]: a colour view and a
/// depth view of the same size, whose contents are kept (the isosurfaces are drawn over them,
/// depth tested against the depth buffer), optionally only a viewport of them and with the
/// caller's own world → clip matrix.
pub struct EmbedTarget<'a> {
    /// The colour attachment.
    pub color: &'a wgpu::TextureView,
    /// Its format.
    pub color_format: wgpu::TextureFormat,
    /// The depth attachment, holding the depth of the caller's scene drawn with
    /// [`crate::GpuRenderer::clip_from_world`].
    pub depth: &'a wgpu::TextureView,
    /// Its format (a depth format; `Depth32Float` keeps the most precision).
    pub depth_format: wgpu::TextureFormat,
    /// The size of both, in pixels.
    pub size: (u32, u32),
    /// The viewport drawn into, `[x, y, width, height]` in pixels (`y` down); `None` for the
    /// whole target. Rays are generated relative to it, so the camera's aspect ratio is the
    /// viewport's.
    pub viewport: Option<[u32; 4]>,
    /// The caller's world → clip matrix (column-major, wgpu's clip conventions), which must
    /// describe `camera`'s view of the viewport (the rays come from the camera); `None` for
    /// [`crate::GpuRenderer::clip_from_world`].
    pub clip_from_world: Option<[[f32; 4]; 4]>,
    /// The surfaces' colours (RGB in `[0, 1]`, encoded as the target stores them), one per
    /// isovalue in order (any number: colours past the isovalues are not used), shaded as the
    /// headless frame shades the palette; surfaces past the list keep the palette's colour of
    /// their index.
    pub colors: &'a [[f64; 3]],
    /// Surfaces coloured by a second field instead of their colour, evaluated per pixel at
    /// the hit from the field's own polynomials (as the scene renderer's shading,
    /// `ihos_scene::effects::Shading`); `None` for none.
    pub color_by: Option<ColorBy<'a>>,
    /// The lights the surfaces are shaded with (as [`ihos_core::shade::lit`], each light
    /// visible), at most [`ihos_core::constants::MAX_LIGHTS`]; none: one headlight of
    /// intensity 1, the headless frame's shading.
    pub lights: &'a [Light],
    /// The cell edges, as the scene effect draws them (`ihos_scene::effects::cell_edges`):
    /// a hit whose right or lower neighbour shows the same surface in another cell, within
    /// this distance along the ray (world units), is darkened; `None` for none. With edges
    /// the frame is drawn into ihos's own targets first and then composed into the caller's,
    /// each hit at its refined depth.
    pub cell_edges: Option<f64>,
    /// Overlay marks (the outline, the axes, labels: `ihos_scene::effects::overlay`), in the
    /// viewport's pixels, drawn in order over the frame as [`ihos_core::Frame::mark`] draws
    /// them on the headless frame — each where no surface of the frame lies nearer — and
    /// over the caller's own scene. With marks, as with edges, the frame is composed.
    pub marks: &'a [Mark],
    /// Shadow maps of some of the directional `lights` (as the scene renderer makes them:
    /// `ihos_scene::effects::ShadowMap`), each drawn on the device before the frame; with
    /// shadows the frame is composed and each hit shaded anew with them.
    pub shadows: &'a [ShadowLight],
    /// Translucent surfaces: the frame's layers peeled on the device (up to
    /// [`crate::MAX_PEEL_LAYERS`] a pixel, through its first opaque crossing, each at its
    /// refined depth whatever the depth mode) and composited front to back over the caller's
    /// colour as the scene renderer composites them (`ihos_scene::effects::composite`), at the
    /// front layer's depth; `None` for opaque surfaces.
    pub translucency: Option<Translucency<'a>>,
}

/// The surfaces of an [`EmbedTarget`] coloured by second fields.
#[derive(Clone, Copy)]
pub struct ColorBy<'a> {
    /// The fields, uploaded on the data drawn ([`crate::GpuRenderer::upload_color_fields`]),
    /// each with the range its colour map spans.
    pub fields: &'a GpuColorFields,
    /// Per surface the field that colours it and its colour map, or `None` for its colour
    /// (surfaces past the list keep their colour).
    pub surfaces: &'a [Option<FieldColors<'a>>],
}

/// How a field colours one surface of [`ColorBy`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldColors<'a> {
    /// The field's index in [`ColorBy::fields`] (the order they were uploaded in).
    pub field: usize,
    /// The colour map's samples, evenly spaced over the field's range and interpolated
    /// linearly (`ihos_scene::Colormap::table`).
    pub colormap: &'a [[f64; 3]; COLORMAP_SAMPLES],
}

/// The translucent surfaces of an [`EmbedTarget`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Translucency<'a> {
    /// Per surface its opacity in `[0, 1]` (surfaces past the list opaque).
    pub opacity: &'a [f64],
    /// Crossings of one surface closer than this along a ray (world units) are one layer
    /// (`ihos_scene::LAYER_MERGE` times the data's diameter).
    pub merge: f64,
}

/// A directional light's shadow map for [`EmbedTarget::shadows`], as the scene renderer makes
/// it (`ihos_scene::effects::ShadowMap`): the surfaces drawn by the device from the light's
/// orthographic `camera` (`ihos_scene::effects::light_camera`) into a `side`² map in quad
/// depth, and looked up per hit with the host's 3×3 filter and depth bias.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowLight {
    /// The light's index in [`EmbedTarget::lights`]: a directional light.
    pub light: usize,
    /// The light's orthographic camera, which sees the whole data.
    pub camera: Camera,
    /// The map's texels a side (`ihos_scene::effects::shadow_side`).
    pub side: u32,
}

/// How a pass shades its hits: the surface colours (the palette's past them), the surfaces
/// coloured by a field and the lights.
struct Look<'a> {
    colors: &'a [[f64; 3]],
    color_by: Option<ColorBy<'a>>,
    lights: &'a [Light],
}

/// The headless frame's look: the palette, one headlight of intensity 1.
const HEADLESS: Look<'static> = Look {
    colors: &[],
    color_by: None,
    lights: &[Light::Headlight { intensity: 1.0 }],
};

impl Look<'_> {
    /// The colouring fields, where a surface is coloured by one.
    fn field(&self) -> Option<&GpuColorFields> {
        self.color_by
            .filter(|c| c.surfaces.iter().any(Option::is_some))
            .map(|c| c.fields)
    }

    /// How surface `k` is coloured by a field, if it is.
    fn field_colors(&self, k: usize) -> Option<FieldColors<'_>> {
        self.color_by
            .and_then(|c| c.surfaces.get(k).copied().flatten())
    }
}

/// What a headless phase-2 pass drew.
#[derive(Clone, Debug, Default)]
pub struct DrawInfo {
    /// Quads drawn (instances over all batches).
    pub quads: u64,
    /// Fragments, as the CPU counts them: the quads' pixels whose rays pass the tests before
    /// Newton's method (not grazing, in front of the eye; a quad trimmed to its cell, as the
    /// CPU trims it, makes none beyond it), counted on the device where the caller asked
    /// ([`crate::GpuRenderer::set_count_refined`]) — by the walk's first pass
    /// ([`crate::Visibility::Walk`]); refining every fragment the depth test passes
    /// ([`crate::Visibility::Every`]), those it refines (the depth test rejects the rest
    /// before they are counted). A peeled layer's: its refinements.
    pub fragments: Option<u64>,
    /// Fragments refined by Newton's method (the mending's apart: [`Mending::refined`]),
    /// counted where the caller asked.
    pub refined: Option<u64>,
    /// What the mending of the frame from each pixel's neighbours did (`ihos_core::mend`);
    /// `None` for a peeled layer, which is not mended.
    pub mended: Option<Mending>,
    /// Per pixel, which pipeline drew it (a mended pixel: the pipeline of its cell):
    /// `geometry order · 4096 (0 for affine cells) + basis code · 1024 + family code · 256 +
    /// degree + 1`, 0 where nothing was drawn (see [`pipeline_code`]).
    pub drawn_by: Vec<u32>,
}

/// The bytes of phase 2's refinement counters (`p2_refined`).
const REFINED_BYTES: u64 = 4 * REFINED_COUNTERS as u64;

/// The code [`DrawInfo::drawn_by`] reports for the pipeline of `(family, degree, basis)` on
/// affine cells (`geometry` `None`) or curved ones of that geometry order.
pub fn pipeline_code(
    family: ihos_poly::Family,
    degree: u32,
    basis: ihos_poly::Basis,
    geometry: Option<u32>,
) -> u32 {
    geometry.unwrap_or(0) * 4096 + basis.code() * 1024 + family.code() * 256 + degree + 1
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

/// [`crate::GpuRenderer::clip_from_world`].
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

/// A caller's world → clip matrix (column-major) as the normalised-world → clip matrix the
/// shaders use: composed with normalised → world, `x = c + L·x'`.
fn normalised_clip(data: &GpuDataset, world: &[[f32; 4]; 4]) -> [[f32; 4]; 4] {
    let n = &data.norm;
    let mut cols = [[0.0f32; 4]; 4];
    for i in 0..4 {
        for j in 0..3 {
            cols[j][i] = (f64::from(world[j][i]) * n.length) as f32;
        }
        let offset: f64 = (0..3)
            .map(|j| f64::from(world[j][i]) * n.center[j])
            .sum::<f64>()
            + f64::from(world[3][i]);
        cols[3][i] = offset as f32;
    }
    cols
}

/// The view uniform of one frame: `viewport` is `[x, y, width, height]` in target pixels,
/// `clip` the normalised-world → clip matrix (column-major) or `None` for ihos's own, and
/// the look's lights.
fn view_data(
    data: &GpuDataset,
    surfaces: &GpuSurfaces,
    camera: &Camera,
    viewport: [u32; 4],
    clip: Option<[[f32; 4]; 4]>,
    params: &Params,
    look: &Look<'_>,
) -> ViewData {
    let [_, _, width, height] = viewport;
    let aspect = f64::from(width) / f64::from(height);
    let clip = clip.unwrap_or_else(|| {
        let m = clip_rows(data, surfaces, camera, aspect);
        let mut c = [[0.0f32; 4]; 4];
        for (i, row) in m.iter().enumerate() {
            for (j, &x) in row.iter().enumerate() {
                c[j][i] = x as f32;
            }
        }
        c
    });
    let (f, r, u) = camera.basis();
    let (ortho, half_height) = match camera.projection {
        Projection::Perspective { fov_y } => (0, (0.5 * fov_y.to_radians()).tan()),
        Projection::Orthographic { height } => (1, 0.5 * height / data.norm.length),
    };
    let v3 = |v: [f64; 3]| v.map(|x| x as f32);
    // The clip planes in normalised coordinates: n·p + d ≥ 0 with p = c + L·p' is
    // n·p' + (n·c + d)/L ≥ 0.
    let mut planes = [[0.0f32; 4]; MAX_CLIP_PLANES];
    for (out, q) in planes.iter_mut().zip(params.clip.planes()) {
        let n = [q[0], q[1], q[2]];
        let d = (dot(n, data.norm.center) + q[3]) / data.norm.length;
        *out = [q[0] as f32, q[1] as f32, q[2] as f32, d as f32];
    }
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
        origin: [viewport[0] as f32, viewport[1] as f32],
        size: [width as f32, height as f32],
        cos_max: params.max_angle_deg.to_radians().cos() as f32,
        n_n2: params.n_n2,
        clip_count: params.clip.planes().len() as u32,
        light_count: look.lights.len().min(MAX_LIGHTS) as u32,
        planes,
        lights: std::array::from_fn(|k| match look.lights.get(k) {
            Some(&Light::Directional {
                direction: d,
                intensity,
            }) => [d[0] as f32, d[1] as f32, d[2] as f32, intensity as f32],
            Some(&Light::Headlight { intensity }) => [0.0, 0.0, 0.0, intensity as f32],
            None => [0.0; 4],
        }),
    }
}

/// The looks of the frame's surfaces, one per isovalue of `surfaces` (at least one entry):
/// each its colour (the look's, else the palette's of its index), the field colouring it and
/// that field's colour map, and its `opacity` (opaque past the list).
fn surface_looks(look: &Look<'_>, surfaces: &GpuSurfaces, opacity: &[f64]) -> Vec<SurfaceLookData> {
    (0..surfaces.isos.values().len().max(1))
        .map(|k| {
            let c = look.colors.get(k).copied().unwrap_or(palette_color(k));
            let field = look.field_colors(k);
            // 1 + the field colouring the surface, 0 for none.
            let w = field.map_or(0, |f| f.field + 1) as f32;
            SurfaceLookData {
                color: [c[0] as f32, c[1] as f32, c[2] as f32, w],
                opacity: opacity.get(k).copied().unwrap_or(1.0) as f32,
                pad: [0; 3],
                colormap: field.map_or([[0.0; 4]; COLORMAP_SAMPLES], |f| {
                    f.colormap
                        .map(|[r, g, b]| [r as f32, g as f32, b as f32, 1.0])
                }),
            }
        })
        .collect()
}

/// The phase-2 resources of `surfaces`, made on its first frame: the view uniform, the
/// surfaces' looks, the refinement counters and per batch the buffers and bind groups of the
/// draw-order pass and of the draw. Later frames only
/// rewrite their contents.
fn resources<'s>(core: &GpuCore, surfaces: &'s GpuSurfaces) -> &'s DrawResources {
    surfaces.draw.get_or_init(|| {
        let ctx = core.context();
        let view = zeroed(
            ctx,
            "ihos view",
            size_of::<ViewData>() as u64,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        // The counters (`p2_refined`, `p2_fragments`): cleared and read back per frame.
        let counters = |label| {
            zeroed(
                ctx,
                label,
                REFINED_BYTES,
                wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_DST
                    | wgpu::BufferUsages::COPY_SRC,
            )
        };
        let (refined, fragments) = (
            counters("ihos fragments refined"),
            counters("ihos fragments"),
        );
        // Each batch's quads take the ids after the batch before it's (`VertexOut.id`), at
        // most its samples.
        let mut first_id = 0u64;
        for b in &surfaces.batches {
            ctx.queue.write_buffer(
                &b.params,
                std::mem::offset_of!(crate::layout::Phase1Params, first_id) as u64,
                bytemuck::bytes_of(&(first_id as u32)),
            );
            first_id += b.samples.size() / size_of::<crate::layout::GpuSample>() as u64;
        }
        assert!(
            first_id < u64::from(u32::MAX),
            "phase 1's sample buffers hold fewer than 2³² samples (their bytes are bound)"
        );
        let looks = zeroed(
            ctx,
            "ihos surface looks",
            (surfaces.isos.values().len().max(1) * size_of::<SurfaceLookData>()) as u64,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        );
        let slots = surfaces
            .batches
            .iter()
            .enumerate()
            .map(|(k, b)| {
                let n = b.pairs.len() as u64;
                let storage = wgpu::BufferUsages::STORAGE;
                let sorted = zeroed(
                    ctx,
                    "ihos sorted pairs",
                    n * 4,
                    storage | wgpu::BufferUsages::COPY_DST,
                );
                let entries = zeroed(ctx, "ihos draw order", n * 8, storage);
                let args = zeroed(
                    ctx,
                    "ihos draw args",
                    16,
                    storage | wgpu::BufferUsages::INDIRECT | wgpu::BufferUsages::COPY_SRC,
                );
                let count = buffer_with(
                    ctx,
                    "ihos draw order params",
                    bytemuck::bytes_of(&(n as u32)),
                    wgpu::BufferUsages::UNIFORM,
                );
                let order_bind = bind_group(
                    &ctx.device,
                    "ihos draw order",
                    &core.layouts().order,
                    &[
                        (0, &count),
                        (1, &sorted),
                        (2, &b.counts),
                        (3, &entries),
                        (4, &args),
                    ],
                );
                let bind = bind_group(
                    &ctx.device,
                    "ihos phase 2",
                    &core.layouts().phase2,
                    &[
                        (5, &view),
                        (6, &b.params),
                        (7, &b.pairs_buf),
                        (8, &b.samples),
                        (9, &entries),
                        (20, &looks),
                        (21, &refined),
                        (22, &fragments),
                    ],
                );
                DrawSlot {
                    batch: k,
                    sorted,
                    args,
                    order_bind,
                    bind,
                }
            })
            .collect();
        DrawResources {
            view,
            looks,
            refined,
            fragments,
            slots,
            args_read: staging(
                ctx,
                16 * surfaces.batches.len().max(1) as u64 + 2 * REFINED_BYTES,
            ),
        }
    })
}

/// +1 where `cell`'s field rises from its centre toward `eye`, −1 where it falls (0 where it
/// is level): within a cell, the sheets of higher isovalues then lie nearer the eye, or
/// farther, as nested sheets do. Phase 2 draws a cell's pairs in that order, nearest sheet
/// first, so that the depth test rejects the fragments of the sheets behind it before they are
/// refined (the frame is the same in any order: the nearest refined quad wins).
fn rise_toward_eye(cell: &ihos_mesh::Cell, eye: [f64; 3]) -> f64 {
    // From the local origin, whose world point orders the cells (`GpuDataset::centers`), to
    // the local unit sphere toward the eye (a hexahedron's face centres): a difference, not a
    // derivative, so that a field centred in the cell (nested spheres) has an order too.
    let toward = cell.to_local.linear(sub(eye, cell.to_world.b));
    let length = dot(toward, toward).sqrt();
    if length <= 0.0 || !length.is_finite() {
        return 0.0;
    }
    let rise = cell.poly.value(toward.map(|x| x / length)) - cell.poly.value([0.0; 3]);
    if rise > 0.0 {
        1.0
    } else if rise < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// One frame's draws: the view uniform and the surfaces' looks written, every batch's pairs
/// sorted front to back by cell (the paper's order, for early depth rejection) and written for
/// the draw-order pass, which `encoder` records (it turns phase 1's counters into the draw
/// order and the indirect arguments on the device: no readback). Returns the slots with batches ordered by their
/// nearest cell.
fn prepare<'s>(
    core: &mut GpuCore,
    encoder: &mut wgpu::CommandEncoder,
    data: &GpuDataset,
    surfaces: &'s GpuSurfaces,
    camera: &Camera,
    view: &ViewData,
    looks: &[SurfaceLookData],
) -> Result<Vec<&'s DrawSlot>, GpuError> {
    let order = core.pass_pipeline(ihos_family::wgsl::DRAW_ORDER)?;
    let queue = core.context().queue.clone();
    let resources = resources(core, surfaces);
    queue.write_buffer(&resources.view, 0, bytemuck::bytes_of(view));
    queue.write_buffer(&resources.looks, 0, bytemuck::cast_slice(looks));
    let slots = &resources.slots;
    let dist = |cell: u32| {
        let d = sub(data.centers[cell as usize], camera.eye);
        dot(d, d)
    };
    let isos = surfaces.isos.values();
    let cells = &data.prepared.dataset().cells;
    let mut out: Vec<(f64, &DrawSlot)> = Vec::with_capacity(slots.len());
    {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("ihos draw order"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&order);
        for slot in slots {
            let b = &surfaces.batches[slot.batch];
            let first = data.chunks[b.chunk].first;
            // A cell's pairs come out of phase 1 together: the sheet order is computed once
            // per cell, and only for cells of more than one sheet.
            let mut pairs: Vec<(f64, f64, u32)> = Vec::with_capacity(b.pairs.len());
            for run in b.pairs.chunk_by(|x, y| x.0 == y.0) {
                let cell = first + run[0].0;
                let d = dist(cell);
                let sign = if run.len() > 1 {
                    rise_toward_eye(&cells[cell as usize], camera.eye)
                } else {
                    0.0
                };
                for &(_, surface) in run {
                    let p = pairs.len() as u32;
                    pairs.push((d, -sign * isos[surface as usize], p));
                }
            }
            pairs.sort_by(|a, b| {
                a.0.total_cmp(&b.0)
                    .then(a.1.total_cmp(&b.1))
                    .then(a.2.cmp(&b.2))
            });
            let sorted: Vec<u32> = pairs.iter().map(|&(_, _, p)| p).collect();
            queue.write_buffer(&slot.sorted, 0, bytemuck::cast_slice(&sorted));
            pass.set_bind_group(0, &slot.order_bind, &[]);
            pass.dispatch_workgroups(1, 1, 1);
            out.push((pairs[0].0, slot));
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out.into_iter().map(|(_, s)| s).collect())
}

/// Records the draws of every batch into `pass`, creating their pipelines as needed; with a
/// colouring `field`, each chunk's group 0 is the field's; `group2` (with its dynamic
/// offsets) where the stage has one.
#[expect(
    clippy::too_many_arguments,
    reason = "the draws, the pass, its stage and its extra groups"
)]
fn record(
    core: &mut GpuCore,
    data: &GpuDataset,
    surfaces: &GpuSurfaces,
    draws: &[&DrawSlot],
    pass: &mut wgpu::RenderPass<'_>,
    stage: Stage,
    group2: Option<(&wgpu::BindGroup, &[u32])>,
    field: Option<&GpuColorFields>,
) -> Result<(), GpuError> {
    if let Some((group, offsets)) = group2 {
        pass.set_bind_group(2, group, offsets);
    }
    for d in draws {
        let b = &surfaces.batches[d.batch];
        let key = PipelineKey {
            family: b.family,
            degree: b.degree,
            basis: b.basis,
            geometry: b.geometry,
            stage,
        };
        let Pipeline::Render(pipeline) = core.pipeline(key)? else {
            unreachable!("phase 2 keys give render pipelines");
        };
        pass.set_pipeline(&pipeline);
        let group0 = field.map_or(&data.chunks[b.chunk].bind, |f| &f.binds[b.chunk]);
        pass.set_bind_group(0, group0, &[]);
        pass.set_bind_group(1, &d.bind, &[]);
        pass.draw_indirect(&d.args, 0);
    }
    Ok(())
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

/// Begins a pass over the frame's `targets`: colours cleared to the background and nothing
/// and depth to the far plane where `clear`, else kept.
fn frame_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    targets: &crate::device::FrameTargets,
    clear: bool,
) -> wgpu::RenderPass<'e> {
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
    fn load<T>(clear: bool, value: T) -> wgpu::LoadOp<T> {
        if clear {
            wgpu::LoadOp::Clear(value)
        } else {
            wgpu::LoadOp::Load
        }
    }
    let colors: Vec<_> = targets
        .views
        .iter()
        .zip(clears)
        .map(|(v, c)| (v, load(clear, c)))
        .collect();
    let depth = load(clear, 1.0);
    begin_pass(encoder, "ihos phase 2", &colors, &targets.depth_view, depth)
}

/// Records one layer of depth peeling (`Stage::Peel`, the peel distances in `peel`) into the
/// cleared `targets`: every fragment beyond a pixel's distance refined, the nearest hit kept.
fn peel_pass(
    core: &mut GpuCore,
    encoder: &mut wgpu::CommandEncoder,
    (data, surfaces, draws): (&GpuDataset, &GpuSurfaces, &[&DrawSlot]),
    targets: &crate::device::FrameTargets,
    stage: Stage,
    (peel, field): (&wgpu::BindGroup, Option<&GpuColorFields>),
) -> Result<(), GpuError> {
    let mut pass = frame_pass(encoder, targets, true);
    record(
        core,
        data,
        surfaces,
        draws,
        &mut pass,
        stage,
        Some((peel, &[])),
        field,
    )
}

/// Records phase 2's frame of `draws` into `targets` with the refinements of `stage` (a
/// `Stage::Phase2` of the frame's targets), as the core's [`Visibility`] says: every fragment
/// the depth test passes, in one pass; or the walk of `visibility.wgsl`, which refines each
/// pixel's fragments in the CPU's order until the pixel is decided — the front pass, then the
/// walk's rounds of a choice and a refinement of the chosen fragments, then one refinement of
/// every fragment still wanted.
fn resolve(
    core: &mut GpuCore,
    encoder: &mut wgpu::CommandEncoder,
    (data, surfaces, draws): (&GpuDataset, &GpuSurfaces, &[&DrawSlot]),
    targets: &crate::device::FrameTargets,
    stage: Stage,
    field: Option<&GpuColorFields>,
) -> Result<(), GpuError> {
    let Stage::Phase2 {
        exact_depth,
        clipped,
        colored,
        counted,
        targets: Targets::Frame,
    } = stage
    else {
        unreachable!("a frame's refinements draw into the frame's targets");
    };
    let rounds = match core.visibility {
        Visibility::Every => {
            let mut pass = frame_pass(encoder, targets, true);
            return record(core, data, surfaces, draws, &mut pass, stage, None, field);
        }
        Visibility::Walk { rounds } => rounds.clamp(1, VIS_MAX_ROUNDS),
    };
    let walk = Stage::Walk {
        exact_depth,
        clipped,
        colored,
        counted,
    };
    let vis = &core.walk_targets(targets)?;
    let stride = core.round_stride;
    {
        let mut pass = begin_pass(
            encoder,
            "ihos visibility front",
            &[(&vis.front, wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT))],
            &vis.depth,
            wgpu::LoadOp::Clear(1.0),
        );
        let front = Stage::Front { clipped, counted };
        record(core, data, surfaces, draws, &mut pass, front, None, field)?;
    }
    let none = f64::from(u32::MAX);
    let unchosen = wgpu::Color {
        r: none,
        g: none,
        b: none,
        a: none,
    };
    for k in (0..rounds).chain([VIS_ALL]) {
        let offset = [round_offset(stride, k, exact_depth)];
        if k != VIS_ALL {
            let mut pass = begin_pass(
                encoder,
                "ihos visibility choice",
                &[(&vis.chosen, wgpu::LoadOp::Clear(unchosen))],
                &vis.depth,
                wgpu::LoadOp::Clear(1.0),
            );
            let choose = Stage::Choose { clipped };
            let group = Some((&vis.choose, &offset[..]));
            record(core, data, surfaces, draws, &mut pass, choose, group, field)?;
        }
        let mut pass = frame_pass(encoder, targets, k == 0);
        let group = Some((&vis.refine, &offset[..]));
        record(core, data, surfaces, draws, &mut pass, walk, group, field)?;
    }
    Ok(())
}

/// Renders the headless frame and reads it back (see [`crate::GpuRenderer::render`]); with
/// `peel` (the bind group of a per-pixel peel-distance buffer), one layer of depth peeling:
/// the nearest hit beyond each pixel's distance, at exact depth.
#[expect(
    clippy::too_many_arguments,
    reason = "render's inputs and the peel layer"
)]
pub(crate) fn render(
    core: &mut GpuCore,
    data: &GpuDataset,
    surfaces: &GpuSurfaces,
    camera: &Camera,
    size: (u32, u32),
    params: &Params,
    depth: DepthMode,
    peel: Option<&wgpu::BindGroup>,
) -> Result<(Frame, DrawInfo), GpuError> {
    surfaces.check(data)?;
    let (width, height) = size;
    let max = core.context().device.limits().max_texture_dimension_2d;
    if width == 0 || height == 0 || width > max || height > max {
        return Err(GpuError::TooLarge(format!(
            "a {width}x{height} frame: this device renders 1..={max} pixels per side"
        )));
    }
    let mut frame =
        Frame::new(width, height, BACKGROUND).map_err(|e| GpuError::TooLarge(e.to_string()))?;
    let ctx = core.context().clone();
    let view = view_data(
        data,
        surfaces,
        camera,
        [0, 0, width, height],
        None,
        params,
        &HEADLESS,
    );
    let targets = core.frame_targets(size)?;
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    let looks = surface_looks(&HEADLESS, surfaces, &[]);
    let draws = prepare(core, &mut encoder, data, surfaces, camera, &view, &looks)?;
    let counted = core.count_refined;
    if counted {
        let r = resources(core, surfaces);
        encoder.clear_buffer(&r.refined, 0, None);
        encoder.clear_buffer(&r.fragments, 0, None);
    }
    let stage = match peel {
        Some(_) => Stage::Peel {
            clipped: !params.clip.is_empty(),
            colored: false,
            counted,
        },
        None => Stage::Phase2 {
            exact_depth: depth == DepthMode::Exact,
            clipped: !params.clip.is_empty(),
            colored: false,
            counted,
            targets: Targets::Frame,
        },
    };
    let batches = (data, surfaces, &draws[..]);
    let walked = matches!(core.visibility, Visibility::Walk { .. });
    match peel {
        Some(peel) => peel_pass(core, &mut encoder, batches, &targets, stage, (peel, None))?,
        None => resolve(core, &mut encoder, batches, &targets, stage, None)?,
    }
    targets.copy_to_staging(&mut encoder);
    // The instance counts of the draws, read back with the frame (quads drawn), the
    // fragments after them, and the fragments refined last.
    let resources = resources(core, surfaces);
    let args = &resources.args_read;
    for (k, d) in draws.iter().enumerate() {
        encoder.copy_buffer_to_buffer(&d.args, 0, args, 16 * k as u64, 16);
    }
    let counted_at = 16 * draws.len().max(1) as u64;
    let refined_at = counted_at + REFINED_BYTES;
    if counted {
        encoder.copy_buffer_to_buffer(&resources.fragments, 0, args, counted_at, REFINED_BYTES);
        encoder.copy_buffer_to_buffer(&resources.refined, 0, args, refined_at, REFINED_BYTES);
    }
    ctx.queue.submit([encoder.finish()]);
    let mut refs: Vec<&wgpu::Buffer> = targets.staging().iter().map(|(b, _)| b).collect();
    refs.push(args);
    let bytes = read_all(&ctx, &refs)?;
    let quads: u64 = bytemuck::pod_collect_to_vec::<u8, [u32; 4]>(&bytes[3][..16 * draws.len()])
        .iter()
        .map(|a| u64::from(a[1]))
        .sum();
    let sum = |at: u64| -> u64 {
        let at = at as usize;
        bytemuck::pod_collect_to_vec::<u8, u32>(&bytes[3][at..at + REFINED_BYTES as usize])
            .iter()
            .map(|&n| u64::from(n))
            .sum()
    };
    // The walk's first pass counts the fragments; without the walk every fragment is refined
    // (and a peeled layer counts only its refinements).
    let fragments = match (peel, walked) {
        (None, true) => counted.then(|| sum(counted_at)),
        _ => counted.then(|| sum(refined_at)),
    };
    let refined = counted.then(|| sum(refined_at));
    let rows = targets.staging().each_ref().map(|(_, row)| *row);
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
    let color: Vec<[u8; 4]> = pixels(&bytes[0], rows[0], width, height);
    let normal_t: Vec<[f32; 4]> = pixels(&bytes[1], rows[1], width, height);
    let ids: Vec<[u32; 4]> = pixels(&bytes[2], rows[2], width, height);
    for i in 0..frame.depth.len() {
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
    let mut drawn_by: Vec<u32> = ids.iter().map(|p| p[2]).collect();
    // A frame is mended from its neighbours; a peeled layer is not (nor are the CPU's).
    let mended = match peel {
        None => Some(crate::mend::mend(
            core,
            data,
            surfaces,
            &resources.view,
            camera,
            params,
            &mut frame,
            &mut drawn_by,
        )?),
        Some(_) => None,
    };
    Ok((
        frame,
        DrawInfo {
            quads,
            fragments,
            refined,
            mended,
            drawn_by,
        },
    ))
}

/// Draws into the caller's target (see [`crate::GpuRenderer::render_into`]).
#[expect(
    clippy::too_many_arguments,
    reason = "mirrors render, plus the encoder and target"
)]
pub(crate) fn render_into(
    core: &mut GpuCore,
    encoder: &mut wgpu::CommandEncoder,
    target: &EmbedTarget<'_>,
    data: &GpuDataset,
    surfaces: &GpuSurfaces,
    camera: &Camera,
    params: &Params,
    depth: DepthMode,
) -> Result<(), GpuError> {
    surfaces.check(data)?;
    let (tw, th) = target.size;
    let viewport = target.viewport.unwrap_or([0, 0, tw, th]);
    let [x, y, w, h] = viewport;
    if w == 0
        || h == 0
        || u64::from(x) + u64::from(w) > u64::from(tw)
        || u64::from(y) + u64::from(h) > u64::from(th)
    {
        return Err(GpuError::TooLarge(format!(
            "viewport {viewport:?} does not lie within the {tw}x{th} target"
        )));
    }
    let clip = target.clip_from_world.map(|m| normalised_clip(data, &m));
    if target.lights.len() > MAX_LIGHTS {
        return Err(GpuError::TooLarge(format!(
            "{} lights: the embedded pass shades with at most {MAX_LIGHTS}",
            target.lights.len()
        )));
    }
    if let Some(c) = &target.color_by {
        c.fields.check(data)?;
        if let Some(f) = c
            .surfaces
            .iter()
            .flatten()
            .find(|f| f.field >= c.fields.count)
        {
            return Err(GpuError::Validation {
                what: "colour by a field".into(),
                message: format!("field {} asked for, {} uploaded", f.field, c.fields.count),
            });
        }
    }
    let look = Look {
        colors: target.colors,
        color_by: target.color_by,
        lights: if target.lights.is_empty() {
            HEADLESS.lights
        } else {
            target.lights
        },
    };
    check_shadows(core, target)?;
    // The walk needs the frame's own targets: its frames are composed.
    if target.cell_edges.is_some()
        || !target.marks.is_empty()
        || !target.shadows.is_empty()
        || target.translucency.is_some()
        || matches!(core.visibility, Visibility::Walk { .. })
    {
        return compose_into(
            core,
            encoder,
            target,
            data,
            surfaces,
            camera,
            params,
            depth,
            (viewport, clip, &look),
        );
    }
    let view = view_data(data, surfaces, camera, viewport, clip, params, &look);
    let looks = surface_looks(&look, surfaces, &[]);
    let draws = prepare(core, encoder, data, surfaces, camera, &view, &looks)?;
    let mut pass = caller_pass(encoder, "ihos phase 2 (embedded)", target, viewport);
    record(
        core,
        data,
        surfaces,
        &draws,
        &mut pass,
        Stage::Phase2 {
            exact_depth: depth == DepthMode::Exact,
            clipped: !params.clip.is_empty(),
            colored: look.field().is_some(),
            counted: false,
            targets: Targets::Color {
                color: target.color_format,
                depth: target.depth_format,
            },
        },
        None,
        look.field(),
    )
}

/// [`render_into`] with the cell edges, overlay marks or shadows: the shadow maps drawn (each
/// in a submission of its own, as the draws share one view uniform), then the frame drawn
/// into ihos's own targets of the `viewport`'s size with the caller's clip matrix (`clip`,
/// normalised) and `look`, then composed into the caller's targets by `compose.wgsl`, which
/// shades each hit anew with the shadows, darkens the edges and writes each hit at its
/// refined depth, depth tested against the caller's scene, and then draws the marks over it.
#[expect(
    clippy::too_many_arguments,
    reason = "render_into's inputs, and how it shades"
)]
fn compose_into(
    core: &mut GpuCore,
    encoder: &mut wgpu::CommandEncoder,
    target: &EmbedTarget<'_>,
    data: &GpuDataset,
    surfaces: &GpuSurfaces,
    camera: &Camera,
    params: &Params,
    depth: DepthMode,
    (viewport, clip, look): ([u32; 4], Option<[[f32; 4]; 4]>, &Look<'_>),
) -> Result<(), GpuError> {
    let [x, y, w, h] = viewport;
    let side = target.shadows.iter().map(|s| s.side).max();
    let extras = core.extras(
        target.marks.len(),
        side.map(|side| (side, target.shadows.len() as u32)),
    )?;
    let shadows = shadow_maps(core, data, surfaces, params, target.shadows, &extras.maps)?;
    let view = view_data(data, surfaces, camera, [0, 0, w, h], clip, params, look);
    let targets = core.frame_targets((w, h))?;
    let opacity = target.translucency.map_or(&[][..], |t| t.opacity);
    let looks = surface_looks(look, surfaces, opacity);
    let draws = prepare(core, encoder, data, surfaces, camera, &view, &looks)?;
    let field = look.field();
    let stage = Stage::Phase2 {
        exact_depth: depth == DepthMode::Exact,
        clipped: !params.clip.is_empty(),
        colored: field.is_some(),
        counted: false,
        targets: Targets::Frame,
    };
    let formats = (target.color_format, target.depth_format);
    // The frame's view, for the shading (of the frame, or of each layer).
    let queue = core.context().queue.clone();
    queue.write_buffer(&targets.compose.view, 0, bytemuck::bytes_of(&view));
    queue.write_buffer(core.compose_looks(), 0, bytemuck::cast_slice(&looks));
    let layers = match target.translucency {
        None => {
            resolve(
                core,
                encoder,
                (data, surfaces, &draws),
                &targets,
                stage,
                field,
            )?;
            None
        }
        Some(t) => Some(peel_layers(
            core,
            encoder,
            (data, surfaces, &draws, field),
            &targets,
            &extras,
            params,
            t,
        )?),
    };
    let pipeline = match layers {
        None => core.compose_pipeline(Composition::Frame, formats.0, formats.1)?,
        Some(_) => core.compose_pipeline(Composition::Layers, formats.0, formats.1)?,
    };
    let length = data.norm.length;
    let marks: Vec<GpuMark> = target
        .marks
        .iter()
        .filter(|m| m.x < w && m.y < h && !m.t.is_nan())
        .map(|m| GpuMark {
            pixel: [m.x, m.y],
            least: least_distance(m.t, length),
            color: u32::from_le_bytes(m.color),
        })
        .collect();
    let marks_pipeline = if marks.is_empty() {
        None
    } else {
        Some(core.compose_pipeline(Composition::Marks, formats.0, formats.1)?)
    };
    queue.write_buffer(&extras.marks, 0, bytemuck::cast_slice(&marks));
    queue.write_buffer(&extras.shadows, 0, bytemuck::bytes_of(&shadows));
    // The front layer's targets where there are layers.
    let front = match &layers {
        Some((front, _)) => front,
        None => &targets,
    };
    let group = &front.compose;
    let compose = ComposeData {
        origin: [x, y],
        continuity: target.cell_edges.map_or(-1.0, |c| (c / length) as f32),
        shaded: u32::from(!target.shadows.is_empty()),
    };
    queue.write_buffer(&group.uniform, 0, bytemuck::bytes_of(&compose));
    let mut pass = caller_pass(encoder, "ihos compose", target, viewport);
    pass.set_pipeline(&pipeline);
    pass.set_bind_group(0, &group.bind, &[]);
    pass.set_bind_group(1, &extras.bind, &[]);
    if let Some((_, layered)) = &layers {
        pass.set_bind_group(2, &layered.bind, &[]);
    }
    pass.draw(0..3, 0..1);
    if let Some(pipeline) = &marks_pipeline {
        pass.set_pipeline(pipeline);
        pass.draw(0..marks.len() as u32, 0..1);
    }
    Ok(())
}

/// Translucency's layers on the device: up to [`crate::MAX_PEEL_LAYERS`] peel passes into
/// `targets` (the nearest hit beyond each pixel's peel distance), each followed by the pass
/// that shades the layer and puts it behind the layers so far (`compose.wgsl`'s
/// `accumulate_fragment`, which also moves the peel distances on); the first layer is kept in
/// the front targets for the composition. Returns them and the layers' state.
fn peel_layers(
    core: &mut GpuCore,
    encoder: &mut wgpu::CommandEncoder,
    (data, surfaces, draws, field): (
        &GpuDataset,
        &GpuSurfaces,
        &[&DrawSlot],
        Option<&GpuColorFields>,
    ),
    targets: &crate::device::FrameTargets,
    extras: &crate::device::Extras,
    params: &Params,
    t: Translucency<'_>,
) -> Result<(crate::device::FrameTargets, crate::device::Layered), GpuError> {
    let (w, h) = targets.size();
    let front = core.front_targets((w, h))?;
    let layered = core.layered(u64::from(w) * u64::from(h))?;
    let accumulate = core.compose_pipeline(
        Composition::Accumulate,
        crate::pipelines::FRAME_FORMATS[0],
        crate::pipelines::FRAME_DEPTH,
    )?;
    let layering = LayeringData {
        merge: (t.merge / data.norm.length) as f32,
        pad: [0; 3],
    };
    let queue = &core.context().queue;
    queue.write_buffer(&layered.uniform, 0, bytemuck::bytes_of(&layering));
    // No layer yet: every peel distance 0 (every hit lies beyond), nothing accumulated.
    encoder.clear_buffer(&layered.beyond, 0, None);
    encoder.clear_buffer(&layered.accumulated, 0, None);
    let stage = Stage::Peel {
        clipped: !params.clip.is_empty(),
        colored: field.is_some(),
        counted: false,
    };
    for layer in 0..crate::MAX_PEEL_LAYERS {
        peel_pass(
            core,
            encoder,
            (data, surfaces, draws),
            targets,
            stage,
            (&layered.peel, field),
        )?;
        if layer == 0 {
            targets.copy_to(encoder, &front);
        }
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("ihos layers"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            ..Default::default()
        });
        pass.set_pipeline(&accumulate);
        pass.set_bind_group(0, &targets.compose.bind, &[]);
        pass.set_bind_group(1, &extras.bind, &[]);
        pass.set_bind_group(2, &layered.bind, &[]);
        pass.draw(0..3, 0..1);
    }
    Ok((front, layered))
}

/// Checks `target`'s shadow maps: each of a directional light of its own, seen by an
/// orthographic camera, of a side the device can draw.
///
/// # Errors
/// [`GpuError::TooLarge`] naming the first that is not.
fn check_shadows(core: &GpuCore, target: &EmbedTarget<'_>) -> Result<(), GpuError> {
    let max = core.context().device.limits().max_texture_dimension_2d;
    for (k, s) in target.shadows.iter().enumerate() {
        let problem = if !matches!(target.lights.get(s.light), Some(Light::Directional { .. })) {
            Some(format!(
                "light {} is not a directional light of the pass",
                s.light
            ))
        } else if target.shadows[..k].iter().any(|o| o.light == s.light) {
            Some(format!("light {} has two", s.light))
        } else if !matches!(s.camera.projection, Projection::Orthographic { .. }) {
            Some("its camera is not orthographic".to_owned())
        } else if s.side == 0 || s.side > max {
            Some(format!(
                "{} texels a side: this device draws 1..={max}",
                s.side
            ))
        } else {
            None
        };
        if let Some(p) = problem {
            return Err(GpuError::TooLarge(format!("shadow map {}: {p}", k + 1)));
        }
    }
    Ok(())
}

/// Draws each of `shadows` on the device — phase 2 from the light's camera in quad depth, in
/// a submission of its own — into its layer of `maps`, and returns their uniform (layer -1
/// for the lights without one).
fn shadow_maps(
    core: &mut GpuCore,
    data: &GpuDataset,
    surfaces: &GpuSurfaces,
    params: &Params,
    shadows: &[ShadowLight],
    maps: &wgpu::Texture,
) -> Result<ShadowsData, GpuError> {
    let mut out = ShadowsData::default();
    for light in &mut out.lights {
        light.layer = -1;
    }
    let n = data.norm;
    for (layer, s) in shadows.iter().enumerate() {
        let size = (s.side, s.side);
        let view = view_data(
            data,
            surfaces,
            &s.camera,
            [0, 0, s.side, s.side],
            None,
            params,
            &HEADLESS,
        );
        let targets = core.shadow_targets(s.side)?;
        let ctx = core.context().clone();
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        let looks = surface_looks(&HEADLESS, surfaces, &[]);
        let draws = prepare(core, &mut encoder, data, surfaces, &s.camera, &view, &looks)?;
        let stage = Stage::Phase2 {
            exact_depth: false,
            clipped: !params.clip.is_empty(),
            colored: false,
            counted: false,
            targets: Targets::Frame,
        };
        resolve(
            core,
            &mut encoder,
            (data, surfaces, &draws),
            &targets,
            stage,
            None,
        )?;
        encoder.copy_texture_to_texture(
            targets.normal_t().as_image_copy(),
            wgpu::TexelCopyTextureInfo {
                texture: maps,
                mip_level: 0,
                origin: wgpu::Origin3d {
                    x: 0,
                    y: 0,
                    z: layer as u32,
                },
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::Extent3d {
                width: size.0,
                height: size.1,
                depth_or_array_layers: 1,
            },
        );
        ctx.queue.submit([encoder.finish()]);
        let height = match s.camera.projection {
            Projection::Orthographic { height } => height,
            Projection::Perspective { .. } => f64::NAN, // refused by check_shadows
        };
        let (f, r, u) = s.camera.basis();
        let v3 = |v: [f64; 3]| v.map(|x| x as f32);
        out.lights[s.light] = ShadowLightData {
            eye: v3(n.point(s.camera.eye)),
            layer: layer as i32,
            forward: v3(f),
            scale: (0.5 * height / n.length) as f32,
            right: v3(r),
            texel: (height / f64::from(s.side) / n.length) as f32,
            up: v3(u),
            side: s.side as f32,
        };
    }
    Ok(out)
}

/// The least f32 surface distance (normalised units) that a mark at world distance `t` shows
/// in front of by [`Frame::mark`]'s rule on the headless frame, whose distances are the
/// device's f32 ones times `length`: the smallest `d` with
/// `t <= d · length · (1 + MARK_DEPTH_SLACK)` in f64 — so that the device's f32 comparison
/// `least <= d` decides every pixel as the host does. `-inf` for marks never hidden, `+inf`
/// for marks beyond every f32 distance.
fn least_distance(t: f64, length: f64) -> f32 {
    let shown = |d: f32| t <= f64::from(d) * length * (1.0 + MARK_DEPTH_SLACK);
    let mut d = (t / length) as f32;
    if !d.is_finite() {
        // Never hidden (-inf), or beyond every f32 distance (hidden by every surface).
        return d;
    }
    while !shown(d) && d < f32::INFINITY {
        d = d.next_up();
    }
    while d > f32::NEG_INFINITY && shown(d.next_down()) {
        d = d.next_down();
    }
    d
}

/// A render pass over the caller's colour target and depth buffer, both kept, drawing into
/// `viewport` only.
fn caller_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    label: &str,
    target: &EmbedTarget<'_>,
    [x, y, w, h]: [u32; 4],
) -> wgpu::RenderPass<'e> {
    let mut pass = begin_pass(
        encoder,
        label,
        &[(target.color, wgpu::LoadOp::Load)],
        target.depth,
        wgpu::LoadOp::Load,
    );
    pass.set_viewport(x as f32, y as f32, w as f32, h as f32, 0.0, 1.0);
    pass.set_scissor_rect(x, y, w, h);
    pass
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each mark's least distance decides every f32 surface distance as `Frame::mark` does on
    /// the headless frame (distances `f64::from(d) * length`): shown at it, hidden below it.
    #[test]
    fn a_marks_least_distance_is_the_hosts_rule_in_f32() {
        let mut rng = ihos_testkit::Rng::new(11);
        for _ in 0..2000 {
            let length = rng.uniform(1e-3, 1e3);
            let t = length * rng.uniform(0.0, 5.0);
            let least = least_distance(t, length);
            let host = |d: f32| {
                let mut frame = Frame::new(1, 1, [0; 4]).unwrap();
                frame.depth[0] = f64::from(d) * length;
                let mark = Mark {
                    x: 0,
                    y: 0,
                    t,
                    color: [255; 4],
                };
                frame.mark(&[mark]) == 1
            };
            assert!(host(least), "t {t}, length {length}: hidden at {least}");
            assert!(!host(least.next_down()), "t {t}, length {length}: {least}");
        }
        assert_eq!(least_distance(f64::NEG_INFINITY, 2.0), f32::NEG_INFINITY);
        assert_eq!(least_distance(f64::INFINITY, 2.0), f32::INFINITY);
        assert_eq!(least_distance(1e300, 2.0), f32::INFINITY);
    }
}
