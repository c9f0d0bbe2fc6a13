// Phase 2 as a render pass: one instanced quad per phase-1 sample, drawn front to back by
// cell; each fragment refines its view ray with n_N2 directional Newton steps (Eq. 3) in the
// cell's local coordinates. Mirrors `ihos_cpu::phase2` with the same constants. The view
// (camera, colours, lights) and its shading are view.wgsl's; a colouring field's evaluation
// color_field.wgsl's.

// Whether the clip tests are compiled in: set by the pipeline (ihos-gpu's `Stage::Phase2`),
// true only for renders with clip planes, so that others carry no clip code.
override CLIPPED: bool = false;

// Whether the fragments refined are counted (`p2_refined`): set by the pipeline, true only
// for a headless frame whose caller asked for the count (ihos-gpu's
// `GpuRenderer::set_count_refined`): a fragment shader that writes storage keeps a GPU from
// testing depth early, and made lavapipe's phase 2 three times slower (2026-12-25).
override COUNTED: bool = false;

// The signed distance of p to the nearest plane's discarded side (>= 0: kept).
fn clip_margin(p: vec3<f32>) -> f32 {
    var m = 3.4e38;
    for (var k = 0u; k < view.clip_count; k++) {
        m = min(m, dot(view.planes[k].xyz, p) + view.planes[k].w);
    }
    return m;
}

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) center: vec3<f32>,
    @location(1) @interpolate(flat) normal: vec3<f32>,
    @location(2) @interpolate(flat) pair: u32,
    // 1 where the quad is trimmed to its cell (`trimmed`), else 0.
    @location(3) @interpolate(flat) trim: u32,
    // The quad point's coordinates along the half-axes (±1 on the quad's edges), interpolated
    // to where the pixel's ray meets the quad: the fragment's `offset`.
    @location(4) ab: vec2<f32>,
    // The quad's half-diagonal: how far behind its quad a hit of its sheet can lie.
    @location(5) @interpolate(flat) reach: f32,
    // The fragment's quad among the frame's: the batch's first id (`p2.first_id`) plus the
    // instance (visibility.wgsl tells a pixel's fragments apart by it).
    @location(6) @interpolate(flat) id: u32,
}

// Whether a quad of pair `k` is trimmed to within EXIT_MARGIN of its cell, as the CPU's
// `QuadTest` trims it: in an affine cell that no other pair of the batch crosses (a cell's
// pairs are neighbours in `p2_pairs`); where several isovalues cross a cell, which sheet a
// pixel shows hangs on the quads' order, and an overhanging quad is often the front sheet's.
fn trimmed(k: u32) -> u32 {
    let cell = p2_pairs[k].cell;
    let crossed = (k > 0u && p2_pairs[k - 1u].cell == cell) || (k + 1u < p2.pairs && p2_pairs[k + 1u].cell == cell);
    return u32(!crossed && cells[cell].geometry == AFFINE_CELL);
}

@group(1) @binding(5) var<uniform> view: View;
@group(1) @binding(20) var<storage, read> looks: array<SurfaceLook>;
// The fragments refined, spread over REFINED_COUNTERS counters by pixel (fewer threads
// contend for each); the host sums them.
@group(1) @binding(21) var<storage, read_write> p2_refined: array<atomic<u32>, REFINED_COUNTERS>;
@group(1) @binding(6) var<uniform> p2: Phase1Params;
@group(1) @binding(7) var<storage, read> p2_pairs: array<Pair>;
@group(1) @binding(8) var<storage, read> p2_samples: array<GpuSample>;
// The draw order: (first instance, pair) for every pair of the batch, cells front to back
// (built on the device by draw_order.wgsl from phase 1's counters).
@group(1) @binding(9) var<storage, read> p2_order: array<vec2<u32>>;

