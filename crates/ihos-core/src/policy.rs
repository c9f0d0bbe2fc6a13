//! The pure rules both backends follow, beside the shared [`crate::constants`]. The WGSL
//! shaders (`shaders/common/`) implement the same rules with the same constants; the GPU
//! backend's tests pin the two together.

use ihos_mesh::vec3::{cross, dot, normalize};
use ihos_poly::Basis;

use crate::constants::{INTEGRATION_GAIN, SEED_REACH, SEED_REACH_S_Q, TANGENT_HELPER_SWITCH};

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

/// The fraction of a full Newton step each of phase 1's `n_i` integration steps takes (at
/// most one).
#[inline]
pub fn integration_damping(n_i: u32) -> f64 {
    (INTEGRATION_GAIN / f64::from(n_i.max(1))).min(1.0)
}

/// How far from its isovalue, in seed spacings and to first order (`|f − iso|/|∇f|` at the
/// seed), phase 1 projects a seed for drawing at quad size `s_q`: [`SEED_REACH`] at `s_q ≥`
/// [`SEED_REACH_S_Q`], `SEED_REACH · (SEED_REACH_S_Q/s_q)²` below (the sample density small
/// quads need grows as `1/s_q²`; below `s_q ≈ 0.5` the reach exceeds the cell and every seed
/// is projected). Every point of a surface has a seed within `√3/2` spacings, and a seed
/// farther off lands where nearer ones do (the lattice's `k` seeds along a gradient line all
/// land at about one point): at the paper's `n_s = 10³` and `s_q = 1.5`, a fifth to a third of
/// the samples that every seed would give are projected and the same surfaces drawn
/// (ihos-cpu's thinning test prints it: 18–31% on its three scenes).
/// Both backends' phase 1 follow it.
#[inline]
pub fn seed_reach(s_q: f64) -> f64 {
    SEED_REACH * (SEED_REACH_S_Q / s_q).powi(2).max(1.0)
}

/// How a cell's map stretches the surface with local gradient `g`: the world images of the
/// two orthonormal directions of the local tangent plane (the plane orthogonal to `g`) that
/// the local → world map stretches most and least, longest first — orthogonal in world, of
/// lengths the map's singular values restricted to the plane. NaN for a vanishing gradient.
pub fn tangent_stretch(to_world: &ihos_mesh::Affine, g: [f64; 3]) -> [[f64; 3]; 2] {
    let (u1, u2) = tangent_frame(normalize(g));
    let (w1, w2) = (to_world.linear(u1), to_world.linear(u2));
    let (a, c, b) = (dot(w1, w1), dot(w2, w2), dot(w1, w2));
    // The eigenvector of the Gram matrix [[a, b], [b, c]] of the larger eigenvalue is at θ.
    let theta = 0.5 * (2.0 * b).atan2(a - c);
    let (cos, sin) = (theta.cos(), theta.sin());
    [
        [0, 1, 2].map(|i| cos * w1[i] + sin * w2[i]),
        [0, 1, 2].map(|i| cos * w2[i] - sin * w1[i]),
    ]
}

/// How far apart on the surface with local gradient `g`, per unit of local spacing, a cell's
/// seeds lie at most: the longer [`tangent_stretch`].
pub fn surface_scale(to_world: &ihos_mesh::Affine, g: [f64; 3]) -> f64 {
    let [w, _] = tangent_stretch(to_world, g);
    dot(w, w).sqrt()
}

/// A sample's quad: its two half-axes in world units, `s_q` seed spacings of `local_spacing`
/// along each [`tangent_stretch`]. Seeds fill the local element at one spacing in every
/// direction, so on the surface they lie that far apart in local units; the quad is the local
/// square of `s_q` spacings mapped to the world, a rectangle along the directions the map
/// stretches most and least, whatever the cell's shape. The paper's square of `cbrt|det|`
/// shrinks quads in slivers (aspect 10⁴: 98% holes); any one size per cell fails some surface:
/// the middle singular value leaves holes where the surface contains a sheared cell's long
/// direction (18% on the hard case `sheared-cells`), the largest one more than doubled
/// `dg-flow`'s fragments when tried on 2026-12-13 (`docs/hard-cases.md`).
pub fn quad_axes(
    to_world: &ihos_mesh::Affine,
    g: [f64; 3],
    s_q: f64,
    local_spacing: f64,
) -> [[f64; 3]; 2] {
    tangent_stretch(to_world, g).map(|w| w.map(|x| s_q * local_spacing * x))
}

/// An upper bound of the length of [`tangent_stretch`]'s diagonal over every surface of a
/// cell: the Frobenius norm of the map's linear part.
pub fn largest_surface_scale(to_world: &ihos_mesh::Affine) -> f64 {
    to_world
        .a
        .iter()
        .flatten()
        .map(|x| x * x)
        .sum::<f64>()
        .sqrt()
}

/// An absolute field tolerance from one relative to the field's range (`ε1`, `ε2`).
#[inline]
pub fn field_tolerance(eps: f64, range: [f64; 2]) -> f64 {
    eps * (range[1] - range[0]).abs().max(f64::MIN_POSITIVE)
}

