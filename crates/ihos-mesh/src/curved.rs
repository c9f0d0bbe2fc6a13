//! Curved cells: the geometry as a polynomial map `x(ξ)` from the reference element to world
//! coordinates, one polynomial per world coordinate, of the cell's own family (`P` for
//! tetrahedra, `Q` for hexahedra, `W` for wedges) at the mesh's geometry order. The affine map
//! is its degree-1 case; a cell keeps a [`CurvedMap`] only when its nodes are not affine.
//!
//! What it gives: points and Jacobians (`J[a][b] = ∂x_a/∂ξ_b`, by the generated evaluators),
//! the inverse map by damped Newton ([`CurvedMap::invert`]), a rigorous world bounding box
//! from each coordinate's Bernstein control points ([`CurvedMap::bounds`]) and the sign of
//! `det J` over the element ([`CurvedMap::jacobian_sign`]), which tells a valid cell from an
//! inverted or degenerate one.

use ihos_poly::{Family, Poly};

use crate::vec3::{norm, sub};
use crate::{Affine, Shape};

/// A cell's geometry as a reader builds it: affine, or curved.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// An affine map local → world.
    Affine(Affine),
    /// A polynomial map.
    Curved(CurvedMap),
}

/// A cell's geometry `x(ξ)`: three polynomials of one family and degree (the geometry order).
#[derive(Clone, Debug)]
pub struct CurvedMap {
    coords: [Poly; 3],
    /// [`CurvedMap::bounds`], computed once.
    bounds: [[f64; 3]; 2],
    /// [`CurvedMap::validate`]'s answer, found once (a reader checks a map where it builds
    /// it, the cell made of it again).
    valid: std::sync::OnceLock<Result<(), String>>,
}

impl PartialEq for CurvedMap {
    /// Equal coordinate polynomials.
    fn eq(&self, other: &Self) -> bool {
        self.coords == other.coords
    }
}

/// The sign of `det J` over a cell's reference element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JacobianSign {
    /// Positive everywhere (proved by a Bernstein bound, or by subdivision of one).
    Positive,
    /// Negative everywhere (a mirrored but valid cell).
    Negative,
    /// Zero or of both signs: the cell is inverted or degenerate. `at` is a point of the
    /// reference element where `det J` has the sign opposite to the majority or vanishes.
    ChangesSign {
        /// Where, in local coordinates.
        at: [f64; 3],
    },
    /// The Bernstein bound could not decide (its degree above the evaluators' 10, or a
    /// prism or tetrahedron whose bound straddles zero); the sign was the same at every point
    /// of a lattice of the element (`positive` says which).
    Sampled {
        /// The sign seen.
        positive: bool,
    },
}

impl CurvedMap {
    /// The map of three coordinate polynomials; `None` unless they share one family and
    /// degree.
    pub fn new(coords: [Poly; 3]) -> Option<Self> {
        let (f, n) = (coords[0].family(), coords[0].degree());
        if !coords.iter().all(|c| c.family() == f && c.degree() == n) {
            return None;
        }
        let r = coords.each_ref().map(ihos_poly::element_range);
        let bounds = [[r[0][0], r[1][0], r[2][0]], [r[0][1], r[1][1], r[2][1]]];
        Some(Self {
            coords,
            bounds,
            valid: std::sync::OnceLock::new(),
        })
    }

    /// The geometry order (the polynomials' degree).
    pub fn order(&self) -> u32 {
        self.coords[0].degree()
    }

    /// The family of the coordinate polynomials.
    pub fn family(&self) -> Family {
        self.coords[0].family()
    }

    /// The coordinate polynomials `x, y, z` of `ξ`.
    pub fn coords(&self) -> &[Poly; 3] {
        &self.coords
    }

