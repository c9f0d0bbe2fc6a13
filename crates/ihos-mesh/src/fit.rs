//! Nodal data → the interpolating monomial polynomial in local coordinates, in f64.
//!
//! Every cell of one shape, degree and node set has the same nodes in local coordinates, so
//! the Vandermonde matrix `V[node][monomial]` of the shape's family is factored once
//! ([`Fitter::new`], LU with partial pivoting, `O(N³)` for `N` coefficients) and each cell costs
//! one solve ([`Fitter::fit`], `O(N²)`). Hexahedral nodes given as a lexicographic tensor grid
//! (`x` fastest, as MFEM stores them and as VTK's nodes are after reordering) are detected and
//! solved axis by axis instead, which is cheaper (`3(n+1)⁴` flops per cell instead of
//! `(n+1)⁶`). Wedge nodes given as a triangle node set times a set of `z` values (triangle
//! fastest, as the equispaced lattice is) are solved as a triangle system and a 1D system.
//!
//! **Accuracy.** The interpolant as a function is reproduced to about `1e-11` relative to the
//! values (ihos-mesh's fitting test prints at most 7e-12 for random polynomials of degree up to
//! 10). Its monomial coefficients are as well determined as the node set allows: from
//! equispaced nodes, random degree-`n` polynomials come back with coefficient errors that grow
//! about tenfold per degree (measured by ihos-mesh's fitting test, worst of all shapes:
//! `4e-14` at degree 4, `1.5e-6` at degree 10), the conditioning of monomials at equispaced
//! points, not of the solver. Monomials are bounded by 1 on `[-1,1]³`, so the
//! matrix needs no scaling; its conditioning is that of the node set (equispaced nodes grow
//! worse with degree, Gauss–Lobatto and Gauss–Legendre nodes stay good). Each fit reports its
//! residual so ill-conditioning is visible rather than silent.

use ihos_poly::{Poly, exponents};

use crate::Shape;

/// Errors fitting nodal data.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// The number of nodes differs from the number of coefficients.
    #[error("{shape:?} of degree {degree} needs {expected} nodes, got {got}")]
    NodeCount {
        /// The shape.
        shape: Shape,
        /// The degree.
        degree: u32,
        /// The family's coefficient count.
        expected: usize,
        /// Nodes given.
        got: usize,
    },
    /// The nodes do not determine a unique polynomial (coincident or coplanar nodes).
    #[error("{shape:?} nodes of degree {degree} are not unisolvent (Vandermonde pivot {pivot:e})")]
    Singular {
        /// The shape.
        shape: Shape,
        /// The degree.
        degree: u32,
        /// The smallest pivot seen.
        pivot: f64,
    },
    /// The polynomial could not be formed (unsupported degree, non-finite values).
    #[error(transparent)]
    Poly(#[from] ihos_poly::PolyError),
}

/// A fitted polynomial and how well it interpolates.
#[derive(Clone, Debug)]
pub struct Fit {
    /// The polynomial in local coordinates.
    pub poly: Poly,
    /// `max |p(node) − value|` over the nodes, relative to `max |value|` (or absolute when
    /// all values are zero).
    pub residual: f64,
}

/// A factored Vandermonde system for one shape, degree and node set.
#[derive(Clone, Debug)]
pub struct Fitter {
    shape: Shape,
    degree: u32,
    solver: Solver,
}

/// How the system is solved.
#[derive(Clone, Debug)]
enum Solver {
    /// One LU of the whole `N×N` Vandermonde matrix.
    Dense(Lu, Vec<f64>),
    /// Hexahedral nodes on a lexicographic tensor grid (`x` fastest): one `(n+1)×(n+1)`
    /// Vandermonde LU per axis, applied along each axis in turn (`3(n+1)⁴` flops per cell, and
    /// the conditioning of a 1D system rather than of their product).
    Tensor([Lu; 3], [Vec<f64>; 3]),
    /// Wedge nodes on a triangle node set × a line node set (triangle index fastest): one
    /// triangle Vandermonde LU and one 1D LU.
    Prism {
        /// The `T×T` system of the triangle nodes, `T = (n+1)(n+2)/2`.
        triangle: Lu,
        /// The `(n+1)×(n+1)` system of the `z` nodes.
        line: Lu,
        /// The two Vandermonde matrices themselves (for residuals).
        matrices: [Vec<f64>; 2],
    },
}

