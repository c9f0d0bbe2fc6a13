// Phase 1 as a compute pass: one invocation per (pair, seed), a pair being an active cell and
// one isovalue crossing it. Mirrors `ihos_cpu::phase1` with the same constants: n_i damped
// gradient steps (the Newton flow), then up to n_N1 directional Newton steps along the
// gradient (Eq. 2), kept when |f − iso| ≤ tol inside the cell; a seed whose first Newton step
// would be longer than p1.reach spacings is not projected. Survivors are appended to the pair's
// segment of the sample buffer with an atomic counter (wgpu has no geometry shaders or
// transform feedback); thinning.wgsl then keeps the ones phase 2 draws.

@group(1) @binding(0) var<uniform> p1: Phase1Params;
// Local position (xyz) and the spacing of its lattice (w).
@group(1) @binding(1) var<storage, read> p1_seeds: array<vec4<f32>>;
@group(1) @binding(2) var<storage, read> p1_pairs: array<Pair>;
@group(1) @binding(3) var<storage, read_write> p1_samples: array<GpuSample>;
@group(1) @binding(4) var<storage, read_write> p1_counts: array<atomic<u32>>;
// Per invocation, the FTLE scale of its seed's quad (read only where p1.scaled is 1).
@group(1) @binding(13) var<storage, read> p1_scales: array<f32>;
// Per cell of the chunk, the surfaces its samples lie on, for thinning's rule: [2c] the largest
// surface + 1, [2c + 1] 256 − the smallest (both 0 where the cell has no sample yet).
@group(1) @binding(14) var<storage, read_write> p1_marks: array<atomic<u32>>;
// Per sample slot of a batch of curved cells, its thinning key in its local coordinates
// (thinning.wgsl's t_keys; written only where CURVED_GEOMETRY).
@group(1) @binding(17) var<storage, read_write> p1_keys: array<vec2<u32>>;

// One damped gradient-Newton step towards f = iso, at most max_len long (local units); w = 0
// at a critical point and, where reach > 0, where the full Newton step |f − iso|/|∇f| is
// longer than reach; w = 2 (and p unchanged) where |f − iso| ≤ stop already. The gradient is
// scaled by its largest component first so that |∇f|² cannot overflow f32.
fn gradient_step(base: u32, p: vec3<f32>, iso: f32, damping: f32, max_len: f32, stop: f32, reach: f32) -> vec4<f32> {
    let vg = poly_value_grad(base, p);
    if abs(vg.x - iso) <= stop {
        return vec4<f32>(p, 2.0);
    }
    let m = max(abs(vg.y), max(abs(vg.z), abs(vg.w)));
    if !(m > 0.0) || !is_finite(m) || !is_finite(vg.x) {
        return vec4<f32>(p, 0.0);
    }
    let g = vg.yzw / m;
    let g2 = dot(g, g);
    if reach > 0.0 && abs(vg.x - iso) > reach * m * sqrt(g2) {
        return vec4<f32>(p, 0.0);
    }
    var s = -(vg.x - iso) / (m * g2) * damping;
    let len = abs(s) * sqrt(g2);
    if len > max_len {
        s *= max_len / len;
    }
    return vec4<f32>(p + s * g, 1.0);
}

@compute @workgroup_size(PHASE1_WORKGROUP)
fn phase1_project(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.y * p1.row + gid.x;
    if gid.x >= p1.row || i >= p1.total {
        return;
    }
    var pair_index = 0u;
    var seed: vec4<f32>;
    var seed_index: u32;
    if p1.seeds > 0u {
        pair_index = i / p1.seeds;
        seed_index = i % p1.seeds;
        seed = p1_seeds[seed_index];
    } else {
        // The last pair whose segment starts at or before i.
        var hi = p1.pairs;
        while hi - pair_index > 1u {
            let mid = (pair_index + hi) / 2u;
            if p1_pairs[mid].first <= i {
                pair_index = mid;
            } else {
                hi = mid;
            }
        }
        seed = p1_seeds[i];
    }
    let pair = p1_pairs[pair_index];
    if p1.seeds == 0u {
        seed_index = i - pair.first;
    }
    let cell = cells[pair.cell];
    var p = seed.xyz;
    let h = seed.w;
    // As ihos_core::policy::integration_damping.
    let damping = min(INTEGRATION_GAIN / f32(max(p1.n_i, 1u)), 1.0);
    // As ihos_core::projection::project: a seed stops integrating once within tol.
    // As ihos_core::projection::project: the reach is tested on the first step only.
    var reach = p1.reach * h;
    for (var k = 0u; k < p1.n_i; k++) {
        let st = gradient_step(cell.base, p, pair.iso, damping, INTEGRATION_MAX_STEP * h, p1.tol, reach);
        reach = 0.0;
        if st.w == 0.0 {
            return;
        }
        if st.w == 2.0 {
            break;
        }
        p = st.xyz;
    }
    for (var k = 0u; k < p1.n_n1; k++) {
        let st = gradient_step(cell.base, p, pair.iso, 1.0, PROJECTION_MAX_STEP * h, -1.0, 0.0);
        if st.w == 0.0 {
            return;
        }
        let moved = length(st.xyz - p);
        p = st.xyz;
        if !inside_element(p, SEED_INSIDE_TOL) {
            return;
        }
        // As ihos_core::projection::project: within tol, and the last step short.
        if abs(poly_value(cell.base, p) - pair.iso) <= p1.tol && moved <= PROJECTED_STEP * h {
            let g = poly_value_grad(cell.base, p).yzw;
            let frame = cell_frame(cell, p);
            let gw = world_gradient(frame.inverse, g);
            let m = max(abs(gw.x), max(abs(gw.y), abs(gw.z)));
            let n = normalize(gw / m);
            if !is_finite3(n) {
                return;
            }
            let slot = atomicAdd(&p1_counts[pair_index], 1u);
            // The pair's first sample marks its surface on the cell.
            if slot == 0u {
                atomicMax(&p1_marks[2u * pair.cell], pair.surface + 1u);
                atomicMax(&p1_marks[2u * pair.cell + 1u], 256u - pair.surface);
            }
            var scale = 1.0;
            if p1.scaled != 0u {
                scale = p1_scales[i];
            }
            let axes = quad_axes(frame.tangent, g, p1.s_q * scale * h);
            if CURVED_GEOMETRY {
                p1_keys[pair.first + slot] = voxel_key(length(affine_linear(frame.inverse, axes[0])), p, n);
            }
            p1_samples[pair.first + slot] = GpuSample(
                frame.world,
                pair.cell,
                n,
                length(axes[1]),
                axes[0],
                seed_index,
            );
            return;
        }
    }
}
