//! The records shared with WGSL (`shaders/common/*.wgsl`), byte for byte, and the bind group
//! layouts every pipeline uses.
//!
//! Group 0 holds a chunk of the dataset (`coeffs`, `cells`, and its curved cells' geometry
//! `geom_coeffs`, which only curved modules declare); group 1 the per-pass resources:
//! bindings 0–4, 13, 14 and 17 for phase 1 (`Phase1Params`, seeds, pairs, samples, counters,
//! FTLE scales, the cells' surface marks, a curved batch's thinning keys), 5–9 for phase 2
//! (`View`, `Phase1Params`, pairs, samples, draw order), 10–12 for the batch evaluator;
//! thinning's pass (`thinning.wgsl`) binds phase 1's 0, 2, 3, 4, 14 and 17 with its scratch
//! buffers 15 and 16.

use bytemuck::{Pod, Zeroable};
use ihos_family::wgsl::{PassModule, THINNING};

/// `CellData` of `cells.wgsl`: one cell's maps in normalised world coordinates.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(crate) struct CellData {
    /// World → local rows (`xyz`) and offsets (`w`).
    pub to_local: [[f32; 4]; 3],
    /// Local → world rows and offsets.
    pub to_world: [[f32; 4]; 3],
    /// Base index of the coefficients in the chunk's buffer.
    pub base: u32,
    /// The cell's index in the dataset.
    pub id: u32,
    /// The rounding of one f32 evaluation of the cell's field, normalised
    /// (`ihos_core::policy::rounding`): phase 2 takes a point this close to the isovalue as
    /// converged.
    pub noise: f32,
    /// A curved cell's base index in the chunk's geometry coefficients, [`AFFINE_CELL`] for
    /// an affine cell.
    pub geometry: u32,
}

/// `AFFINE_CELL` of `cells.wgsl`: [`CellData::geometry`] of an affine cell.
pub(crate) const AFFINE_CELL: u32 = u32::MAX;

/// `Phase1Params` of `samples.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(crate) struct Phase1Params {
    pub pairs: u32,
    /// Seeds per pair of a lattice batch; 0 for a batch of subdivided pairs, whose seed list
    /// holds every pair's seeds in turn.
    pub seeds: u32,
    pub row: u32,
    pub n_i: u32,
    pub n_n1: u32,
    pub tol: f32,
    /// Invocations: seeds over all the batch's pairs.
    pub total: u32,
    pub s_q: f32,
    /// 1 where `p1_scales` holds each invocation's FTLE quad scale, else 0.
    pub scaled: u32,
    /// The seed reach in seed spacings (`ihos_core::policy::seed_reach`).
    pub reach: f32,
    /// Phase 2: the id of the batch's first quad (the samples of the batches before it),
    /// written by the first frame (`phase2::resources`).
    pub first_id: u32,
    pub pad2: u32,
}

/// `Pair` of `samples.wgsl`: an active cell (index into the chunk) and an isovalue crossing it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(crate) struct PairData {
    pub cell: u32,
    pub surface: u32,
    pub iso: f32,
    /// The start of the pair's segment of the samples (and, in a batch of subdivided pairs, of
    /// the seed list).
    pub first: u32,
}

/// `GpuSample` of `samples.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(crate) struct GpuSample {
    pub position: [f32; 3],
    pub cell: u32,
    pub normal: [f32; 3],
    pub second: f32,
    pub first: [f32; 3],
    /// The sample's seed among its pair's.
    pub seed: u32,
}

/// `View` of `phase2.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(crate) struct ViewData {
    /// Normalised world → clip, column-major.
    pub clip: [[f32; 4]; 4],
    pub eye: [f32; 3],
    pub ortho: u32,
    pub forward: [f32; 3],
    pub half_height: f32,
    pub right: [f32; 3],
    pub aspect: f32,
    pub up: [f32; 3],
    pub tol: f32,
    /// The viewport's top-left corner in target pixels.
    pub origin: [f32; 2],
    /// The viewport's size in pixels.
    pub size: [f32; 2],
    pub cos_max: f32,
    pub n_n2: u32,
    /// The clip planes in use (the first of `planes`).
    pub clip_count: u32,
    /// The lights in use (the first of `lights`).
    pub light_count: u32,
    /// Clip planes `[n, d]` in normalised world coordinates (kept where `n·p + d ≥ 0`).
    pub planes: [[f32; 4]; ihos_core::constants::MAX_CLIP_PLANES],
    /// Lights: the direction the light travels in (`xyz`; zero for a headlight) and its
    /// intensity (`w`).
    pub lights: [[f32; 4]; ihos_core::constants::MAX_LIGHTS],
}