/// An LU factorisation with its row permutation.
#[derive(Clone, Debug)]
struct Lu {
    lu: Vec<f64>,
    perm: Vec<usize>,
}

/// The 1D node coordinates per axis when `nodes` form a lexicographic tensor grid.
fn tensor_axes(nodes: &[[f64; 3]], degree: u32) -> Option<[Vec<f64>; 3]> {
    let w = degree as usize + 1;
    let axes = [1, w, w * w].map(|stride| (0..w).map(|i| nodes[i * stride]).collect::<Vec<_>>());
    let coords: [Vec<f64>; 3] = [0, 1, 2].map(|a| axes[a].iter().map(|p| p[a]).collect());
    for (idx, p) in nodes.iter().enumerate() {
        let ijk = [idx % w, (idx / w) % w, idx / (w * w)];
        if (0..3).any(|a| (p[a] - coords[a][ijk[a]]).abs() > 1e-12 * (1.0 + p[a].abs())) {
            return None;
        }
    }
    Some(coords)
}

/// The full monomial Vandermonde matrix `V[node][monomial]` of the shape's family.
fn vandermonde(shape: Shape, degree: u32, nodes: &[[f64; 3]]) -> Vec<f64> {
    let exps: Vec<[u32; 3]> = exponents(shape.family(), degree).collect();
    let mut v = Vec::with_capacity(nodes.len() * exps.len());
    for p in nodes {
        let pw = |x: f64| -> Vec<f64> { (0..=degree as i32).map(|e| x.powi(e)).collect() };
        let (px, py, pz) = (pw(p[0]), pw(p[1]), pw(p[2]));
        v.extend(
            exps.iter()
                .map(|&[i, j, k]| px[i as usize] * py[j as usize] * pz[k as usize]),
        );
    }
    v
}

/// The triangle nodes and the `z` values when wedge `nodes` are the product of a triangle
/// node set (fastest) and a set of `z` values.
fn prism_axes(nodes: &[[f64; 3]], degree: u32) -> Option<(Vec<[f64; 2]>, Vec<f64>)> {
    let w = degree as usize + 1;
    let t = w * (w + 1) / 2;
    let tri: Vec<[f64; 2]> = nodes[..t].iter().map(|p| [p[0], p[1]]).collect();
    let zs: Vec<f64> = (0..w).map(|k| nodes[k * t][2]).collect();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + a.abs());
    nodes
        .iter()
        .enumerate()
        .all(|(idx, p)| {
            let (ti, k) = (idx % t, idx / t);
            close(p[0], tri[ti][0]) && close(p[1], tri[ti][1]) && close(p[2], zs[k])
        })
        .then_some((tri, zs))
}

/// The monomial Vandermonde matrix of triangle nodes: `xⁱyʲ`, `i + j ≤ n`, `j` outer.
fn vandermonde_triangle(tri: &[[f64; 2]], degree: u32) -> Vec<f64> {
    let mono: Vec<(i32, i32)> = (0..=degree as i32)
        .flat_map(|j| (0..=degree as i32 - j).map(move |i| (i, j)))
        .collect();
    tri.iter()
        .flat_map(|p| mono.iter().map(move |&(i, j)| p[0].powi(i) * p[1].powi(j)))
        .collect()
}

/// The 1D monomial Vandermonde matrix of `xs`, degree `xs.len() − 1`.
fn vandermonde_1d(xs: &[f64]) -> Vec<f64> {
    xs.iter()
        .flat_map(|&x| (0..xs.len() as i32).map(move |e| x.powi(e)))
        .collect()
}

