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

@compute @workgroup_size(PASS_WORKGROUP)
fn draw_order(@builtin(local_invocation_index) t: u32) {
    let n = order_params.count;
    // Each invocation sums one contiguous run of the sorted pairs (scan.wgsl).
    let run = scan_run(t, n);
    var sum = 0u;
    for (var i = run.x; i < run.y; i++) {
        sum += pair_counts[sorted_pairs[i]];
    }
    let scanned = scan_exclusive(t, sum);
    var first = scanned.x;
    for (var i = run.x; i < run.y; i++) {
        let p = sorted_pairs[i];
        entries[i] = vec2<u32>(first, p);
        first += pair_counts[p];
    }
    if t == 0u {
        draw_args[0] = 4u;
        draw_args[1] = scanned.y;
        draw_args[2] = 0u;
        draw_args[3] = 0u;
    }
}
