// The view a frame is drawn with — its camera, clip planes and lights — the looks of its
// surfaces (colours, colour maps, opacities) and its shading, shared by phase 2 (phase2.wgsl)
// and the composition (compose.wgsl). The functions read the module's `view` uniform and
// `looks` storage, which each of them declares: passing the View by value made every call a
// copy of it, which Mesa's lavapipe took minutes to compile once colour maps were in it.

struct View {
    // Normalised world → clip space (column-major), computed by ihos-gpu's `clip_matrix`.
    clip: mat4x4<f32>,
    // Normalised world position of the eye.
    eye: vec3<f32>,
    // 1 for an orthographic camera, 0 for perspective.
    ortho: u32,
    forward: vec3<f32>,
    // tan(fov_y / 2) (perspective) or half the visible height (orthographic).
    half_height: f32,
    right: vec3<f32>,
    // Width / height.
    aspect: f32,
    up: vec3<f32>,
    // Fragment tolerance on the normalised field.
    tol: f32,
    // The viewport's top-left corner in target pixels.
    origin: vec2<f32>,
    // The viewport's size in pixels.
    size: vec2<f32>,
    // Cosine of the gradient angle threshold.
    cos_max: f32,
    n_n2: u32,
    // The clip planes in use (the first of `planes`).
    clip_count: u32,
    // The lights in use (the first of `lights`).
    light_count: u32,
    // Clip planes (n, d), normalised world: a point p is kept where dot(n, p) + d >= 0.
    planes: array<vec4<f32>, MAX_CLIP_PLANES>,
    // Lights: the direction the light travels in (xyz; zero for a headlight) and its
    // intensity (w).
    lights: array<vec4<f32>, MAX_LIGHTS>,
}

// How one surface of the frame is drawn (the frame's `looks`, one per isovalue in order).
struct SurfaceLook {
    // Its colour (xyz); w = 1 + f where it is coloured by field f of color_field.wgsl
    // instead, through its `colormap` (w = 0: its colour).
    color: vec4<f32>,
    // Its opacity (translucency's; 1: opaque).
    opacity: f32,
    pad: u32,
    pad2: vec2<u32>,
    // Where it is coloured by a field, its colour map: the samples (xyz), evenly spaced over
    // [0, 1].
    colormap: array<vec4<f32>, COLORMAP_SAMPLES>,
}

// The entry of surface s in `looks` (the last for a surface past them).
fn look_of(s: u32) -> u32 {
    return min(s, arrayLength(&looks) - 1u);
}

// The field colouring surface s (its colour's w − 1), or 0xffffffff for none.
fn surface_field(s: u32) -> u32 {
    return u32(looks[look_of(s)].color.w) - 1u;
}

// As ihos_scene's Colormap::color: the colour of x in [0, 1] in surface s's colour map, the
// samples interpolated linearly.
fn colormap(s: u32, x: f32) -> vec3<f32> {
    let f = x * f32(COLORMAP_SAMPLES - 1u);
    let i = min(u32(floor(f)), COLORMAP_SAMPLES - 2u);
    let w = f - f32(i);
    let k = look_of(s);
    return looks[k].colormap[i].xyz * (1.0 - w) + looks[k].colormap[i + 1u].xyz * w;
}

// The steps of a field's colour-map position in a surface id: 2^24 − 1 over [0, 1].
const POSITION_STEPS: f32 = 16777215.0;

// A hit's surface and its field's colour-map position x (clamped to [0, 1], as
// Colormap::color clamps it, in POSITION_STEPS; NaN: 0) in one id: the surface in the low 8
// bits, x above them.
fn surface_id(surface: u32, x: f32) -> u32 {
    let nan = (bitcast<u32>(x) & 0x7fffffffu) > 0x7f800000u;
    let steps = select(clamp(x, 0.0, 1.0), 0.0, nan) * POSITION_STEPS;
    return (surface & 0xffu) | (u32(round(steps)) << 8u);
}

// The surface of surface id `id` (`surface_id`).
fn id_surface(id: u32) -> u32 {
    return id & 0xffu;
}

// The base colour of the hit of surface id `id`: its surface's colour, or its colour map's at
// its field's position.
fn base_color(id: u32) -> vec3<f32> {
    let s = id_surface(id);
    let c = looks[look_of(s)].color;
    if c.w > 0.0 {
        return colormap(s, f32(id >> 8u) / POSITION_STEPS);
    }
    return c.xyz;
}

// A view ray: its origin and unit direction, normalised world.
struct ViewRay {
    origin: vec3<f32>,
    dir: vec3<f32>,
}

// The view's ray through `frag`, a position in the viewport's pixels (pixel centres at
// i + 0.5), as ihos_core's `Camera::ray_through`.
fn view_ray(frag: vec2<f32>) -> ViewRay {
    let u = (2.0 * frag.x / view.size.x - 1.0) * view.aspect;
    let w = 1.0 - 2.0 * frag.y / view.size.y;
    if view.ortho == 1u {
        return ViewRay(view.eye + view.half_height * (u * view.right + w * view.up), view.forward);
    }
    return ViewRay(view.eye, normalize(view.forward + view.half_height * (u * view.right + w * view.up)));
}

// As ihos_core::shade::lit with the view's lights at the hit point `at` (normalised world),
// light k blocked there by the fraction `light_blocked(k, at, n)` (0 where lit, 1 in its
// shadow; each module that shades defines it: phase 2 shadows nothing, the composition looks
// up the shadow maps): ambient, and per light its intensity times a diffuse term and a white
// highlight; a headlight lights both sides, a directional light the side it faces.
// One headlight of intensity 1 (the headless frame's) is ihos_core::shade::shade.
fn lit(base: vec3<f32>, n: vec3<f32>, dir: vec3<f32>, at: vec3<f32>) -> vec4<f32> {
    var diffuse = 0.0;
    var spec = 0.0;
    for (var k = 0u; k < view.light_count; k++) {
        let light = view.lights[k];
        var ndl = abs(dot(n, dir));
        var ndh = ndl;
        if any(light.xyz != vec3<f32>(0.0)) {
            let l = -light.xyz;
            ndl = max(dot(n, l), 0.0);
            ndh = select(0.0, max(dot(n, normalize(l - dir)), 0.0), ndl > 0.0);
        }
        let intensity = light.w * (1.0 - light_blocked(k, at, n));
        diffuse += intensity * ndl;
        spec += intensity * pow(ndh, SHADE_SHININESS);
    }
    let c = SHADE_AMBIENT * base + SHADE_DIFFUSE * base * diffuse + SHADE_SPECULAR * spec;
    return vec4<f32>(clamp(c, vec3<f32>(0.0), vec3<f32>(1.0)), 1.0);
}
