// Thinning on the device, as ihos_cpu::thinning (the same keys, rules and constants): one
// workgroup per pair keeps, of the pair's samples in each voxel of its cell's local grid
// (THIN_VOXEL times the quad's half-size; by quad size level and facing), the first per_voxel
// in phase 1's seed order, and shrinks the quads of the voxels whose 3 × 3 × 3 neighbourhood
// holds `dense` kept samples or more to THIN_DENSE_SCALE. The rule is SEVERAL_SURFACES' where
// the cell's samples lie on more than one surface (phase 1's marks), else ONE_SURFACE's.
//
// The pair's entries (key, seed, slot) are sorted by key and seed in place (a bitonic network
// over the next power of two, the missing entries taken as +∞); each voxel's run then holds
// its kept samples first. The kept samples are copied, in key order, to the scratch copies
// and back to the front of the pair's segment; its counter becomes the number kept, and the
// number phase 1 projected is written after the batch's counters.

@group(1) @binding(0) var<uniform> t_params: Phase1Params;
@group(1) @binding(2) var<storage, read> t_pairs: array<Pair>;
@group(1) @binding(3) var<storage, read_write> t_samples: array<GpuSample>;
// The batch's counters: [p] phase 1's samples of pair p, then the samples kept; [pairs + p]
// the samples phase 1 projected.
@group(1) @binding(4) var<storage, read_write> t_counts: array<u32>;
// Phase 1's marks of the surfaces each cell's samples lie on (phase1.wgsl's p1_marks).
@group(1) @binding(14) var<storage, read> t_marks: array<u32>;
// Per entry: the voxel key (x: quad size level (8 bits) · 2¹⁸ + facing (3) · 2¹⁵ + voxel x
// (15); y: voxel y · 2¹⁵ + voxel z; x = NO_KEY for a sample that is never thinned), the
// sample's seed (z) and its slot in the pair's segment of the samples (w). While the kept
// samples are chosen, each sample's `seed` holds what is done with it: 0 dropped, 1 drawn
// whole, 2 drawn at THIN_DENSE_SCALE.
@group(1) @binding(15) var<storage, read_write> t_entries: array<vec4<u32>>;
// The kept samples, in key order, before they are copied back.
@group(1) @binding(16) var<storage, read_write> t_copies: array<GpuSample>;
// A curved batch's keys, by sample slot (phase1.wgsl's p1_keys).
@group(1) @binding(17) var<storage, read> t_keys: array<vec2<u32>>;

var<workgroup> wg_count: u32;

// The key of sample s of `cell` (as ihos_cpu::thinning's `key`, without the surface: one pair
// holds one): of an affine cell from its maps; a curved cell's voxels are those of its tangent
// map at the sample, which phase 1 knew and keyed it by (t_keys).
fn thin_key(cell: CellData, s: GpuSample, at: u32) -> vec2<u32> {
    if cell.geometry != AFFINE_CELL {
        return t_keys[at];
    }
    // Both half-axes are images of unit local vectors times s_q·h: one length in local units.
    return voxel_key(length(affine_linear(cell.to_local, s.first)), affine_apply(cell.to_local, s.position), s.normal);
}

// Whether entry a sorts before entry b: by key, then seed.
fn entry_less(a: vec4<u32>, b: vec4<u32>) -> bool {
    if a.x != b.x {
        return a.x < b.x;
    }
    if a.y != b.y {
        return a.y < b.y;
    }
    return a.z < b.z;
}

// Whether the sorted entry at q (of the segment from base) is among the first `per` of its
// voxel: kept.
fn thin_kept(base: u32, q: u32, per: u32) -> bool {
    if q < per {
        return true;
    }
    return any(t_entries[base + q - per].xy != t_entries[base + q].xy);
}

// Whether the 3 × 3 × 3 voxels around e's hold `enough` kept samples or more (of the n sorted
// entries from base), as ihos_cpu::thinning's `is_dense`.
fn thin_dense(base: u32, n: u32, e: vec2<u32>, per: u32, enough: u32) -> bool {
    let vx = e.x & 0x7fffu;
    let rest = e.x & ~0x7fffu;
    let vy = e.y >> 15u;
    let vz = e.y & 0x7fffu;
    var count = 0u;
    for (var r = 0u; r < 9u; r++) {
        // Voxel coordinates start at 1 (see thin_key): the one below is 0.
        let hi = rest | (vx + r % 3u - 1u);
        let first = ((vy + r / 3u - 1u) << 15u) | (vz - 1u);
        // The first entry at or after (hi, first): the row of three voxels along z lies
        // together in the key order.
        var lo_i = 0u;
        var hi_i = n;
        while lo_i < hi_i {
            let mid = (lo_i + hi_i) / 2u;
            let m = t_entries[base + mid];
            if m.x < hi || (m.x == hi && m.y < first) {
                lo_i = mid + 1u;
            } else {
                hi_i = mid;
            }
        }
        for (var q = lo_i; q < n; q++) {
            let m = t_entries[base + q];
            if m.x != hi || m.y > first + 2u {
                break;
            }
            if thin_kept(base, q, per) {
                count++;
                if count >= enough {
                    return true;
                }
            }
        }
    }
    return false;
}

