//! Gmsh's node order of its complete Lagrange hexahedra, tetrahedra and prisms, as lattice
//! points: vertices; each edge's interior nodes from its first vertex to its second; each
//! face's interior as an element of two orders less in the face's own vertex order (triangles
//! three less); then the interior — a hexahedron (tetrahedron) of two (four) orders less,
//! recursively, and for prisms, per interior node of the triangle of three orders less, the
//! line of two orders less (its ends, then its inside). Checked against the coordinates Gmsh
//! 4.15 itself reports for every type up to order 10 (`tests/data/gmsh-node-order.txt`).

use crate::Shape;

type P = [i64; 3];

/// Gmsh's edges, as vertex pairs.
const HEX_EDGES: [[usize; 2]; 12] = [
    [0, 1],
    [0, 3],
    [0, 4],
    [1, 2],
    [1, 5],
    [2, 3],
    [2, 6],
    [3, 7],
    [4, 5],
    [4, 7],
    [5, 6],
    [6, 7],
];
const TET_EDGES: [[usize; 2]; 6] = [[0, 1], [1, 2], [2, 0], [3, 0], [3, 2], [3, 1]];
const PRISM_EDGES: [[usize; 2]; 9] = [
    [0, 1],
    [0, 2],
    [0, 3],
    [1, 2],
    [1, 4],
    [2, 5],
    [3, 4],
    [3, 5],
    [4, 5],
];
/// Gmsh's faces, each in the vertex order its interior nodes follow.
const HEX_FACES: [[usize; 4]; 6] = [
    [0, 3, 2, 1],
    [0, 1, 5, 4],
    [0, 4, 7, 3],
    [1, 2, 6, 5],
    [2, 3, 7, 6],
    [4, 5, 6, 7],
];
const TET_FACES: [[usize; 3]; 4] = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [3, 1, 2]];
const PRISM_TRIANGLES: [[usize; 3]; 2] = [[0, 2, 1], [3, 4, 5]];
const PRISM_QUADS: [[usize; 4]; 3] = [[0, 1, 4, 3], [0, 3, 5, 2], [1, 2, 5, 4]];

/// The nodes of Gmsh's `shape` of order `n` (≥ 1), as points of the lattice `{0..n}` of the
/// reference element (hexahedron `((u+1)/2, (v+1)/2, (w+1)/2)·n`, tetrahedron `(u, v, w)·n`,
/// prism `(u, v, (w+1)/2)·n` in Gmsh's reference coordinates).
pub fn gmsh_order(shape: Shape, n: u32) -> Vec<[u32; 3]> {
    let n = i64::from(n);
    let mut out = Vec::new();
    match shape {
        Shape::Hexahedron => hex(n, [0, 0, 0], &mut out),
        Shape::Tetrahedron => tet(n, [0, 0, 0], &mut out),
        Shape::Wedge => prism(n, &mut out),
    }
    out.into_iter()
        .map(|p| p.map(|c| u32::try_from(c).expect("lattice points are non-negative")))
        .collect()
}

/// `gmsh_order` in ihos's local coordinates (`[-1, 1]` per lattice axis).
pub fn gmsh_nodes(shape: Shape, n: u32) -> Vec<[f64; 3]> {
    let scale = 2.0 / f64::from(n);
    gmsh_order(shape, n)
        .into_iter()
        .map(|p| p.map(|c| f64::from(c) * scale - 1.0))
        .collect()
}

