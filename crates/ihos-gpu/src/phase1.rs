//! Phase 1 on the device: [`GpuSurfaces`], the samples of one set of isovalues that phase 2
//! draws. As the CPU's ([`ihos_core::policy::seed_reach`], `ihos_cpu::thinning`): seeds
//! farther from the surface than the reach are not projected, and each pair's samples are
//! thinned on the device (`shaders/common/thinning.wgsl`) before phase 2 draws them.

use std::collections::BTreeMap;

use ihos_core::constants::PHASE1_WORKGROUP;
use ihos_core::coverage::{CellSeeds, cell_seeds};
use ihos_core::policy::seed_reach;
use ihos_core::vec3::{cross, normalize};
use ihos_core::{
    DatasetId, Isovalues, Params, PreparedDataset, Progress, Sample, Samples, seed_grid,
};
use ihos_family::wgsl::THINNING;
use ihos_poly::{Basis, Family};

use crate::GpuError;
use crate::dataset::GpuDataset;
use crate::device::GpuCore;
use crate::layout::{GpuSample, PairData, Phase1Params, bind_group};
use crate::pipelines::{Pipeline, PipelineKey, Stage};
use crate::readback::{PendingRead, buffer_with, read_all, staging, zeroed};

/// The pairs of one chunk and (family, degree, basis, geometry order), with their sample
/// segments on the device.
pub(crate) struct Batch {
    pub chunk: usize,
    pub family: Family,
    pub degree: u32,
    pub basis: Basis,
    /// The geometry order of its curved cells, `None` for affine ones.
    pub geometry: Option<u32>,
    /// (cell index within the chunk, surface) per pair.
    pub pairs: Vec<(u32, u32)>,
    /// Per pair the samples drawn (phase 1's atomic counters, then thinning's), then per pair
    /// the samples phase 1 projected (thinning writes them): `2 · pairs` counters, on the
    /// device.
    pub counts: wgpu::Buffer,
    /// Where each pair's segment of `samples` starts (its length: the pair's seeds).
    pub firsts: Vec<u32>,
    pub params: wgpu::Buffer,
    pub pairs_buf: wgpu::Buffer,
    pub samples: wgpu::Buffer,
    /// A batch of curved cells: each sample slot's thinning key, which phase 1 computes in the
    /// cell's local coordinates and thinning reads; one unread key in an affine batch.
    pub keys: wgpu::Buffer,
}

/// A batch's phase-2 resources, rewritten each frame: its pairs sorted front to back (by the
/// CPU), the `(first instance, pair)` entries and indirect draw arguments the draw-order pass
/// makes of them on the device, and the bind groups of both passes.
pub(crate) struct DrawSlot {
    /// The batch.
    pub batch: usize,
    /// The batch's pairs, sorted front to back each frame.
    pub sorted: wgpu::Buffer,
    /// The indirect draw's arguments.
    pub args: wgpu::Buffer,
    /// Group 0 of the draw-order pass.
    pub order_bind: wgpu::BindGroup,
    /// Group 1 of phase 2.
    pub bind: wgpu::BindGroup,
}

/// Phase 2's resources of one [`GpuSurfaces`], made by its first frame (`phase2`).
pub(crate) struct DrawResources {
    /// The view uniform every slot's bind group holds.
    pub view: wgpu::Buffer,
    /// The surfaces' looks (`SurfaceLookData`, one per isovalue), which every slot's bind
    /// group holds.
    pub looks: wgpu::Buffer,
    /// The headless frame's counters of fragments refined (`p2_refined`), which every slot's
    /// bind group holds.
    pub refined: wgpu::Buffer,
    /// Its counters of fragments (`p2_fragments`, the visibility's first pass), held the same.
    pub fragments: wgpu::Buffer,
    /// One slot per batch.
    pub slots: Vec<DrawSlot>,
    /// Where a headless frame reads the slots' draw arguments back (quads drawn), after them
    /// the fragments and the fragments refined.
    pub args_read: wgpu::Buffer,
}

