//! Small hand-made files in every encoding read correctly (the malformed corpus: tests/malformed.rs).

use std::path::PathBuf;

use ihos_mesh::vtu::{self, ReadOptions};
use ihos_mesh::{Dataset, Shape, mfem};
use ihos_testkit::poly::Rng;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data")
        .join(name)
}

/// The field of the small files: x + 2y + 3z + xy (in Q(1) and in P(2)).
fn field([x, y, z]: [f64; 3]) -> f64 {
    x + 2.0 * y + 3.0 * z + x * y
}

fn check_small(ds: &Dataset, shapes: &[(Shape, u32)]) {
    assert_eq!(ds.cells.len(), shapes.len(), "{}", ds.source);
    let mut rng = Rng::new(5);
    for (c, &(shape, degree)) in ds.cells.iter().zip(shapes) {
        assert_eq!((c.shape, c.poly.degree()), (shape, degree));
        for _ in 0..100 {
            let local = rng.point(1.0);
            if !shape.contains(local, 0.0) {
                continue;
            }
            let w = c.to_world.apply(local);
            assert!(
                (c.value_at(w).unwrap() - field(w)).abs() < 1e-12,
                "{}: at {w:?}",
                ds.source
            );
        }
    }
}

#[test]
fn small_vtu_files_in_every_encoding() {
    for f in [
        "small-ascii.vtu",
        "small-zlib-base64.vtu",
        "small-appended-raw.vtu",
        "small-base64-joint.vtu",
    ] {
        let ds = vtu::read(&data(f), &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(ds.field, "u");
        check_small(&ds, &[(Shape::Hexahedron, 1), (Shape::Tetrahedron, 2)]);
    }
}

#[test]
fn small_mfem_file() {
    let ds = mfem::read(&data("small.mesh"), &data("small-l2.gf"), 0, false)
        .unwrap_or_else(|e| panic!("{e}"));
    check_small(&ds, &[(Shape::Hexahedron, 1)]);
}

/// The rows of a node-order table (`shape [type] order i,j,k …`, `#` comments): each shape,
/// order and its nodes as lattice points; `typed` tables carry the file format's type number
/// after the shape.
pub(crate) fn order_table(name: &str, typed: bool) -> Vec<(Shape, u32, Vec<[u32; 3]>)> {
    let table = std::fs::read_to_string(data(name)).unwrap();
    table
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|line| {
            let mut it = line.split_whitespace();
            let shape = match it.next().unwrap() {
                "hex" => Shape::Hexahedron,
                "tet" => Shape::Tetrahedron,
                _ => Shape::Wedge,
            };
            if typed {
                it.next();
            }
            let n: u32 = it.next().unwrap().parse().unwrap();
            let nodes = it
                .map(|t| {
                    let v: Vec<u32> = t.split(',').map(|x| x.parse().unwrap()).collect();
                    [v[0], v[1], v[2]]
                })
                .collect();
            (shape, n, nodes)
        })
        .collect()
}

#[test]
fn vtk_point_order_matches_vtk_itself() {
    // tests/data/vtk-lagrange-order.txt: VTK 9.7.2's vtkLagrange{Hexahedron,Tetra,Wedge}
    // parametric coordinates × n, for n = 1..=10.
    let rows = order_table("vtk-lagrange-order.txt", false);
    for (shape, n, want) in &rows {
        assert_eq!(
            &vtu::order::vtk_order(*shape, *n),
            want,
            "{shape:?} degree {n}"
        );
    }
    assert_eq!(rows.len(), 30);
}

#[test]
fn write_then_read_round_trips_builtins_and_shared_files() {
    let mut sets = vec![
        ihos_mesh::builtin::builtin("dg-flow").unwrap(),
        ihos_mesh::builtin::builtin("tangle").unwrap(),
    ];
    sets.push(vtu::read(&data("ngsolve-prism-p4.vtu"), &ReadOptions::default()).unwrap());
    sets.push(mfem::read(&data("small.mesh"), &data("small-l2.gf"), 0, false).unwrap());
    let mut rng = Rng::new(11);
    for ds in sets {
        let bytes = vtu::to_bytes(&ds);
        let back = vtu::read_bytes("round-trip.vtu", &bytes, &ReadOptions::default())
            .unwrap_or_else(|e| panic!("{}: {e}", ds.source));
        assert_eq!(back.cells.len(), ds.cells.len());
        assert_eq!(back.field, ds.field);
        let scale = ds.field_range[1].abs().max(ds.field_range[0].abs());
        for (a, b) in ds.cells.iter().zip(&back.cells) {
            assert_eq!((a.shape, a.poly.degree()), (b.shape, b.poly.degree()));
            for _ in 0..5 {
                let local = rng.point(1.0);
                let w = a.to_world.apply(local);
                assert!(
                    (a.value_at(w).unwrap() - b.value_at(w).unwrap()).abs() <= 1e-11 * scale,
                    "{}",
                    ds.source
                );
            }
        }
    }
}

