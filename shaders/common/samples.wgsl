// What phase 1 writes and thinning and phase 2 read: the parameters of a batch, its pairs
// (an active cell and one isovalue crossing it) and their samples.

struct Phase1Params {
    // Pairs in this batch.
    pairs: u32,
    // Seeds per pair of a lattice batch (the seed list's length; also each pair's segment
    // length); 0 in a batch of subdivided pairs (ihos_core::coverage), whose seed list holds
    // every pair's seeds in turn, pair p's from pairs[p].first.
    seeds: u32,
    // Invocations per row of the 2-D dispatch.
    row: u32,
    n_i: u32,
    n_n1: u32,
    // Acceptance tolerance on the normalised field.
    tol: f32,
    // Invocations: seeds over all pairs.
    total: u32,
    // Quad half-size in seed spacings.
    s_q: f32,
    // 1 where p1_scales holds each invocation's FTLE quad scale (ihos_core::ftle), 0 where
    // every quad keeps s_q.
    scaled: u32,
    // How far from its isovalue (to first order, in seed spacings) a seed is still projected
    // (ihos_core::policy::seed_reach).
    reach: f32,
    // Phase 2: the id of the batch's first quad (the samples of the batches before it), that
    // its instances' ids follow (phase2.wgsl's VertexOut.id).
    first_id: u32,
    pad2: u32,
}

struct Pair {
    // The cell, as an index into this chunk's `cells`.
    cell: u32,
    // Which isovalue.
    surface: u32,
    // The isovalue, normalised.
    iso: f32,
    // The start of the pair's segment of the samples (and of the seeds, in a batch of
    // subdivided pairs; and of thinning's entries).
    first: u32,
}

struct GpuSample {
    // Normalised world position.
    position: vec3<f32>,
    // The cell, as an index into this chunk's `cells`.
    cell: u32,
    // Unit world normal.
    normal: vec3<f32>,
    // The length of the quad's second half-axis, cross(normal, first) (normalised world units).
    second: f32,
    // The quad's first (longer) half-axis (ihos_core::policy::quad_axes).
    first: vec3<f32>,
    // The sample's seed among its pair's (phase 1's order, which thinning keeps the first of).
    seed: u32,
}

// A thinning key that is never thinned (thinning.wgsl).
const NO_KEY: u32 = 0xffffffffu;

// The voxel key of a sample (as ihos_cpu::thinning's `key`, without the surface: one pair
// holds one) at local point p, its quad's half-size a in local units and its unit normal:
// x: quad size level (8 bits) · 2¹⁸ + facing (3) · 2¹⁵ + voxel x (15); y: voxel y · 2¹⁵ +
// voxel z; x = NO_KEY for a sample that is never thinned.
fn voxel_key(a: f32, p: vec3<f32>, normal: vec3<f32>) -> vec2<u32> {
    if !(a > 0.0) || !is_finite(a) {
        return vec2<u32>(NO_KEY, 0u);
    }
    let level = floor(log2(a) * THIN_LEVELS_PER_OCTAVE + THIN_LEVEL_SLACK);
    let voxel = THIN_VOXEL * exp2(level / THIN_LEVELS_PER_OCTAVE);
    // Local positions lie in [-1, 1] up to the inside tolerance: one just outside a face is in
    // the face's voxel. One voxel of margin.
    let v = max(floor((p + 1.0) / voxel), vec3<f32>(0.0)) + 1.0;
    if !is_finite3(v) || any(v < vec3<f32>(1.0)) || any(v >= vec3<f32>(THIN_MAX_VOXELS)) {
        return vec2<u32>(NO_KEY, 0u);
    }
    // The dominant axis of the normal (the last of equal ones, as the CPU's max_by) and its
    // sign: the two sides of a fold stay apart.
    let n = abs(normal);
    var dominant = 0u;
    if n.y >= n.x {
        dominant = 1u;
    }
    if n.z >= n[dominant] {
        dominant = 2u;
    }
    let facing = 2u * dominant + select(0u, 1u, normal[dominant] > 0.0);
    let lvl = u32(i32(level) + 128) & 0xffu;
    let vi = vec3<u32>(v);
    return vec2<u32>((lvl << 18u) | (facing << 15u) | vi.x, (vi.y << 15u) | vi.z);
}
