//! Datasets from arrays (`ihos_mesh::arrays`): cells given by their nodes' points and values,
//! checked against the analytic maps and fields the nodes were made of.

use ihos_mesh::arrays::{LagrangeBlock, from_lagrange};
use ihos_mesh::vtu::order::vtk_order;
use ihos_mesh::{Location, Shape};

/// A field of degree 2 in each local coordinate: exact in Q(2), P(2) and W(2) cells.
fn field(xi: [f64; 3]) -> f64 {
    xi[0] * xi[0] - 0.5 * xi[1] * xi[2] + 0.25 * xi[2] + 1.0
}

/// The local coordinates of a degree-`n` cell's nodes of `shape`, in VTK's order.
fn lattice(shape: Shape, n: u32) -> Vec<[f64; 3]> {
    vtk_order(shape, n)
        .into_iter()
        .map(|ijk| ijk.map(|i| 2.0 * f64::from(i) / f64::from(n) - 1.0))
        .collect()
}

/// The world points of a degree-`n` cell's nodes under `map` from local coordinates.
fn nodes(shape: Shape, n: u32, map: fn([f64; 3]) -> [f64; 3]) -> Vec<[f64; 3]> {
    lattice(shape, n).into_iter().map(map).collect()
}

/// An affine map from local coordinates.
fn affine(p: [f64; 3]) -> [f64; 3] {
    [1.0 + 0.5 * p[0], 2.0 + 0.5 * p[1] + 0.1 * p[0], 0.5 * p[2]]
}

/// A curved (quadratic) map from local coordinates.
fn bent(p: [f64; 3]) -> [f64; 3] {
    [p[0] + 0.2 * p[1] * p[1], p[1], p[2] + 0.1 * p[0] * p[0]]
}

/// Affine cells of every shape, their nodes past the vertices reversed (matched by position),
/// and a curved hexahedron bent by a quadratic map (its nodes in VTK's order), carrying a
/// field of degree 2 in the local coordinates: every cell maps local points as its map does
/// and carries the field exactly there, at the nodes and between them.
#[test]
fn cells_from_arrays_carry_the_nodes_geometry_and_values() {
    // Shape, map, nodes' world points, values.
    type Made = (Shape, fn([f64; 3]) -> [f64; 3], Vec<[f64; 3]>, Vec<f64>);
    let cells: Vec<Made> = [
        (Shape::Hexahedron, false),
        (Shape::Tetrahedron, false),
        (Shape::Wedge, false),
        (Shape::Hexahedron, true),
    ]
    .into_iter()
    .map(|(shape, curved)| {
        let map: fn([f64; 3]) -> [f64; 3] = if curved { bent } else { affine };
        let mut xi = lattice(shape, 2);
        if !curved {
            xi[shape.vertices().len()..].reverse();
        }
        let v = xi.iter().map(|&l| field(l)).collect();
        (shape, map, xi.into_iter().map(map).collect(), v)
    })
    .collect();
    let blocks: Vec<LagrangeBlock<'_>> = cells
        .iter()
        .map(|(shape, _, p, v)| LagrangeBlock {
            shape: *shape,
            nodes: p.len(),
            points: p,
            values: v,
        })
        .collect();
    let ds = from_lagrange("arrays", "f", &blocks, false).unwrap();
    assert_eq!(ds.cells.len(), 4);
    assert_eq!(ds.curved_cells().0, 1, "only the bent hexahedron is curved");
    // Local points of every shape: the nodes, and points between them.
    let inside = [[-0.6, -0.5, -0.2], [-0.3, -0.45, 0.1], [0.3, -0.45, 0.7]];
    for (cell, &(shape, map, _, _)) in ds.cells.iter().zip(&cells) {
        let points: Vec<[f64; 3]> = (lattice(shape, 2).into_iter().chain(inside))
            .filter(|&xi| shape.contains(xi, 1e-12))
            .collect();
        assert!(
            points.len() > shape.family().count(2),
            "{shape:?}: {}",
            points.len()
        );
        for xi in points {
            let (w, expected) = (cell.world(xi), map(xi));
            assert!(
                (0..3).all(|a| (w[a] - expected[a]).abs() < 1e-12),
                "{shape:?} {xi:?}: {w:?}"
            );
            let value = cell.value_at(w).expect("a point of the cell");
            assert!(
                (value - field(xi)).abs() < 1e-12,
                "{shape:?} {xi:?}: {value}"
            );
        }
    }
}

/// Bad arrays are one error naming the block or cell.
#[test]
fn bad_arrays_are_refused_naming_the_block_or_cell() {
    let p = nodes(Shape::Hexahedron, 1, affine);
    let v: Vec<f64> = p.iter().map(|&x| field(x)).collect();
    let mut nan = v.clone();
    nan[3] = f64::NAN;
    let mut flat = p.clone();
    flat[6] = flat[2];
    // Points, values, nodes per cell; the error's location and part of its message.
    type Case<'a> = (&'a [[f64; 3]], &'a [f64], usize, Option<Location>, &'a str);
    let cases: [Case<'_>; 4] = [
        (&p, &v, 9, None, "block 0: 9 nodes per cell fit no degree"),
        (&p, &v[..7], 8, None, "block 0: 8 points and 7 values"),
        (&p, &nan, 8, Some(Location::Cell(0)), "value NaN at node 3"),
        (&flat, &v, 8, Some(Location::Cell(0)), ""),
    ];
    for (points, values, nodes, location, message) in cases {
        let block = LagrangeBlock {
            shape: Shape::Hexahedron,
            nodes,
            points,
            values,
        };
        let e = from_lagrange("arrays", "f", &[block], false).unwrap_err();
        assert_eq!(e.location, location, "{e}");
        assert!(e.message.contains(message), "{e}");
        assert!(e.to_string().starts_with("arrays"), "{e}");
    }
    assert_eq!(
        from_lagrange("arrays", "f", &[], false)
            .unwrap_err()
            .message,
        "no cells"
    );
}
