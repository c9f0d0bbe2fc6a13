// Second fields that colour surfaces (ihos-gpu's `GpuColorFields`), per chunk in one buffer of
// u32: the chunk's cell count n; then per field f and cell c of the chunk (CellData order), at
// 1 + f·n + c, the index of its block; each block its degree, then its monomial coefficients
// (f32 bits, the order of ihos-family) of the field's colour-map position
// x = (v − lo) · scale (ihos_core::shade::colormap_scale), in the cell's local coordinates — of
// any degree, whatever the data's. Read only where the pipeline colours by a field (COLORED);
// others bind one unread value.
@group(0) @binding(3) var<storage, read> color_coeffs: array<u32>;

// Whether phase 2 evaluates the colour field at its hits: set by the pipeline (ihos-gpu's
// `Stage::Phase2`), true only for frames with a surface coloured by a field.
override COLORED: bool = false;

// The colour-map position of field `field` in chunk cell `cell` at local point p: the
// monomials summed row by row (each row of x powers by Horner), rows and slabs by ascending
// powers of y and z, as the family (POLY_FAMILY: P 0, Q 1, W 2) lays them out.
fn color_value(field: u32, cell: u32, p: vec3<f32>) -> f32 {
    var at = color_coeffs[1u + field * color_coeffs[0] + cell];
    let n = color_coeffs[at];
    at += 1u;
    var sum = 0.0;
    var zk = 1.0;
    for (var k = 0u; k <= n; k++) {
        var slab = 0.0;
        var yj = 1.0;
        var j_max = n;
        if POLY_FAMILY == 0u {
            j_max = n - k;
        }
        for (var j = 0u; j <= j_max; j++) {
            var i_max = n;
            if POLY_FAMILY == 0u {
                i_max = n - j - k;
            } else if POLY_FAMILY == 2u {
                i_max = n - j;
            }
            var row = bitcast<f32>(color_coeffs[at + i_max]);
            for (var i = i_max; i > 0u; i--) {
                row = row * p.x + bitcast<f32>(color_coeffs[at + i - 1u]);
            }
            at += i_max + 1u;
            slab += row * yj;
            yj *= p.y;
        }
        sum += slab * zk;
        zk *= p.z;
    }
    return sum;
}
