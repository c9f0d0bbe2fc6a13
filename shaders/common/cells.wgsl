// Per-cell geometry, shared by phase 1 and phase 2. World coordinates on the GPU are
// normalised: (world − dataset centre) / dataset diameter, so that f32 keeps its precision for
// data at any position and scale; the field is normalised the same way on upload
// ((f − mid-range) / half-range), so isovalues and tolerances stay O(1) whatever the units.

struct CellData {
    // World → local: rows of the linear part in xyz, the offset in w (local = A·world + b).
    to_local: array<vec4<f32>, 3>,
    // Local → world, same layout.
    to_world: array<vec4<f32>, 3>,
    // Base index of the cell's coefficients in this chunk's `coeffs`.
    base: u32,
    // The cell's index in the whole dataset (what the frame's cell channel reports).
    id: u32,
    // The largest column norm of local → world (ihos_core::policy::cell_scale): the world
    // length of a unit step along the cell's longest local axis.
    scale: f32,
    pad: u32,
}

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

// Whether the local point lies in this module's reference element, within `tol` of every
// face: the hexahedron [-1,1]³ (Q), the tetrahedron x,y,z ≥ −1, x+y+z ≤ −1 (P), the wedge
// x,y ≥ −1, x+y ≤ 0, |z| ≤ 1 (W), as ihos-mesh's `Shape::half_spaces`.
fn inside_element(p: vec3<f32>, tol: f32) -> bool {
    let lower = all(p >= vec3<f32>(-1.0 - tol));
    if POLY_FAMILY == 1u {
        return lower && all(p <= vec3<f32>(1.0 + tol));
    }
    if POLY_FAMILY == 0u {
        return lower && p.x + p.y + p.z <= -1.0 + tol;
    }
    return lower && p.x + p.y <= tol && p.z <= 1.0 + tol;
}

// Whether x is finite, by its bits: WGSL lets compilers assume floats are never NaN or
// infinite, so comparisons such as x == x cannot be relied on to detect them.
fn is_finite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u;
}

fn is_finite3(v: vec3<f32>) -> bool {
    return is_finite(v.x) && is_finite(v.y) && is_finite(v.z);
}
