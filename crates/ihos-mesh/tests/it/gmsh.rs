//! Gmsh's own files: its node order against the coordinates Gmsh reports, and `.msh` meshes
//! with node data read against Gmsh's own evaluation (`gmsh.view.probe`) at probe points.

use ihos_mesh::gmsh::{self, order::gmsh_order};
use ihos_mesh::vtu::ReadOptions;
use ihos_mesh::{Dataset, Shape};

use crate::shared_files::data;

#[test]
fn node_order_matches_gmsh_itself() {
    // tests/data/gmsh-node-order.txt: Gmsh 4.15.2's getElementProperties, as lattice points.
    let rows = crate::readers::order_table("gmsh-node-order.txt", true);
    for (shape, n, want) in &rows {
        assert_eq!(&gmsh_order(*shape, *n), want, "{shape:?} order {n}");
    }
    assert_eq!(rows.len(), 28);
}

/// `(x, y, z, value)` rows of a Gmsh probes file.
fn probes(name: &str) -> Vec<([f64; 3], f64)> {
    std::fs::read_to_string(data(name))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('x') && !l.trim().is_empty())
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|s| s.trim().parse().unwrap()).collect();
            ([f[0], f[1], f[2]], f[3])
        })
        .collect()
}

/// The file's first view (step `step`) against Gmsh's own probe values: every point in some
/// cell, the value to 1e-12 of the field's range.
fn agrees(file: &str, step: usize, probe_file: &str) -> Dataset {
    let ds = gmsh::read_step(
        &data(&format!("gmsh/{file}")),
        step,
        &ReadOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let rows = probes(&format!("gmsh/{probe_file}"));
    assert_eq!(rows.len(), 50);
    let range = ds.field_range[1] - ds.field_range[0];
    let mut worst: f64 = 0.0;
    for (x, want) in rows {
        let k = ds
            .locate(x, 1e-9)
            .unwrap_or_else(|| panic!("{file}: no cell holds {x:?}"));
        let err = (ds.cells[k].value_at(x).unwrap() - want).abs() / range;
        worst = worst.max(err);
    }
    println!("{file} step {step}: worst probe {worst:.1e} of the range");
    assert!(
        worst <= 1e-12,
        "{file}: a probe differs by {worst:.1e} of the range"
    );
    ds
}

#[test]
fn node_data_is_gmshs_own_interpolation_on_every_shape() {
    let hex = agrees("hex-o3.nodedata.msh", 0, "hex-o3.nodedata.probes.csv");
    assert_eq!(hex.cells.len(), 8);
    assert!(
        hex.cells
            .iter()
            .all(|c| c.poly.degree() == 3 && c.curved.is_none())
    );
    let tet = agrees("tet-o4.nodedata.msh", 0, "tet-o4.nodedata.probes.csv");
    assert!(
        tet.cells
            .iter()
            .all(|c| c.shape == Shape::Tetrahedron && c.poly.degree() == 4)
    );
    let pri = agrees("pri-o2.nodedata.msh", 0, "pri-o2.nodedata.probes.csv");
    assert!(
        pri.cells
            .iter()
            .all(|c| c.shape == Shape::Wedge && c.poly.degree() == 2)
    );
    // Format 2.2 and binary 4.1 hold the same mesh and view.
    let old = agrees("hex-o3.nodedata.v22.msh", 0, "hex-o3.nodedata.probes.csv");
    assert_eq!(old.cells.len(), hex.cells.len());
    let binary = agrees("hex-o3.nodedata.bin.msh", 0, "hex-o3.nodedata.probes.csv");
    for (a, b) in binary.cells.iter().zip(&hex.cells) {
        let (x, y) = (a.world([0.3, -0.2, 0.7]), b.world([0.3, -0.2, 0.7]));
        assert!((0..3).all(|k| (x[k] - y[k]).abs() < 1e-12), "{x:?} {y:?}");
        let worst = (a.poly.coeffs().iter().zip(b.poly.coeffs()))
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        // ASCII holds 16 significant digits.
        assert!(worst < 1e-12, "binary and text differ by {worst:e}");
    }
}

#[test]
fn curved_hexahedra_keep_their_quadratic_geometry() {
    let ds = agrees(
        "hex-o2-curved.nodedata.msh",
        0,
        "hex-o2-curved.nodedata.probes.csv",
    );
    assert_eq!(ds.cells.len(), 24);
    let (curved, orders) = ds.curved_cells();
    assert!(curved > 0 && orders.keys().all(|&o| o == 2), "{orders:?}");
}

#[test]
fn a_view_at_three_times_is_three_steps() {
    let path = data("gmsh/hex-o3.timeseries.msh");
    let times = gmsh::steps(&path, &ReadOptions::default()).unwrap();
    assert_eq!(times, [0.0, 0.5, 1.25]);
    for step in 0..3 {
        let ds = agrees(
            "hex-o3.timeseries.msh",
            step,
            &format!("hex-o3.timeseries.step{step}.probes.csv"),
        );
        assert!(
            ds.about[0].contains(&format!("step {step} of 3")),
            "{:?}",
            ds.about
        );
    }
    let err = gmsh::read_step(&path, 3, &ReadOptions::default()).unwrap_err();
    assert!(
        err.to_string().contains("has no step 3 (it has 3)"),
        "{err}"
    );
}

#[test]
fn element_node_data_is_the_polynomial_of_its_interpolation_scheme() {
    // Degree-4 monomial schemes (identity on hex-o3, mixed coefficients on the others) on
    // meshes of order 3, 4 and 2; the oracle applies the scheme at Gmsh's own inverse map.
    for (file, degree) in [
        ("hex-o3.interp.msh", 4),
        ("tet-o4.interp.msh", 4),
        ("pri-o2.interp.msh", 4),
        ("hex-o2-curved.interp.msh", 4),
    ] {
        let probes = file.replace(".msh", ".probes.csv");
        let ds = agrees(file, 0, &probes);
        assert!(ds.cells.iter().all(|c| c.poly.degree() == degree), "{file}");
    }
}