/// The isosurface samples of phase 1, kept on the device for phase 2. Made by
/// [`crate::GpuRenderer::phase1`]; valid for the dataset (it is tagged with its
/// [`DatasetId`]: phase 2 refuses another), isovalues and parameters it was made with.
pub struct GpuSurfaces {
    pub(crate) dataset: DatasetId,
    pub(crate) batches: Vec<Batch>,
    /// (cell, isovalue) pairs whose range contains the isovalue.
    pub pairs: usize,
    /// Seeds placed (as [`Samples::seeds`]).
    pub seeds: usize,
    /// The isovalues, in surface order.
    pub isos: Isovalues,
    /// A bound on every quad's half-diagonal, normalised units.
    pub(crate) max_half: f64,
    /// Phase 2's resources, made on the first frame and reused.
    pub(crate) draw: std::sync::OnceLock<DrawResources>,
    /// The counters' read without a wait ([`request_counts`]), once asked for.
    pub(crate) counting: std::sync::OnceLock<PendingRead>,
}

impl GpuSurfaces {
    /// Whether these surfaces were made from `data`'s dataset.
    ///
    /// # Errors
    /// [`GpuError::WrongDataset`] otherwise.
    pub(crate) fn check(&self, data: &GpuDataset) -> Result<(), GpuError> {
        if self.dataset == data.prepared.id() {
            Ok(())
        } else {
            Err(GpuError::WrongDataset)
        }
    }

    /// The number of batches (one per chunk and (family, degree, basis), more when a batch's samples
    /// exceed one storage binding): the dispatches of phase 1 and draws of phase 2.
    pub fn batch_count(&self) -> usize {
        self.batches.len()
    }
}

/// A pair of a batch: (cell index within the chunk, surface).
type Pair = (u32, u32);

/// What a batch's pairs share: chunk, family, degree, basis and geometry order.
type BatchKey = (usize, Family, u32, Basis, Option<u32>);