impl Fitter {
    /// Factors the Vandermonde matrix of `shape`'s family at `nodes` (local coordinates).
    ///
    /// # Errors
    /// [`FitError::NodeCount`] unless there is one node per coefficient;
    /// [`FitError::Singular`] when the nodes do not determine the polynomial.
    pub fn new(shape: Shape, degree: u32, nodes: &[[f64; 3]]) -> Result<Self, FitError> {
        let family = shape.family();
        if !ihos_poly::is_supported_degree(degree) {
            return Err(ihos_poly::PolyError::UnsupportedDegree { family, degree }.into());
        }
        let n = family.count(degree);
        if nodes.len() != n {
            return Err(FitError::NodeCount {
                shape,
                degree,
                expected: n,
                got: nodes.len(),
            });
        }
        let singular = |pivot| FitError::Singular {
            shape,
            degree,
            pivot,
        };
        let w = degree as usize + 1;
        let tensor = (shape == Shape::Hexahedron)
            .then(|| tensor_axes(nodes, degree))
            .flatten();
        let prism = (shape == Shape::Wedge)
            .then(|| prism_axes(nodes, degree))
            .flatten();
        let solver = if let Some(axes) = tensor {
            let mats = axes.map(|xs| vandermonde_1d(&xs));
            let [x, y, z] = mats.clone().map(|m| lu_factor(m, w));
            Solver::Tensor(
                [
                    x.map_err(singular)?,
                    y.map_err(singular)?,
                    z.map_err(singular)?,
                ],
                mats,
            )
        } else if let Some((tri, zs)) = prism {
            let (vt, vz) = (vandermonde_triangle(&tri, degree), vandermonde_1d(&zs));
            Solver::Prism {
                triangle: lu_factor(vt.clone(), tri.len()).map_err(singular)?,
                line: lu_factor(vz.clone(), w).map_err(singular)?,
                matrices: [vt, vz],
            }
        } else {
            let v = vandermonde(shape, degree, nodes);
            Solver::Dense(lu_factor(v.clone(), n).map_err(singular)?, v)
        };
        Ok(Self {
            shape,
            degree,
            solver,
        })
    }

    /// The shape.
    pub fn shape(&self) -> Shape {
        self.shape
    }

    /// The degree.
    pub fn degree(&self) -> u32 {
        self.degree
    }

