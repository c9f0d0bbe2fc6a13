//! Reference shapes as convex polyhedra of half-spaces in local coordinates.

use crate::vec3::dot;
use ihos_poly::Family;

/// A half-space `normal · p ≤ offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfSpace {
    /// Outward normal (not normalised).
    pub normal: [f64; 3],
    /// Offset.
    pub offset: f64,
}

const fn hs(normal: [f64; 3], offset: f64) -> HalfSpace {
    HalfSpace { normal, offset }
}

/// A cell shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Shape {
    /// Hexahedron, reference `[-1,1]³`.
    Hexahedron,
    /// Tetrahedron, reference `x, y, z ≥ −1`, `x + y + z ≤ −1`.
    Tetrahedron,
    /// Wedge (prism), reference triangle `x, y ≥ −1`, `x + y ≤ 0` times `z ∈ [−1, 1]`.
    Wedge,
}

const HEX_VERTICES: [[f64; 3]; 8] = [
    [-1.0, -1.0, -1.0],
    [1.0, -1.0, -1.0],
    [1.0, 1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
    [1.0, -1.0, 1.0],
    [1.0, 1.0, 1.0],
    [-1.0, 1.0, 1.0],
];
const TET_VERTICES: [[f64; 3]; 4] = [
    [-1.0, -1.0, -1.0],
    [1.0, -1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
];
const WEDGE_VERTICES: [[f64; 3]; 6] = [
    [-1.0, -1.0, -1.0],
    [1.0, -1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
    [1.0, -1.0, 1.0],
    [-1.0, 1.0, 1.0],
];
const HEX_FACES: [HalfSpace; 6] = [
    hs([-1.0, 0.0, 0.0], 1.0),
    hs([1.0, 0.0, 0.0], 1.0),
    hs([0.0, -1.0, 0.0], 1.0),
    hs([0.0, 1.0, 0.0], 1.0),
    hs([0.0, 0.0, -1.0], 1.0),
    hs([0.0, 0.0, 1.0], 1.0),
];
const TET_FACES: [HalfSpace; 4] = [
    hs([-1.0, 0.0, 0.0], 1.0),
    hs([0.0, -1.0, 0.0], 1.0),
    hs([0.0, 0.0, -1.0], 1.0),
    hs([1.0, 1.0, 1.0], -1.0),
];
const WEDGE_FACES: [HalfSpace; 5] = [
    hs([-1.0, 0.0, 0.0], 1.0),
    hs([0.0, -1.0, 0.0], 1.0),
    hs([1.0, 1.0, 0.0], 0.0),
    hs([0.0, 0.0, -1.0], 1.0),
    hs([0.0, 0.0, 1.0], 1.0),
];

impl Shape {
    /// All shapes.
    pub const ALL: [Shape; 3] = [Shape::Hexahedron, Shape::Tetrahedron, Shape::Wedge];

    /// The polynomial family of the shape.
    pub fn family(self) -> Family {
        match self {
            Shape::Hexahedron => Family::Q,
            Shape::Tetrahedron => Family::P,
            Shape::Wedge => Family::W,
        }
    }

    /// The degree 1..=[`ihos_poly::MAX_DEGREE`] of the Lagrange cells of this shape that
    /// have `nodes` nodes, if any.
    pub fn lagrange_degree(self, nodes: usize) -> Option<u32> {
        (1..=ihos_poly::MAX_DEGREE).find(|&n| self.family().count(n) == nodes)
    }

    /// The corner vertices in local coordinates, in VTK's order.
    pub fn vertices(self) -> &'static [[f64; 3]] {
        match self {
            Shape::Hexahedron => &HEX_VERTICES,
            Shape::Tetrahedron => &TET_VERTICES,
            Shape::Wedge => &WEDGE_VERTICES,
        }
    }

    /// Indices of three vertices whose edges from vertex 0 span the local axes `x`, `y`, `z`
    /// (each edge is `2·eₐ` in local coordinates).
    pub fn axis_vertices(self) -> [usize; 3] {
        match self {
            Shape::Hexahedron => [1, 3, 4],
            Shape::Tetrahedron | Shape::Wedge => [1, 2, 3],
        }
    }

    /// The faces as half-spaces; the shape is their intersection.
    pub fn half_spaces(self) -> &'static [HalfSpace] {
        match self {
            Shape::Hexahedron => &HEX_FACES,
            Shape::Tetrahedron => &TET_FACES,
            Shape::Wedge => &WEDGE_FACES,
        }
    }

    /// Whether `p` lies in the reference element, within `tol` of every face plane. Every
    /// face is tested (no early exit): for a known shape a loop of these tests over many
    /// points runs vectorised (phase 2's ray–quad tests of a quad trimmed to its cell).
    #[inline]
    pub fn contains(self, p: [f64; 3], tol: f64) -> bool {
        match self {
            // The cube's faces are the coordinate planes ±1: the same test, without the
            // products by the face normals' zeros (a refinement's test per Newton step).
            Shape::Hexahedron => p
                .iter()
                .fold(true, |inside, x| inside & (x.abs() <= 1.0 + tol)),
            _ => self.half_spaces().iter().fold(true, |inside, h| {
                inside & (dot(h.normal, p) <= h.offset + tol)
            }),
        }
    }

    /// The parameter interval `[t0, t1]` of the line `o + t·d` inside the reference element,
    /// or `None` when the line misses it.
    pub fn clip_line(self, o: [f64; 3], d: [f64; 3]) -> Option<[f64; 2]> {
        let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
        for h in self.half_spaces() {
            let (nd, no) = (dot(h.normal, d), dot(h.normal, o));
            if nd == 0.0 {
                if no > h.offset {
                    return None;
                }
            } else if nd > 0.0 {
                t1 = t1.min((h.offset - no) / nd);
            } else {
                t0 = t0.max((h.offset - no) / nd);
            }
        }
        (t0 <= t1).then_some([t0, t1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertices_lie_on_the_boundary_and_inside() {
        for s in Shape::ALL {
            for &v in s.vertices() {
                assert!(s.contains(v, 1e-12), "{s:?} {v:?}");
                let on = s
                    .half_spaces()
                    .iter()
                    .filter(|h| (dot(h.normal, v) - h.offset).abs() < 1e-12);
                assert!(on.count() >= 3, "{s:?}: vertex {v:?} on fewer than 3 faces");
            }
            let centroid = s
                .vertices()
                .iter()
                .fold([0.0; 3], |c, v| [0, 1, 2].map(|a| c[a] + v[a]));
            let centroid = centroid.map(|c| c / s.vertices().len() as f64);
            assert!(
                s.contains(centroid, -1e-3),
                "{s:?}: centroid strictly inside"
            );
            assert!(!s.contains([1.01, 1.01, 1.01], 0.0));
        }
    }

    #[test]
    fn clip_line_through_the_tetrahedron() {
        // Along x at y = z = −1 + ε·0: the edge from (−1,−1,−1) to (1,−1,−1).
        let [t0, t1] = Shape::Tetrahedron
            .clip_line([0.0, -0.5, -0.5], [1.0, 0.0, 0.0])
            .unwrap();
        assert!((t0 + 1.0).abs() < 1e-15 && t1.abs() < 1e-15, "{t0} {t1}");
        assert!(
            Shape::Wedge
                .clip_line([0.5, 0.5, 0.0], [0.0, 0.0, 1.0])
                .is_none()
        );
        let [t0, t1] = Shape::Hexahedron
            .clip_line([0.0; 3], [0.0, 0.0, 2.0])
            .unwrap();
        assert_eq!([t0, t1], [-0.5, 0.5]);
    }
}
