//! Curved cells from the solvers' files: MFEM meshes with order-3 nodes (H1 and the legacy
//! `Cubic` collection) and MFEM's own ParaView (VTK Lagrange) export of them read as curved
//! cells whose geometry and field reproduce MFEM's own values (`tests/data/curved/make.py`: world points by MFEM's element
//! transformation, values by `GridFunction::GetValue`) and the analytic field `|x|²`.

use ihos_mesh::vtu::{self, ReadOptions};
use ihos_mesh::{Dataset, mfem};

use crate::shared_files::{data, probes};

fn curved(name: &str) -> String {
    format!("curved/{name}")
}

fn read_mfem(name: &str) -> Dataset {
    mfem::read(
        &data(&curved(&format!("{name}.mesh"))),
        &data(&curved(&format!("{name}.gf"))),
        0,
        false,
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

/// Every probe of `name` lies in its cell and in that cell's world bounds, where the field
/// is MFEM's value; the point is found by `locate` too, in a cell of the same value; and
/// `analytic`, when given, is the field.
fn check(ds: &Dataset, name: &str, analytic: Option<fn([f64; 3]) -> f64>) {
    let rows = probes(&curved(&format!("{name}.probes.csv")));
    assert_eq!(rows.len(), 100);
    for (p, cell, want) in rows {
        let c = &ds.cells[cell];
        assert!(
            c.contains(p, 1e-9),
            "{name}: cell {cell} does not hold {p:?}"
        );
        let [lo, hi] = c.world_bounds();
        assert!(
            (0..3).all(|a| lo[a] <= p[a] && p[a] <= hi[a]),
            "{name}: {p:?} outside the hull"
        );
        let got = c.value_at(p).expect("inverted inside the cell");
        assert!(
            (got - want).abs() < 1e-11,
            "{name}: cell {cell} at {p:?}: {got} vs MFEM's {want}"
        );
        if let Some(f) = analytic {
            assert!((got - f(p)).abs() < 1e-10, "{name}: {got} vs {}", f(p));
        }
        let found = ds.locate(p, 1e-9).expect("located");
        let v = ds.cells[found].value_at(p).unwrap();
        assert!(
            (v - want).abs() < 1e-11,
            "{name}: located in {found}: {v} vs {want}"
        );
    }
}

fn radius_squared(p: [f64; 3]) -> f64 {
    p.iter().map(|x| x * x).sum()
}

#[test]
fn curved_mfem_meshes_and_mfems_vtk_export_reproduce_mfems_values() {
    for shape in ["hex", "tet", "prism"] {
        let name = format!("shell-{shape}-g3");
        let ds = read_mfem(&name);
        let n = ds.cells.len();
        // Every cell of the bent shell is curved, at the nodes' order 3.
        assert_eq!(ds.curved_cells(), (n, [(3, n)].into()), "{name}");
        check(&ds, &name, Some(radius_squared));
        // MFEM's ParaView export holds the same cubic geometry as order-6 Lagrange cells.
        let path = data(&curved(&format!("{name}.vtu")));
        let vtk = vtu::read(&path, &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(vtk.curved_cells(), (n, [(6, n)].into()), "{name}.vtu");
        check(&vtk, &name, Some(radius_squared));
    }
    // MFEM's own example meshes: toroid-hex (H1_3D_P3 nodes), escher-p3 (tetrahedra) and
    // fichera-q3 (hexahedra) in the legacy `Cubic` collection.
    for name in ["toroid-hex", "escher-p3", "fichera-q3"] {
        let ds = read_mfem(name);
        let n = ds.cells.len();
        assert_eq!(ds.curved_cells(), (n, [(3, n)].into()), "{name}");
        check(&ds, name, None);
    }
}

#[test]
fn a_curved_dataset_is_bounded_by_its_cells_hulls() {
    // The shell is r ∈ [1, 2], angle ∈ [0, π/2], z ∈ [0, 1]; the order-3 interpolant of its
    // circular arcs bulges by a few thousandths, and the hull adds little.
    let ds = read_mfem("shell-hex-g3");
    let [lo, hi] = ds.bounds();
    for a in 0..3 {
        let want_hi = [2.0, 2.0, 1.0][a];
        assert!(lo[a] > -1e-3 && lo[a] <= 1e-12, "{lo:?}");
        assert!(hi[a] >= want_hi - 1e-12 && hi[a] < want_hi + 0.01, "{hi:?}");
    }
}

#[test]
fn convert_writes_curved_cells_that_read_back() {
    let ds = read_mfem("shell-tet-g3");
    let bytes = vtu::to_bytes(&ds);
    let back = vtu::read_bytes("back.vtu", &bytes, &ReadOptions::default()).unwrap();
    assert_eq!(back.curved_cells().0, ds.cells.len());
    check(&back, "shell-tet-g3", Some(radius_squared));
    // A file of version 1.0 orders its hexahedra's vertical edges otherwise: curved
    // hexahedra there are refused, naming the first.
    let mut old = vtu::to_bytes(&read_mfem("shell-hex-g3"));
    let at = old
        .windows(13)
        .position(|w| w == b"version=\"2.2\"")
        .unwrap();
    old[at..at + 13].copy_from_slice(b"version=\"1.0\"");
    let err = vtu::read_bytes("old.vtu", &old, &ReadOptions::default()).unwrap_err();
    assert_eq!(err.location, Some(ihos_mesh::Location::Cell(0)), "{err}");
    assert!(
        err.to_string().contains("version 1.0") && err.to_string().contains("4 such cell(s)"),
        "{err}"
    );
}

#[test]
fn an_inverted_curved_cell_is_an_error_naming_it() {
    // The last node of the file is an interior node of the last element (MFEM numbers
    // vertices, then edges, faces and interiors): moved far outside, it folds that element.
    let text = std::fs::read_to_string(data(&curved("shell-hex-g3.mesh"))).unwrap();
    let lines: Vec<&str> = text.trim_end().lines().collect();
    let (last, rest) = lines.split_last().unwrap();
    let moved: Vec<String> = last
        .split_whitespace()
        .map(|x| (x.parse::<f64>().unwrap() + 40.0).to_string())
        .collect();
    assert_eq!(
        moved.len(),
        3,
        "the nodes are byVDIM, one node per line: {last}"
    );
    let folded = format!("{}\n{}\n", rest.join("\n"), moved.join(" "));
    let gf = std::fs::read_to_string(data(&curved("shell-hex-g3.gf"))).unwrap();
    let err = mfem::read_str("folded.mesh", &folded, "f.gf", &gf, 0, false).unwrap_err();
    assert_eq!(err.path, "folded.mesh", "{err}");
    assert_eq!(err.location, Some(ihos_mesh::Location::Cell(3)), "{err}");
    assert!(err.to_string().contains("inverted or degenerate"), "{err}");
}

/// The same data with straight cells: no curved cell left, every field kept, each fit the
/// least-squares map of its cell's geometry (the fit's image of the reference centre within a
/// tenth of the cell's size of the map's).
#[test]
fn affine_fits_straighten_every_curved_cell_and_keep_the_fields() {
    for name in ["shell-hex-g3", "shell-tet-g3", "shell-prism-g3"] {
        let ds = read_mfem(name);
        assert!(ds.has_curved_cells(), "{name}");
        let fits = ds.affine_fits();
        assert!(!fits.has_curved_cells(), "{name}");
        assert_eq!(fits.cells.len(), ds.cells.len());
        for (c, f) in ds.cells.iter().zip(&fits.cells) {
            assert_eq!(c.poly, f.poly, "{name}");
            let v = c.shape.vertices();
            let centre = [0, 1, 2].map(|a| v.iter().map(|p| p[a]).sum::<f64>() / v.len() as f64);
            let [lo, hi] = c.world_bounds();
            let size = ihos_mesh::vec3::norm(ihos_mesh::vec3::sub(hi, lo));
            let off = ihos_mesh::vec3::norm(ihos_mesh::vec3::sub(c.world(centre), f.world(centre)));
            assert!(off < 0.1 * size, "{name}: {off} of {size}");
        }
    }
}