/// `SurfaceLook` of `view.wgsl`: how one surface is drawn.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(crate) struct SurfaceLookData {
    /// Its colour (`xyz`); `w` = 1 + the field colouring it instead (0: none).
    pub color: [f32; 4],
    /// Its opacity (1: opaque).
    pub opacity: f32,
    pub pad: [u32; 3],
    /// Its colour map's samples, where a field colours it.
    pub colormap: [[f32; 4]; ihos_core::constants::COLORMAP_SAMPLES],
}

/// `MendJob` of `phase2.wgsl`: one refinement of the mending (`ihos_core::mend::Job`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(crate) struct MendJobData {
    /// The pixel's index in the headless frame.
    pub pixel: u32,
    /// The neighbour's cell, its index in the chunk.
    pub cell: u32,
    /// The neighbour's isovalue, normalised.
    pub iso: f32,
    /// The neighbour's hit's distance, normalised units.
    pub t0: f32,
}

/// `MendResult` of `phase2.wgsl`: a mending job's root.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(crate) struct MendResultData {
    /// Its unit normal, facing the viewer.
    pub normal: [f32; 3],
    /// Its distance along the unit ray, normalised units; negative for none.
    pub t: f32,
}

/// `Compose` of `compose.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(crate) struct ComposeData {
    /// The viewport's top-left corner in target pixels.
    pub origin: [u32; 2],
    /// The cell edges' continuity, normalised units (negative: none).
    pub continuity: f32,
    /// 1: the hits shaded anew with the shadow maps; 0: the frame's colours kept.
    pub shaded: u32,
}

/// `ShadowLight` of `compose.wgsl`: a directional light's shadow map, normalised units.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(crate) struct ShadowLightData {
    /// The light camera's eye.
    pub eye: [f32; 3],
    /// The map's layer of the shadow maps; -1 for a light without one.
    pub layer: i32,
    /// The light camera's view direction.
    pub forward: [f32; 3],
    /// Half the light camera's height.
    pub scale: f32,
    /// Its right vector.
    pub right: [f32; 3],
    /// A texel's size.
    pub texel: f32,
    /// Its up vector.
    pub up: [f32; 3],
    /// Texels a side.
    pub side: f32,
}

/// `Shadows` of `compose.wgsl`: per light of the view its shadow map.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(crate) struct ShadowsData {
    /// The lights' maps, in the view's light order.
    pub lights: [ShadowLightData; ihos_core::constants::MAX_LIGHTS],
}

/// `Layering` of `compose.wgsl`: translucency's merge distance.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct LayeringData {
    /// Crossings of one surface closer than this along a ray are one layer, normalised units.
    pub merge: f32,
    pub pad: [u32; 3],
}

/// `Mark` of `compose.wgsl`: an overlay mark (`ihos_core::Mark`) as the device draws it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(crate) struct GpuMark {
    /// The pixel, in the viewport.
    pub pixel: [u32; 2],
    /// The least surface distance (normalised units, f32) the mark shows in front of: the
    /// host's rule for a frame of f32 distances (see `phase2::least_distance`).
    pub least: f32,
    /// Its colour, RGBA8 packed as `unpack4x8unorm` reads it.
    pub color: u32,
}

/// `Round` of `visibility.wgsl`: which pass of phase 2's visibility walk a draw is.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(crate) struct RoundData {
    /// The round (0: the central fragment's), or [`VIS_ALL`] for the last pass.
    pub index: u32,
    /// 1 with exact depth.
    pub exact: u32,
    pub pad: [u32; 2],
}

/// `RoundData::index` of the visibility's last pass (`visibility.wgsl`'s `VIS_ALL`).
pub(crate) const VIS_ALL: u32 = u32::MAX;

/// The most rounds of phase 2's visibility walk before its last pass (`visibility.wgsl`).
pub(crate) const VIS_MAX_ROUNDS: u32 = 8;

/// Bytes of one pixel's `VisState` (`visibility.wgsl`; pinned by the mirror test).
pub(crate) const VIS_STATE_BYTES: u64 = 76;