@vertex
fn phase2_vertex(@builtin(vertex_index) corner: u32, @builtin(instance_index) instance: u32) -> VertexOut {
    // The order entry holding this instance: the last whose first instance is ≤ it (pairs
    // without samples share their successor's first instance, so it is never one of them).
    var lo = 0u;
    var hi = p2.pairs;
    while hi - lo > 1u {
        let mid = (lo + hi) / 2u;
        if p2_order[mid].x <= instance {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let entry = p2_order[lo];
    let s = p2_samples[p2_pairs[entry.y].first + instance - entry.x];
    let second = s.second * normalize(cross(s.normal, s.first));
    // Triangle strip: (−1,−1), (1,−1), (−1,1), (1,1).
    let a = f32(corner & 1u) * 2.0 - 1.0;
    let b = f32(corner >> 1u) * 2.0 - 1.0;
    let w = s.position + a * s.first + b * second;
    let reach = sqrt(dot(s.first, s.first) + s.second * s.second);
    let id = p2.first_id + instance;
    // A quad wholly beyond a clip plane: degenerate (all corners at one point), no fragments.
    if CLIPPED && clip_margin(s.position) < -reach {
        return VertexOut(vec4<f32>(0.0, 0.0, 2.0, 1.0), s.position, s.normal, entry.y, 0u, vec2<f32>(0.0), reach, id);
    }
    return VertexOut(view.clip * vec4<f32>(w, 1.0), s.position, s.normal, entry.y, trimmed(entry.y), vec2<f32>(a, b), reach, id);
}

// view.wgsl's `lit` in phase 2: no light is blocked (the composition shades shadows).
fn light_blocked(k: u32, at: vec3<f32>, n: vec3<f32>) -> f32 {
    return 0.0;
}

// A refined fragment: ok = 0 when it must be discarded.
struct Hit {
    color: vec4<f32>,
    // Unit normal facing the viewer.
    normal: vec3<f32>,
    // Distance along the unit view ray, normalised world units.
    t: f32,
    cell: u32,
    // The surface and, where it is coloured by a field, the field's colour-map position
    // (view.wgsl's surface_id).
    surface: u32,
    // Depth-buffer value of the refined hit.
    depth: f32,
    ok: u32,
    // The hit's sheet as visibility.wgsl tells sheets apart: surface · 2 + 1 where its
    // gradient points along the ray (away from the eye).
    sheet: u32,
    // Where it failed: 1 where the fragments like it fail too (the CPU's `Failure::shared`: its
    // iterate left the cell, or it converged outside it or beyond a clip plane).
    like_fail: u32,
}

// A fragment refined along its ray.
struct Refined {
    // The parameter along d of the root.
    s: f32,
    // The local gradient that gives the normal.
    grad: vec3<f32>,
    // Whether it converged.
    ok: bool,
    // Whether an iterate left the cell (the CPU's `Failure::Left`).
    left: bool,
}

// A fragment's ray refined in its cell (the geometry piece's ray_hit): the root's distance
// along the unit ray, its local point, the world gradient there, and whether it converged.
struct RayHit {
    t: f32,
    local: vec3<f32>,
    grad: vec3<f32>,
    ok: bool,
    // Whether an iterate left the cell.
    left: bool,
}

// As ihos_cpu::phase2's `multiplicity`: the multiplicity of the root that Newton steps of
// this ratio approach; 1 below the multiple-root window (a simple root), 0 above it.
fn multiplicity(ratio: f32) -> f32 {
    if abs(ratio) < MULTIPLE_ROOT_RATIO_MIN {
        return 1.0;
    }
    if ratio >= MULTIPLE_ROOT_RATIO_MIN && ratio < MULTIPLE_ROOT_RATIO_MAX {
        return round(1.0 / (1.0 - ratio));
    }
    return 0.0;
}

// The directional Newton refinement of one fragment along d from the local point p0 and its
// convergence test, as ihos_cpu's `refine`: n_N2 steps (fewer where one is short enough for
// the test to take the next; no hit where an iterate leaves the cell, EXIT_MARGIN); then, where
// the field is within tol but the steps shrink only linearly (a multiple root), up to
// MULTIPLE_ROOT_STEPS steps lengthened
// by the multiplicity their ratio shows; converged when |f - iso| <= tol and the next step is
// at most CONVERGED_STEP, or f - iso changes sign across ±CONVERGED_STEP along the ray (the
// normal then from the gradients at the bracket's ends). f32 only (the CPU's f64 rounding is
// below every tolerance): where |f - iso| is within the cell's rounding `noise` but the next
// step is long (a flat gradient, or a grazing ray from a quad point near the surface), the step
// cannot be told from noise, and the sign change is sought across twice that step instead (at
// most EXIT_MARGIN), the hit where the chord through the bracket's ends crosses the isovalue.
fn refine_along(base: u32, noise: f32, p0: vec3<f32>, d: vec3<f32>, iso: f32) -> Refined {
    var out: Refined;
    out.ok = false;
    let len = length(d);
    var s = 0.0;
    var last = 0.0;
    for (var k = 0u; k < view.n_n2; k++) {
        let vd = poly_value_dir(base, p0 + s * d, d);
        if vd.y == 0.0 || !is_finite(vd.y) {
            break;
        }
        let step = (vd.x - iso) / vd.y;
        // Within the cell's f32 rounding of the isovalue, a long step is noise over noise (a
        // multiple root's zone, where the derivative is rounding too) and can throw the point
        // anywhere: stay.
        if abs(vd.x - iso) <= noise && abs(step) * len > CONVERGED_STEP {
            break;
        }
        // As the CPU's `exit_margin`: an iterate beyond EXIT_MARGIN of the cell — or, where
        // the steps shrink faster than the multiple-root window (a simple root), beyond the
        // inside tolerance plus this step — heads for a root outside it: no hit.
        var margin = EXIT_MARGIN;
        if last != 0.0 && abs(step) < MULTIPLE_ROOT_RATIO_MIN * abs(last) {
            margin = min(FRAGMENT_INSIDE_TOL + abs(step) * len, EXIT_MARGIN);
        }
        last = step;
        s -= last;
        if !inside_element(p0 + s * d, margin) {
            out.left = true;
            return out;
        }
        // Converging: the test below takes the next step.
        if abs(last) * len <= CONVERGED_STEP {
            break;
        }
    }
    var vg = poly_value_grad(base, p0 + s * d);
    var k = 0u;
    // The bracket's half-width where the test below cannot be told from f32's rounding.
    var wide = 0.0;
    loop {
        out.s = s;
        out.grad = vg.yzw;
        if !(abs(vg.x - iso) <= view.tol) {
            return out;
        }
        // The next Newton step: a converged root when short. As on the CPU, that step is
        // taken too, lengthened by the multiplicity its ratio shows, where it brings the field
        // closer to the isovalue (a triple root: from a third of the distance to rounding).
        let step = (vg.x - iso) / dot(vg.yzw, d);
        let ratio = step / last;
        if abs(step) * len <= CONVERGED_STEP {
            let polished = s - multiplicity(ratio) * step;
            if abs(poly_value(base, p0 + polished * d) - iso) < abs(vg.x - iso) {
                out.s = polished;
            }
            out.ok = true;
            return out;
        }
        // As close as f32 can tell, but the step is long: a bracket of its length either side.
        if abs(vg.x - iso) <= noise {
            wide = min(2.0 * abs(step), EXIT_MARGIN / len);
            break;
        }
        if k == MULTIPLE_ROOT_STEPS || !(ratio >= MULTIPLE_ROOT_RATIO_MIN && ratio < MULTIPLE_ROOT_RATIO_MAX) {
            break;
        }
        s -= multiplicity(ratio) * step;
        last = step;
        k++;
        vg = poly_value_grad(base, p0 + s * d);
    }
    let h = max(CONVERGED_STEP / len, wide);
    let a = poly_value_grad(base, p0 + (s - h) * d);
    let b = poly_value_grad(base, p0 + (s + h) * d);
    out.ok = (a.x - iso) * (b.x - iso) < 0.0;
    out.grad = a.yzw + b.yzw;
    if out.ok && wide > CONVERGED_STEP / len {
        out.s = s - h + 2.0 * h * (a.x - iso) / ((a.x - iso) - (b.x - iso));
    }
    return out;
}

// A quad's fragment before its refinement: the pixel's view ray, where it meets the quad's
// plane (`t_quad`, distance along the unit ray), how far from the sample (`offset`, the CPU's
// `Fragment::offset`) and from which side; ok = false where the ray grazes the quad, meets it
// behind the eye, or (a trimmed quad) beyond EXIT_MARGIN of its cell: no fragment, as on the CPU.
struct Fragment {
    origin: vec3<f32>,
    dir: vec3<f32>,
    t_quad: f32,
    offset: f32,
    // Whether the sample's normal points along the ray.
    along: bool,
    ok: bool,
}

fn fragment(in: VertexOut) -> Fragment {
    // In the fragment stage the position builtin is the pixel centre (x + 0.5, y + 0.5) in
    // target pixels; rays are relative to the viewport.
    let ray = view_ray(in.clip.xy - view.origin);
    var out = Fragment(ray.origin, ray.dir, 0.0, max(abs(in.ab.x), abs(in.ab.y)), false, false);
    let dn = dot(ray.dir, in.normal);
    if abs(dn) < GRAZING_COS {
        return out;
    }
    out.t_quad = dot(in.center - ray.origin, in.normal) / dn;
    out.along = dn > 0.0;
    if !(out.t_quad > 0.0) {
        return out;
    }
    // A trimmed quad's point beyond EXIT_MARGIN of its cell: no fragment (the CPU draws none).
    let cell = cells[p2_pairs[in.pair].cell];
    out.ok = in.trim == 0u || inside_element(affine_apply(cell.to_local, ray.origin + out.t_quad * ray.dir), EXIT_MARGIN);
    return out;
}

fn refine(in: VertexOut) -> Hit {
    return refine_fragment(in, fragment(in));
}

// Fragment `fr` of `in`'s quad refined (a miss where it is no fragment).
fn refine_fragment(in: VertexOut, fr: Fragment) -> Hit {
    var miss: Hit;
    miss.ok = 0u;
    miss.like_fail = 0u;
    if !fr.ok {
        return miss;
    }
    let origin = fr.origin;
    let dir = fr.dir;
    let t_quad = fr.t_quad;
    let pair = p2_pairs[in.pair];
    let cell = cells[pair.cell];
    if COUNTED {
        atomicAdd(&p2_refined[(u32(in.clip.x) + u32(in.clip.y)) % REFINED_COUNTERS], 1u);
    }
    let r = ray_hit(cell, pair.iso, origin, dir, t_quad);
    let t = r.t;
    miss.like_fail = u32(r.left);
    if !r.ok {
        return miss;
    }
    miss.like_fail = 1u;
    if !is_finite(t) || !(t > 0.0) || !inside_element(r.local, FRAGMENT_INSIDE_TOL) {
        return miss;
    }
    if CLIPPED && !(clip_margin(origin + t * dir) >= 0.0) {
        return miss;
    }
    miss.like_fail = 0u;
    let gw = r.grad;
    let m = max(abs(gw.x), max(abs(gw.y), abs(gw.z)));
    let n = normalize(gw / m);
    let c = dot(n, in.normal);
    if !is_finite(c) || !(c >= view.cos_max) {
        return miss;
    }
    var hit: Hit;
    hit.normal = select(n, -n, dot(n, dir) > 0.0);
    hit.sheet = pair.surface * 2u + u32(dot(n, dir) > 0.0);
    hit.like_fail = 0u;
    // A surface coloured by a field: the field at the hit's local point.
    var x = 0.0;
    let field = surface_field(pair.surface);
    if COLORED && field != 0xffffffffu {
        x = color_value(field, pair.cell, r.local);
    }
    hit.surface = surface_id(pair.surface, x);
    hit.color = lit(base_color(hit.surface), hit.normal, dir, origin + t * dir);
    hit.t = t;
    hit.cell = cell.id;
    let c_hit = view.clip * vec4<f32>(origin + t * dir, 1.0);
    hit.depth = c_hit.z / c_hit.w;
    hit.ok = 1u;
    return hit;
}

// The mending's refinements (ihos_core::mend, ihos-gpu's mend.rs): per job, a pixel's ray
// refined in the cell of a neighbour's hit towards its isovalue, from that hit's depth, with
// the tests of `refine` but the sample's normal (the host tests the normal against the
// neighbour's and picks each pixel's hit).
struct MendJob {
    // The pixel, its index in the headless frame (row by row).
    pixel: u32,
    // The neighbour's cell, its index in this chunk.
    cell: u32,
    // The neighbour's isovalue, normalised.
    iso: f32,
    // The neighbour's hit's distance along the unit ray (normalised units): the start.
    t0: f32,
}

struct MendResult {
    // The root's unit normal, facing the viewer.
    normal: vec3<f32>,
    // Its distance along the unit ray (normalised units); negative where the refinement failed.
    t: f32,
}

@group(1) @binding(18) var<storage, read> mend_jobs: array<MendJob>;
@group(1) @binding(19) var<storage, read_write> mend_results: array<MendResult>;

@compute @workgroup_size(MEND_WORKGROUP)
fn phase2_mend(@builtin(global_invocation_id) gid: vec3<u32>) {
    let k = gid.x;
    if k >= arrayLength(&mend_jobs) {
        return;
    }
    let job = mend_jobs[k];
    let width = u32(view.size.x);
    let ray = view_ray(vec2<f32>(f32(job.pixel % width) + 0.5, f32(job.pixel / width) + 0.5));
    var out = MendResult(vec3<f32>(0.0), -1.0);
    let r = ray_hit(cells[job.cell], job.iso, ray.origin, ray.dir, job.t0);
    if r.ok && is_finite(r.t) && r.t > 0.0 && inside_element(r.local, FRAGMENT_INSIDE_TOL)
        && (!CLIPPED || clip_margin(ray.origin + r.t * ray.dir) >= 0.0) {
        let gw = r.grad;
        let n = normalize(gw / max(abs(gw.x), max(abs(gw.y), abs(gw.z))));
        if is_finite3(n) {
            out = MendResult(select(n, -n, dot(n, ray.dir) > 0.0), r.t);
        }
    }
    mend_results[k] = out;
}

// Depth peeling (translucency): per viewport pixel the distance (normalised units) a hit must
// lie beyond — the previous layer's plus the merge distance, -1 for the first layer, +inf where
// the pixel is done. Bound (group 2) only for the peel pipelines, which alone read it.
@group(2) @binding(0) var<storage, read> peel: array<f32>;

// Headless targets: colour, (normal, distance), (cell, surface id, pipeline code, depth bits).
struct Targets {
    @location(0) color: vec4<f32>,
    @location(1) normal_t: vec4<f32>,
    @location(2) ids: vec4<u32>,
}

struct TargetsDepth {
    @location(0) color: vec4<f32>,
    @location(1) normal_t: vec4<f32>,
    @location(2) ids: vec4<u32>,
    @builtin(frag_depth) depth: f32,
}

struct ColorDepth {
    @location(0) color: vec4<f32>,
    @builtin(frag_depth) depth: f32,
}

// Which pipeline drew a pixel: geometry order · 4096 (0 for affine cells) + basis code · 1024
// + family code · 256 + degree, + 1 (0 = none).
const PIPELINE_CODE: u32 = GEOMETRY_CODE + POLY_BASIS * 1024u + POLY_FAMILY * 256u + POLY_DEGREE + 1u;

// The fourth id is the hit's depth-buffer value (bits), which compose.wgsl writes.
fn targets(h: Hit) -> Targets {
    return Targets(h.color, vec4<f32>(h.normal, h.t), vec4<u32>(h.cell, h.surface, PIPELINE_CODE, bitcast<u32>(h.depth)));
}

// Headless, quad depth (the depth test keeps the quad's depth: early rejection), every
// fragment the depth test passes refined (`Visibility::Every`; the walk's are visibility.wgsl's).
@fragment
fn phase2_fragment_quad(in: VertexOut) -> Targets {
    let h = refine(in);
    if h.ok == 0u {
        discard;
    }
    return targets(h);
}

// Headless, exact depth (the refined hit's depth is written).
@fragment
fn phase2_fragment_exact(in: VertexOut) -> TargetsDepth {
    let h = refine(in);
    if h.ok == 0u {
        discard;
    }
    let o = targets(h);
    return TargetsDepth(o.color, o.normal_t, o.ids, h.depth);
}

// Headless, one layer of depth peeling: the nearest refined hit beyond the pixel's peel
// distance (exact depth).
@fragment
fn phase2_fragment_peel(in: VertexOut) -> TargetsDepth {
    let frag = in.clip.xy - view.origin;
    let beyond = peel[u32(frag.y) * u32(view.size.x) + u32(frag.x)];
    // A pixel done (its peel distance infinite, or f32's largest): nothing to refine.
    if beyond >= 3.4e38 {
        discard;
    }
    let h = refine(in);
    if h.ok == 0u || !(h.t > beyond) {
        discard;
    }
    let o = targets(h);
    return TargetsDepth(o.color, o.normal_t, o.ids, h.depth);
}

// Embedded, quad depth: colour only, into the caller's target.
@fragment
fn phase2_fragment_quad_color(in: VertexOut) -> @location(0) vec4<f32> {
    let h = refine(in);
    if h.ok == 0u {
        discard;
    }
    return h.color;
}

// Embedded, exact depth: colour and the refined depth, into the caller's targets.
@fragment
fn phase2_fragment_exact_color(in: VertexOut) -> ColorDepth {
    let h = refine(in);
    if h.ok == 0u {
        discard;
    }
    return ColorDepth(h.color, h.depth);
}