    /// The interpolating polynomial of `values` (one per node, in node order).
    ///
    /// # Errors
    /// [`FitError::NodeCount`] when the value count differs from the node count;
    /// [`FitError::Poly`] when a value is not finite.
    pub fn fit(&self, values: &[f64]) -> Result<Fit, FitError> {
        let n = self.shape.family().count(self.degree);
        if values.len() != n {
            return Err(FitError::NodeCount {
                shape: self.shape,
                degree: self.degree,
                expected: n,
                got: values.len(),
            });
        }
        // Solve, then multiply back by the same structured matrix for the residual.
        let w = self.degree as usize + 1;
        let (coeffs, reproduced) = match &self.solver {
            Solver::Dense(lu, v) => {
                let c = lu.solve(values);
                let back = v.chunks_exact(n).map(|row| dot(row, &c)).collect();
                (c, back)
            }
            Solver::Tensor(axes, mats) => {
                // Values and Q(n) coefficients share the lexicographic index i + w(j + w·k).
                let mut c = values.to_vec();
                for (axis, lu) in axes.iter().enumerate() {
                    ihos_poly::tensor::map_lines(&mut c, w, axis, |line, out| {
                        out.copy_from_slice(&lu.solve(line))
                    });
                }
                let mut back = c.clone();
                for (axis, m) in mats.iter().enumerate() {
                    ihos_poly::tensor::map_lines(&mut back, w, axis, |line, out| {
                        matvec(m, line, out)
                    });
                }
                (c, back)
            }
            Solver::Prism {
                triangle,
                line,
                matrices: [vt, vz],
            } => {
                // Values and W(n) coefficients share the index t + T·k (triangle fastest).
                let t = triangle.perm.len();
                let along_z = |data: &mut [f64], f: &dyn Fn(&[f64], &mut [f64])| {
                    let (mut col, mut out) = (vec![0.0; w], vec![0.0; w]);
                    for ti in 0..t {
                        for (k, x) in col.iter_mut().enumerate() {
                            *x = data[ti + t * k];
                        }
                        f(&col, &mut out);
                        for (k, &x) in out.iter().enumerate() {
                            data[ti + t * k] = x;
                        }
                    }
                };
                let mut c = values.to_vec();
                along_z(&mut c, &|col, out| out.copy_from_slice(&line.solve(col)));
                for slab in c.chunks_exact_mut(t) {
                    let x = triangle.solve(slab);
                    slab.copy_from_slice(&x);
                }
                let mut back = c.clone();
                for slab in back.chunks_exact_mut(t) {
                    let x: Vec<f64> = vt.chunks_exact(t).map(|row| dot(row, slab)).collect();
                    slab.copy_from_slice(&x);
                }
                along_z(&mut back, &|col, out| matvec(vz, col, out));
                (c, back)
            }
        };
        let poly = Poly::new(self.shape.family(), self.degree, coeffs)?;
        let scale = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = reproduced
            .iter()
            .zip(values)
            .map(|(r, v)| (r - v).abs())
            .fold(0.0f64, f64::max);
        let residual = if scale > 0.0 { worst / scale } else { worst };
        Ok(Fit { poly, residual })
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `out = M·x` for the row-major square matrix `m`.
fn matvec(m: &[f64], x: &[f64], out: &mut [f64]) {
    for (o, row) in out.iter_mut().zip(m.chunks_exact(x.len())) {
        *o = dot(row, x);
    }
}

/// In-place LU with partial pivoting of the row-major `n×n` matrix `a`; `Err(pivot)` when a
/// pivot is negligible relative to the matrix's largest entry.
fn lu_factor(mut a: Vec<f64>, n: usize) -> Result<Lu, f64> {
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut perm: Vec<usize> = (0..n).collect();
    for col in 0..n {
        let (piv, pmax) = (col..n)
            .map(|r| (r, a[r * n + col].abs()))
            .fold((col, -1.0), |best, x| if x.1 > best.1 { x } else { best });
        if pmax.is_nan() || pmax <= 1e-13 * scale {
            return Err(pmax);
        }
        if piv != col {
            for c in 0..n {
                a.swap(col * n + c, piv * n + c);
            }
            perm.swap(col, piv);
        }
        let d = a[col * n + col];
        for r in col + 1..n {
            let f = a[r * n + col] / d;
            a[r * n + col] = f;
            if f != 0.0 {
                for c in col + 1..n {
                    a[r * n + c] -= f * a[col * n + c];
                }
            }
        }
    }
    Ok(Lu { lu: a, perm })
}

impl Lu {
    /// Solves `A·x = b`.
    fn solve(&self, b: &[f64]) -> Vec<f64> {
        let (lu, n) = (&self.lu, self.perm.len());
        let mut x: Vec<f64> = self.perm.iter().map(|&p| b[p]).collect();
        for r in 0..n {
            let s: f64 = (0..r).map(|c| lu[r * n + c] * x[c]).sum();
            x[r] -= s;
        }
        for r in (0..n).rev() {
            let s: f64 = (r + 1..n).map(|c| lu[r * n + c] * x[c]).sum();
            x[r] = (x[r] - s) / lu[r * n + r];
        }
        x
    }
}

/// Equispaced nodes of `shape` and `degree` in local coordinates, lexicographic (`x` fastest):
/// the nodes of VTK's Lagrange cells, in a different order.
pub fn equispaced_nodes(shape: Shape, degree: u32) -> Vec<[f64; 3]> {
    let h = |i: u32| 2.0 * f64::from(i) / f64::from(degree) - 1.0;
    exponents(shape.family(), degree)
        .map(|[i, j, k]| [h(i), h(j), h(k)])
        .collect()
}

/// `(P_m(x), P_m'(x))`, the Legendre polynomial of degree `m` and its derivative.
fn legendre(m: u32, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    if m == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=m {
        let k = f64::from(k);
        let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    let m = f64::from(m);
    // P_m' = m (x P_m − P_{m−1}) / (x² − 1), away from ±1 (where the nodes never are).
    (p1, m * (x * p1 - p0) / (x * x - 1.0))
}

/// Polishes a root of `f` (given with its derivative) by Newton's method.
fn newton(mut x: f64, f: impl Fn(f64) -> (f64, f64)) -> f64 {
    for _ in 0..100 {
        let (v, d) = f(x);
        let step = v / d;
        x -= step;
        if step.abs() <= 1e-16 * x.abs().max(1.0) {
            break;
        }
    }
    x
}

/// The `n + 1` Gauss–Legendre points on `[0, 1]`, ascending (MFEM's `BasisType::GaussLegendre`).
pub fn gauss_legendre_01(n: u32) -> Vec<f64> {
    let m = n + 1;
    let mut xs: Vec<f64> = (0..m)
        .map(|i| {
            let guess =
                -(std::f64::consts::PI * (f64::from(i) + 0.75) / (f64::from(m) + 0.5)).cos();
            newton(guess, |x| legendre(m, x))
        })
        .collect();
    xs.sort_by(f64::total_cmp);
    xs.into_iter().map(|x| (x + 1.0) / 2.0).collect()
}

/// The `n + 1` Gauss–Lobatto points on `[0, 1]`, ascending (MFEM's `BasisType::GaussLobatto`):
/// the end points and the roots of `P_n'`.
pub fn gauss_lobatto_01(n: u32) -> Vec<f64> {
    let mut xs = vec![-1.0];
    for i in 1..n {
        let guess = -(std::f64::consts::PI * f64::from(i) / f64::from(n)).cos();
        // Roots of P_n': Newton on P_n' with P_n'' = (2x P_n' − n(n+1) P_n) / (1 − x²).
        let nn = f64::from(n);
        xs.push(newton(guess, |x| {
            let (p, dp) = legendre(n, x);
            (dp, (2.0 * x * dp - nn * (nn + 1.0) * p) / (1.0 - x * x))
        }));
    }
    xs.push(1.0);
    xs.sort_by(f64::total_cmp);
    xs.into_iter().map(|x| (x + 1.0) / 2.0).collect()
}

/// Hexahedral nodes on the tensor grid of the 1D points `pts01` (in `[0, 1]`), lexicographic
/// (`x` fastest), in local coordinates.
pub fn tensor_nodes(pts01: &[f64]) -> Vec<[f64; 3]> {
    let l: Vec<f64> = pts01.iter().map(|p| 2.0 * p - 1.0).collect();
    let mut out = Vec::with_capacity(l.len().pow(3));
    for &z in &l {
        for &y in &l {
            for &x in &l {
                out.push([x, y, z]);
            }
        }
    }
    out
}

/// MFEM's nodes of its `L2` tetrahedra and prisms, in local coordinates and MFEM's order, from
/// the 1D points `op` (`n + 1` of them, in `[0, 1]`): simplex node `(i, j, k)` sits at
/// `(op[i], op[j], op[k]) / (op[i] + op[j] + op[k] + op[n−i−j−k])` (`k` slowest, `i` fastest);
/// a prism node is the triangle node `(op[i], op[j]) / (op[i] + op[j] + op[n−i−j])` at height
/// `op[k]`.
///
/// # Panics
/// For hexahedra (their nodes are [`tensor_nodes`]).
pub fn mfem_simplex_nodes(shape: Shape, op: &[f64]) -> Vec<[f64; 3]> {
    let n = op.len() - 1;
    let local = |x: f64| 2.0 * x - 1.0;
    let mut out = Vec::new();
    for k in 0..=n {
        let j_max = if shape == Shape::Tetrahedron {
            n - k
        } else {
            n
        };
        for j in 0..=j_max {
            for i in 0..=j_max - j {
                out.push(match shape {
                    Shape::Tetrahedron => {
                        let w = op[i] + op[j] + op[k] + op[n - i - j - k];
                        [op[i] / w, op[j] / w, op[k] / w].map(local)
                    }
                    Shape::Wedge => {
                        let w = op[i] + op[j] + op[n - i - j];
                        [local(op[i] / w), local(op[j] / w), local(op[k])]
                    }
                    Shape::Hexahedron => panic!("hexahedral nodes are tensor_nodes"),
                });
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_points_are_the_known_ones() {
        let gl = gauss_legendre_01(1);
        let h = 0.5 / 3f64.sqrt();
        assert!((gl[0] - (0.5 - h)).abs() < 1e-15 && (gl[1] - (0.5 + h)).abs() < 1e-15);
        let gll = gauss_lobatto_01(4);
        let r = (3.0f64 / 7.0).sqrt() / 2.0;
        for (g, w) in gll.iter().zip([0.0, 0.5 - r, 0.5, 0.5 + r, 1.0]) {
            assert!((g - w).abs() < 1e-15, "{gll:?}");
        }
        for n in 1..=10 {
            // Symmetric and strictly increasing.
            for pts in [gauss_legendre_01(n), gauss_lobatto_01(n)] {
                assert_eq!(pts.len(), n as usize + 1);
                assert!(pts.windows(2).all(|w| w[0] < w[1]));
                for (a, b) in pts.iter().zip(pts.iter().rev()) {
                    assert!((a + b - 1.0).abs() < 1e-14);
                }
            }
        }
    }
}
