//! The pure rules both backends follow, beside the shared [`crate::constants`]. The WGSL
//! shaders (`shaders/common/`) implement the same rules with the same constants; the GPU
//! backend's tests pin the two together.

use ihos_mesh::vec3::{cross, normalize};
use ihos_poly::Basis;

use crate::constants::{INTEGRATION_GAIN, TANGENT_HELPER_SWITCH};

/// Two unit vectors spanning the plane orthogonal to the unit normal `n`: the tangent frame of
/// a sample's quad.
#[inline]
pub fn tangent_frame(n: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let helper = if n[0].abs() < TANGENT_HELPER_SWITCH {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let t1 = normalize(cross(n, helper));
    (t1, cross(n, t1))
}

/// The fraction of a full Newton step each of phase 1's `n_i` integration steps takes.
#[inline]
pub fn integration_damping(n_i: u32) -> f64 {
    INTEGRATION_GAIN / f64::from(n_i.max(1))
}

/// A sample's quad half-size in world units: `s_q` seed spacings, the local spacing scaled by
/// the cell's mean linear size `scale` (`cbrt|det(local → world)|`).
#[inline]
pub fn quad_half_size(s_q: f64, local_spacing: f64, scale: f64) -> f64 {
    s_q * local_spacing * scale
}

/// An absolute field tolerance from one relative to the field's range (`ε1`, `ε2`).
#[inline]
pub fn field_tolerance(eps: f64, range: [f64; 2]) -> f64 {
    eps * (range[1] - range[0]).abs().max(f64::MIN_POSITIVE)
}

/// How well one cell's polynomial survives rounding, in each basis (see
/// [`ihos_poly::chebyshev::conditioning`]). `κ·u` estimates how far, as a fraction of the
/// cell, an evaluation with unit roundoff `u` can move the surface: the rigorous bound is
/// `κ·m·u` (`m` the total degree), and on the built-in `dg-flow` the device's measured f32
/// errors are 0.1–0.5 `κ·u` in both bases.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conditioning {
    /// `κ` of the monomial form (what the readers produce and the CPU backend evaluates).
    pub monomial: f64,
    /// `κ` of the Chebyshev form.
    pub chebyshev: f64,
}

/// The monomial conditioning above which an `f32` backend considers the Chebyshev basis. At
/// `κ = 16` the f32 Horner error is still about `1e-6` of the cell; the suite's cancellation
/// cases (`docs/hard-cases.md`) have monomial `κ` of 10³ to 10⁸ and Chebyshev `κ` near 1.
pub const F32_MONOMIAL_LIMIT: f64 = 16.0;

/// How much better conditioned the Chebyshev form must be before an `f32` backend uses it:
/// Clenshaw's recurrence rounds about twice as much as Horner's at equal `κ` (measured on the
/// device on `dg-flow`'s cells), and costs up to twice the operations.
pub const CHEBYSHEV_GAIN: f64 = 2.0;

/// The basis an `f32` backend evaluates a cell of this conditioning in: monomials (nested
/// Horner, the cheaper) unless their `κ` exceeds [`F32_MONOMIAL_LIMIT`] and the Chebyshev form
/// is at least [`CHEBYSHEV_GAIN`] times better conditioned. (For hexahedra the Chebyshev `κ`
/// is small for every polynomial; tetrahedra and wedges fill only part of the local cube that
/// both bases are conditioned over, so either `κ` can be large there.)
pub fn f32_basis(c: Conditioning) -> Basis {
    if c.monomial > F32_MONOMIAL_LIMIT && c.chebyshev * CHEBYSHEV_GAIN < c.monomial {
        Basis::Chebyshev
    } else {
        Basis::Monomial
    }
}

/// The arithmetic a backend evaluates cells in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    /// `f32`, each cell in the basis [`f32_basis`] picks (the GPU backend).
    F32,
    /// `f64`, monomials (the CPU backend and the exact renderer).
    F64,
}

impl Precision {
    /// The unit roundoff.
    pub fn unit_roundoff(self) -> f64 {
        match self {
            Precision::F32 => f64::from(f32::EPSILON) / 2.0,
            Precision::F64 => f64::EPSILON / 2.0,
        }
    }

    /// The conditioning of a cell in the basis this precision evaluates it in.
    pub fn kappa(self, c: Conditioning) -> f64 {
        match (self, f32_basis(c)) {
            (Precision::F32, Basis::Chebyshev) => c.chebyshev,
            _ => c.monomial,
        }
    }
}