@compute @workgroup_size(PASS_WORKGROUP)
fn thin_pair(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_index) t: u32,
) {
    let pair_index = wid.y * groups.x + wid.x;
    if pair_index >= t_params.pairs {
        return;
    }
    let pair = t_pairs[pair_index];
    let base = pair.first;
    if t == 0u {
        wg_count = t_counts[pair_index];
    }
    let n = workgroupUniformLoad(&wg_count);
    if t == 0u {
        t_counts[t_params.pairs + pair_index] = n;
    }
    if n == 0u {
        return;
    }
    let cell = cells[pair.cell];
    // The cell's rule (ihos_cpu::thinning::Rule::of).
    let top = t_marks[2u * pair.cell];
    let bottom = 256u - t_marks[2u * pair.cell + 1u];
    var per = ONE_SURFACE_PER_VOXEL;
    var enough = ONE_SURFACE_DENSE;
    if top - 1u != bottom {
        per = SEVERAL_SURFACES_PER_VOXEL;
        enough = SEVERAL_SURFACES_DENSE;
    }
    for (var q = t; q < n; q += PASS_WORKGROUP) {
        let s = t_samples[base + q];
        t_entries[base + q] = vec4<u32>(thin_key(cell, s, base + q), s.seed, q);
    }
    storageBarrier();
    // The bitonic network over the next power of two, every comparison putting the smaller
    // entry first: the merge of each block compares mirrored entries, then halves.
    var size = 1u;
    while size < n {
        size *= 2u;
    }
    for (var block = 2u; block <= size; block *= 2u) {
        for (var j = block / 2u; j > 0u; j /= 2u) {
            for (var m = t; m < size / 2u; m += PASS_WORKGROUP) {
                var i: u32;
                var l: u32;
                if j == block / 2u {
                    i = m / j * block + m % j;
                    l = m / j * block + block - 1u - m % j;
                } else {
                    i = m / j * 2u * j + m % j;
                    l = i + j;
                }
                // An entry past n is +∞: never swapped.
                if l < n {
                    let a = t_entries[base + i];
                    let b = t_entries[base + l];
                    if entry_less(b, a) {
                        t_entries[base + i] = b;
                        t_entries[base + l] = a;
                    }
                }
            }
            storageBarrier();
        }
    }
    // What is done with each sample.
    for (var q = t; q < n; q += PASS_WORKGROUP) {
        let e = t_entries[base + q];
        var action = 0u;
        if e.x == NO_KEY {
            action = 1u;
        } else if thin_kept(base, q, per) {
            action = select(1u, 2u, thin_dense(base, n, e.xy, per, enough));
        }
        t_samples[base + e.w].seed = action;
    }
    storageBarrier();
    // The kept samples' places: each invocation counts a run of the sorted entries, then a
    // prefix sum of the runs' counts (scan.wgsl).
    let run = scan_run(t, n);
    var kept = 0u;
    for (var q = run.x; q < run.y; q++) {
        kept += u32(t_samples[base + t_entries[base + q].w].seed != 0u);
    }
    let scanned = scan_exclusive(t, kept);
    var place = scanned.x;
    for (var q = run.x; q < run.y; q++) {
        let e = t_entries[base + q];
        var s = t_samples[base + e.w];
        if s.seed != 0u {
            if s.seed == 2u {
                s.first *= THIN_DENSE_SCALE;
                s.second *= THIN_DENSE_SCALE;
            }
            s.seed = e.z;
            t_copies[base + place] = s;
            place++;
        }
    }
    storageBarrier();
    let total = scanned.y;
    for (var q = t; q < total; q += PASS_WORKGROUP) {
        t_samples[base + q] = t_copies[base + q];
    }
    if t == 0u {
        t_counts[pair_index] = total;
    }
}