/// The rounds' indices in their uniform entries' order ([`round_entries`]).
fn round_indices() -> impl Iterator<Item = u32> {
    (0..VIS_MAX_ROUNDS).chain([VIS_ALL])
}

/// The rounds' uniform entries: with quad depth each of [`round_indices`], then the same with
/// exact depth; each `stride` bytes apart (the device's uniform offset alignment), as
/// `vis_round`'s dynamic offsets pick them.
pub(crate) fn round_entries(stride: u64) -> Vec<u8> {
    let mut bytes = Vec::new();
    for exact in [0, 1] {
        for index in round_indices() {
            let at = bytes.len();
            bytes.extend_from_slice(bytemuck::bytes_of(&RoundData {
                index,
                exact,
                pad: [0; 2],
            }));
            bytes.resize(at + stride as usize, 0);
        }
    }
    bytes
}

/// The dynamic offset of the entry of round `index` (one of [`round_indices`]) with `exact`
/// depth in [`round_entries`].
pub(crate) fn round_offset(stride: u64, index: u32, exact: bool) -> u32 {
    let k = round_indices()
        .position(|i| i == index)
        .expect("a round of the entries");
    let per_mode = round_indices().count();
    ((usize::from(exact) * per_mode + k) as u64 * stride) as u32
}

/// The bind group layouts and the two pipeline layouts built from them.
pub(crate) struct Layouts {
    /// Group 0: a chunk's coefficients, cells, geometry and colouring field.
    pub data: wgpu::BindGroupLayout,
    /// Group 1 of phase 1.
    pub phase1: wgpu::BindGroupLayout,
    /// Group 1 of phase 2.
    pub phase2: wgpu::BindGroupLayout,
    /// Phase 1's pipeline layout.
    pub compute: wgpu::PipelineLayout,
    /// Phase 2's pipeline layout.
    pub render: wgpu::PipelineLayout,
    /// Group 1 of the mending's refinements (`phase2_mend`): the view, the jobs, the results.
    pub mend: wgpu::BindGroupLayout,
    /// The mending's pipeline layout: the chunk's group 0 and its group 1.
    pub mend_pipeline: wgpu::PipelineLayout,
    /// Group 2 of the peel pipelines: the per-pixel peel distances.
    pub peel: wgpu::BindGroupLayout,
    /// The peel pipelines' layout: phase 2's and group 2.
    pub render_peel: wgpu::PipelineLayout,
    /// Group 2 of the visibility's choices (`visibility_choose`): the round, the pixels'
    /// state, the front target.
    pub choose: wgpu::BindGroupLayout,
    /// The choices' pipeline layout: phase 2's and group 2.
    pub render_choose: wgpu::PipelineLayout,
    /// Group 2 of the walk's refinements (`visibility_refine_quad`, `_exact`): the
    /// round, the pixels' state, the choice target.
    pub refine: wgpu::BindGroupLayout,
    /// The headless refinements' pipeline layout: phase 2's and group 2.
    pub render_refine: wgpu::PipelineLayout,
    /// Group 0 of the composition (`compose.wgsl`): its uniform and the frame's colour,
    /// normal-and-distance and ids targets.
    pub compose: wgpu::BindGroupLayout,
    /// The composition's pipeline layout (the frame's and the marks' pipelines): its groups 0
    /// and 1.
    pub compose_pipeline: wgpu::PipelineLayout,
    /// Group 2 of translucency's composition: the opacities, peel distances and layers so far.
    pub layered: wgpu::BindGroupLayout,
    /// Translucency's pipeline layout (the layers' accumulation and composition): groups 0 to 2.
    pub layered_pipeline: wgpu::PipelineLayout,
    /// Group 1 of the composition: the shadow maps and their uniform, and the overlay marks.
    pub extras: wgpu::BindGroupLayout,
    /// Group 0 of the draw-order pass.
    pub order: wgpu::BindGroupLayout,
    /// The draw-order pass's pipeline layout.
    pub order_pipeline: wgpu::PipelineLayout,
    /// Group 1 of thinning.
    pub thin: wgpu::BindGroupLayout,
    /// Thinning's pipeline layout: the chunk's group 0 and its group 1.
    pub thin_pipeline: wgpu::PipelineLayout,
}

fn entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    ty: wgpu::BufferBindingType,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

