// Phase 2's visibility on the device (a headless or composed frame, a shadow map): which of a
// pixel's fragments are refined, in which order, by the CPU's rules (ihos_cpu::phase2's
// `Phase2::nearest`): the fragment nearest its own sample among the front sheet's quads first
// (the central one), then — only where it failed, or where a fragment of another sheet lies in
// front of its hit — the others in quad-depth order until the pixel is decided, skipping those
// like a fragment whose root lay outside its cell. A GPU cannot walk a pixel's fragments in
// turn, so the walk is made of render passes over every quad, in each of which most
// fragments do next to nothing (ihos-gpu's `phase2::resolve` records them):
//   1. `visibility_front`: the nearest fragment's quad depth and half-diagonal (depth test);
//   2. `visibility_choose`, round 0: the central fragment (a depth test on the offset among
//      the fragments within the nearest one's reach);
//   3. `visibility_refine_quad` / `_exact`, round 0: the chosen fragment alone refined, its
//      outcome kept in the pixel's `vis_state`;
//   4. rounds 1, 2, …: `visibility_choose` picks the next fragment in quad-depth order the
//      rules still want (`wanted`), the refinement pass refines it and keeps its outcome;
//   5. the last pass (round VIS_ALL) refines every fragment still wanted at once, the depth
//      test keeping the rule's winner: the few pixels the rounds left undecided.
// The frame's depth test keeps the winner throughout: with quad depth the fragments wanted
// after a central hit lie in front of it, and with exact depth a nearer hit replaces it.

// What a pass of the walk is.
struct Round {
    // The round: 0 the central fragment's, then the walk's; VIS_ALL the last pass.
    index: u32,
    // 1 with exact depth (the nearest hit wins), 0 with quad depth (the first that passes).
    exact: u32,
    pad: vec2<u32>,
}

// Round.index of the last pass.
const VIS_ALL: u32 = 0xffffffffu;

// A fragment refined by the walk, as a pixel's state keeps it.
struct Tried {
    // Its quad depth (distance along the unit ray, normalised units).
    t_quad: f32,
    // The CPU's `Fragment::offset`: max(|a|, |b|) of the quad point.
    offset: f32,
    // Its quad's half-diagonal.
    reach: f32,
    // Its quad (VertexOut.id).
    id: u32,
    // Its cell (CellData.id).
    cell: u32,
    // Its surface · 2 + 1 where its sample's normal points along the ray.
    sheet: u32,
    // Where it hit: the hit's distance and sheet (Hit.sheet).
    t_hit: f32,
    hit_sheet: u32,
}

// A hit kept after the central one's, as `same_sheet` reads it.
struct Kept {
    cell: u32,
    // The hit's sheet (Hit.sheet) and distance.
    sheet: u32,
    t_hit: f32,
}

// A failure whose like fail too, as `fails_like` reads it.
struct Failure {
    t_quad: f32,
    offset: f32,
    reach: f32,
    cell: u32,
    sheet: u32,
}

fn kept(f: Tried) -> Kept {
    return Kept(f.cell, f.hit_sheet, f.t_hit);
}

fn failure(f: Tried) -> Failure {
    return Failure(f.t_quad, f.offset, f.reach, f.cell, f.sheet);
}

// VisState.flags: the pixel is decided; the central fragment hit; it failed so that its like
// fail too; a later hit is kept in `best`; a later such failure in `failed`.
const VIS_DONE: u32 = 1u;
const VIS_CENTRAL_HIT: u32 = 2u;
const VIS_CENTRAL_SHARED: u32 = 4u;
const VIS_BEST: u32 = 8u;
const VIS_FAILED: u32 = 16u;

// A pixel's walk so far. Round 0 writes it for every pixel that has a fragment (its front
// fragment is a candidate for the central one), so no state of an earlier frame is read.
struct VisState {
    flags: u32,
    // The last fragment the walk refined: its order key and id (0, 0: the walk's start).
    cursor: f32,
    cursor_id: u32,
    central: Tried,
    // With exact depth, the nearest hit after the central one's.
    best: Kept,
    // The last fragment that failed so that its like fail too.
    failed: Failure,
}