fn add(a: P, b: P) -> P {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `a + s·(b − a)/n + t·(d − a)/n`, exact on the lattice.
fn along(a: P, b: P, d: P, s: i64, t: i64, n: i64) -> P {
    [0, 1, 2].map(|k| a[k] + (s * (b[k] - a[k]) + t * (d[k] - a[k])) / n)
}

/// The vertices `v` scaled to order `n` and offset by `o`.
fn corners(unit: &[P], n: i64, o: P) -> Vec<P> {
    unit.iter().map(|u| add(o, u.map(|c| c * n))).collect()
}

fn edges(v: &[P], list: &[[usize; 2]], n: i64, out: &mut Vec<P>) {
    for &[a, b] in list {
        for j in 1..n {
            out.push(along(v[a], v[b], v[a], j, 0, n));
        }
    }
}

/// A quadrilateral of order `m` in the lattice square `(s, t) ∈ {0..m}²`, Gmsh's order.
fn quad(m: i64, out: &mut Vec<[i64; 2]>, o: i64) {
    if m < 0 {
        return;
    }
    if m == 0 {
        out.push([o, o]);
        return;
    }
    let v = [[0, 0], [m, 0], [m, m], [0, m]];
    out.extend(v.map(|p| [p[0] + o, p[1] + o]));
    for k in 0..4 {
        let (a, b) = (v[k], v[(k + 1) % 4]);
        for j in 1..m {
            out.push([0, 1].map(|c| o + a[c] + j * (b[c] - a[c]) / m));
        }
    }
    quad(m - 2, out, o + 1);
}

/// A triangle of order `m` in the lattice `s, t ≥ 0, s + t ≤ m`, Gmsh's order.
fn triangle(m: i64, out: &mut Vec<[i64; 2]>, o: i64) {
    if m < 0 {
        return;
    }
    if m == 0 {
        out.push([o, o]);
        return;
    }
    let v = [[0, 0], [m, 0], [0, m]];
    out.extend(v.map(|p| [p[0] + o, p[1] + o]));
    for k in 0..3 {
        let (a, b) = (v[k], v[(k + 1) % 3]);
        for j in 1..m {
            out.push([0, 1].map(|c| o + a[c] + j * (b[c] - a[c]) / m));
        }
    }
    triangle(m - 3, out, o + 1);
}

/// Face `f`'s interior of an element of order `n` (vertices `v`): the face's own lattice
/// points of `inner` (offset by one from its first vertex).
fn face(v: &[P], f: &[usize], n: i64, inner: &[[i64; 2]], out: &mut Vec<P>) {
    let (a, b) = (v[f[0]], v[f[1]]);
    let d = v[*f.last().expect("a face")];
    for &[s, t] in inner {
        out.push(along(a, b, d, s + 1, t + 1, n));
    }
}

fn hex(n: i64, o: P, out: &mut Vec<P>) {
    if n < 0 {
        return;
    }
    if n == 0 {
        out.push(add(o, [0, 0, 0]));
        return;
    }
    let unit: [P; 8] = [
        [0, 0, 0],
        [1, 0, 0],
        [1, 1, 0],
        [0, 1, 0],
        [0, 0, 1],
        [1, 0, 1],
        [1, 1, 1],
        [0, 1, 1],
    ];
    let v = corners(&unit, n, o);
    out.extend(&v);
    edges(&v, &HEX_EDGES, n, out);
    let mut inner = Vec::new();
    quad(n - 2, &mut inner, 0);
    for f in &HEX_FACES {
        face(&v, f, n, &inner, out);
    }
    hex(n - 2, add(o, [1, 1, 1]), out);
}

fn tet(n: i64, o: P, out: &mut Vec<P>) {
    if n < 0 {
        return;
    }
    if n == 0 {
        out.push(o);
        return;
    }
    let unit: [P; 4] = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]];
    let v = corners(&unit, n, o);
    out.extend(&v);
    edges(&v, &TET_EDGES, n, out);
    let mut inner = Vec::new();
    triangle(n - 3, &mut inner, 0);
    for f in &TET_FACES {
        face(&v, f, n, &inner, out);
    }
    tet(n - 4, add(o, [1, 1, 1]), out);
}

fn prism(n: i64, out: &mut Vec<P>) {
    let unit: [P; 6] = [
        [0, 0, 0],
        [1, 0, 0],
        [0, 1, 0],
        [0, 0, 1],
        [1, 0, 1],
        [0, 1, 1],
    ];
    let v = corners(&unit, n, [0, 0, 0]);
    out.extend(&v);
    edges(&v, &PRISM_EDGES, n, out);
    let mut tri = Vec::new();
    triangle(n - 3, &mut tri, 0);
    for f in &PRISM_TRIANGLES {
        face(&v, f, n, &tri, out);
    }
    let mut sq = Vec::new();
    quad(n - 2, &mut sq, 0);
    for f in &PRISM_QUADS {
        face(&v, f, n, &sq, out);
    }
    // The interior: each node of the inner triangle, with the inner line through it.
    let line: Vec<i64> = if n >= 2 {
        [1, n - 1]
            .into_iter()
            .chain(2..n - 1)
            .take((n - 1) as usize)
            .collect()
    } else {
        Vec::new()
    };
    for [s, t] in tri {
        for &k in &line {
            out.push([s + 1, t + 1, k]);
        }
    }
}