const READ: wgpu::BufferBindingType = wgpu::BufferBindingType::Storage { read_only: true };
const WRITE: wgpu::BufferBindingType = wgpu::BufferBindingType::Storage { read_only: false };
const UNIFORM: wgpu::BufferBindingType = wgpu::BufferBindingType::Uniform;

/// Group 0: a chunk's `coeffs`, `cells`, `geom_coeffs` and `color_coeffs`, read by every stage.
pub(crate) const DATA_BINDINGS: [(u32, wgpu::BufferBindingType); 4] =
    [(0, READ), (1, READ), (2, READ), (3, READ)];
/// Group 1 of phase 1: `p1`, `p1_seeds`, `p1_pairs`, `p1_samples`, `p1_counts`, `p1_scales`,
/// `p1_marks`, `p1_keys`.
pub(crate) const PHASE1_BINDINGS: [(u32, wgpu::BufferBindingType); 8] = [
    (0, UNIFORM),
    (1, READ),
    (2, READ),
    (3, WRITE),
    (4, WRITE),
    (13, READ),
    (14, WRITE),
    (17, WRITE),
];
/// Group 1 of thinning (its own module, group 0 the chunk's): `t_params`, `t_pairs`,
/// `t_samples`, `t_counts`, `t_marks`, `t_entries`, `t_copies`, `t_keys`.
pub(crate) const THIN_BINDINGS: [(u32, wgpu::BufferBindingType); 8] = [
    (0, UNIFORM),
    (2, READ),
    (3, WRITE),
    (4, WRITE),
    (14, READ),
    (15, WRITE),
    (16, WRITE),
    (17, READ),
];
/// Group 0 of the draw-order pass (its own module): `order_params`, `sorted_pairs`,
/// `pair_counts`, `entries`, `draw_args`.
pub(crate) const ORDER_BINDINGS: [(u32, wgpu::BufferBindingType); 5] =
    [(0, UNIFORM), (1, READ), (2, READ), (3, WRITE), (4, WRITE)];
/// Group 2 of the peel pipelines: `peel`.
pub(crate) const PEEL_BINDINGS: [(u32, wgpu::BufferBindingType); 1] = [(0, READ)];
/// Group 1 of the mending's refinements, beside phase 2's `view` (binding 5): `mend_jobs`,
/// `mend_results`.
pub(crate) const MEND_BINDINGS: [(u32, wgpu::BufferBindingType); 2] = [(18, READ), (19, WRITE)];
/// Group 1 of phase 2: `view`, `p2`, `p2_pairs`, `p2_samples`, `p2_order`, `looks`,
/// `p2_refined`, `p2_fragments`.
pub(crate) const PHASE2_BINDINGS: [(u32, wgpu::BufferBindingType); 8] = [
    (5, UNIFORM),
    (6, UNIFORM),
    (7, READ),
    (8, READ),
    (9, READ),
    (20, READ),
    (21, WRITE),
    (22, WRITE),
];
/// The buffers of group 2 of phase 2's visibility passes (`visibility.wgsl`): `vis_round` (at
/// a dynamic offset: one entry per round), `vis_state` and `vis_last`; beside them the choice's group has
/// the front target (binding 3), the refinements' the choice target (binding 4).
pub(crate) const VIS_BINDINGS: [(u32, wgpu::BufferBindingType); 3] =
    [(1, UNIFORM), (2, WRITE), (5, WRITE)];