    /// `x(ξ)`.
    pub fn apply(&self, xi: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|a| self.coords[a].value(xi))
    }

    /// `x(ξ)` and the Jacobian `J[a][b] = ∂x_a/∂ξ_b`.
    pub fn jacobian(&self, xi: [f64; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
        let mut x = [0.0; 3];
        let mut j = [[0.0; 3]; 3];
        for a in 0..3 {
            (x[a], j[a]) = self.coords[a].value_grad(xi);
        }
        (x, j)
    }

    /// The world bounding box `[min, max]` of the cell: each coordinate's rigorous range over
    /// the reference element ([`ihos_poly::element_range`], from its Bernstein control points).
    pub fn bounds(&self) -> [[f64; 3]; 2] {
        self.bounds
    }

    /// The local point `ξ` with `x(ξ) = world`, by Newton's method from `start` with the step
    /// halved while it does not reduce the residual; `None` when it does not converge to
    /// within `1e-10` of the cell's size (a point far outside the cell, where the map need not
    /// be invertible) or leaves `[-3, 3]³`. Inside a valid cell it converges quadratically
    /// from any start in the element.
    pub fn invert(&self, world: [f64; 3], start: [f64; 3]) -> Option<[f64; 3]> {
        let [lo, hi] = self.bounds();
        let size = crate::affine::dist(lo, hi).max(f64::MIN_POSITIVE);
        let mut xi = start;
        let (x, mut j) = self.jacobian(xi);
        let mut r = sub(x, world);
        let mut rn = norm(r);
        for _ in 0..64 {
            if rn <= 1e-14 * size {
                break;
            }
            let step = solve3(&j, r)?;
            let mut lambda = 1.0;
            let accepted = loop {
                let cand = [0, 1, 2].map(|a| xi[a] - lambda * step[a]);
                if cand.iter().all(|c| c.abs() <= 3.0) {
                    let (x, jc) = self.jacobian(cand);
                    let rc = sub(x, world);
                    if norm(rc) < rn {
                        break Some((cand, jc, rc));
                    }
                }
                lambda *= 0.5;
                if lambda < 1e-8 {
                    break None;
                }
            };
            let Some((cand, jc, rc)) = accepted else {
                break;
            };
            let moved = norm(sub(cand, xi));
            (xi, j, r, rn) = (cand, jc, rc, norm(rc));
            if moved <= 1e-15 {
                break;
            }
        }
        let _ = r;
        (rn <= 1e-10 * size).then_some(xi)
    }

    /// The sign of `det J` over the reference element of `shape`. `det J` is a polynomial in
    /// `ξ`; where its degree fits the evaluators (≤ 10: geometry order ≤ 3 on hexahedra and
    /// wedges, ≤ 4 on tetrahedra) its Bernstein range over the element decides, refined by
    /// subdividing the box on hexahedra. Otherwise `det J` is evaluated on a lattice of the
    /// element: a vanishing or opposite sign there is a [`JacobianSign::ChangesSign`], a
    /// consistent sign a [`JacobianSign::Sampled`].
    pub fn jacobian_sign(&self, shape: Shape) -> JacobianSign {
        let [lo, hi] = self.bounds();
        let scale = (0..3).map(|a| hi[a] - lo[a]).fold(0.0, f64::max) / 2.0;
        // |det J| below this (relative to the cell's size cubed) counts as vanishing.
        let tiny = 1e-12 * scale.powi(3);
        if let Some(det) = self.det_poly() {
            let [a, b] = ihos_poly::element_range(&det);
            if a > tiny {
                return JacobianSign::Positive;
            }
            if b < -tiny {
                return JacobianSign::Negative;
            }
            if shape == Shape::Hexahedron {
                if let Some(sign) = subdivided_sign(&det.bernstein_box(), tiny, 6) {
                    return sign;
                }
            }
        }
        let det_at = |p: [f64; 3]| {
            let (_, j) = self.jacobian(p);
            det3(&j)
        };
        let m = 4 * self.order() + 2;
        let mut seen = None;
        for p in lattice(shape, m) {
            let d = det_at(p);
            if d.abs() <= tiny {
                return JacobianSign::ChangesSign { at: p };
            }
            match seen {
                None => seen = Some(d > 0.0),
                Some(s) if s != (d > 0.0) => return JacobianSign::ChangesSign { at: p },
                Some(_) => {}
            }
        }
        JacobianSign::Sampled {
            positive: seen.unwrap_or(true),
        }
    }

    /// `Ok` unless `det J` vanishes or changes sign in the reference element of `shape`
    /// (the shape of the map's family; [`CurvedMap::jacobian_sign`]); the error names the
    /// order and the local point. Found once per map.
    ///
    /// # Errors
    /// The message for an inverted or degenerate cell.
    pub fn validate(&self, shape: Shape) -> Result<(), String> {
        self.valid
            .get_or_init(|| match self.jacobian_sign(shape) {
                JacobianSign::ChangesSign { at } => Err(format!(
                    "inverted or degenerate curved cell: det J of its order-{} geometry vanishes or changes sign (at local {at:.3?})",
                    self.order()
                )),
                _ => Ok(()),
            })
            .clone()
    }

    /// `det J` as a polynomial of the family, when its degree is at most 10.
    fn det_poly(&self) -> Option<Poly> {
        let d: Vec<[Dense; 3]> = self
            .coords
            .iter()
            .map(|c| {
                let p = Dense::from_poly(c);
                [p.derivative(0), p.derivative(1), p.derivative(2)]
            })
            .collect();
        let j = |a: usize, b: usize| &d[a][b];
        let minor = |r1: usize, r2: usize, c1: usize, c2: usize| {
            j(r1, c1)
                .mul(j(r2, c2))
                .add(&j(r1, c2).mul(j(r2, c1)), -1.0)
        };
        let det = j(0, 0)
            .mul(&minor(1, 2, 1, 2))
            .add(&j(0, 1).mul(&minor(1, 2, 0, 2)), -1.0)
            .add(&j(0, 2).mul(&minor(1, 2, 0, 1)), 1.0);
        det.to_poly(self.family())
    }
}

