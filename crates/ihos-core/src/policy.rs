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
/// the cell's [`cell_scale`].
#[inline]
pub fn quad_half_size(s_q: f64, local_spacing: f64, scale: f64) -> f64 {
    s_q * local_spacing * scale
}

/// The scale of a cell's quads: the middle singular value of the local → world map. A
/// surface's tangent plane always contains a direction the map stretches at least this much
/// (and at most the largest singular value), so seeds one local spacing apart lie about this
/// many times that apart on the surface, whatever the cell's shape: the paper's isotropic
/// `cbrt|det|` shrinks quads in slivers (aspect 10⁴: 98% holes, `docs/hard-cases.md`) and grows
/// them in needles; the largest singular value over-covers sheared cells (twice the fragments
/// on `dg-flow`).
pub fn cell_scale(to_world: &ihos_mesh::Affine) -> f64 {
    let a = &to_world.a;
    // M = AᵀA, symmetric positive semi-definite: its middle eigenvalue is σ₂².
    let m = |i: usize, j: usize| (0..3).map(|k| a[k][i] * a[k][j]).sum::<f64>();
    let (m00, m11, m22, m01, m02, m12) = (m(0, 0), m(1, 1), m(2, 2), m(0, 1), m(0, 2), m(1, 2));
    let q = (m00 + m11 + m22) / 3.0;
    let off = m01 * m01 + m02 * m02 + m12 * m12;
    let p2 = (m00 - q).powi(2) + (m11 - q).powi(2) + (m22 - q).powi(2) + 2.0 * off;
    if p2 <= 1e-30 * q * q {
        return q.max(0.0).sqrt();
    }
    let p = (p2 / 6.0).sqrt();
    // B = (M − qI)/p; det(B)/2 = cos(3φ).
    let b = |x: f64| x / p;
    let (b00, b11, b22) = (b(m00 - q), b(m11 - q), b(m22 - q));
    let (b01, b02, b12) = (b(m01), b(m02), b(m12));
    let det = b00 * (b11 * b22 - b12 * b12) - b01 * (b01 * b22 - b12 * b02)
        + b02 * (b01 * b12 - b11 * b02);
    let phi = (det / 2.0).clamp(-1.0, 1.0).acos() / 3.0;
    let largest = q + 2.0 * p * phi.cos();
    let smallest = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    (3.0 * q - largest - smallest).max(0.0).sqrt()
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
    /// `κ` of the Chebyshev form, computed only where the monomial `κ` exceeds
    /// [`F32_MONOMIAL_LIMIT`] (below it no backend considers the Chebyshev form).
    pub chebyshev: Option<f64>,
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
    match c.chebyshev {
        Some(k) if c.monomial > F32_MONOMIAL_LIMIT && k * CHEBYSHEV_GAIN < c.monomial => {
            Basis::Chebyshev
        }
        _ => Basis::Monomial,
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
        match (self, f32_basis(c), c.chebyshev) {
            (Precision::F32, Basis::Chebyshev, Some(k)) => k,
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
        PreparedDataset::new(Dataset {
            source: "test".into(),
            field: "f".into(),
            cells: vec![Cell::new(shape, Affine::IDENTITY, poly).unwrap()],
            field_range: [-1.0, 1.0],
            fit_residual: 0.0,
            geometry_deviation: 0.0,
        })
    }

    #[test]
    fn cell_scale_is_the_middle_singular_value() {
        let diag = |d: [f64; 3]| Affine {
            a: [[d[0], 0.0, 0.0], [0.0, d[1], 0.0], [0.0, 0.0, d[2]]],
            b: [0.0; 3],
        };
        for (d, want) in [
            ([0.5, 0.5, 0.5], 0.5),
            ([0.5, 0.5, 5e-5], 0.5),
            ([1.0, 1e-4, 1e-4], 1e-4),
            ([0.2, -0.4, 0.3], 0.3),
        ] {
            let got = cell_scale(&diag(d));
            // Relative to the largest singular value, the closed form keeps 1e-16; relative to
            // a middle one 10⁴ times smaller, 1e-8.
            assert!((got - want).abs() < 1e-6 * want, "{d:?}: {got}");
        }
        // A rotation does not change it; a shear: against the singular values of A (computed
        // by power iteration on AᵀA and its deflation).
        let (c, s) = (0.6f64, 0.8f64);
        let rotated = Affine {
            a: [
                [0.5 * c, -0.1 * s, 0.0],
                [0.5 * s, 0.1 * c, 0.0],
                [0.0, 0.0, 0.3],
            ],
            b: [1.0, 2.0, 3.0],
        };
        assert!((cell_scale(&rotated) - 0.3).abs() < 1e-12);
        let sheared = Affine {
            a: [[1.0, 0.7, 0.2], [0.0, 0.5, 0.3], [0.0, 0.0, 0.25]],
            b: [0.0; 3],
        };
        let ata = |v: [f64; 3]| {
            let av: Vec<f64> = (0..3)
                .map(|i| (0..3).map(|j| sheared.a[i][j] * v[j]).sum())
                .collect();
            [0, 1, 2].map(|j| (0..3).map(|i| sheared.a[i][j] * av[i]).sum::<f64>())
        };
        let norm = |v: [f64; 3]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let mut v1 = [1.0, 0.3, 0.2];
        for _ in 0..500 {
            let w = ata(v1);
            v1 = w.map(|x| x / norm(w));
        }
        let l1 = norm(ata(v1));
        let mut v2 = [0.1, 1.0, -0.4];
        for _ in 0..500 {
            let w = ata(v2);
            let along: f64 = (0..3).map(|i| w[i] * v1[i]).sum();
            let w = [0, 1, 2].map(|i| w[i] - along * v1[i]);
            v2 = w.map(|x| x / norm(w));
        }
        let l2 = norm(ata(v2));
        assert!(l2 < l1);
        assert!(
            (cell_scale(&sheared) - l2.sqrt()).abs() < 1e-9,
            "{}",
            l2.sqrt()
        );
    }

    #[test]
    fn a_well_conditioned_cell_stays_in_monomials_and_a_cancelling_one_switches() {
        let linear = Poly::from_fn(Family::Q, 2, |e| if e == [1, 0, 0] { 1.0 } else { 0.0 });
        let d = one_cell(Shape::Hexahedron, linear.unwrap());
        let c = d.conditioning()[0];
        assert!(
            (c.monomial - 1.0).abs() < 1e-12 && c.chebyshev.is_none(),
            "{c:?}"
        );
        assert_eq!(f32_basis(c), Basis::Monomial);
        assert!(d.untrusted(&[0], Precision::F32).is_empty());
        // T₈(x)·T₈(y)·T₈(z): monomial κ ≈ 577³/… ≫ 16, Chebyshev κ near 1.
        let t = ihos_poly::chebyshev::monomials_of(8);
        let product = Poly::from_fn(Family::Q, 8, |[i, j, k]| {
            t[i as usize] * t[j as usize] * t[k as usize]
        });
        let d = one_cell(Shape::Hexahedron, product.unwrap());
        let c = d.conditioning()[0];
        assert!(c.monomial > 1e8 && c.chebyshev.unwrap() < 4.0, "{c:?}");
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
        assert!(c.monomial > 1e5 && c.chebyshev.unwrap() > 1e5, "{c:?}");
        assert_eq!(d.untrusted(&[0], Precision::F32), vec![0], "{c:?}");
        assert!(d.untrusted(&[0], Precision::F64).is_empty(), "{c:?}");
    }
}