impl Layouts {
    pub fn new(device: &wgpu::Device) -> Self {
        use wgpu::ShaderStages as S;
        let bgl = |label, entries: &[wgpu::BindGroupLayoutEntry]| {
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(label),
                entries,
            })
        };
        let entries = |list: &[(u32, wgpu::BufferBindingType)], stages| -> Vec<_> {
            list.iter().map(|&(b, ty)| entry(b, stages, ty)).collect()
        };
        let data = bgl(
            "ihos data",
            &entries(&DATA_BINDINGS, S::COMPUTE | S::VERTEX | S::FRAGMENT),
        );
        let phase1 = bgl("ihos phase 1", &entries(&PHASE1_BINDINGS, S::COMPUTE));
        // The fragment stage alone writes (the refinement counters): vertex stages may not.
        let phase2_entries: Vec<_> = PHASE2_BINDINGS
            .iter()
            .map(|&(b, ty)| match ty {
                WRITE => entry(b, S::FRAGMENT, ty),
                _ => entry(b, S::VERTEX | S::FRAGMENT, ty),
            })
            .collect();
        let phase2 = bgl("ihos phase 2", &phase2_entries);
        let pipeline_layout = |label, group1| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: &[Some(&data), Some(group1)],
                immediate_size: 0,
            })
        };
        let compute = pipeline_layout("ihos phase 1", &phase1);
        let thin = bgl("ihos thinning", &entries(&THIN_BINDINGS, S::COMPUTE));
        let thin_pipeline = pipeline_layout("ihos thinning", &thin);
        let render = pipeline_layout("ihos phase 2", &phase2);
        let mut mend_entries = entries(&MEND_BINDINGS, S::COMPUTE);
        mend_entries.push(entry(5, S::COMPUTE, UNIFORM));
        let mend = bgl("ihos mend", &mend_entries);
        let mend_pipeline = pipeline_layout("ihos mend", &mend);
        let peel = bgl("ihos peel", &entries(&PEEL_BINDINGS, S::FRAGMENT));
        let render_peel = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("ihos phase 2 (peel)"),
            bind_group_layouts: &[Some(&data), Some(&phase2), Some(&peel)],
            immediate_size: 0,
        });
        // The marks' vertex stage reads the frame's size.
        let texture = |binding, sample_type| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: S::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type,
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        };
        let unfiltered = wgpu::TextureSampleType::Float { filterable: false };
        let visibility = |label, target: wgpu::BindGroupLayoutEntry| {
            let mut round = entry(VIS_BINDINGS[0].0, S::FRAGMENT, VIS_BINDINGS[0].1);
            if let wgpu::BindingType::Buffer {
                has_dynamic_offset, ..
            } = &mut round.ty
            {
                *has_dynamic_offset = true;
            }
            let mut entries = vec![round, target];
            entries.extend(
                VIS_BINDINGS[1..]
                    .iter()
                    .map(|&(b, ty)| entry(b, S::FRAGMENT, ty)),
            );
            let layout = bgl(label, &entries);
            let pipeline = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: &[Some(&data), Some(&phase2), Some(&layout)],
                immediate_size: 0,
            });
            (layout, pipeline)
        };
        let (choose, render_choose) =
            visibility("ihos visibility (choice)", texture(3, unfiltered));
        let (refine, render_refine) = visibility(
            "ihos visibility (refinement)",
            texture(4, wgpu::TextureSampleType::Uint),
        );
        let compose = bgl(
            "ihos compose",
            &[
                entry(0, S::FRAGMENT, UNIFORM),
                texture(1, unfiltered),
                texture(2, unfiltered),
                texture(3, wgpu::TextureSampleType::Uint),
                entry(4, S::FRAGMENT, UNIFORM),
                entry(5, S::FRAGMENT, READ),
            ],
        );
        let extras = bgl(
            "ihos compose extras",
            &[
                entry(0, S::FRAGMENT, UNIFORM),
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: S::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: unfiltered,
                        view_dimension: wgpu::TextureViewDimension::D2Array,
                        multisampled: false,
                    },
                    count: None,
                },
                entry(2, S::VERTEX_FRAGMENT, READ),
            ],
        );
        let compose_pipeline = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("ihos compose"),
            bind_group_layouts: &[Some(&compose), Some(&extras)],
            immediate_size: 0,
        });
        let layered = bgl(
            "ihos layers",
            &[
                entry(0, S::FRAGMENT, UNIFORM),
                entry(1, S::FRAGMENT, WRITE),
                entry(2, S::FRAGMENT, WRITE),
            ],
        );
        let layered_pipeline = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("ihos layers"),
            bind_group_layouts: &[Some(&compose), Some(&extras), Some(&layered)],
            immediate_size: 0,
        });
        let order = bgl("ihos draw order", &entries(&ORDER_BINDINGS, S::COMPUTE));
        let order_pipeline = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("ihos draw order"),
            bind_group_layouts: &[Some(&order)],
            immediate_size: 0,
        });
        Self {
            data,
            phase1,
            phase2,
            compute,
            render,
            mend,
            mend_pipeline,
            peel,
            render_peel,
            choose,
            render_choose,
            refine,
            render_refine,
            compose,
            compose_pipeline,
            extras,
            layered,
            layered_pipeline,
            order,
            order_pipeline,
            thin,
            thin_pipeline,
        }
    }

    /// The pipeline layout of pass module `m`.
    pub fn pass_layout(&self, m: PassModule) -> &wgpu::PipelineLayout {
        if m == THINNING {
            &self.thin_pipeline
        } else {
            &self.order_pipeline
        }
    }
}