/// How far, as a fraction of the cell, rounding may be estimated to move a surface (`κ·u`)
/// before ihos warns: a thousandth of a cell is about a pixel of a 1024² view across ten cells.
pub const PLACEMENT_LIMIT: f64 = 1e-3;

/// Whether evaluating a cell of conditioning `c` in `precision` keeps the surface within
/// [`PLACEMENT_LIMIT`] of the cell by the estimate `κ·u`, with `κ` in the basis that
/// precision uses.
pub fn trustworthy(c: Conditioning, precision: Precision) -> bool {
    precision.kappa(c) * precision.unit_roundoff() <= PLACEMENT_LIMIT
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PreparedDataset;
    use ihos_mesh::{Affine, Cell, Dataset, Shape};
    use ihos_poly::{Family, Poly};

    /// One cell of `shape` with the identity map carrying `poly`.
    fn one_cell(shape: Shape, poly: Poly) -> PreparedDataset {
        let identity = Affine {
            a: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            b: [0.0; 3],
        };
        PreparedDataset::new(Dataset {
            source: "test".into(),
            field: "f".into(),
            cells: vec![Cell::new(shape, identity, poly).unwrap()],
            field_range: [-1.0, 1.0],
            fit_residual: 0.0,
            geometry_deviation: 0.0,
        })
    }

    /// `Tₙ(x)` in monomials.
    fn chebyshev(n: u32) -> Vec<f64> {
        let (mut prev, mut cur) = (vec![1.0], vec![0.0, 1.0]);
        for _ in 1..n {
            let mut next = vec![0.0; cur.len() + 1];
            for (i, &c) in cur.iter().enumerate() {
                next[i + 1] += 2.0 * c;
            }
            for (i, &c) in prev.iter().enumerate() {
                next[i] -= c;
            }
            (prev, cur) = (cur, next);
        }
        cur
    }

    #[test]
    fn a_well_conditioned_cell_stays_in_monomials_and_a_cancelling_one_switches() {
        let linear = Poly::from_fn(Family::Q, 2, |e| if e == [1, 0, 0] { 1.0 } else { 0.0 });
        let d = one_cell(Shape::Hexahedron, linear.unwrap());
        let c = d.conditioning()[0];
        assert!((c.monomial - 1.0).abs() < 1e-12, "{c:?}");
        assert_eq!(f32_basis(c), Basis::Monomial);
        assert!(d.untrusted(&[0], Precision::F32).is_empty());
        // T₈(x)·T₈(y)·T₈(z): monomial κ ≈ 577³/… ≫ 16, Chebyshev κ near 1.
        let t = chebyshev(8);
        let product = Poly::from_fn(Family::Q, 8, |[i, j, k]| {
            t[i as usize] * t[j as usize] * t[k as usize]
        });
        let d = one_cell(Shape::Hexahedron, product.unwrap());
        let c = d.conditioning()[0];
        assert!(c.monomial > 1e8 && c.chebyshev < 4.0, "{c:?}");
        assert_eq!(f32_basis(c), Basis::Chebyshev);
        assert!(d.untrusted(&[0], Precision::F32).is_empty(), "{c:?}");
        assert!(d.untrusted(&[0], Precision::F64).is_empty(), "{c:?}");
    }

    #[test]
    fn a_tetrahedron_large_outside_its_corner_of_the_cube_is_untrusted_in_f32_only() {
        // (x + y + z + 2)¹⁰ is at most 1 on the tetrahedron (x + y + z ≤ -1) but reaches 5¹⁰
        // at the far corner of the local cube, which both bases are conditioned over.
        let poly = Poly::from_fn(Family::P, 10, |[i, j, k]| {
            let fact = |n: u32| (1..=n).map(f64::from).product::<f64>();
            let l = 10 - i - j - k;
            fact(10) / (fact(i) * fact(j) * fact(k) * fact(l)) * 2f64.powi(l as i32)
        });
        let d = one_cell(Shape::Tetrahedron, poly.unwrap());
        let c = d.conditioning()[0];
        assert!(c.monomial > 1e5 && c.chebyshev > 1e5, "{c:?}");
        assert_eq!(d.untrusted(&[0], Precision::F32), vec![0], "{c:?}");
        assert!(d.untrusted(&[0], Precision::F64).is_empty(), "{c:?}");
    }
}