@group(2) @binding(1) var<uniform> vis_round: Round;
@group(2) @binding(2) var<storage, read_write> vis_state: array<VisState>;
// With quad depth after a central hit, per pixel the order key (bits) of the last fragment in
// front of the central one that is not of its hit's sheet (0: none): the CPU refines the
// fragments up to it (past it, the first that passes converges to the central hit). Reset by
// round 0's refinement, found by round 1's choice.
@group(2) @binding(5) var<storage, read_write> vis_last: array<atomic<u32>>;
// Pass 1's output: the nearest fragment's quad depth and half-diagonal (read by round 0's
// choice).
@group(2) @binding(3) var vis_front: texture_2d<f32>;
// The fragment a round chose per pixel (its id; none: 0xffffffff).
@group(2) @binding(4) var vis_chosen: texture_2d<u32>;
// The fragments (quads' pixels the tests before Newton's method pass), spread over
// REFINED_COUNTERS counters as `p2_refined`: counted by pass 1 where COUNTED.
@group(1) @binding(22) var<storage, read_write> p2_fragments: array<atomic<u32>, REFINED_COUNTERS>;

// The quad-depth order of the walk, in [0, 1) as a depth buffer keeps it: increasing in t.
fn order_key(t: f32) -> f32 {
    return t / (t + 1.0);
}

fn tried(in: VertexOut, fr: Fragment) -> Tried {
    let pair = p2_pairs[in.pair];
    return Tried(fr.t_quad, fr.offset, in.reach, in.id, cells[pair.cell].id, pair.surface * 2u + u32(fr.along), -1.0, 0u);
}

// The CPU's `Phase2::same_sheet`: f is of the sheet of hit `g` — a quad of its cell and
// surface, met from the same side, within its reach of the hit.
fn same_sheet(f: Tried, g: Kept) -> bool {
    return f.cell == g.cell && f.sheet == g.sheet && abs(f.t_quad - g.t_hit) <= f.reach;
}

// The CPU's `Phase2::fails_like`: f is like g, which failed so that its like fail too.
fn fails_like(f: Tried, g: Failure) -> bool {
    return f.cell == g.cell && f.sheet == g.sheet && f.offset >= g.offset
        && abs(f.t_quad - g.t_quad) <= 0.5 * max(f.reach, g.reach);
}

// Whether f comes before g in quad-depth order (ties by id).
fn before(f: Tried, g: Tried) -> bool {
    let a = order_key(f.t_quad);
    let b = order_key(g.t_quad);
    return a < b || (a == b && f.id < g.id);
}

// The nearest hit kept so far (f32's largest: none).
fn nearest_kept(s: VisState) -> f32 {
    var t = 3.4e38;
    if (s.flags & VIS_CENTRAL_HIT) != 0u {
        t = s.central.t_hit;
    }
    if (s.flags & VIS_BEST) != 0u {
        t = min(t, s.best.t_hit);
    }
    return t;
}

// Whether the walk still wants fragment f of a pixel in state s, after the central one: the
// next in quad-depth order past the cursor that the CPU's rules would refine. With quad depth
// after a central hit, those in front of it up to the last one of another sheet, whose order
// key is `last` (`vis_last`; past it, the first that passes converges to the central hit);
// else, and with exact depth, the rest but those like a failure kept, and with exact depth
// those of a kept hit's sheet and those whose quad lies farther behind the nearest hit than
// its half-diagonal.
fn wanted(f: Tried, s: VisState, last: f32) -> bool {
    if (s.flags & VIS_DONE) != 0u || f.id == s.central.id {
        return false;
    }
    let key = order_key(f.t_quad);
    if !(key > s.cursor || (key == s.cursor && f.id > s.cursor_id)) {
        return false;
    }
    let central_hit = (s.flags & VIS_CENTRAL_HIT) != 0u;
    if vis_round.exact == 0u && central_hit {
        return before(f, s.central) && key <= last;
    }
    if vis_round.exact == 1u {
        if (central_hit && same_sheet(f, kept(s.central))) || ((s.flags & VIS_BEST) != 0u && same_sheet(f, s.best)) {
            return false;
        }
        if f.t_quad - f.reach > nearest_kept(s) {
            return false;
        }
    }
    return !((s.flags & VIS_CENTRAL_SHARED) != 0u && fails_like(f, failure(s.central)))
        && !((s.flags & VIS_FAILED) != 0u && fails_like(f, s.failed));
}

// The state's index of the fragment's pixel (the frame's targets are the viewport's).
fn vis_pixel(in: VertexOut) -> u32 {
    return u32(in.clip.y) * u32(view.size.x) + u32(in.clip.x);
}

// Pass 1: the nearest fragment's quad depth and half-diagonal (the depth test keeps it).
@fragment
fn visibility_front(in: VertexOut) -> @location(0) vec2<f32> {
    let fr = fragment(in);
    if !fr.ok {
        discard;
    }
    if COUNTED {
        atomicAdd(&p2_fragments[(u32(in.clip.x) + u32(in.clip.y)) % REFINED_COUNTERS], 1u);
    }
    return vec2<f32>(fr.t_quad, in.reach);
}

