// The coefficient buffer shared by every cell of one (family, degree): f32 monomial
// coefficients in local coordinates, in the order of ihos-family (z slowest, x fastest), each
// cell's block starting at its base index. Evaluators read coeffs[base + K] with constant K.
@group(0) @binding(0) var<storage, read> coeffs: array<f32>;