/// The sign of a Bernstein box's polynomial over it, splitting the longest-undecided box in
/// halves along each axis in turn, to `depth` levels; `None` when undecided.
fn subdivided_sign(b: &ihos_poly::BernsteinBox, tiny: f64, depth: u32) -> Option<JacobianSign> {
    let [lo, hi] = b.range();
    if lo > tiny {
        return Some(JacobianSign::Positive);
    }
    if hi < -tiny {
        return Some(JacobianSign::Negative);
    }
    if depth == 0 {
        return None;
    }
    let axis = (depth % 3) as usize;
    let [l, r] = b.split(axis);
    match (
        subdivided_sign(&l, tiny, depth - 1)?,
        subdivided_sign(&r, tiny, depth - 1)?,
    ) {
        (JacobianSign::Positive, JacobianSign::Positive) => Some(JacobianSign::Positive),
        (JacobianSign::Negative, JacobianSign::Negative) => Some(JacobianSign::Negative),
        _ => None,
    }
}

/// The points of a lattice of `m + 1` points per edge that lie in the reference element.
fn lattice(shape: Shape, m: u32) -> impl Iterator<Item = [f64; 3]> {
    let t = move |i: u32| -1.0 + 2.0 * f64::from(i) / f64::from(m);
    (0..=m)
        .flat_map(move |k| (0..=m).flat_map(move |j| (0..=m).map(move |i| [t(i), t(j), t(k)])))
        .filter(move |&p| shape.contains(p, 1e-12))
}

/// `det` of a 3×3 matrix.
pub fn det3(j: &[[f64; 3]; 3]) -> f64 {
    j[0][0] * (j[1][1] * j[2][2] - j[1][2] * j[2][1])
        - j[0][1] * (j[1][0] * j[2][2] - j[1][2] * j[2][0])
        + j[0][2] * (j[1][0] * j[2][1] - j[1][1] * j[2][0])
}

