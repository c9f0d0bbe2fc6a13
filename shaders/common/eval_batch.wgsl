// Batch evaluation harness: runs the three evaluators of this module at many points, each
// point naming the base index of its polynomial's coefficients, and color_field.wgsl's
// evaluator of the same polynomial (field 0 of `color_coeffs`, its cell the polynomial's
// index).

struct EvalPoint {
    // Point in local coordinates.
    p: vec3<f32>,
    // Base index of the polynomial's coefficients in `coeffs`.
    base: u32,
    // Direction for the directional derivative.
    d: vec3<f32>,
    // The polynomial's cell in `color_coeffs`.
    cell: u32,
}

struct EvalResult {
    // poly_value(p)
    value: f32,
    // poly_value_dir(p, d): value and derivative along d
    dir_value: f32,
    dir_deriv: f32,
    // poly_value_grad(p): value and gradient
    grad_value: f32,
    grad: vec3<f32>,
    // color_value(cell, p)
    color: f32,
}

struct EvalParams {
    count: u32,
}

@group(1) @binding(10) var<storage, read> eval_points: array<EvalPoint>;
@group(1) @binding(11) var<storage, read_write> eval_results: array<EvalResult>;
@group(1) @binding(12) var<uniform> eval_params: EvalParams;

@compute @workgroup_size(EVAL_WORKGROUP)
fn eval_batch(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= eval_params.count {
        return;
    }
    let q = eval_points[i];
    let v = poly_value(q.base, q.p);
    let vd = poly_value_dir(q.base, q.p, q.d);
    let vg = poly_value_grad(q.base, q.p);
    eval_results[i] = EvalResult(v, vd.x, vd.y, vg.x, vg.yzw, color_value(0u, q.cell, q.p));
}