#[test]
fn pvtu_reads_all_pieces_and_pvd_its_first_dataset() {
    let ds =
        vtu::read(&data("small.pvtu"), &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    check_small(
        &ds,
        &[
            (Shape::Hexahedron, 1),
            (Shape::Tetrahedron, 2),
            (Shape::Hexahedron, 1),
            (Shape::Tetrahedron, 2),
        ],
    );
    let ds =
        vtu::read(&data("small.pvd"), &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    check_small(&ds, &[(Shape::Hexahedron, 1), (Shape::Tetrahedron, 2)]);
}

#[test]
fn arrays_by_name_component_and_magnitude() {
    use ihos_mesh::vtu::Component;
    let path = data("small-vector.vtu");
    let read = |field: Option<&str>, component| {
        let opts = ReadOptions {
            field: field.map(str::to_owned),
            component,
            allow_non_affine: false,
        };
        vtu::read(&path, &opts).unwrap_or_else(|e| panic!("{e}"))
    };
    // Default: the first scalar array, "u", although "vel" comes first.
    assert_eq!(read(None, Component::Scalar).field, "u");
    let p = [0.3, 0.6, 0.2];
    let u = field(p);
    for (component, want) in [
        (Component::Index(0), u),
        (Component::Index(1), -2.0 * u),
        (Component::Index(2), 3.0),
    ] {
        let ds = read(Some("vel"), component);
        assert!(
            (ds.cells[0].value_at(p).unwrap() - want).abs() < 1e-12,
            "{component:?}"
        );
    }
    // The magnitude is fitted at the nodes: exact at nodes, not a polynomial in between.
    let ds = read(Some("vel"), Component::Magnitude);
    let node = [1.0, 1.0, 1.0];
    let want = (5.0 * field(node).powi(2) + 9.0).sqrt();
    assert!((ds.cells[0].value_at(node).unwrap() - want).abs() < 1e-12);
    let err = vtu::read(
        &path,
        &ReadOptions {
            field: Some("vel".into()),
            component: Component::Index(3),
            allow_non_affine: false,
        },
    )
    .unwrap_err();
    assert!(
        err.to_string()
            .contains("component 3 requested of a 3-component array"),
        "{err}"
    );
    let err = vtu::read(
        &path,
        &ReadOptions {
            field: Some("pressure".into()),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(
        err.to_string().contains("no DataArray \"pressure\""),
        "{err}"
    );
}

#[test]
fn a_bent_lagrange_cell_is_curved_unless_the_affine_fit_is_asked_for() {
    let text = std::fs::read_to_string(data("small-ascii.vtu")).unwrap();
    // Bend the tetrahedron's first edge: its midpoint (node 12, u = 2.5) moves off the
    // straight edge.
    let curved = text.replacen("2.5 0.0 0.0", "2.5 0.05 0.0", 1);
    let ds = vtu::read_bytes("curved.vtu", curved.as_bytes(), &ReadOptions::default()).unwrap();
    assert!(ds.cells[0].curved.is_none());
    let tet = &ds.cells[1];
    assert_eq!(tet.geometry_order(), 2);
    // The edge's midpoint (local (0, −1, −1)) is where the node was moved, and the field
    // there is the node's value.
    let moved = tet.world([0.0, -1.0, -1.0]);
    assert!(
        ihos_mesh::affine::dist(moved, [2.5, 0.05, 0.0]) < 1e-12,
        "{moved:?}"
    );
    assert!((tet.value_at([2.5, 0.05, 0.0]).unwrap() - 2.5).abs() < 1e-12);
    let opts = ReadOptions {
        allow_non_affine: true,
        ..Default::default()
    };
    let ds = vtu::read_bytes("curved.vtu", curved.as_bytes(), &opts).unwrap();
    assert!(ds.cells[1].curved.is_none());
    assert!(
        ds.geometry_deviation > 0.01 && ds.geometry_deviation < 0.1,
        "{}",
        ds.geometry_deviation
    );
}

#[test]
fn lagrange_nodes_are_matched_by_position_in_any_order() {
    // VTK's old and new hexahedron orders differ in two vertical edges; any order of the
    // non-vertex nodes must give the same polynomial.
    let text = std::fs::read_to_string(data("small-ascii.vtu")).unwrap();
    let shuffled = text.replacen("12 13 14 15 16 17<", "17 15 13 16 14 12<", 1);
    assert_ne!(text, shuffled);
    let a = vtu::read_bytes("a.vtu", text.as_bytes(), &ReadOptions::default()).unwrap();
    let b = vtu::read_bytes("b.vtu", shuffled.as_bytes(), &ReadOptions::default()).unwrap();
    for (x, y) in a.cells.iter().zip(&b.cells) {
        let diff = x
            .poly
            .coeffs()
            .iter()
            .zip(y.poly.coeffs())
            .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
        assert!(diff < 1e-13, "{diff}");
    }
}