/// The solution `s` of `J·s = r` (Cramer's rule), `None` when `J` is singular.
pub fn solve3(j: &[[f64; 3]; 3], r: [f64; 3]) -> Option<[f64; 3]> {
    let d = det3(j);
    if !d.is_normal() {
        return None;
    }
    let with = |col: usize| {
        let mut m = *j;
        for (row, v) in m.iter_mut().zip(r) {
            row[col] = v;
        }
        det3(&m) / d
    };
    let s = [with(0), with(1), with(2)];
    s.iter().all(|v| v.is_finite()).then_some(s)
}

/// A polynomial as a dense array of monomial coefficients, `c[i + w·(j + w·k)]` for
/// `xⁱyʲzᵏ`, exponents below `w` on every axis: what products and derivatives of the
/// geometry's polynomials are computed in.
#[derive(Clone, Debug)]
struct Dense {
    w: usize,
    c: Vec<f64>,
}

impl Dense {
    fn from_poly(p: &Poly) -> Self {
        let w = p.degree() as usize + 1;
        let mut c = vec![0.0; w * w * w];
        for (e, &v) in ihos_poly::exponents(p.family(), p.degree()).zip(p.coeffs()) {
            c[e[0] as usize + w * (e[1] as usize + w * e[2] as usize)] = v;
        }
        Self { w, c }
    }

    fn exps(w: usize) -> impl Iterator<Item = (usize, [usize; 3])> {
        (0..w * w * w).map(move |n| (n, [n % w, (n / w) % w, n / (w * w)]))
    }

    fn derivative(&self, axis: usize) -> Self {
        let w = self.w;
        let mut c = vec![0.0; w * w * w];
        for (n, e) in Self::exps(w) {
            if e[axis] > 0 {
                let mut f = e;
                f[axis] -= 1;
                c[f[0] + w * (f[1] + w * f[2])] += e[axis] as f64 * self.c[n];
            }
        }
        Self { w, c }
    }