/// Runs phase 1 (see [`crate::GpuRenderer::phase1`]).
pub(crate) fn project_seeds(
    core: &mut GpuCore,
    data: &GpuDataset,
    isos: &Isovalues,
    params: &Params,
    progress: &dyn Progress,
) -> Result<GpuSurfaces, GpuError> {
    // Pairs (cell, surface) grouped by chunk and (family, degree, basis, geometry order),
    // cells in index order.
    let mut groups: BTreeMap<BatchKey, Vec<(u32, u32)>> = BTreeMap::new();
    let all_pairs = data.prepared.pairs(isos);
    for &(c, s) in &all_pairs {
        let (chunk, local) = data.locate(c);
        let (shape, degree, basis, geometry) = data.kinds[c as usize];
        groups
            .entry((chunk, shape.family(), degree, basis, geometry))
            .or_default()
            .push((local, u32::from(s)));
    }
    // FTLE's quad scales where asked for (computed on the CPU, the core's one definition),
    // by cell, with the largest of each.
    let active = PreparedDataset::cells_of(&all_pairs);
    let scales = data.prepared.quad_scales(&active, params, progress);
    let quad_scales: BTreeMap<u32, (std::sync::Arc<[f32]>, f64)> = active
        .into_iter()
        .zip(scales)
        .filter_map(|(c, s)| {
            let s = s?;
            let largest = f64::from(s.iter().copied().fold(1.0, f32::max));
            Some((c, (s, largest)))
        })
        .collect();
    let limit = core.binding_limit();
    let ctx = core.context().clone();
    // Bound where a batch has no FTLE scales (the shader does not read it).
    let unscaled = zeroed(&ctx, "ihos no quad scales", 4, wgpu::BufferUsages::STORAGE);
    // Per chunk with active cells, the surfaces each cell's samples lie on (phase 1 marks
    // them, thinning reads them): two counters per cell.
    let mut marks: BTreeMap<usize, wgpu::Buffer> = BTreeMap::new();
    for &(chunk, ..) in groups.keys() {
        let end = data
            .chunks
            .get(chunk + 1)
            .map_or(data.kinds.len() as u32, |c| c.first);
        let cells = u64::from(end - data.chunks[chunk].first);
        marks.entry(chunk).or_insert_with(|| {
            zeroed(
                &ctx,
                "ihos surface marks",
                2 * 4 * cells,
                wgpu::BufferUsages::STORAGE,
            )
        });
    }
    let mut batches = Vec::new();
    let mut seeds_total = 0usize;
    let mut max_half: f64 = 0.0;
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    for ((chunk, family, degree, basis, geometry), mut pairs) in groups {
        pairs.sort_unstable();
        let first = data.chunks[chunk].first;
        let shape = data.kinds[(first + pairs[0].0) as usize].0;
        let key = PipelineKey {
            family,
            degree,
            basis,
            geometry,
            stage: Stage::Phase1,
        };
        let (lattice, h) = seed_grid(shape, params.n_s);
        let sample_size = size_of::<GpuSample>() as u64;
        let max_seeds = (limit / sample_size).max(1) as usize;
        // Each pair's seeds: the shared lattice, or the subdivided cell's own.
        let mut lattice_pairs = Vec::new();
        let mut subdivided: Vec<(Pair, Vec<[f32; 4]>)> = Vec::new();
        for &(local, surface) in &pairs {
            // The quad's half-diagonal is at most this (`largest_surface_scale`; no seed's
            // spacing exceeds the lattice's, no FTLE scale its cell's largest).
            let ftle = quad_scales.get(&(first + local)).map_or(1.0, |s| s.1);
            max_half = max_half.max(params.s_q * ftle * h * data.scales[(first + local) as usize]);
            let iso = isos.values()[surface as usize];
            match cell_seeds(&data.prepared, first + local, iso, params) {
                CellSeeds::Lattice => lattice_pairs.push((local, surface)),
                // A list too long for one binding goes in pieces, each drawn (and thinned)
                // as a pair.
                CellSeeds::Subdivided(seeds) => {
                    for piece in seeds.chunks(max_seeds) {
                        let list = piece.iter().map(|s| seed_vec(s.at, s.spacing)).collect();
                        subdivided.push(((local, surface), list));
                    }
                }
            }
        }
        if !lattice_pairs.is_empty() {
            let sample_bytes = lattice.len() as u64 * sample_size;
            if sample_bytes > limit {
                return Err(GpuError::TooLarge(format!(
                    "{} seeds per cell need {sample_bytes} bytes of samples per cell, more than one storage binding ({limit} bytes): lower n_s",
                    lattice.len()
                )));
            }
            let max_pairs =
                (limit / sample_bytes).min(limit / size_of::<PairData>() as u64) as usize;
            let seed_data: Vec<[f32; 4]> = lattice.iter().map(|&p| seed_vec(p, h)).collect();
            let seed_buf = buffer_with(
                &ctx,
                "ihos seeds",
                bytemuck::cast_slice(&seed_data),
                wgpu::BufferUsages::STORAGE,
            );
            let per_pair = lattice.len() as u32;
            for part in lattice_pairs.chunks(max_pairs) {
                let firsts = (0..part.len() as u32).map(|p| p * per_pair).collect();
                seeds_total += part.len() * lattice.len();
                // Each pair's seeds' FTLE scales in turn, as the invocations run.
                let scales = params.ftle.then(|| {
                    let all: Vec<f32> = part
                        .iter()
                        .flat_map(|&(local, _)| quad_scales[&(first + local)].0.iter().copied())
                        .collect();
                    buffer_with(
                        &ctx,
                        "ihos quad scales",
                        bytemuck::cast_slice(&all),
                        wgpu::BufferUsages::STORAGE,
                    )
                });
                let work = Work {
                    chunk,
                    key,
                    pairs: part,
                    firsts,
                    seeds: &seed_buf,
                    per_pair,
                    scales: scales.as_ref().unwrap_or(&unscaled),
                    scaled: scales.is_some(),
                    marks: &marks[&chunk],
                };
                batches.push(dispatch(core, &mut encoder, data, isos, params, work)?);
            }
        }
        // Subdivided pairs: batches of whole pairs whose seeds fit one storage binding.
        let mut rest = subdivided.as_slice();
        while !rest.is_empty() {
            let (mut n, mut total) = (0, 0u64);
            while n < rest.len()
                && (n == 0 || (total + rest[n].1.len() as u64) * sample_size <= limit)
            {
                total += rest[n].1.len() as u64;
                n += 1;
            }
            let (part, later) = rest.split_at(n);
            rest = later;
            let mut firsts = Vec::with_capacity(part.len());
            let mut seed_data: Vec<[f32; 4]> = Vec::with_capacity(total as usize);
            for (_, seeds) in part {
                firsts.push(seed_data.len() as u32);
                seed_data.extend_from_slice(seeds);
            }
            seeds_total += seed_data.len();
            let seed_buf = buffer_with(
                &ctx,
                "ihos subdivided seeds",
                bytemuck::cast_slice(&seed_data),
                wgpu::BufferUsages::STORAGE,
            );
            let pairs: Vec<(u32, u32)> = part.iter().map(|(pair, _)| *pair).collect();
            let work = Work {
                chunk,
                key,
                pairs: &pairs,
                firsts,
                seeds: &seed_buf,
                per_pair: 0,
                scales: &unscaled,
                scaled: false,
                marks: &marks[&chunk],
            };
            batches.push(dispatch(core, &mut encoder, data, isos, params, work)?);
        }
    }
    // Once every batch's samples are marked on their cells: thinning.
    thin(core, &mut encoder, data, &batches, &marks)?;
    // Submitted, not waited for: phase 2 reads the counters on the device.
    ctx.queue.submit([encoder.finish()]);
    Ok(GpuSurfaces {
        dataset: data.prepared.id(),
        pairs: all_pairs.len(),
        batches,
        seeds: seeds_total,
        isos: isos.clone(),
        max_half,
        draw: std::sync::OnceLock::new(),
        counting: std::sync::OnceLock::new(),
    })
}

