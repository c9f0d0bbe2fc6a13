// Per-cell records, shared by phase 1 and phase 2 (a curved cell's map: geometry_curved.wgsl).
// World coordinates on the GPU are normalised: (world − dataset centre) / dataset diameter, so
// that f32 keeps its precision for data at any position and scale; the field is normalised the
// same way on upload ((f − mid-range) / half-range), so isovalues and tolerances stay O(1)
// whatever the units.

struct CellData {
    // World → local (of a curved cell: its corners' affine map, phase 2's first guess of a
    // point's ξ): rows of the linear part in xyz, the offset in w (local = A·world + b).
    to_local: array<vec4<f32>, 3>,
    // Local → world, same layout.
    to_world: array<vec4<f32>, 3>,
    // Base index of the cell's coefficients in this chunk's `coeffs`.
    base: u32,
    // The cell's index in the whole dataset (what the frame's cell channel reports).
    id: u32,
    // The rounding of one f32 evaluation of the cell's field, normalised
    // (ihos_core::policy::rounding): values of f - iso within it cannot be told from zero.
    noise: f32,
    // A curved cell's base index in this chunk's `geom_coeffs` (geometry_curved.wgsl: its x,
    // y and z coordinate polynomials, GEOM_COUNT coefficients each); AFFINE_CELL for an affine
    // cell, whose maps above are exact.
    geometry: u32,
}

// CellData.geometry of an affine cell.
const AFFINE_CELL: u32 = 0xffffffffu;

@group(0) @binding(1) var<storage, read> cells: array<CellData>;

fn affine_apply(m: array<vec4<f32>, 3>, p: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(dot(m[0].xyz, p) + m[0].w, dot(m[1].xyz, p) + m[1].w, dot(m[2].xyz, p) + m[2].w);
}

fn affine_linear(m: array<vec4<f32>, 3>, v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(dot(m[0].xyz, v), dot(m[1].xyz, v), dot(m[2].xyz, v));
}

// The world gradient Aᵀ·g from the local gradient g (A: the world → local linear part).
fn world_gradient(m: array<vec4<f32>, 3>, g: vec3<f32>) -> vec3<f32> {
    return m[0].xyz * g.x + m[1].xyz * g.y + m[2].xyz * g.z;
}

// Two unit vectors spanning the plane orthogonal to n (as ihos_core::policy::tangent_frame).
fn tangent_frame(n: vec3<f32>) -> mat2x3<f32> {
    var helper = vec3<f32>(0.0, 1.0, 0.0);
    if abs(n.x) < TANGENT_HELPER_SWITCH {
        helper = vec3<f32>(1.0, 0.0, 0.0);
    }
    let t1 = normalize(cross(n, helper));
    return mat2x3<f32>(t1, cross(n, t1));
}

// A sample's quad half-axes for the surface with local gradient g: `half` local units along
// the directions of the local tangent plane that local → world (m, as CellData's to_world)
// stretches most and least, mapped to the world (as ihos_core::policy::quad_axes).
fn quad_axes(m: array<vec4<f32>, 3>, g: vec3<f32>, half: f32) -> mat2x3<f32> {
    let t = tangent_frame(normalize(g));
    let w1 = affine_linear(m, t[0]);
    let w2 = affine_linear(m, t[1]);
    let theta = 0.5 * atan2(2.0 * dot(w1, w2), dot(w1, w1) - dot(w2, w2));
    let c = cos(theta);
    let s = sin(theta);
    return mat2x3<f32>(half * (c * w1 + s * w2), half * (c * w2 - s * w1));
}

// Whether x is finite, by its bits: WGSL lets compilers assume floats are never NaN or
// infinite, so comparisons such as x == x cannot be relied on to detect them.
fn is_finite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u;
}

fn is_finite3(v: vec3<f32>) -> bool {
    return is_finite(v.x) && is_finite(v.y) && is_finite(v.z);
}
