//! The three polynomial families of ihos and the one coefficient order that the Rust evaluators,
//! the WGSL evaluators and the GPU coefficient buffers share; and the [`constants`] that the
//! CPU and GPU backends share (the generator writes them into every WGSL module).
//!
//! This crate has no generated parts on purpose: the code generator (`cargo xtask codegen`)
//! depends on it, so a stale or broken generated file can never stop the generator from
//! building and repairing it.
//!
//! # Families
//! A polynomial is a sum of monomials `c·xⁱyʲzᵏ` in the cell's local coordinates, where the
//! cell's reference element fills `[-1,1]³`. Which exponents `(i, j, k)` occur depends on the
//! family and the degree `n` (`1 ≤ n ≤ 10`):
//!
//! | family | cells | exponents | coefficient count |
//! |---|---|---|---|
//! | `P(n)` | tetrahedra | `i + j + k ≤ n` | `(n+1)(n+2)(n+3)/6` |
//! | `Q(n)` | hexahedra | `i, j, k ≤ n` | `(n+1)³` |
//! | `W(n)` | wedges (prisms) | `i + j ≤ n`, `k ≤ n` | `(n+1)²(n+2)/2` |
//!
//! # Coefficient order
//! Coefficients are stored `z`-slowest, `x`-fastest, each exponent ascending:
//!
//! ```text
//! for k in 0..=k_max            (k_max = n)
//!   for j in 0..=j_max(k)       (P: n-k,   Q: n, W: n)
//!     for i in 0..=i_max(j, k)  (P: n-j-k, Q: n, W: n-j)
//!       push c[i, j, k]
//! ```
//!
//! [`index`] gives the position of `(i, j, k)` in closed form and [`exponents`] enumerates the
//! order. The order implies the Horner nesting every evaluator uses,
//!
//! ```text
//! f(x,y,z) = Σ_k zᵏ · ( Σ_j yʲ · ( Σ_i cᵢⱼₖ xⁱ ) )
//! ```
//!
//! evaluated innermost-first: a Horner scheme in `x` over one contiguous row of coefficients,
//! whose results feed a Horner scheme in `y`, whose results feed one in `z`. Every row is
//! contiguous in memory, and the evaluators read each coefficient exactly once.
#![deny(missing_docs)]

pub mod constants;
pub mod wgsl;

use std::fmt;

/// The smallest supported polynomial degree.
pub const MIN_DEGREE: u32 = 1;
/// The largest supported polynomial degree.
pub const MAX_DEGREE: u32 = 10;

/// A polynomial family: which monomials a degree-`n` polynomial of a cell shape contains.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Family {
    /// Total degree `i + j + k ≤ n` (tetrahedra).
    P,
    /// Each exponent `≤ n` (hexahedra, tensor product).
    Q,
    /// `i + j ≤ n` and `k ≤ n` (wedges: triangle × interval).
    W,
}

impl Family {
    /// All families, in a fixed order.
    pub const ALL: [Family; 3] = [Family::P, Family::Q, Family::W];

    /// The lower-case letter used in module and file names (`p`, `q`, `w`).
    pub fn letter(self) -> char {
        match self {
            Family::P => 'p',
            Family::Q => 'q',
            Family::W => 'w',
        }
    }

    /// A stable numeric code (P = 0, Q = 1, W = 2), used in GPU buffers and WGSL constants.
    pub fn code(self) -> u32 {
        match self {
            Family::P => 0,
            Family::Q => 1,
            Family::W => 2,
        }
    }

    /// The number of coefficients of a degree-`n` polynomial of this family.
    pub fn count(self, n: u32) -> usize {
        let n = n as usize;
        match self {
            Family::P => (n + 1) * (n + 2) * (n + 3) / 6,
            Family::Q => (n + 1).pow(3),
            Family::W => (n + 1) * (n + 1) * (n + 2) / 2,
        }
    }

    /// Whether the monomial `xⁱyʲzᵏ` belongs to the degree-`n` polynomials of this family.
    pub fn contains(self, n: u32, [i, j, k]: [u32; 3]) -> bool {
        match self {
            Family::P => i + j + k <= n,
            Family::Q => i <= n && j <= n && k <= n,
            Family::W => i + j <= n && k <= n,
        }
    }

    /// The largest `j` present in the `zᵏ` slab (`k ≤ n`).
    pub fn j_max(self, n: u32, k: u32) -> u32 {
        match self {
            Family::P => n - k,
            Family::Q | Family::W => n,
        }
    }

    /// The largest `i` present in the row of `yʲzᵏ` (`k ≤ n`, `j ≤ j_max(n, k)`).
    pub fn i_max(self, n: u32, j: u32, k: u32) -> u32 {
        match self {
            Family::P => n - j - k,
            Family::Q => n,
            Family::W => n - j,
        }
    }

    /// The largest total degree `i + j + k` of the family: the degree in `t` of the polynomial
    /// restricted to a line `t ↦ f(o + t·d)` (P: `n`, Q: `3n`, W: `2n`).
    pub fn max_total_degree(self, n: u32) -> u32 {
        match self {
            Family::P => n,
            Family::Q => 3 * n,
            Family::W => 2 * n,
        }
    }