/// One dispatch of phase 1: a batch's pairs, where their sample segments start, and their
/// seeds (`per_pair` seeds shared by every pair, or 0: the list holds each pair's seeds from
/// its segment's start), with the FTLE scale of each invocation's quad where `scaled`, and the
/// chunk's surface marks.
struct Work<'a> {
    chunk: usize,
    key: PipelineKey,
    pairs: &'a [(u32, u32)],
    firsts: Vec<u32>,
    seeds: &'a wgpu::Buffer,
    per_pair: u32,
    scales: &'a wgpu::Buffer,
    scaled: bool,
    marks: &'a wgpu::Buffer,
}

/// A seed as the shader reads it: local position and its lattice's spacing.
fn seed_vec(p: [f64; 3], spacing: f64) -> [f32; 4] {
    [p[0] as f32, p[1] as f32, p[2] as f32, spacing as f32]
}

/// Records `work`'s dispatch into `encoder`, with its buffers: the batch it makes.
fn dispatch(
    core: &mut GpuCore,
    encoder: &mut wgpu::CommandEncoder,
    data: &GpuDataset,
    isos: &Isovalues,
    params: &Params,
    work: Work<'_>,
) -> Result<Batch, GpuError> {
    let ctx = core.context().clone();
    let max_x = u64::from(ctx.device.limits().max_compute_workgroups_per_dimension);
    let invocations = if work.per_pair > 0 {
        work.pairs.len() as u64 * u64::from(work.per_pair)
    } else {
        work.seeds.size() / size_of::<[f32; 4]>() as u64
    };
    let pair_data: Vec<PairData> = work
        .pairs
        .iter()
        .zip(&work.firsts)
        .map(|(&(cell, surface), &first)| PairData {
            cell,
            surface,
            iso: data.norm.value(isos.values()[surface as usize]) as f32,
            first,
        })
        .collect();
    let groups_needed = invocations.div_ceil(u64::from(PHASE1_WORKGROUP));
    let gx = groups_needed.min(max_x);
    let gy = groups_needed.div_ceil(gx);
    let p1 = Phase1Params {
        pairs: work.pairs.len() as u32,
        seeds: work.per_pair,
        row: (gx * u64::from(PHASE1_WORKGROUP)) as u32,
        n_i: params.n_i,
        n_n1: params.n_n1,
        tol: data.norm.tolerance(params.eps1) as f32,
        total: invocations as u32,
        s_q: params.s_q as f32,
        scaled: u32::from(work.scaled),
        reach: seed_reach(params.s_q) as f32,
        ..Phase1Params::default()
    };
    let key_slots = if work.key.geometry.is_some() {
        invocations
    } else {
        1
    };
    let (samples, pairs_buf, params_buf, counts, keys) = ctx.allocating(
        "phase 1 sample buffers",
        invocations * 32 + key_slots * 8,
        || {
            (
                zeroed(
                    &ctx,
                    "ihos samples",
                    invocations * size_of::<GpuSample>() as u64,
                    wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                ),
                buffer_with(
                    &ctx,
                    "ihos pairs",
                    bytemuck::cast_slice(&pair_data),
                    wgpu::BufferUsages::STORAGE,
                ),
                buffer_with(
                    &ctx,
                    "ihos phase 1 params",
                    bytemuck::bytes_of(&p1),
                    // Phase 2's first frame writes the batch's first quad id.
                    wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                ),
                zeroed(
                    &ctx,
                    "ihos counts",
                    2 * work.pairs.len() as u64 * 4,
                    wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                ),
                zeroed(
                    &ctx,
                    "ihos thinning keys",
                    key_slots * 8,
                    wgpu::BufferUsages::STORAGE,
                ),
            )
        },
    )?;
    let bind = bind_group(
        &ctx.device,
        "ihos phase 1",
        &core.layouts().phase1,
        &[
            (0, &params_buf),
            (1, work.seeds),
            (2, &pairs_buf),
            (3, &samples),
            (4, &counts),
            (13, work.scales),
            (14, work.marks),
            (17, &keys),
        ],
    );
    let Pipeline::Compute(pipeline) = core.pipeline(work.key)? else {
        unreachable!("phase 1 keys give compute pipelines");
    };
    {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("ihos phase 1"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &data.chunks[work.chunk].bind, &[]);
        pass.set_bind_group(1, &bind, &[]);
        pass.dispatch_workgroups(gx as u32, gy as u32, 1);
    }
    Ok(Batch {
        chunk: work.chunk,
        family: work.key.family,
        degree: work.key.degree,
        basis: work.key.basis,
        geometry: work.key.geometry,
        pairs: work.pairs.to_vec(),
        counts,
        firsts: work.firsts,
        params: params_buf,
        pairs_buf,
        samples,
        keys,
    })
}