/// How well one cell's polynomial survives rounding, in each basis (see
/// [`ihos_poly::chebyshev::conditioning`]). `κ·u` estimates how far, as a fraction of the
/// cell, an evaluation with unit roundoff `u` can move the surface: the rigorous bound is
/// `κ·m·u` (`m` the total degree), and on the built-in `dg-flow` the device's f32
/// errors measured 0.1–0.5 `κ·u` in both bases (2026-12-13).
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
/// device on `dg-flow`'s cells, 2026-12-13), and costs up to twice the operations.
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

/// The rounding of one evaluation of a cell's field in `precision` (`κ·u·m` times half its
/// `range`, `m = 3n` the nested Horner or Clenshaw sweeps of degree `n`, `κ` in the basis the
/// precision uses): values of `f − iso` within it cannot be told from zero.
pub fn rounding(precision: Precision, c: Conditioning, degree: u32, range: [f64; 2]) -> f64 {
    precision.kappa(c)
        * precision.unit_roundoff()
        * f64::from(3 * degree)
        * 0.5
        * (range[1] - range[0])
}

/// How far, as a fraction of the cell, rounding may be estimated to move a surface (`κ·u`)
/// before ihos warns: a thousandth of a cell is a pixel where one cell fills a 1024² view, a
/// tenth of a pixel where ten cells span it.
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
            about: Vec::new(),
        })
    }

    /// The world normal of the surface with local gradient `g`: the world gradient `A⁻ᵀg`.
    fn sheared_world_normal(m: &Affine, g: [f64; 3]) -> [f64; 3] {
        // A is upper triangular here: solve Aᵀn = g by forward substitution.
        let a = &m.a;
        let n0 = g[0] / a[0][0];
        let n1 = (g[1] - a[0][1] * n0) / a[1][1];
        let n2 = (g[2] - a[0][2] * n0 - a[1][2] * n1) / a[2][2];
        [n0, n1, n2]
    }

    #[test]
    fn surface_scale_is_the_largest_stretch_within_the_tangent_plane() {
        let diag = |d: [f64; 3]| Affine {
            a: [[d[0], 0.0, 0.0], [0.0, d[1], 0.0], [0.0, 0.0, d[2]]],
            b: [1.0, 2.0, 3.0],
        };
        let (x, z) = ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]);
        // A sliver and a needle, each with a surface along and across its short axes.
        for (d, g, want) in [
            ([0.5, 0.5, 0.5], x, 0.5),
            ([1.0, 1.0, 1e-4], z, 1.0),
            ([1.0, 1.0, 1e-4], x, 1.0),
            ([1e-4, 1e-4, 1.0], x, 1.0),
            ([1e-4, 1e-4, 1.0], z, 1e-4),
        ] {
            let got = surface_scale(&diag(d), g);
            assert!((got - want).abs() < 1e-12 * want, "{d:?} {g:?}: {got}");
        }
        // A shear, any gradient: against the largest |A v| over unit v ⊥ g, sampled finely.
        let sheared = Affine {
            a: [[1.0, 5.0, 0.2], [0.0, 1.0, 0.3], [0.0, 0.0, 0.25]],
            b: [0.0; 3],
        };
        for g in [[1.0, -5.0, 0.5], [0.3, 0.2, 1.0], [0.0, 1.0, 0.0]] {
            let (u1, u2) = tangent_frame(normalize(g));
            // |A v| for unit v ⊥ g, every 1/100,000 of a half turn.
            let stretches: Vec<f64> = (0..100_000)
                .map(|k| {
                    let t = std::f64::consts::PI * f64::from(k) / 100_000.0;
                    let v = [0, 1, 2].map(|i| t.cos() * u1[i] + t.sin() * u2[i]);
                    let w = sheared.linear(v);
                    dot(w, w).sqrt()
                })
                .collect();
            let brute = stretches.iter().copied().fold(0.0, f64::max);
            let got = surface_scale(&sheared, g);
            assert!(
                got >= brute && got - brute < 1e-8 * got,
                "{g:?}: {got} vs {brute}"
            );
            // The axes: orthogonal, in the world tangent plane, the second the least stretch.
            let [w1, w2] = tangent_stretch(&sheared, g);
            let n = normalize(sheared_world_normal(&sheared, g));
            assert!(dot(w1, w2).abs() < 1e-12 * got * got);
            assert!(dot(w1, n).abs() < 1e-12 * got && dot(w2, n).abs() < 1e-12 * got);
            let least = stretches.iter().copied().fold(f64::INFINITY, f64::min);
            let second = dot(w2, w2).sqrt();
            assert!(
                second <= least && least - second < 1e-8 * got,
                "{second} vs {least}"
            );
            let diagonal = (got * got + second * second).sqrt();
            assert!(diagonal <= largest_surface_scale(&sheared));
            // The quad: s_q spacings along each.
            let q = quad_axes(&sheared, g, 1.5, 0.2);
            assert!((dot(q[0], w1) - 0.3 * got * got).abs() < 1e-12);
        }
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
