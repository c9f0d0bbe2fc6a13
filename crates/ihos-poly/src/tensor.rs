//! Axis-wise operations on dense `w×w×w` tensors stored `i + w·(j + w·k)` (`x` fastest), the
//! layout of tensor-product coefficients and of lexicographic nodal values.

/// Replaces every line of `data` along `axis` (0 = `x`, 1 = `y`, 2 = `z`) by `f(line, out)`'s
/// output `out` (both of length `w`).
///
/// # Panics
/// When `data.len() != w³` or `axis > 2`.
pub fn map_lines(data: &mut [f64], w: usize, axis: usize, mut f: impl FnMut(&[f64], &mut [f64])) {
    assert_eq!(data.len(), w * w * w, "tensor of side {w}");
    assert!(axis < 3, "axis {axis}");
    let stride = w.pow(axis as u32);
    let (mut line, mut out) = (vec![0.0; w], vec![0.0; w]);
    for start in 0..data.len() {
        if !(start / stride).is_multiple_of(w) {
            continue; // not the first element of a line along this axis
        }
        for (l, v) in line.iter_mut().enumerate() {
            *v = data[start + l * stride];
        }
        f(&line, &mut out);
        for (l, &v) in out.iter().enumerate() {
            data[start + l * stride] = v;
        }
    }
}
