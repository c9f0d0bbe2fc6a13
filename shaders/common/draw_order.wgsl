// Phase 2's draw order, built on the device from phase 1's counters (no readback): the CPU
// writes a batch's pairs sorted front to back (`sorted_pairs`); one workgroup turns their
// sample counts into `(first instance, pair)` entries by an exclusive prefix sum and writes
// the indirect draw's arguments (4 vertices, the total instance count).

struct OrderParams {
    // Pairs in the batch (entries to write).
    count: u32,
}

@group(0) @binding(0) var<uniform> order_params: OrderParams;
@group(0) @binding(1) var<storage, read> sorted_pairs: array<u32>;
@group(0) @binding(2) var<storage, read> pair_counts: array<u32>;
@group(0) @binding(3) var<storage, read_write> entries: array<vec2<u32>>;
// vertex_count, instance_count, first_vertex, first_instance (wgpu's DrawIndirectArgs).
@group(0) @binding(4) var<storage, read_write> draw_args: array<u32, 4>;

var<workgroup> partial: array<u32, ORDER_WORKGROUP>;

@compute @workgroup_size(ORDER_WORKGROUP)
fn draw_order(@builtin(local_invocation_index) t: u32) {
    let n = order_params.count;
    // Each invocation sums one contiguous run of the sorted pairs.
    let per = (n + ORDER_WORKGROUP - 1u) / ORDER_WORKGROUP;
    let start = min(t * per, n);
    let end = min(start + per, n);
    var sum = 0u;
    for (var i = start; i < end; i++) {
        sum += pair_counts[sorted_pairs[i]];
    }
    partial[t] = sum;
    workgroupBarrier();
    // Inclusive scan of the runs' sums (Hillis–Steele).
    for (var offset = 1u; offset < ORDER_WORKGROUP; offset *= 2u) {
        var left = 0u;
        if t >= offset {
            left = partial[t - offset];
        }
        workgroupBarrier();
        partial[t] += left;
        workgroupBarrier();
    }
    var first = partial[t] - sum;
    for (var i = start; i < end; i++) {
        let p = sorted_pairs[i];
        entries[i] = vec2<u32>(first, p);
        first += pair_counts[p];
    }
    if t == ORDER_WORKGROUP - 1u {
        draw_args[0] = 4u;
        draw_args[1] = partial[t];
        draw_args[2] = 0u;
        draw_args[3] = 0u;
    }
}