    /// The name of the generated module for degree `n`, e.g. `q3`.
    pub fn module_name(self, n: u32) -> String {
        format!("{}{n}", self.letter())
    }
}

impl fmt::Display for Family {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.letter().to_ascii_uppercase())
    }
}

/// The basis a backend holds a cell's polynomial in. Readers and the CPU backend keep the
/// monomial basis of the crate docs; the GPU backend stores cells whose monomial form is too
/// ill-conditioned for `f32` in the Chebyshev basis, `Σ dₐᵦ꜀ Tₐ(x) Tᵦ(y) T꜀(z)`, in the same
/// coefficient order (the change of basis maps `xⁱ` to `T₀..Tᵢ`, so every family keeps its
/// exponent set) and evaluates them with nested Clenshaw recurrences.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Basis {
    /// Monomials `xⁱyʲzᵏ`, evaluated by nested Horner.
    Monomial,
    /// Chebyshev polynomials `Tᵢ(x)Tⱼ(y)Tₖ(z)`, evaluated by nested Clenshaw.
    Chebyshev,
}

impl Basis {
    /// Both bases, monomial first.
    pub const ALL: [Basis; 2] = [Basis::Monomial, Basis::Chebyshev];

    /// A stable numeric code (monomial 0, Chebyshev 1), used in WGSL constants.
    pub fn code(self) -> u32 {
        match self {
            Basis::Monomial => 0,
            Basis::Chebyshev => 1,
        }
    }

    /// The name of the generated module of `(family, n)` in this basis: `q3` (monomial),
    /// `q3c` (Chebyshev).
    pub fn module_name(self, family: Family, n: u32) -> String {
        match self {
            Basis::Monomial => family.module_name(n),
            Basis::Chebyshev => format!("{}c", family.module_name(n)),
        }
    }
}

impl fmt::Display for Basis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Basis::Monomial => "monomial",
            Basis::Chebyshev => "Chebyshev",
        })
    }
}

/// Whether `n` is a supported degree (`MIN_DEGREE..=MAX_DEGREE`).
pub fn is_supported_degree(n: u32) -> bool {
    (MIN_DEGREE..=MAX_DEGREE).contains(&n)
}

/// The position of the coefficient of `xⁱyʲzᵏ` in the shared order, or `None` when the
/// monomial is not in the family.
///
/// Closed form, `O(1)`: a `zᵏ` slab offset, plus a `yʲ` row offset within the slab, plus `i`.
pub fn index(family: Family, n: u32, ijk: [u32; 3]) -> Option<usize> {
    if !family.contains(n, ijk) {
        return None;
    }
    let [i, j, k] = ijk.map(|e| e as usize);
    let n = n as usize;
    // Rows of a triangular slab {i + j ≤ m} before row j: Σ_{j'<j} (m − j' + 1).
    let tri_rows = |m: usize, j: usize| j * (m + 1) - j * (j.saturating_sub(1)) / 2;
    let slab_and_row = match family {
        Family::P => {
            // Slabs k' < k hold C(n+3,3) − C(n−k+3,3) coefficients.
            let tet = |m: usize| (m + 1) * (m + 2) * (m + 3) / 6;
            tet(n) - tet(n - k) + tri_rows(n - k, j)
        }
        Family::Q => (k * (n + 1) + j) * (n + 1),
        Family::W => k * (n + 1) * (n + 2) / 2 + tri_rows(n, j),
    };
    Some(slab_and_row + i)
}

/// The exponents `[i, j, k]` of every coefficient, in the shared order.
pub fn exponents(family: Family, n: u32) -> impl Iterator<Item = [u32; 3]> {
    (0..=n).flat_map(move |k| {
        (0..=family.j_max(n, k))
            .flat_map(move |j| (0..=family.i_max(n, j, k)).map(move |i| [i, j, k]))
    })
}

/// Every supported `(family, degree)` pair, families in [`Family::ALL`] order, degrees ascending.
pub fn all_family_degrees() -> impl Iterator<Item = (Family, u32)> {
    Family::ALL
        .into_iter()
        .flat_map(|f| (MIN_DEGREE..=MAX_DEGREE).map(move |n| (f, n)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_matches_enumeration_and_count() {
        for (family, n) in all_family_degrees() {
            let all: Vec<_> = exponents(family, n).collect();
            assert_eq!(all.len(), family.count(n), "{family}{n}");
            for (pos, &e) in all.iter().enumerate() {
                assert!(family.contains(n, e));
                assert_eq!(index(family, n, e), Some(pos), "{family}{n} {e:?}");
            }
            // Every monomial of the family appears exactly once.
            let mut inside = 0;
            for i in 0..=n {
                for j in 0..=n {
                    for k in 0..=n {
                        inside += usize::from(family.contains(n, [i, j, k]));
                    }
                }
            }
            assert_eq!(inside, all.len());
            assert_eq!(index(family, n, [n + 1, 0, 0]), None);
        }
    }

    #[test]
    fn max_total_degree_is_attained() {
        for (family, n) in all_family_degrees() {
            let max = exponents(family, n).map(|[i, j, k]| i + j + k).max();
            assert_eq!(max, Some(family.max_total_degree(n)));
        }
    }
}
