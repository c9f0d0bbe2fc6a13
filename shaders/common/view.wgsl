// The view a frame is drawn with — its camera, surface colours, clip planes and lights —
// and its shading, shared by phase 2 (phase2.wgsl) and the composition (compose.wgsl).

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
    // Surface colours, one per isovalue in order (then repeated).
    palette: array<vec4<f32>, PALETTE_LEN>,
    // Clip planes (n, d), normalised world: a point p is kept where dot(n, p) + d >= 0.
    planes: array<vec4<f32>, MAX_CLIP_PLANES>,
    // Lights: the direction the light travels in (xyz; zero for a headlight) and its
    // intensity (w).
    lights: array<vec4<f32>, MAX_LIGHTS>,
}

// A view ray: its origin and unit direction, normalised world.
struct ViewRay {
    origin: vec3<f32>,
    dir: vec3<f32>,
}

// The ray of view `v` through `frag`, a position in the viewport's pixels (pixel centres at
// i + 0.5), as ihos_core's `Camera::ray_through`.
fn view_ray(v: View, frag: vec2<f32>) -> ViewRay {
    let u = (2.0 * frag.x / v.size.x - 1.0) * v.aspect;
    let w = 1.0 - 2.0 * frag.y / v.size.y;
    if v.ortho == 1u {
        return ViewRay(v.eye + v.half_height * (u * v.right + w * v.up), v.forward);
    }
    return ViewRay(v.eye, normalize(v.forward + v.half_height * (u * v.right + w * v.up)));
}

// As ihos_core::shade::lit with view `v`'s lights, light k blocked by the fraction
// `shadowed[k]` (0 where lit, 1 in its shadow; `array<f32, MAX_LIGHTS>()` for none):
// ambient, and per light its intensity times a diffuse term and a white highlight; a
// headlight lights both sides, a directional light the side it faces.
// One headlight of intensity 1 (the headless frame's) is ihos_core::shade::shade.
fn lit(base: vec3<f32>, n: vec3<f32>, dir: vec3<f32>, v: View, shadowed: array<f32, MAX_LIGHTS>) -> vec4<f32> {
    var diffuse = 0.0;
    var spec = 0.0;
    var blocked = shadowed;
    for (var k = 0u; k < v.light_count; k++) {
        let light = v.lights[k];
        var ndl = abs(dot(n, dir));
        var ndh = ndl;
        if any(light.xyz != vec3<f32>(0.0)) {
            let l = -light.xyz;
            ndl = max(dot(n, l), 0.0);
            ndh = select(0.0, max(dot(n, normalize(l - dir)), 0.0), ndl > 0.0);
        }
        let intensity = light.w * (1.0 - blocked[k]);
        diffuse += intensity * ndl;
        spec += intensity * pow(ndh, SHADE_SHININESS);
    }
    let c = SHADE_AMBIENT * base + SHADE_DIFFUSE * base * diffuse + SHADE_SPECULAR * spec;
    return vec4<f32>(clamp(c, vec3<f32>(0.0), vec3<f32>(1.0)), 1.0);
}