/// Records thinning (`shaders/common/thinning.wgsl`) of every batch into `encoder`, after
/// phase 1 of all of them (a cell's pairs may lie in several batches, and its rule depends on
/// all its samples): one workgroup per pair, its scratch entries and copies shared by the
/// batches, which thin one after another.
fn thin(
    core: &mut GpuCore,
    encoder: &mut wgpu::CommandEncoder,
    data: &GpuDataset,
    batches: &[Batch],
    marks: &BTreeMap<usize, wgpu::Buffer>,
) -> Result<(), GpuError> {
    let Some(largest) = batches.iter().map(|b| b.samples.size()).max() else {
        return Ok(());
    };
    let slots = largest / size_of::<GpuSample>() as u64;
    let pipeline = core.pass_pipeline(THINNING)?;
    let ctx = core.context().clone();
    let storage = wgpu::BufferUsages::STORAGE;
    let (entries, copies) = ctx.allocating("thinning's scratch buffers", slots * 64, || {
        (
            zeroed(&ctx, "ihos thinning entries", slots * 16, storage),
            zeroed(&ctx, "ihos thinning copies", largest, storage),
        )
    })?;
    let max_x = u64::from(ctx.device.limits().max_compute_workgroups_per_dimension);
    let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
        label: Some("ihos thinning"),
        timestamp_writes: None,
    });
    pass.set_pipeline(&pipeline);
    for b in batches {
        let bind = bind_group(
            &ctx.device,
            "ihos thinning",
            &core.layouts().thin,
            &[
                (0, &b.params),
                (2, &b.pairs_buf),
                (3, &b.samples),
                (4, &b.counts),
                (14, &marks[&b.chunk]),
                (15, &entries),
                (16, &copies),
                (17, &b.keys),
            ],
        );
        let pairs = b.pairs.len() as u64;
        let gx = pairs.min(max_x);
        pass.set_bind_group(0, &data.chunks[b.chunk].bind, &[]);
        pass.set_bind_group(1, &bind, &[]);
        pass.dispatch_workgroups(gx as u32, pairs.div_ceil(gx) as u32, 1);
    }
    Ok(())
}

/// A batch's counters, read back: per pair, the samples phase 2 draws and the samples phase 1
/// projected (before thinning).
pub(crate) struct Counts {
    pub drawn: Vec<u32>,
    pub projected: Vec<u32>,
}

