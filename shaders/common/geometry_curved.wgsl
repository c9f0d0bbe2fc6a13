// A curved cell's geometry: the map x(ξ) from its reference element, three coordinate
// polynomials of order GEOM_ORDER in normalised world units (the generated geom_value_grad).
// The same names as geometry_affine.wgsl, through the map: as ihos_mesh's Cell::world,
// world_gradient_at and tangent_map, and ihos_cpu::curved::refine. A module of this piece
// draws only curved cells of its geometry order (ihos-gpu's phase 1 batches cells by it).

// The chunk's curved cells' geometry: per cell from CellData.geometry, the monomial
// coefficients of x, then of y, then of z (GEOM_COUNT each, the order of ihos-family).
@group(0) @binding(2) var<storage, read> geom_coeffs: array<f32>;

// Whether the module draws curved cells (phase 1 then keys their samples for thinning).
const CURVED_GEOMETRY: bool = true;

// What a pipeline of this geometry adds to phase2.wgsl's PIPELINE_CODE.
const GEOMETRY_CODE: u32 = GEOM_ORDER * 4096u;

// The evaluations that invert the map at a fragment's quad point (from each start: the
// corners' affine map, then the element's centre), and the longest last step (local units) of
// a converged inversion or refinement: a few f32 roundings of a local coordinate.
const CURVED_INVERT_STEPS: u32 = 24u;
const CURVED_STEP: f32 = 1e-5;
// The smallest fraction of a Newton step the inversion's backtracking takes.
const CURVED_MIN_FRACTION: f32 = 1.0 / 64.0;
// An iterate farther than this from the reference element's centre on any axis has left the
// cell: no root of this cell (as the CPU's ±3).
const CURVED_LOCAL_LIMIT: f32 = 3.0;

struct CellFrame {
    world: vec3<f32>,
    tangent: array<vec4<f32>, 3>,
    inverse: array<vec4<f32>, 3>,
}

// x(p) (in w) and the rows of the Jacobian J[a][b] = ∂x_a/∂ξ_b (in xyz): the tangent map's
// rows. One call of the evaluator in a loop, not three: lavapipe and other compilers inline
// every call, and a curved module's compile time grows with the evaluators' copies.
fn jacobian(cell: CellData, p: vec3<f32>) -> array<vec4<f32>, 3> {
    var j: array<vec4<f32>, 3>;
    for (var a = 0u; a < 3u; a++) {
        let g = geom_value_grad(cell.geometry + a * GEOM_COUNT, p);
        j[a] = vec4<f32>(g.yzw, g.x);
    }
    return j;
}

fn frame_point(j: array<vec4<f32>, 3>) -> vec3<f32> {
    return vec3<f32>(j[0].w, j[1].w, j[2].w);
}

// The rows of J⁻¹ (w = 0): with c_b the columns of J, (c1 × c2, c2 × c0, c0 × c1) / det J.
// Infinite or NaN where det J = 0, which the callers' finiteness tests catch.
fn inverse_rows(j: array<vec4<f32>, 3>) -> array<vec4<f32>, 3> {
    let c0 = vec3<f32>(j[0].x, j[1].x, j[2].x);
    let c1 = vec3<f32>(j[0].y, j[1].y, j[2].y);
    let c2 = vec3<f32>(j[0].z, j[1].z, j[2].z);
    let r0 = cross(c1, c2);
    let r1 = cross(c2, c0);
    let r2 = cross(c0, c1);
    let inv = 1.0 / dot(c0, r0);
    return array<vec4<f32>, 3>(vec4<f32>(r0 * inv, 0.0), vec4<f32>(r1 * inv, 0.0), vec4<f32>(r2 * inv, 0.0));
}

fn cell_frame(cell: CellData, p: vec3<f32>) -> CellFrame {
    let j = jacobian(cell, p);
    return CellFrame(frame_point(j), j, inverse_rows(j));
}

// The solution s of A·s = b for the matrix of rows a0, a1, a2 (Cramer's rule by cross
// products); not finite where A is singular.
fn solve_rows(a0: vec3<f32>, a1: vec3<f32>, a2: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    let k0 = cross(a1, a2);
    let k1 = cross(a2, a0);
    let k2 = cross(a0, a1);
    return (b.x * k0 + b.y * k1 + b.z * k2) / dot(a0, k0);
}

