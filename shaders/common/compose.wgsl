// Composes a headless phase-2 frame, drawn with the caller's clip matrix, into a caller's
// colour target and depth buffer (ihos-gpu's phase2.rs, `render_into`), applying the
// effects the device draws on the frame: the cell edges, as ihos_scene::effects::cell_edges,
// and the overlay marks, as ihos_core::Frame::mark. The frame's pixels are the viewport's;
// each hit writes its refined depth (the ids target's fourth channel), depth tested against
// the caller's scene; the marks are drawn after it, over the caller's scene.

struct Compose {
    // The viewport's top-left corner in target pixels.
    origin: vec2<u32>,
    // Cell edges: a hit whose right or lower neighbour shows the same surface in another
    // cell within this distance along the ray (normalised units) is darkened; negative: none.
    continuity: f32,
    // 1: each hit shaded anew with `view`'s lights and the shadow maps; 0: the frame's
    // colour kept.
    shaded: u32,
}

@group(0) @binding(0) var<uniform> compose: Compose;
@group(0) @binding(1) var frame_color: texture_2d<f32>;
@group(0) @binding(2) var frame_normal_t: texture_2d<f32>;
@group(0) @binding(3) var frame_ids: texture_2d<u32>;
// The frame's view (phase 2's), for the rays and the lights of the shading.
@group(0) @binding(4) var<uniform> view: View;
@group(0) @binding(5) var<storage, read> looks: array<SurfaceLook>;

// A directional light's shadow map (ihos_scene::effects::ShadowMap, in normalised units):
// the light's orthographic camera — its eye and frame, half its height (`scale`) — a
// texel's size, texels a side, and the map's layer of `shadow_maps` (-1: no map).
struct ShadowLight {
    eye: vec3<f32>,
    layer: i32,
    forward: vec3<f32>,
    scale: f32,
    right: vec3<f32>,
    texel: f32,
    up: vec3<f32>,
    side: f32,
}

// Per light of the view, its shadow map.
struct Shadows {
    lights: array<ShadowLight, MAX_LIGHTS>,
}

@group(1) @binding(0) var<uniform> shadows: Shadows;
// The maps: each a quad-depth frame drawn from its light, its distance in the 4th channel
// (0 where no surface: every hit lies at a positive distance).
@group(1) @binding(1) var shadow_maps: texture_2d_array<f32>;

// One triangle over the whole target; the viewport and scissor keep it to the view.
@vertex
fn compose_vertex(@builtin(vertex_index) k: u32) -> @builtin(position) vec4<f32> {
    let xy = vec2<f32>(f32((k << 1u) & 2u), f32(k & 2u));
    return vec4<f32>(xy * 2.0 - 1.0, 0.0, 1.0);
}

struct Composed {
    @location(0) color: vec4<f32>,
    @builtin(frag_depth) depth: f32,
}

// Whether the neighbour q of a hit (ids, at distance t) shows the same surface in another
// cell within the continuity distance.
fn across(q: vec2<u32>, ids: vec4<u32>, t: f32) -> bool {
    let size = textureDimensions(frame_ids);
    if q.x >= size.x || q.y >= size.y {
        return false;
    }
    let other = textureLoad(frame_ids, q, 0);
    let u = textureLoad(frame_normal_t, q, 0).w;
    return other.z != 0u && id_surface(other.y) == id_surface(ids.y) && other.x != ids.x && abs(u - t) <= compose.continuity;
}

// As ihos_scene::effects::ShadowMap::visibility: the fraction of the 3×3 texels around p (a
// surface point whose normal makes an angle of cosine `cos` with the light) in which p is not
// behind the light's nearest surface, with the host's depth bias (two texels plus a slope of
// that angle across 1.5 texels, the angle capped at cosine 0.12).
fn visibility(s: ShadowLight, p: vec3<f32>, cos: f32) -> f32 {
    let v = p - s.eye;
    let px = (dot(v, s.right) / s.scale + 1.0) * 0.5 * s.side;
    let py = (1.0 - dot(v, s.up) / s.scale) * 0.5 * s.side;
    let t = dot(v, s.forward);
    let c = max(abs(cos), 0.12);
    let bias = s.texel * (2.0 + 1.5 * sqrt(1.0 - c * c) / c);
    let side = i32(s.side);
    let ix = i32(clamp(floor(px), -1.0, s.side));
    let iy = i32(clamp(floor(py), -1.0, s.side));
    var seen = 0u;
    for (var dy = -1; dy <= 1; dy++) {
        for (var dx = -1; dx <= 1; dx++) {
            let q = vec2<i32>(clamp(ix + dx, 0, side - 1), clamp(iy + dy, 0, side - 1));
            let d = textureLoad(shadow_maps, q, s.layer, 0).w;
            seen += u32(d == 0.0 || t <= d + bias);
        }
    }
    return f32(seen) / 9.0;
}

// view.wgsl's `lit` in the composition: the fraction of light k that its shadow map blocks
// at `at` (normal n), 0 for a light without one.
fn light_blocked(k: u32, at: vec3<f32>, n: vec3<f32>) -> f32 {
    let s = shadows.lights[k];
    if s.layer < 0 {
        return 0.0;
    }
    return 1.0 - visibility(s, at, dot(n, view.lights[k].xyz));
}

// The hit (ids, normal and distance) at viewport pixel p shaded with `view`'s lights,
// each blocked by its shadow map where it has one, in its surface's colour or its field's.
fn shaded(p: vec2<u32>, ids: vec4<u32>, normal_t: vec4<f32>) -> vec4<f32> {
    let ray = view_ray(vec2<f32>(p) + 0.5);
    return lit(base_color(ids.y), normal_t.xyz, ray.dir, ray.origin + normal_t.w * ray.dir);
}