/// Reads the counters back, per batch (a wait for the device: reports and checks, not the
/// render path).
pub(crate) fn read_counts(core: &GpuCore, surfaces: &GpuSurfaces) -> Result<Vec<Counts>, GpuError> {
    let reads = copy_counts(core, surfaces);
    let refs: Vec<&wgpu::Buffer> = reads.iter().collect();
    Ok(decode_counts(surfaces, read_all(core.context(), &refs)?))
}

/// Starts reading the counters without a wait, once per surface set (what [`ready_counts`]
/// takes once the device has copied them).
pub(crate) fn request_counts(core: &GpuCore, surfaces: &GpuSurfaces) {
    surfaces
        .counting
        .get_or_init(|| PendingRead::start(copy_counts(core, surfaces)));
}

/// The counters of [`request_counts`], once they have arrived (`None` before, or when never
/// asked for); a poll of the device, never a wait.
pub(crate) fn ready_counts(
    core: &GpuCore,
    surfaces: &GpuSurfaces,
) -> Option<Result<Vec<Counts>, GpuError>> {
    let read = surfaces.counting.get()?.take(core.context())?;
    Some(read.map(|bytes| decode_counts(surfaces, bytes)))
}

/// Staging buffers with every batch's counters copied in (submitted).
fn copy_counts(core: &GpuCore, surfaces: &GpuSurfaces) -> Vec<wgpu::Buffer> {
    let ctx = core.context();
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    let reads: Vec<wgpu::Buffer> = surfaces
        .batches
        .iter()
        .map(|b| {
            let size = b.counts.size();
            let read = staging(ctx, size);
            encoder.copy_buffer_to_buffer(&b.counts, 0, &read, 0, size);
            read
        })
        .collect();
    ctx.queue.submit([encoder.finish()]);
    reads
}

/// The counters of every batch from their staging buffers' bytes.
fn decode_counts(surfaces: &GpuSurfaces, bytes: Vec<Vec<u8>>) -> Vec<Counts> {
    bytes
        .into_iter()
        .zip(&surfaces.batches)
        .map(|(bytes, b)| {
            let n = b.pairs.len();
            let all: Vec<u32> = bytemuck::pod_collect_to_vec(&bytes[..2 * n * 4]);
            Counts {
                drawn: all[..n].to_vec(),
                projected: all[n..].to_vec(),
            }
        })
        .collect()
}

/// Reads the samples phase 2 draws back into the CPU's [`Samples`] (world coordinates, f64).
pub(crate) fn read(
    core: &GpuCore,
    data: &GpuDataset,
    surfaces: &GpuSurfaces,
) -> Result<Samples, GpuError> {
    surfaces.check(data)?;
    let counts = read_counts(core, surfaces)?;
    let ctx = core.context();
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    let mut reads = Vec::new();
    for b in &surfaces.batches {
        let size = b.samples.size();
        let read = staging(ctx, size);
        encoder.copy_buffer_to_buffer(&b.samples, 0, &read, 0, size);
        reads.push(read);
    }
    ctx.queue.submit([encoder.finish()]);
    let refs: Vec<&wgpu::Buffer> = reads.iter().collect();
    let all = read_all(ctx, &refs)?;
    let norm = &data.norm;
    let mut samples = Vec::new();
    for ((b, bytes), counts) in surfaces.batches.iter().zip(all).zip(&counts) {
        let gpu: Vec<GpuSample> = bytemuck::pod_collect_to_vec(&bytes);
        let first = data.chunks[b.chunk].first;
        for ((&(cell, surface), &count), &start) in b.pairs.iter().zip(&counts.drawn).zip(&b.firsts)
        {
            let segment = &gpu[start as usize..][..count as usize];
            for s in segment {
                let normal = s.normal.map(f64::from);
                let longer = s.first.map(|x| f64::from(x) * norm.length);
                let across = normalize(cross(normal, longer));
                samples.push(Sample {
                    position: norm.world(s.position.map(f64::from)),
                    normal,
                    half_axes: [
                        longer,
                        across.map(|x| x * f64::from(s.second) * norm.length),
                    ],
                    cell: first + cell,
                    surface: surface as u8,
                });
            }
        }
    }
    Ok(Samples {
        samples,
        pairs: surfaces.pairs,
        seeds: surfaces.seeds,
    })
}
