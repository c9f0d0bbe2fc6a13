//! MFEM's numbering of H1 degrees of freedom, reproduced: which global dof each node of each
//! element carries, and where MFEM's H1 nodes sit in the reference element.
//!
//! Global dofs are vertex dofs first (the vertex index), then `n − 1` per edge, then the face
//! interiors (`(n − 1)²` per quadrilateral, `(n − 1)(n − 2)/2` per triangle), then the element
//! interiors. Edges and faces are numbered in order of first appearance: elements in order,
//! each element's edges and faces in MFEM's local order. Along an edge the dofs run from the
//! smaller global vertex to the larger. A face's dofs are laid out in the frame of the face as
//! its first element lists it: on a quadrilateral, lexicographically with the first vertex as
//! origin, the fast axis towards the second vertex and the slow one towards the fourth; on a
//! triangle, by the barycentric weights `(i, j)` of its second and third vertices, `j` slowest.
//! Element interiors follow MFEM's native order (lexicographic for hexahedra; `k`, then `j`,
//! then `i` for tetrahedra; level by level for prisms). All of it was checked against PyMFEM
//! 4.10 on meshes with shuffled vertex numbers (every edge and face orientation), degrees 2–6.
//!
//! Nodes are indexed by the integer coordinates `c` of the family's exponent lattice
//! ([`ihos_poly::exponents`]): a hexahedron's tensor index, a tetrahedron's barycentric
//! `(λ₁, λ₂, λ₃)` with `λ₀ = n − i − j − k`, a prism's triangle barycentric `(λ₁, λ₂)` and level
//! `k`.

use std::collections::HashMap;

use crate::Shape;

type C = [i64; 3];

/// MFEM's local edges and faces of each shape (vertex order shared with VTK).
fn edges(shape: Shape) -> &'static [[usize; 2]] {
    match shape {
        Shape::Hexahedron => &[
            [0, 1],
            [1, 2],
            [3, 2],
            [0, 3],
            [4, 5],
            [5, 6],
            [7, 6],
            [4, 7],
            [0, 4],
            [1, 5],
            [2, 6],
            [3, 7],
        ],
        Shape::Tetrahedron => &[[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]],
        Shape::Wedge => &[
            [0, 1],
            [1, 2],
            [2, 0],
            [3, 4],
            [4, 5],
            [5, 3],
            [0, 3],
            [1, 4],
            [2, 5],
        ],
    }
}

fn faces(shape: Shape) -> &'static [&'static [usize]] {
    match shape {
        Shape::Hexahedron => &[
            &[3, 2, 1, 0],
            &[0, 1, 5, 4],
            &[1, 2, 6, 5],
            &[2, 3, 7, 6],
            &[3, 0, 4, 7],
            &[4, 5, 6, 7],
        ],
        Shape::Tetrahedron => &[&[1, 2, 3], &[0, 3, 2], &[0, 1, 3], &[0, 2, 1]],
        Shape::Wedge => &[
            &[0, 2, 1],
            &[3, 4, 5],
            &[0, 1, 4, 3],
            &[1, 2, 5, 4],
            &[2, 0, 3, 5],
        ],
    }
}

/// The integer coordinates of local vertex `v` on the degree-`n` lattice.
fn corner(shape: Shape, n: i64, v: usize) -> C {
    let unit: [i64; 3] = match shape {
        Shape::Hexahedron => [
            ((v & 1) ^ ((v >> 1) & 1)) as i64,
            ((v >> 1) & 1) as i64,
            (v >> 2) as i64,
        ],
        Shape::Tetrahedron => [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]][v],
        Shape::Wedge => [
            [0, 0, 0],
            [1, 0, 0],
            [0, 1, 0],
            [0, 0, 1],
            [1, 0, 1],
            [0, 1, 1],
        ][v],
    };
    unit.map(|u| u * n)
}