// The factor of the cell edges at the hit (ids, at distance t) of viewport pixel p:
// CELL_EDGE_SHADE on an edge, else 1.
fn edge_factor(p: vec2<u32>, ids: vec4<u32>, t: f32) -> f32 {
    let edge = compose.continuity >= 0.0 && (across(p + vec2<u32>(1u, 0u), ids, t) || across(p + vec2<u32>(0u, 1u), ids, t));
    return select(1.0, CELL_EDGE_SHADE, edge);
}

@fragment
fn compose_fragment(@builtin(position) at: vec4<f32>) -> Composed {
    let p = vec2<u32>(at.xy) - compose.origin;
    let ids = textureLoad(frame_ids, p, 0);
    if ids.z == 0u {
        discard;
    }
    var color = textureLoad(frame_color, p, 0);
    let normal_t = textureLoad(frame_normal_t, p, 0);
    if compose.shaded == 1u {
        color = shaded(p, ids, normal_t);
    }
    color = vec4<f32>(color.rgb * edge_factor(p, ids, normal_t.w), color.a);
    return Composed(color, bitcast<f32>(ids.w));
}

// Translucency on the device: the frame's layers peeled one pass each (phase2.wgsl's
// phase2_fragment_peel, reading `beyond` as its peel distances), each layer composited front
// to back into `accumulated` by `accumulate_fragment` as ihos_scene::effects::composite does,
// then `layers_fragment` composes the sum over the caller's colour. The merge distance
// (normalised units); the surfaces' opacities are their `looks`'.
struct Layering {
    merge: f32,
    pad: u32,
    pad2: vec2<u32>,
}

@group(2) @binding(0) var<uniform> layering: Layering;
// Per viewport pixel the distance the next layer's hit must lie beyond (0: none yet; ≥ 3.4e38:
// the pixel is done, at its first opaque crossing or its first pass without a hit).
@group(2) @binding(1) var<storage, read_write> beyond: array<f32>;
// Per viewport pixel the layers so far: their colours, each weighted by its opacity and the
// light that reaches it through the layers in front (rgb), and the covered fraction (a).
@group(2) @binding(2) var<storage, read_write> accumulated: array<vec4<f32>>;

// One layer: the frame's hit (the nearest beyond the pixel's peel distance) shaded and put
// behind the layers so far; the peel distance moved past it (the merge distance on), or the
// pixel done. Writes no colour (a render pass of the frame's depth alone).
@fragment
fn accumulate_fragment(@builtin(position) at: vec4<f32>) {
    let p = vec2<u32>(at.xy);
    let i = p.y * textureDimensions(frame_ids).x + p.x;
    let ids = textureLoad(frame_ids, p, 0);
    if ids.z == 0u {
        beyond[i] = 3.4e38;
        return;
    }
    let normal_t = textureLoad(frame_normal_t, p, 0);
    let a = looks[look_of(id_surface(ids.y))].opacity;
    beyond[i] = select(normal_t.w + layering.merge, 3.4e38, a >= 1.0);
    let c = shaded(p, ids, normal_t).rgb;
    let acc = accumulated[i];
    accumulated[i] = vec4<f32>(acc.rgb + (1.0 - acc.a) * a * c, acc.a + (1.0 - acc.a) * a);
}

// The layers composed over the caller's colour (blended: the sum plus the caller's colour
// times the light that passes every layer), at the front layer's depth, with the cell edges
// of the front layer (this group 0's frame) darkening both.
@fragment
fn layers_fragment(@builtin(position) at: vec4<f32>) -> Composed {
    let p = vec2<u32>(at.xy) - compose.origin;
    let ids = textureLoad(frame_ids, p, 0);
    if ids.z == 0u {
        discard;
    }
    let acc = accumulated[p.y * textureDimensions(frame_ids).x + p.x];
    let f = edge_factor(p, ids, textureLoad(frame_normal_t, p, 0).w);
    // Blended as rgb + (1 − a) · caller's: the sum and the light through every layer, both
    // darkened on an edge.
    return Composed(vec4<f32>(acc.rgb * f, 1.0 - (1.0 - acc.a) * f), bitcast<f32>(ids.w));
}

// An overlay mark: its pixel in the viewport, the least f32 distance of a surface it shows in
// front of (-inf: never hidden; ihos-gpu's `least_distance` gives the host's rule), and its
// colour (RGBA8).
struct Mark {
    pixel: vec2<u32>,
    least: f32,
    color: u32,
}

@group(1) @binding(2) var<storage, read> marks: array<Mark>;

struct MarkOut {
    @builtin(position) at: vec4<f32>,
    @location(0) @interpolate(flat) index: u32,
}

// One point per mark, at its pixel's centre; drawn in order, so later marks cover earlier
// ones as on the host.
@vertex
fn marks_vertex(@builtin(vertex_index) k: u32) -> MarkOut {
    let size = vec2<f32>(textureDimensions(frame_ids));
    let p = (vec2<f32>(marks[k].pixel) + 0.5) / size;
    return MarkOut(vec4<f32>(2.0 * p.x - 1.0, 1.0 - 2.0 * p.y, 0.0, 1.0), k);
}

// A mark where no surface of the frame lies nearer than it.
@fragment
fn marks_fragment(in: MarkOut) -> @location(0) vec4<f32> {
    let m = marks[in.index];
    let ids = textureLoad(frame_ids, m.pixel, 0);
    if ids.z != 0u && !(m.least <= textureLoad(frame_normal_t, m.pixel, 0).w) {
        discard;
    }
    return unpack4x8unorm(m.color);
}