    fn mul(&self, other: &Self) -> Self {
        let w = self.w + other.w - 1;
        let mut c = vec![0.0; w * w * w];
        for (n, a) in Self::exps(self.w) {
            if self.c[n] == 0.0 {
                continue;
            }
            for (m, b) in Self::exps(other.w) {
                let e = [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
                c[e[0] + w * (e[1] + w * e[2])] += self.c[n] * other.c[m];
            }
        }
        Self { w, c }
    }

    /// `self + s·other`.
    fn add(&self, other: &Self, s: f64) -> Self {
        let w = self.w.max(other.w);
        let mut c = vec![0.0; w * w * w];
        for (src, k) in [(self, 1.0), (other, s)] {
            for (n, e) in Self::exps(src.w) {
                c[e[0] + w * (e[1] + w * e[2])] += k * src.c[n];
            }
        }
        Self { w, c }
    }

    /// The polynomial of `family` of the least degree holding every non-zero coefficient,
    /// when that degree is at most 10.
    fn to_poly(&self, family: Family) -> Option<Poly> {
        let nonzero: Vec<[u32; 3]> = Self::exps(self.w)
            .filter(|&(n, _)| self.c[n] != 0.0)
            .map(|(_, e)| e.map(|x| x as u32))
            .collect();
        let degree = (1..=10).find(|&n| nonzero.iter().all(|&e| family.contains(n, e)))?;
        let w = self.w;
        Poly::from_fn(family, degree, |e| {
            let e = e.map(|x| x as usize);
            if e.iter().all(|&x| x < w) {
                self.c[e[0] + w * (e[1] + w * e[2])]
            } else {
                0.0
            }
        })
        .ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The map whose coordinate `a` has the coefficient `f(e, a)` of the monomial `e`.
    fn map(family: Family, n: u32, f: impl Fn([u32; 3], usize) -> f64) -> CurvedMap {
        CurvedMap::new([0, 1, 2].map(|a| Poly::from_fn(family, n, |e| f(e, a)).unwrap())).unwrap()
    }

    /// x = ξ + ε·(ξ_y², ξ_z², ξ_x²)·(quadratic bend): a mildly curved hexahedron.
    fn bent(eps: f64) -> CurvedMap {
        map(Family::Q, 2, |e, a| {
            let unit = [[1, 0, 0], [0, 1, 0], [0, 0, 1]][a];
            let sq = [[0, 2, 0], [0, 0, 2], [2, 0, 0]][a];
            if e == unit {
                1.0
            } else if e == sq {
                eps
            } else {
                0.0
            }
        })
    }

    #[test]
    fn newton_inverts_a_curved_map_to_rounding() {
        let m = bent(0.3);
        let mut rng = 7u64;
        let mut next = || {
            rng = rng
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (rng >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..200 {
            let xi = [next(), next(), next()];
            let got = m.invert(m.apply(xi), [0.0; 3]).expect("converges inside");
            assert!(norm(sub(got, xi)) < 1e-12, "{xi:?} → {got:?}");
        }
    }

    #[test]
    fn the_bounds_hold_every_point_and_are_tight_at_corners() {
        let m = bent(0.3);
        let [lo, hi] = m.bounds();
        for p in lattice(Shape::Hexahedron, 10) {
            let x = m.apply(p);
            assert!((0..3).all(|a| lo[a] - 1e-12 <= x[a] && x[a] <= hi[a] + 1e-12));
        }
        // x = ξ_x + 0.3 ξ_y² reaches 1.3 at a corner, where the bound is attained; its
        // minimum −1 lies inside an edge, which the hull widens to −1.3.
        assert!(
            (hi[0] - 1.3).abs() < 1e-12 && (lo[0] + 1.3).abs() < 1e-12,
            "{lo:?} {hi:?}"
        );
    }

    #[test]
    fn det_j_tells_valid_from_inverted_cells() {
        assert_eq!(
            bent(0.3).jacobian_sign(Shape::Hexahedron),
            JacobianSign::Positive
        );
        // x = ξ + ε(ξ_y², ξ_z², ξ_x²) has det J = 1 + 8ε³ ξ_x ξ_y ξ_z: positive for
        // ε = 0.3, of both signs for ε = 0.6 (8ε³ > 1).
        assert!(matches!(
            bent(0.6).jacobian_sign(Shape::Hexahedron),
            JacobianSign::ChangesSign { .. }
        ));
        // Mirrored: x ↦ −x keeps the cell valid with a negative determinant.
        let mirrored = map(Family::Q, 1, |e, a| match (a, e) {
            (0, [1, 0, 0]) => -1.0,
            (1, [0, 1, 0]) | (2, [0, 0, 1]) => 1.0,
            _ => 0.0,
        });
        assert_eq!(
            mirrored.jacobian_sign(Shape::Hexahedron),
            JacobianSign::Negative
        );
        // A tetrahedron of order 2 folded over itself: x = ξ_x + ξ_x² has ∂x/∂ξ_x = 1 + 2ξ_x,
        // negative at the vertex ξ_x = −1; its bound straddles zero and the lattice decides.
        let folded = map(Family::P, 2, |e, a| match (a, e) {
            (0, [1, 0, 0] | [2, 0, 0]) | (1, [0, 1, 0]) | (2, [0, 0, 1]) => 1.0,
            _ => 0.0,
        });
        assert!(matches!(
            folded.jacobian_sign(Shape::Tetrahedron),
            JacobianSign::ChangesSign { .. }
        ));
    }

    #[test]
    fn the_determinant_polynomial_is_the_determinant() {
        let m = bent(0.45);
        let det = m.det_poly().expect("degree 5 on a Q2 map");
        for p in lattice(Shape::Hexahedron, 6) {
            let (_, j) = m.jacobian(p);
            assert!((det.value(p) - det3(&j)).abs() < 1e-13, "{p:?}");
        }
    }
}
