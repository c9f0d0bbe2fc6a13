// What the pass modules (draw_order.wgsl, thinning.wgsl) share: a workgroup of PASS_WORKGROUP
// invocations that splits n items into contiguous runs, one per invocation, and an exclusive
// prefix sum of the runs' counts.

var<workgroup> scan_partial: array<u32, PASS_WORKGROUP>;

// Invocation t's run of n items: [x, y).
fn scan_run(t: u32, n: u32) -> vec2<u32> {
    let per = (n + PASS_WORKGROUP - 1u) / PASS_WORKGROUP;
    let start = min(t * per, n);
    return vec2<u32>(start, min(start + per, n));
}

// Called by every invocation of the workgroup with its run's count: the sum of the counts of
// the runs before t's (x) and of all runs (y), by an inclusive scan (Hillis–Steele).
fn scan_exclusive(t: u32, count: u32) -> vec2<u32> {
    scan_partial[t] = count;
    workgroupBarrier();
    for (var offset = 1u; offset < PASS_WORKGROUP; offset *= 2u) {
        var left = 0u;
        if t >= offset {
            left = scan_partial[t - offset];
        }
        workgroupBarrier();
        scan_partial[t] += left;
        workgroupBarrier();
    }
    return vec2<u32>(scan_partial[t] - count, scan_partial[PASS_WORKGROUP - 1u]);
}