/// The local vertices whose closure holds node `c`: one for a vertex node, an edge's two, a
/// face's vertices, or all of them for an interior node.
fn support(shape: Shape, n: i64, c: C) -> Vec<usize> {
    let [i, j, k] = c;
    match shape {
        Shape::Hexahedron => (0..8)
            .filter(|&v| {
                let p = corner(shape, n, v);
                (0..3).all(|d| !(c[d] == 0 || c[d] == n) || p[d] == c[d])
            })
            .collect(),
        Shape::Tetrahedron => [n - i - j - k, i, j, k]
            .iter()
            .enumerate()
            .filter(|(_, l)| **l > 0)
            .map(|(v, _)| v)
            .collect(),
        Shape::Wedge => {
            let tri: Vec<usize> = [n - i - j, i, j]
                .iter()
                .enumerate()
                .filter(|(_, l)| **l > 0)
                .map(|(v, _)| v)
                .collect();
            let levels: &[usize] = if k == 0 {
                &[0]
            } else if k == n {
                &[3]
            } else {
                &[0, 3]
            };
            levels
                .iter()
                .flat_map(|&l| tri.iter().map(move |&t| t + l))
                .collect()
        }
    }
}

fn sub(a: C, b: C) -> C {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: C, b: C) -> i64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Steps of node `c` from lattice point `o` along the lattice edge `o → p` (`n` steps long).
fn steps(c: C, o: C, p: C, n: i64) -> i64 {
    let e = sub(p, o);
    dot(sub(c, o), e) * n / dot(e, e)
}

/// Barycentric weights `(α, β)·n` of node `c` in the triangle `p0, p1, p2`.
fn tri_coords(c: C, p0: C, p1: C, p2: C, n: i64) -> (i64, i64) {
    let (a, b, r) = (sub(p1, p0), sub(p2, p0), sub(c, p0));
    let (aa, ab, bb, ar, br) = (dot(a, a), dot(a, b), dot(b, b), dot(a, r), dot(b, r));
    let det = aa * bb - ab * ab;
    ((ar * bb - br * ab) * n / det, (br * aa - ar * ab) * n / det)
}

/// The interior nodes of a triangle of degree `n` in MFEM's order: `j` slowest, `i` fastest.
fn triangle_interior(n: i64) -> impl Iterator<Item = (i64, i64)> {
    (1..n).flat_map(move |j| (1..n - j).map(move |i| (i, j)))
}

fn face_dofs(len: usize, n: i64) -> usize {
    let q = (n - 1) as usize;
    if len == 4 {
        q * q
    } else {
        q * q.saturating_sub(1) / 2
    }
}

/// The interior nodes of one element in MFEM's native order.
fn interior(shape: Shape, n: i64) -> Vec<C> {
    let mut out = Vec::new();
    match shape {
        Shape::Hexahedron => {
            for k in 1..n {
                for j in 1..n {
                    for i in 1..n {
                        out.push([i, j, k]);
                    }
                }
            }
        }
        Shape::Tetrahedron => {
            for k in 1..n {
                for j in 1..n - k {
                    for i in 1..n - j - k {
                        out.push([i, j, k]);
                    }
                }
            }
        }
        Shape::Wedge => {
            for k in 1..n {
                out.extend(triangle_interior(n).map(|(i, j)| [i, j, k]));
            }
        }
    }
    out
}