// Whether a Newton iterate may go on: finite and near the element.
fn in_reach(xi: vec3<f32>) -> bool {
    return is_finite3(xi) && all(abs(xi) <= vec3<f32>(CURVED_LOCAL_LIMIT));
}

fn max_abs(v: vec3<f32>) -> f32 {
    return max(abs(v.x), max(abs(v.y), abs(v.z)));
}

// Phase 2's refinement in a curved cell, as ihos_cpu's Phase2::refine_curved: the quad point q
// = origin + t_quad·dir inverted (Newton on x(ξ) = q with backtracking from the corners'
// affine map, and again from the element's centre where that fails, at most
// CURVED_INVERT_STEPS evaluations each), then Newton's method on the ray's two normal components
// n_i·(x(ξ) − q) and f(ξ) − iso (at most CURVED_REFINE_STEPS steps); each converged once a step
// is at most CURVED_STEP; the root accepted where the field is within the view's tolerance
// (or the cell's rounding) of the isovalue. One loop with one call of each evaluator, the
// last pass evaluating the root (see jacobian).
fn ray_hit(cell: CellData, iso: f32, origin: vec3<f32>, dir: vec3<f32>, t_quad: f32) -> RayHit {
    var out: RayHit;
    out.ok = false;
    let q = origin + t_quad * dir;
    let normals = tangent_frame(dir);
    let n1 = normals[0];
    let n2 = normals[1];
    var xi = affine_apply(cell.to_local, q);
    var j: array<vec4<f32>, 3>;
    var vg = vec4<f32>(0.0);
    var refining = false;
    var converged = false;
    // Whether the inversion started again from the element's centre (as the CPU's Cell::local
    // does where the corners' map is a poor guess: a cell bent far from it).
    var restarted = false;
    var steps = 0u;
    // The inversion's backtracking (as CurvedMap::invert's): the last point accepted, its
    // residual, the step from it and the fraction of it taken. A step that does not reduce the
    // residual, or leaves the reach, is halved: a full Newton step in a cell bent far from its
    // linearisation (a sliver: `curved-sliver-tet`) overshoots by its bend over its thickness.
    var base = xi;
    var best = 3.4e38;
    var step = vec3<f32>(0.0);
    var lambda = 1.0;
    loop {
        if !refining && !restarted && (steps == CURVED_INVERT_STEPS || !in_reach(xi)) {
            xi = element_centre();
            base = xi;
            best = 3.4e38;
            step = vec3<f32>(0.0);
            restarted = true;
            steps = 0u;
        }
        j = jacobian(cell, xi);
        if refining {
            vg = poly_value_grad(cell.base, xi);
        }
        if converged {
            break;
        }
        let budget = select(CURVED_INVERT_STEPS, CURVED_REFINE_STEPS, refining);
        if steps == budget {
            return out;
        }
        steps++;
        let r = frame_point(j) - q;
        if refining {
            let a0 = n1.x * j[0].xyz + n1.y * j[1].xyz + n1.z * j[2].xyz;
            let a1 = n2.x * j[0].xyz + n2.y * j[1].xyz + n2.z * j[2].xyz;
            step = solve_rows(a0, a1, vg.yzw, vec3<f32>(dot(n1, r), dot(n2, r), vg.x - iso));
            xi -= step;
            if !in_reach(xi) {
                out.left = true;
                return out;
            }
            converged = max_abs(step) <= CURVED_STEP;
            continue;
        }
        let residual = max_abs(r);
        if !(residual < best) && lambda > CURVED_MIN_FRACTION {
            lambda *= 0.5;
            xi = base - lambda * step;
            continue;
        }
        base = xi;
        best = residual;
        step = affine_linear(inverse_rows(j), r);
        lambda = 1.0;
        xi = base - step;
        while !in_reach(xi) && lambda > CURVED_MIN_FRACTION {
            lambda *= 0.5;
            xi = base - lambda * step;
        }
        if max_abs(step) <= CURVED_STEP {
            refining = true;
            steps = 0u;
        }
    }
    let off = abs(vg.x - iso);
    out.ok = off <= view.tol || off <= cell.noise;
    out.t = t_quad + dot(dir, frame_point(j) - q);
    out.local = xi;
    out.grad = world_gradient(inverse_rows(j), vg.yzw);
    return out;
}
