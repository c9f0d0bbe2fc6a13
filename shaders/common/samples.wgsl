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
    pad1: u32,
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
