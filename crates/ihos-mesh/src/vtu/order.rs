//! VTK's point order of Lagrange cells (files of version ≥ 2.1), as lattice indices `(i, j, k)`
//! of the equispaced nodes, `p = (i, j, k)/n` in VTK's parametric coordinates.
//!
//! - Hexahedron: 8 vertices; 12 edges (bottom 0-1, 1-2, 3-2, 0-3; the same on top; vertical
//!   0-4, 1-5, 2-6, 3-7); 6 faces (`i = 0`, `i = n`, `j = 0`, `j = n`, `k = 0`, `k = n`, each
//!   lexicographic); the interior lexicographic, `i` fastest.
//! - Tetrahedron: 4 vertices; 6 edges (0-1, 1-2, 2-0, 0-3, 1-3, 2-3); 4 faces (0,1,3), (2,3,1),
//!   (0,3,2), (0,2,1), each an order-`n−3` triangle ordered recursively (vertices, edges,
//!   interior); then the interior as an order-`n−4` tetrahedron, recursively.
//! - Wedge: 6 vertices; 9 edges (bottom 0-1, 1-2, 2-0; top 3-4, 4-5, 5-3; vertical 0-3, 1-4,
//!   2-5); the bottom and top triangles' interiors (lexicographic); the quadrilaterals
//!   (0,1,4,3), (1,2,5,4), (2,0,3,5) (lexicographic, the vertical index slowest); the interior
//!   layer by layer.
//!
//! The reader places the nodes of curved cells by it (affine cells' nodes are matched to the
//! lattice by position); the writer writes in it. A test checks all three shapes at degrees 1..=10 against the parametric coordinates
//! VTK 9.7.2 itself reports.

use crate::Shape;

type Ijk = [u32; 3];

fn lerp(a: Ijk, b: Ijk, t: u32, n: u32) -> Ijk {
    // a + (b − a)·t/n on the integer lattice (exact: a, b are vertices of the order-n lattice).
    [0, 1, 2].map(|c| {
        ((i64::from(a[c]) * i64::from(n - t) + i64::from(b[c]) * i64::from(t)) / i64::from(n))
            as u32
    })
}

/// The points of an order-`m` triangle in VTK's recursive order (vertices, edges, interior),
/// `point(a, b, c)` giving the lattice point of barycentric integers `a + b + c = m`.
fn triangle_recursive(m: i64, point: &dyn Fn(i64, i64, i64) -> Ijk, out: &mut Vec<Ijk>) {
    if m < 0 {
        return;
    }
    if m == 0 {
        out.push(point(0, 0, 0));
        return;
    }
    out.extend([point(m, 0, 0), point(0, m, 0), point(0, 0, m)]);
    out.extend((1..m).map(|t| point(m - t, t, 0)));
    out.extend((1..m).map(|t| point(0, m - t, t)));
    out.extend((1..m).map(|t| point(t, 0, m - t)));
    triangle_recursive(m - 3, &|a, b, c| point(a + 1, b + 1, c + 1), out);
}

fn tetra(n: i64, offset: Ijk, out: &mut Vec<Ijk>) {
    if n < 0 {
        return;
    }
    let at = |p: [i64; 3]| [0, 1, 2].map(|c| offset[c] + p[c] as u32);
    if n == 0 {
        out.push(at([0, 0, 0]));
        return;
    }
    let v = [[0, 0, 0], [n, 0, 0], [0, n, 0], [0, 0, n]];
    out.extend(v.map(at));
    // Point at barycentric integers (b0..b3), Σ = n.
    let bary = |b: [i64; 4]| at([b[1], b[2], b[3]]);
    let edge = |a: usize, b: usize, t: i64| {
        let mut w = [0; 4];
        w[a] = n - t;
        w[b] = t;
        bary(w)
    };
    for (a, b) in [(0, 1), (1, 2), (2, 0), (0, 3), (1, 3), (2, 3)] {
        out.extend((1..n).map(|t| edge(a, b, t)));
    }
    for [a, b, c] in [[0, 1, 3], [2, 3, 1], [0, 3, 2], [0, 2, 1]] {
        triangle_recursive(
            n - 3,
            &|x, y, z| {
                let mut w = [0; 4];
                w[a] = x + 1;
                w[b] = y + 1;
                w[c] = z + 1;
                bary(w)
            },
            out,
        );
    }
    tetra(n - 4, at([1, 1, 1]), out);
}

/// VTK's order of the degree-`n` Lagrange cell of `shape`, as lattice indices.
pub fn vtk_order(shape: Shape, n: u32) -> Vec<Ijk> {
    let mut out = Vec::with_capacity(shape.family().count(n));
    match shape {
        Shape::Hexahedron => {
            let c = |i, j, k| [i, j, k];
            out.extend([
                c(0, 0, 0),
                c(n, 0, 0),
                c(n, n, 0),
                c(0, n, 0),
                c(0, 0, n),
                c(n, 0, n),
                c(n, n, n),
                c(0, n, n),
            ]);
            let inner = || 1..n;
            for k in [0, n] {
                out.extend(inner().map(|i| c(i, 0, k)));
                out.extend(inner().map(|j| c(n, j, k)));
                out.extend(inner().map(|i| c(i, n, k)));
                out.extend(inner().map(|j| c(0, j, k)));
            }
            for (i, j) in [(0, 0), (n, 0), (n, n), (0, n)] {
                out.extend(inner().map(|k| c(i, j, k)));
            }
            for i in [0, n] {
                out.extend(inner().flat_map(|k| inner().map(move |j| c(i, j, k))));
            }
            for j in [0, n] {
                out.extend(inner().flat_map(|k| inner().map(move |i| c(i, j, k))));
            }
            for k in [0, n] {
                out.extend(inner().flat_map(|j| inner().map(move |i| c(i, j, k))));
            }
            out.extend(
                inner().flat_map(|k| inner().flat_map(move |j| inner().map(move |i| c(i, j, k)))),
            );
        }
        Shape::Tetrahedron => tetra(i64::from(n), [0, 0, 0], &mut out),
        Shape::Wedge => {
            let v = [
                [0, 0, 0],
                [n, 0, 0],
                [0, n, 0],
                [0, 0, n],
                [n, 0, n],
                [0, n, n],
            ];
            out.extend(v);
            for (a, b) in [
                (0, 1),
                (1, 2),
                (2, 0),
                (3, 4),
                (4, 5),
                (5, 3),
                (0, 3),
                (1, 4),
                (2, 5),
            ] {
                out.extend((1..n).map(|t| lerp(v[a], v[b], t, n)));
            }
            // Triangle interiors, lexicographic: i ≥ 1, j ≥ 1, i + j ≤ n − 1.
            let tri = move |k: u32| {
                (1..n).flat_map(move |j| (1..n.saturating_sub(j)).map(move |i| [i, j, k]))
            };
            out.extend(tri(0));
            out.extend(tri(n));
            for (a, b) in [(0, 1), (1, 2), (2, 0)] {
                for k in 1..n {
                    out.extend((1..n).map(|t| {
                        let [i, j, _] = lerp(v[a], v[b], t, n);
                        [i, j, k]
                    }));
                }
            }
            for k in 1..n {
                out.extend(tri(k));
            }
        }
    }
    out
}
