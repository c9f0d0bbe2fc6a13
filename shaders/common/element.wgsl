// The reference element of the module's family (POLY_FAMILY, from the generated evaluators):
// the one piece of the cell helpers that depends on it.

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

// The centroid of this module's reference element.
fn element_centre() -> vec3<f32> {
    if POLY_FAMILY == 1u {
        return vec3<f32>(0.0);
    }
    if POLY_FAMILY == 0u {
        return vec3<f32>(-0.5);
    }
    return vec3<f32>(-1.0 / 3.0, -1.0 / 3.0, 0.0);
}
