//! Mending the headless frame from each pixel's neighbours (`ihos_core::mend`, as the CPU
//! mends its frames): the host finds the jobs in the frame read back, the device refines each
//! in its cell's pipeline (`phase2_mend` of `phase2.wgsl`, one dispatch per chunk and kind of
//! the cells the jobs start from), and the host picks each pixel's hit.

use std::collections::HashMap;

use ihos_core::constants::MEND_WORKGROUP;
use ihos_core::mend::{Job, Refined, apply, jobs};
use ihos_core::{Camera, Frame, Params};

use crate::GpuError;
use crate::dataset::GpuDataset;
use crate::device::GpuCore;
use crate::layout::{MendJobData, MendResultData, bind_group};
use crate::phase1::GpuSurfaces;
use crate::pipelines::{Pipeline, PipelineKey, Stage};
use crate::readback::{buffer_with, read_all, staging, zeroed};

/// What the mending of a frame did: refinements made (one per job), holes filled, hits
/// brought forward, and which pixels it changed.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Mending {
    /// Refinements made (every job's, passed or not).
    pub refined: u64,
    /// Holes filled from a neighbour's hit.
    pub filled: u64,
    /// Hits replaced by a nearer one of a neighbour's sheet.
    pub nearer: u64,
    /// The pixels mended (filled or brought forward), in order.
    pub pixels: Vec<u32>,
}

/// A dispatch's chunk and pipeline.
type Group = (usize, PipelineKey);

/// The most jobs of one dispatch: its workgroups within the device's limit per dimension.
fn dispatch_jobs(core: &GpuCore) -> usize {
    let groups = core
        .context()
        .device
        .limits()
        .max_compute_workgroups_per_dimension;
    groups as usize * MEND_WORKGROUP as usize
}

/// Mends `frame` (the headless frame of `camera`, read back) on the device, `view` the frame's
/// view uniform; a mended pixel's `drawn_by` becomes its neighbour's (the pipeline of the same
/// cell).
#[expect(
    clippy::too_many_arguments,
    reason = "the frame, what it shows and how it was drawn"
)]
pub(crate) fn mend(
    core: &mut GpuCore,
    data: &GpuDataset,
    surfaces: &GpuSurfaces,
    view: &wgpu::Buffer,
    camera: &Camera,
    params: &Params,
    frame: &mut Frame,
    drawn_by: &mut [u32],
) -> Result<Mending, GpuError> {
    let rays = camera.pixel_rays(frame.width, frame.height);
    let jobs = jobs(frame, &rays);
    if jobs.is_empty() {
        return Ok(Mending::default());
    }
    // The jobs (their indices and device records) by the chunk and kind of the neighbour's
    // cell (its pipeline), groups in the order of their first jobs.
    let mut groups: Vec<(Group, Vec<(usize, MendJobData)>)> = Vec::new();
    let mut group_of: HashMap<Group, usize> = HashMap::new();
    let stage = Stage::Mend {
        clipped: !params.clip.is_empty(),
    };
    let isos = surfaces.isos.values();
    for (k, job) in jobs.iter().enumerate() {
        let from = job.from as usize;
        let cell = frame.cell[from];
        let (chunk, local) = data.locate(cell);
        let (shape, degree, basis, geometry) = data.kinds[cell as usize];
        let key = PipelineKey {
            family: shape.family(),
            degree,
            basis,
            geometry,
            stage,
        };
        let g = *group_of.entry((chunk, key)).or_insert_with(|| {
            groups.push(((chunk, key), Vec::new()));
            groups.len() - 1
        });
        groups[g].1.push((
            k,
            MendJobData {
                pixel: job.pixel,
                cell: local,
                iso: data.norm.value(isos[usize::from(frame.surface[from])]) as f32,
                t0: (frame.depth[from] / data.norm.length) as f32,
            },
        ));
    }
    let ctx = core.context().clone();
    let length = data.norm.length;
    let result_bytes = size_of::<MendResultData>() as u64;
    let read = staging(&ctx, result_bytes * jobs.len() as u64);
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    // Where each group's results land in `read`, in the order of the groups.
    let mut placed: Vec<&[(usize, MendJobData)]> = Vec::new();
    let mut at = 0;
    let most = dispatch_jobs(core);
    for ((chunk, key), members) in &groups {
        let Pipeline::Compute(pipeline) = core.pipeline(*key)? else {
            unreachable!("the mending's keys give compute pipelines");
        };
        for piece in members.chunks(most) {
            let records: Vec<MendJobData> = piece.iter().map(|&(_, r)| r).collect();
            let input = buffer_with(
                &ctx,
                "ihos mend jobs",
                bytemuck::cast_slice(&records),
                wgpu::BufferUsages::STORAGE,
            );
            let size = result_bytes * piece.len() as u64;
            let output = zeroed(
                &ctx,
                "ihos mend results",
                size,
                wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            );
            let bind = bind_group(
                &ctx.device,
                "ihos mend",
                &core.layouts().mend,
                &[(5, view), (18, &input), (19, &output)],
            );
            {
                let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("ihos mend"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&pipeline);
                pass.set_bind_group(0, &data.chunks[*chunk].bind, &[]);
                pass.set_bind_group(1, &bind, &[]);
                pass.dispatch_workgroups(
                    piece.len().div_ceil(MEND_WORKGROUP as usize) as u32,
                    1,
                    1,
                );
            }
            encoder.copy_buffer_to_buffer(&output, 0, &read, at, size);
            at += size;
            placed.push(piece);
        }
    }
    ctx.queue.submit([encoder.finish()]);
    let bytes = read_all(&ctx, &[&read])?;
    let results: Vec<MendResultData> = bytemuck::pod_collect_to_vec(&bytes[0]);
    let mut refined: Vec<Option<Refined>> = vec![None; jobs.len()];
    for (&(k, _), r) in placed.iter().flat_map(|p| p.iter()).zip(&results) {
        refined[k] = (r.t > 0.0).then(|| Refined {
            t: f64::from(r.t) * length,
            normal: r.normal.map(f64::from),
        });
    }
    let cos_max = params.max_angle_deg.to_radians().cos();
    let (mended, chosen) = apply(frame, &rays, &jobs, &refined, cos_max);
    let mut pixels = Vec::with_capacity(chosen.len());
    for k in chosen {
        let Job { pixel, from } = jobs[k];
        drawn_by[pixel as usize] = drawn_by[from as usize];
        pixels.push(pixel);
    }
    Ok(Mending {
        refined: jobs.len() as u64,
        filled: mended.filled,
        nearer: mended.nearer,
        pixels,
    })
}
