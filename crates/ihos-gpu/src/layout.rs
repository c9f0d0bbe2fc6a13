//! The records shared with WGSL (`shaders/common/*.wgsl`), byte for byte, and the bind group
//! layouts every pipeline uses.
//!
//! Group 0 holds a chunk of the dataset (`coeffs`, `cells`); group 1 the per-pass resources:
//! bindings 0–4 for phase 1 (`Phase1Params`, seeds, pairs, samples, counters), 5–9 for phase 2
//! (`View`, `Phase1Params`, pairs, samples, draw order), 10–12 for the batch evaluator.

use bytemuck::{Pod, Zeroable};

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
    /// `cbrt|det(local → world)|`.
    pub scale: f32,
    /// Padding.
    pub pad: u32,
}

/// `Phase1Params` of `phase1.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(crate) struct Phase1Params {
    pub pairs: u32,
    pub seeds: u32,
    pub row: u32,
    pub n_i: u32,
    pub n_n1: u32,
    pub tol: f32,
    pub h: f32,
    pub s_q: f32,
}

/// `Pair` of `phase1.wgsl`: an active cell (index into the chunk) and an isovalue crossing it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(crate) struct PairData {
    pub cell: u32,
    pub surface: u32,
    pub iso: f32,
    pub pad: u32,
}

/// `GpuSample` of `phase1.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(crate) struct GpuSample {
    pub position: [f32; 3],
    pub half_size: f32,
    pub normal: [f32; 3],
    pub cell: u32,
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
    pub size: [f32; 2],
    pub cos_max: f32,
    pub n_n2: u32,
    pub palette: [[f32; 4]; 6],
}

/// The bind group layouts and the two pipeline layouts built from them.
pub(crate) struct Layouts {
    /// Group 0: a chunk's coefficients and cells.
    pub data: wgpu::BindGroupLayout,
    /// Group 1 of phase 1.
    pub phase1: wgpu::BindGroupLayout,
    /// Group 1 of phase 2.
    pub phase2: wgpu::BindGroupLayout,
    /// Phase 1's pipeline layout.
    pub compute: wgpu::PipelineLayout,
    /// Phase 2's pipeline layout.
    pub render: wgpu::PipelineLayout,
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

impl Layouts {
    pub fn new(device: &wgpu::Device) -> Self {
        use wgpu::ShaderStages as S;
        let bgl = |label, entries: &[wgpu::BindGroupLayoutEntry]| {
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(label),
                entries,
            })
        };
        let all = S::COMPUTE | S::VERTEX | S::FRAGMENT;
        let data = bgl("ihos data", &[entry(0, all, READ), entry(1, all, READ)]);
        let c = S::COMPUTE;
        let phase1 = bgl(
            "ihos phase 1",
            &[
                entry(0, c, UNIFORM),
                entry(1, c, READ),
                entry(2, c, READ),
                entry(3, c, WRITE),
                entry(4, c, WRITE),
            ],
        );
        let vf = S::VERTEX | S::FRAGMENT;
        let phase2 = bgl(
            "ihos phase 2",
            &[
                entry(5, vf, UNIFORM),
                entry(6, vf, UNIFORM),
                entry(7, vf, READ),
                entry(8, vf, READ),
                entry(9, vf, READ),
            ],
        );
        let pipeline_layout = |label, group1| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: &[Some(&data), Some(group1)],
                immediate_size: 0,
            })
        };
        let compute = pipeline_layout("ihos phase 1", &phase1);
        let render = pipeline_layout("ihos phase 2", &phase2);
        Self {
            data,
            phase1,
            phase2,
            compute,
            render,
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