struct Chosen {
    @location(0) id: u32,
    @builtin(frag_depth) depth: f32,
}

// A round's choice: round 0 the central fragment (the least offset within the nearest
// fragment's reach of it), later rounds the next wanted fragment in quad-depth order.
@fragment
fn visibility_choose(in: VertexOut) -> Chosen {
    let fr = fragment(in);
    if !fr.ok {
        discard;
    }
    if vis_round.index == 0u {
        let front = textureLoad(vis_front, vec2<i32>(in.clip.xy), 0).xy;
        if !(fr.t_quad <= front.x + front.y) {
            discard;
        }
        return Chosen(in.id, 0.5 * fr.offset);
    }
    let px = vis_pixel(in);
    let f = tried(in, fr);
    let s = vis_state[px];
    // Round 1 finds `vis_last` while it chooses the front fragment of those in front.
    var last = 2.0;
    if vis_round.index == 1u {
        if vis_round.exact == 0u && (s.flags & VIS_CENTRAL_HIT) != 0u && before(f, s.central) && !same_sheet(f, kept(s.central)) {
            atomicMax(&vis_last[px], bitcast<u32>(order_key(f.t_quad)));
        }
    } else {
        last = bitcast<f32>(atomicLoad(&vis_last[px]));
    }
    if !wanted(f, s, last) {
        discard;
    }
    return Chosen(in.id, order_key(fr.t_quad));
}

// The fragment of `in` that this refinement pass refines, refined (a miss for the others):
// in a round the chosen one, its outcome kept in the pixel's state; in the last pass every
// one still wanted.
fn visible(in: VertexOut) -> Hit {
    var miss: Hit;
    miss.ok = 0u;
    let px = vis_pixel(in);
    if vis_round.index == VIS_ALL {
        let fr = fragment(in);
        let last = bitcast<f32>(atomicLoad(&vis_last[px]));
        if !fr.ok || !wanted(tried(in, fr), vis_state[px], last) {
            return miss;
        }
        return refine_fragment(in, fr);
    }
    if textureLoad(vis_chosen, vec2<i32>(in.clip.xy), 0).x != in.id {
        return miss;
    }
    let fr = fragment(in);
    var f = tried(in, fr);
    var s = vis_state[px];
    // Round 1 chose the front fragment in front of a central hit before `vis_last` was known:
    // past the last of another sheet, the pixel is decided (the central hit), unrefined.
    if vis_round.index > 0u && vis_round.exact == 0u && (s.flags & VIS_CENTRAL_HIT) != 0u
        && order_key(f.t_quad) > bitcast<f32>(atomicLoad(&vis_last[px])) {
        s.flags |= VIS_DONE;
        vis_state[px] = s;
        return miss;
    }
    let h = refine_fragment(in, fr);
    if h.ok == 1u {
        f.t_hit = h.t;
        f.hit_sheet = h.sheet;
    }
    if vis_round.index == 0u {
        atomicStore(&vis_last[px], 0u);
        s.flags = select(select(0u, VIS_CENTRAL_SHARED, h.like_fail == 1u), VIS_CENTRAL_HIT, h.ok == 1u);
        s.cursor = 0.0;
        s.cursor_id = 0u;
        s.central = f;
    } else {
        s.cursor = order_key(f.t_quad);
        s.cursor_id = f.id;
        if h.ok == 1u && vis_round.exact == 0u {
            s.flags |= VIS_DONE;
        } else if h.ok == 1u && h.t < nearest_kept(s) {
            s.flags |= VIS_BEST;
            s.best = kept(f);
        } else if h.ok == 0u && h.like_fail == 1u {
            s.flags |= VIS_FAILED;
            s.failed = failure(f);
        }
    }
    vis_state[px] = s;
    return h;
}

// The walk's refinements into the frame's targets, quad depth (the depth test keeps the
// quad's depth). A fragment shader that writes storage (the state) keeps a GPU from testing
// depth early, and made lavapipe's fragments several times dearer: phase2.wgsl's
// `phase2_fragment_quad`, which writes none, refines without the walk (`Visibility::Every`).
@fragment
fn visibility_refine_quad(in: VertexOut) -> Targets {
    let h = visible(in);
    if h.ok == 0u {
        discard;
    }
    return targets(h);
}

// The walk's refinements, exact depth (the refined hit's depth is written).
@fragment
fn visibility_refine_exact(in: VertexOut) -> TargetsDepth {
    let h = visible(in);
    if h.ok == 0u {
        discard;
    }
    let o = targets(h);
    return TargetsDepth(o.color, o.normal_t, o.ids, h.depth);
}
