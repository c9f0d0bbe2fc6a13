//! Affine maps `y = A·x + b` in 3D, in f64.

use crate::Shape;

/// The affine map `y = A·x + b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Affine {
    /// The linear part, row-major: `y_r = Σ_c a[r][c]·x_c + b_r`.
    pub a: [[f64; 3]; 3],
    /// The translation.
    pub b: [f64; 3],
}

impl Affine {
    /// The identity map.
    pub const IDENTITY: Affine = Affine {
        a: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        b: [0.0; 3],
    };

    /// `A·x + b`.
    #[inline]
    pub fn apply(&self, x: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|r| self.linear(x)[r] + self.b[r])
    }

    /// `A·x` (for directions).
    #[inline]
    pub fn linear(&self, x: [f64; 3]) -> [f64; 3] {
        self.a
            .map(|row| row[0] * x[0] + row[1] * x[1] + row[2] * x[2])
    }

    /// `det A`.
    pub fn det(&self) -> f64 {
        let a = &self.a;
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    }

    /// The inverse map, or `None` when `A` is singular relative to its own scale
    /// (`|det A| ≤ 1e-14·‖A‖³`, a degenerate cell).
    pub fn inverse(&self) -> Option<Affine> {
        let a = &self.a;
        let det = self.det();
        let norm = a.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
        if !det.is_finite() || det.abs() <= 1e-14 * norm.powi(3) {
            return None;
        }
        // Adjugate / det.
        let cof = |r0: usize, r1: usize, c0: usize, c1: usize| {
            a[r0][c0] * a[r1][c1] - a[r0][c1] * a[r1][c0]
        };
        let inv = [
            [cof(1, 2, 1, 2), -cof(0, 2, 1, 2), cof(0, 1, 1, 2)],
            [-cof(1, 2, 0, 2), cof(0, 2, 0, 2), -cof(0, 1, 0, 2)],
            [cof(1, 2, 0, 1), -cof(0, 2, 0, 1), cof(0, 1, 0, 1)],
        ]
        .map(|row| row.map(|x| x / det));
        let m = Affine {
            a: inv,
            b: [0.0; 3],
        };
        let mb = m.linear(self.b);
        Some(Affine {
            a: inv,
            b: mb.map(|x| -x),
        })
    }

    /// `self ∘ other`: first `other`, then `self`.
    pub fn compose(&self, other: &Affine) -> Affine {
        let a = [0, 1, 2]
            .map(|r| [0, 1, 2].map(|c| (0..3).map(|k| self.a[r][k] * other.a[k][c]).sum()));
        Affine {
            a,
            b: self.apply(other.b),
        }
    }

    /// The map from the shape's local coordinates to world coordinates that takes the reference
    /// vertices to `world` (in VTK's vertex order), fitted from vertex 0 and the three
    /// [`Shape::axis_vertices`], and the largest distance by which any vertex misses it,
    /// relative to the largest distance between two vertices (zero for an exactly affine
    /// cell).
    ///
    /// # Panics
    /// When `world` does not hold one point per vertex of the shape.
    pub fn local_to_world(shape: Shape, world: &[[f64; 3]]) -> (Affine, f64) {
        assert_eq!(
            world.len(),
            shape.vertices().len(),
            "one world point per vertex"
        );
        let w0 = world[0];
        let cols = shape
            .axis_vertices()
            .map(|v| [0, 1, 2].map(|r| (world[v][r] - w0[r]) / 2.0));
        let a = [0, 1, 2].map(|r| [cols[0][r], cols[1][r], cols[2][r]]);
        // Vertex 0 is local (−1,−1,−1): b = w0 + A·(1,1,1).
        let b = [0, 1, 2].map(|r| w0[r] + a[r][0] + a[r][1] + a[r][2]);
        let map = Affine { a, b };
        let diameter = diameter(world);
        let deviation = shape
            .vertices()
            .iter()
            .zip(world)
            .map(|(&l, w)| dist(map.apply(l), *w))
            .fold(0.0, f64::max);
        (map, deviation / diameter)
    }
}

impl Affine {
    /// The least-squares affine map taking each `local[i]` to `world[i]` (at least four points,
    /// not coplanar), or `None` when the points do not determine one.
    pub fn least_squares(local: &[[f64; 3]], world: &[[f64; 3]]) -> Option<Affine> {
        // Normal equations M·[a_r | b_r] = rhs_r with M = Σ [l,1][l,1]ᵀ (4×4), per row r.
        let mut m = [[0.0; 4]; 4];
        let mut rhs = [[0.0; 4]; 3];
        for (l, w) in local.iter().zip(world) {
            let x = [l[0], l[1], l[2], 1.0];
            for i in 0..4 {
                for j in 0..4 {
                    m[i][j] += x[i] * x[j];
                }
                for r in 0..3 {
                    rhs[r][i] += x[i] * w[r];
                }
            }
        }
        // Gaussian elimination with partial pivoting on [M | rhsᵀ].
        let mut aug = [[0.0; 7]; 4];
        for i in 0..4 {
            aug[i][..4].copy_from_slice(&m[i]);
            for r in 0..3 {
                aug[i][4 + r] = rhs[r][i];
            }
        }
        let scale = m.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
        for col in 0..4 {
            let piv = (col..4).max_by(|&a, &b| aug[a][col].abs().total_cmp(&aug[b][col].abs()))?;
            if aug[piv][col].abs() <= 1e-12 * scale {
                return None;
            }
            aug.swap(col, piv);
            for r in 0..4 {
                if r != col {
                    let f = aug[r][col] / aug[col][col];
                    let pivot_row = aug[col];
                    for (x, p) in aug[r].iter_mut().zip(pivot_row).skip(col) {
                        *x -= f * p;
                    }
                }
            }
        }
        let sol = |i: usize, r: usize| aug[i][4 + r] / aug[i][i];
        Some(Affine {
            a: [0, 1, 2].map(|r| [sol(0, r), sol(1, r), sol(2, r)]),
            b: [0, 1, 2].map(|r| sol(3, r)),
        })
    }
}

/// The largest distance between two of `points`.
pub fn diameter(points: &[[f64; 3]]) -> f64 {
    points
        .iter()
        .flat_map(|p| points.iter().map(move |q| dist(*p, *q)))
        .fold(0.0, f64::max)
}

/// Euclidean distance.
pub fn dist(p: [f64; 3], q: [f64; 3]) -> f64 {
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_and_vertex_fit_round_trip() {
        // Rotation, reflection, shear, scale and translation together.
        let m = Affine {
            a: [[0.0, -2.0, 0.3], [1.5, 0.0, 0.0], [0.2, 0.1, -0.7]],
            b: [3.0, -1.0, 10.0],
        };
        assert!(m.det() != 0.0);
        let inv = m.inverse().unwrap();
        let id = inv.compose(&m);
        for r in 0..3 {
            for c in 0..3 {
                assert!((id.a[r][c] - Affine::IDENTITY.a[r][c]).abs() < 1e-14);
            }
            assert!(id.b[r].abs() < 1e-13);
        }
        for shape in Shape::ALL {
            let world: Vec<_> = shape.vertices().iter().map(|&v| m.apply(v)).collect();
            let (fit, dev) = Affine::local_to_world(shape, &world);
            assert!(dev < 1e-13, "{shape:?}: {dev}");
            assert!((fit.a[0][1] - m.a[0][1]).abs() < 1e-14 && (fit.b[2] - m.b[2]).abs() < 1e-13);
        }
        let flat = Affine {
            a: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]],
            b: [0.0; 3],
        };
        assert!(flat.inverse().is_none());
    }
}