/// Bind group entries for whole buffers at the given bindings.
pub(crate) fn bind_group(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    buffers: &[(u32, &wgpu::Buffer)],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry<'_>> = buffers
        .iter()
        .map(|&(binding, b)| wgpu::BindGroupEntry {
            binding,
            resource: b.as_entire_binding(),
        })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &entries,
    })
}

/// The Rust mirrors pinned to the generated WGSL: every shared struct's size and field offsets,
/// and every binding's group, number and kind, read from a generated module by naga.
#[cfg(test)]
mod tests {
    use std::mem::{offset_of, size_of};

    use super::*;
    use ihos_family::wgsl::DRAW_ORDER;

    /// A WGSL struct's name, the Rust mirror's size and its field offsets in WGSL member order.
    type Mirror = (&'static str, usize, Vec<(&'static str, usize)>);

    fn mirrors() -> Vec<Mirror> {
        vec![
            (
                "MendJob",
                size_of::<MendJobData>(),
                vec![
                    ("pixel", offset_of!(MendJobData, pixel)),
                    ("cell", offset_of!(MendJobData, cell)),
                    ("iso", offset_of!(MendJobData, iso)),
                    ("t0", offset_of!(MendJobData, t0)),
                ],
            ),
            (
                "MendResult",
                size_of::<MendResultData>(),
                vec![
                    ("normal", offset_of!(MendResultData, normal)),
                    ("t", offset_of!(MendResultData, t)),
                ],
            ),
            (
                "CellData",
                size_of::<CellData>(),
                vec![
                    ("to_local", offset_of!(CellData, to_local)),
                    ("to_world", offset_of!(CellData, to_world)),
                    ("base", offset_of!(CellData, base)),
                    ("id", offset_of!(CellData, id)),
                    ("noise", offset_of!(CellData, noise)),
                    ("geometry", offset_of!(CellData, geometry)),
                ],
            ),
            (
                "Phase1Params",
                size_of::<Phase1Params>(),
                vec![
                    ("pairs", offset_of!(Phase1Params, pairs)),
                    ("seeds", offset_of!(Phase1Params, seeds)),
                    ("row", offset_of!(Phase1Params, row)),
                    ("n_i", offset_of!(Phase1Params, n_i)),
                    ("n_n1", offset_of!(Phase1Params, n_n1)),
                    ("tol", offset_of!(Phase1Params, tol)),
                    ("total", offset_of!(Phase1Params, total)),
                    ("s_q", offset_of!(Phase1Params, s_q)),
                    ("scaled", offset_of!(Phase1Params, scaled)),
                    ("reach", offset_of!(Phase1Params, reach)),
                    ("first_id", offset_of!(Phase1Params, first_id)),
                    ("pad2", offset_of!(Phase1Params, pad2)),
                ],
            ),
            (
                "Pair",
                size_of::<PairData>(),
                vec![
                    ("cell", offset_of!(PairData, cell)),
                    ("surface", offset_of!(PairData, surface)),
                    ("iso", offset_of!(PairData, iso)),
                    ("first", offset_of!(PairData, first)),
                ],
            ),
            (
                "GpuSample",
                size_of::<GpuSample>(),
                vec![
                    ("position", offset_of!(GpuSample, position)),
                    ("cell", offset_of!(GpuSample, cell)),
                    ("normal", offset_of!(GpuSample, normal)),
                    ("second", offset_of!(GpuSample, second)),
                    ("first", offset_of!(GpuSample, first)),
                    ("seed", offset_of!(GpuSample, seed)),
                ],
            ),
            (
                "View",
                size_of::<ViewData>(),
                vec![
                    ("clip", offset_of!(ViewData, clip)),
                    ("eye", offset_of!(ViewData, eye)),
                    ("ortho", offset_of!(ViewData, ortho)),
                    ("forward", offset_of!(ViewData, forward)),
                    ("half_height", offset_of!(ViewData, half_height)),
                    ("right", offset_of!(ViewData, right)),
                    ("aspect", offset_of!(ViewData, aspect)),
                    ("up", offset_of!(ViewData, up)),
                    ("tol", offset_of!(ViewData, tol)),
                    ("origin", offset_of!(ViewData, origin)),
                    ("size", offset_of!(ViewData, size)),
                    ("cos_max", offset_of!(ViewData, cos_max)),
                    ("n_n2", offset_of!(ViewData, n_n2)),
                    ("clip_count", offset_of!(ViewData, clip_count)),
                    ("light_count", offset_of!(ViewData, light_count)),
                    ("planes", offset_of!(ViewData, planes)),
                    ("lights", offset_of!(ViewData, lights)),
                ],
            ),
            (
                "EvalPoint",
                size_of::<crate::eval::EvalPoint>(),
                vec![
                    ("p", offset_of!(crate::eval::EvalPoint, p)),
                    ("base", offset_of!(crate::eval::EvalPoint, base)),
                    ("d", offset_of!(crate::eval::EvalPoint, d)),
                    ("cell", offset_of!(crate::eval::EvalPoint, cell)),
                ],
            ),
            (
                "EvalResult",
                size_of::<crate::eval::EvalResult>(),
                vec![
                    ("value", offset_of!(crate::eval::EvalResult, value)),
                    ("dir_value", offset_of!(crate::eval::EvalResult, dir_value)),
                    ("dir_deriv", offset_of!(crate::eval::EvalResult, dir_deriv)),
                    (
                        "grad_value",
                        offset_of!(crate::eval::EvalResult, grad_value),
                    ),
                    ("grad", offset_of!(crate::eval::EvalResult, grad)),
                    ("color", offset_of!(crate::eval::EvalResult, color)),
                ],
            ),
        ]
    }

    /// A curved module: every binding of an affine one, and the geometry's.
    fn module() -> naga::Module {
        parse(
            &crate::module_source(ihos_poly::Family::W, 3, ihos_poly::Basis::Monomial, Some(2))
                .unwrap(),
        )
    }

    fn parse(source: &str) -> naga::Module {
        naga::front::wgsl::parse_str(source).unwrap()
    }

    /// `(group, binding, kind)` of every buffer binding of `m`.
    fn bindings(m: &naga::Module) -> Vec<(u32, u32, wgpu::BufferBindingType)> {
        let mut out: Vec<_> = m
            .global_variables
            .iter()
            .filter_map(|(_, g)| {
                let b = g.binding.as_ref()?;
                let ty = match g.space {
                    naga::AddressSpace::Handle => return None, // textures
                    naga::AddressSpace::Uniform => UNIFORM,
                    naga::AddressSpace::Storage { access } => wgpu::BufferBindingType::Storage {
                        read_only: !access.contains(naga::StorageAccess::STORE),
                    },
                    other => panic!("unexpected address space {other:?}"),
                };
                Some((b.group, b.binding, ty))
            })
            .collect();
        out.sort_by_key(|&(g, b, _)| (g, b));
        out
    }

    #[test]
    fn rust_structs_match_the_wgsl_structs() {
        let mut compose = vec![
            (
                "Compose",
                size_of::<ComposeData>(),
                vec![
                    ("origin", offset_of!(ComposeData, origin)),
                    ("continuity", offset_of!(ComposeData, continuity)),
                    ("shaded", offset_of!(ComposeData, shaded)),
                ],
            ),
            (
                "Layering",
                size_of::<LayeringData>(),
                vec![
                    ("merge", offset_of!(LayeringData, merge)),
                    ("pad", offset_of!(LayeringData, pad)),
                    ("pad2", offset_of!(LayeringData, pad) + 4),
                ],
            ),
            (
                "SurfaceLook",
                size_of::<SurfaceLookData>(),
                vec![
                    ("color", offset_of!(SurfaceLookData, color)),
                    ("opacity", offset_of!(SurfaceLookData, opacity)),
                    ("pad", offset_of!(SurfaceLookData, pad)),
                    ("pad2", offset_of!(SurfaceLookData, pad) + 4),
                    ("colormap", offset_of!(SurfaceLookData, colormap)),
                ],
            ),
            (
                "ShadowLight",
                size_of::<ShadowLightData>(),
                vec![
                    ("eye", offset_of!(ShadowLightData, eye)),
                    ("layer", offset_of!(ShadowLightData, layer)),
                    ("forward", offset_of!(ShadowLightData, forward)),
                    ("scale", offset_of!(ShadowLightData, scale)),
                    ("right", offset_of!(ShadowLightData, right)),
                    ("texel", offset_of!(ShadowLightData, texel)),
                    ("up", offset_of!(ShadowLightData, up)),
                    ("side", offset_of!(ShadowLightData, side)),
                ],
            ),
            (
                "Mark",
                size_of::<GpuMark>(),
                vec![
                    ("pixel", offset_of!(GpuMark, pixel)),
                    ("least", offset_of!(GpuMark, least)),
                    ("color", offset_of!(GpuMark, color)),
                ],
            ),
        ];
        // The composition's module holds the view (view.wgsl) too.
        compose.extend(mirrors().into_iter().filter(|m| m.0 == "View"));
        let visibility = module();
        check_mirrors(
            &visibility,
            vec![(
                "Round",
                size_of::<RoundData>(),
                vec![
                    ("index", offset_of!(RoundData, index)),
                    ("exact", offset_of!(RoundData, exact)),
                    ("pad", offset_of!(RoundData, pad)),
                ],
            )],
        );
        let state = visibility.types.iter().find_map(|(_, t)| match &t.inner {
            naga::TypeInner::Struct { span, .. } if t.name.as_deref() == Some("VisState") => {
                Some(u64::from(*span))
            }
            _ => None,
        });
        assert_eq!(state, Some(VIS_STATE_BYTES));
        let compose_module = parse(&crate::shader_source::pass_source(
            ihos_family::wgsl::COMPOSE,
        ));
        for (m, mirrors) in [(module(), mirrors()), (compose_module, compose)] {
            check_mirrors(&m, mirrors);
        }
    }

    /// Each mirror's size and offsets against its struct in `m`.
    fn check_mirrors(m: &naga::Module, mirrors: Vec<Mirror>) {
        for (name, size, fields) in mirrors {
            let (members, span) = m
                .types
                .iter()
                .find_map(|(_, t)| match &t.inner {
                    naga::TypeInner::Struct { members, span }
                        if t.name.as_deref() == Some(name) =>
                    {
                        Some((members.clone(), *span))
                    }
                    _ => None,
                })
                .unwrap_or_else(|| panic!("struct {name} not in the WGSL"));
            // The Rust struct may only add trailing padding that WGSL's span also has.
            assert_eq!(span as usize, size, "{name}: WGSL size {span}, Rust {size}");
            let wgsl: Vec<(String, usize)> = members
                .iter()
                .map(|m| (m.name.clone().unwrap_or_default(), m.offset as usize))
                .collect();
            let rust: Vec<(String, usize)> =
                fields.iter().map(|&(n, o)| (n.to_owned(), o)).collect();
            assert_eq!(wgsl, rust, "{name}: member offsets");
        }
    }

    #[test]
    fn bindings_match_the_layouts() {
        let mut wgsl: Vec<_> = bindings(&module())
            .into_iter()
            .filter(|&(group, binding, _)| !(group == 1 && (10..=12).contains(&binding))) // the test harness
            .collect();
        let mut rust: Vec<(u32, u32, wgpu::BufferBindingType)> = Vec::new();
        rust.extend(DATA_BINDINGS.iter().map(|&(b, t)| (0, b, t)));
        rust.extend(PHASE1_BINDINGS.iter().map(|&(b, t)| (1, b, t)));
        rust.extend(PHASE2_BINDINGS.iter().map(|&(b, t)| (1, b, t)));
        rust.extend(PEEL_BINDINGS.iter().map(|&(b, t)| (2, b, t)));
        rust.extend(VIS_BINDINGS.iter().map(|&(b, t)| (2, b, t)));
        rust.extend(MEND_BINDINGS.iter().map(|&(b, t)| (1, b, t)));
        wgsl.sort_by_key(|&(g, b, _)| (g, b));
        rust.sort_by_key(|&(g, b, _)| (g, b));
        assert_eq!(wgsl, rust);
        let order: Vec<_> = ORDER_BINDINGS.iter().map(|&(b, t)| (0, b, t)).collect();
        assert_eq!(
            bindings(&parse(&crate::shader_source::pass_source(DRAW_ORDER))),
            order
        );
        let mut thin: Vec<_> = THIN_BINDINGS.iter().map(|&(b, t)| (1, b, t)).collect();
        thin.push((0, 1, READ));
        thin.sort_by_key(|&(g, b, _)| (g, b));
        let mut wgsl = bindings(&parse(&crate::shader_source::pass_source(THINNING)));
        wgsl.sort_by_key(|&(g, b, _)| (g, b));
        assert_eq!(wgsl, thin);
    }
}