/// For every element, the global dof of each of its nodes in the family's exponent order, and
/// the total number of dofs.
pub fn dofs(elements: &[(Shape, Vec<usize>)], nv: usize, degree: u32) -> (Vec<Vec<usize>>, usize) {
    let n = i64::from(degree);
    let q = (n - 1) as usize;
    let mut edge_id: HashMap<[usize; 2], usize> = HashMap::new();
    // Sorted vertices → (number, dof offset, vertices as first listed).
    let mut face_id: HashMap<Vec<usize>, (usize, Vec<usize>)> = HashMap::new();
    let mut face_total = 0;
    for (shape, v) in elements {
        for &[a, b] in edges(*shape) {
            let mut key = [v[a], v[b]];
            key.sort_unstable();
            let next = edge_id.len();
            edge_id.entry(key).or_insert(next);
        }
        for f in faces(*shape) {
            let stored: Vec<usize> = f.iter().map(|&l| v[l]).collect();
            let mut key = stored.clone();
            key.sort_unstable();
            face_id.entry(key).or_insert_with(|| {
                let off = face_total;
                face_total += face_dofs(f.len(), n);
                (off, stored)
            });
        }
    }
    let edge_base = nv;
    let face_base = edge_base + edge_id.len() * q;
    let mut interior_base = face_base + face_total;
    let mut out = Vec::with_capacity(elements.len());
    for (shape, v) in elements {
        let shape = *shape;
        let inner = interior(shape, n);
        let inner_index: HashMap<C, usize> =
            inner.iter().enumerate().map(|(i, &c)| (c, i)).collect();
        let pos = |l: usize| corner(shape, n, l);
        let local_of = |g: usize| {
            v.iter()
                .position(|&x| x == g)
                .expect("a vertex of the element")
        };
        let mut dofs = Vec::with_capacity(shape.family().count(degree));
        for e in ihos_poly::exponents(shape.family(), degree) {
            let c = e.map(i64::from);
            let sup = support(shape, n, c);
            let on_edge = edges(shape)
                .iter()
                .find(|ab| sup.len() == 2 && ab.iter().all(|x| sup.contains(x)));
            let on_face = faces(shape)
                .iter()
                .find(|f| sup.len() == f.len() && f.iter().all(|x| sup.contains(x)));
            let dof = if sup.len() == 1 {
                v[sup[0]]
            } else if let Some(&[a, b]) = on_edge {
                let (lo, hi) = if v[a] < v[b] { (a, b) } else { (b, a) };
                let mut key = [v[a], v[b]];
                key.sort_unstable();
                edge_base + edge_id[&key] * q + (steps(c, pos(lo), pos(hi), n) - 1) as usize
            } else if let Some(f) = on_face {
                let mut key: Vec<usize> = f.iter().map(|&l| v[l]).collect();
                key.sort_unstable();
                let (off, stored) = &face_id[&key];
                let s: Vec<C> = stored.iter().map(|&g| pos(local_of(g))).collect();
                let within = if f.len() == 4 {
                    let (u, w) = (steps(c, s[0], s[1], n), steps(c, s[0], s[3], n));
                    (u - 1) as usize + q * (w - 1) as usize
                } else {
                    let (i, j) = tri_coords(c, s[0], s[1], s[2], n);
                    triangle_interior(n)
                        .position(|t| t == (i, j))
                        .expect("a face-interior node")
                };
                face_base + off + within
            } else {
                interior_base + inner_index[&c]
            };
            dofs.push(dof);
        }
        interior_base += inner.len();
        out.push(dofs);
    }
    (out, interior_base)
}

/// MFEM's H1 node positions (local coordinates) of `shape` and `degree` in the family's
/// exponent order, from the closed 1D points `cp` (Gauss–Lobatto on `[0, 1]`): tensor points
/// on hexahedra, `(cp[λ₁], cp[λ₂], cp[λ₃]) / Σ cp[λ]` on tetrahedra, the triangle analogue times
/// `cp[k]` on prisms.
pub fn node_positions(shape: Shape, degree: u32, cp: &[f64]) -> Vec<[f64; 3]> {
    let n = degree as usize;
    ihos_poly::exponents(shape.family(), degree)
        .map(|e| {
            let [i, j, k] = e.map(|x| x as usize);
            let unit = match shape {
                Shape::Hexahedron => [cp[i], cp[j], cp[k]],
                Shape::Tetrahedron => {
                    let w = cp[i] + cp[j] + cp[k] + cp[n - i - j - k];
                    [cp[i] / w, cp[j] / w, cp[k] / w]
                }
                Shape::Wedge => {
                    let w = cp[i] + cp[j] + cp[n - i - j];
                    [cp[i] / w, cp[j] / w, cp[k]]
                }
            };
            unit.map(|x| 2.0 * x - 1.0)
        })
        .collect()
}
