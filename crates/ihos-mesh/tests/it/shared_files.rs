//! The real solver files load, and at every probe point the converted polynomial reproduces
//! the producing library's value to 1e-9 relative to the field range.

use std::path::PathBuf;

use ihos_mesh::vtu::{self, ReadOptions};
use ihos_mesh::{Dataset, Shape};

pub(crate) fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data")
        .join(name)
}

/// `(x, y, z, cell, value)` rows of a probes file.
pub(crate) fn probes(name: &str) -> Vec<([f64; 3], usize, f64)> {
    let text = std::fs::read_to_string(data(name)).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('x') && !l.trim().is_empty())
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|s| s.trim().parse().unwrap()).collect();
            ([f[0], f[1], f[2]], f[3] as usize, f[4])
        })
        .collect()
}

fn check_probes(ds: &Dataset, probe_file: &str) {
    let rows = probes(probe_file);
    assert!(rows.len() >= 100);
    let range = ds.field_range[1] - ds.field_range[0];
    let mut worst: f64 = 0.0;
    for (p, cell, want) in rows {
        let c = &ds.cells[cell];
        assert!(
            c.contains(p, 1e-9),
            "{}: probe {p:?} not inside its cell {cell}",
            ds.source
        );
        let err = (c.value_at(p).unwrap() - want).abs() / range;
        worst = worst.max(err);
        assert!(
            err <= 1e-9,
            "{}: cell {cell} at {p:?}: {} vs {want} (rel {err:e})",
            ds.source,
            c.value_at(p).unwrap()
        );
    }
    println!(
        "{}: worst probe error {worst:.1e} of the range, fit residual {:.1e}",
        ds.source, ds.fit_residual
    );
}

fn load(name: &str) -> Dataset {
    vtu::read(&data(name), &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn pyfr_hex_probes() {
    let ds = load("pyfr-tgv-hex-p4.vtu");
    assert_eq!(ds.cells.len(), 512);
    assert_eq!(ds.field, "Density");
    assert!(
        ds.cells
            .iter()
            .all(|c| c.shape == Shape::Hexahedron && c.poly.degree() == 4)
    );
    let [lo, hi] = ds.field_range;
    assert!(
        (0.97..0.98).contains(&lo) && (1.05..1.06).contains(&hi),
        "{lo} {hi}"
    );
    check_probes(&ds, "pyfr-tgv-hex-p4.probes.csv");
}

#[test]
fn ngsolve_tet_probes_raw_and_ascii() {
    for file in ["ngsolve-tet-p4.vtu", "ngsolve-tet-p4-ascii.vtu"] {
        let ds = load(file);
        assert_eq!(ds.cells.len(), 648);
        assert!(
            ds.cells
                .iter()
                .all(|c| c.shape == Shape::Tetrahedron && c.poly.degree() == 4)
        );
        check_probes(&ds, "ngsolve-tet-p4.probes.csv");
    }
}

#[test]
fn ngsolve_prism_probes_raw_and_zlib_base64() {
    for file in ["ngsolve-prism-p4.vtu", "ngsolve-prism-p4-zlib-base64.vtu"] {
        let ds = load(file);
        assert_eq!(ds.cells.len(), 250);
        assert!(
            ds.cells
                .iter()
                .all(|c| c.shape == Shape::Wedge && c.poly.degree() == 4)
        );
        check_probes(&ds, "ngsolve-prism-p4.probes.csv");
    }
}

fn load_mfem() -> Dataset {
    ihos_mesh::mfem::read(
        &data("mfem-tgv-hex-p4.mesh"),
        &data("mfem-tgv-hex-p4-rho.gf"),
        0,
        false,
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn mfem_hex_probes() {
    let ds = load_mfem();
    assert_eq!(ds.cells.len(), 512);
    assert!(
        ds.cells
            .iter()
            .all(|c| c.shape == Shape::Hexahedron && c.poly.degree() == 4)
    );
    check_probes(&ds, "mfem-tgv-hex-p4-rho.probes.csv");
}

#[test]
fn pyfr_and_mfem_taylor_green_agree() {
    // Same problem, same mesh, two solvers: they agree to 2.7e-8 at random points (printed).
    let (pyfr, mfem) = (load("pyfr-tgv-hex-p4.vtu"), load_mfem());
    let mut rng = ihos_testkit::poly::Rng::new(0x7A6);
    let [lo, hi] = pyfr.bounds();
    let mut worst: f64 = 0.0;
    for _ in 0..300 {
        // Cell interiors only: DG fields are two-valued on faces.
        let p = [0, 1, 2].map(|a| rng.uniform(lo[a], hi[a]));
        let (Some(a), Some(b)) = (pyfr.locate(p, -1e-6), mfem.locate(p, -1e-6)) else {
            continue;
        };
        let diff = (pyfr.cells[a].value_at(p).unwrap() - mfem.cells[b].value_at(p).unwrap()).abs();
        worst = worst.max(diff);
    }
    println!("PyFR vs MFEM: worst difference {worst:.1e}");
    assert!(worst < 1e-6, "PyFR and MFEM differ by {worst:e}");
}

/// A random local point inside the shape's reference element.
fn inside(rng: &mut ihos_testkit::poly::Rng, shape: Shape) -> [f64; 3] {
    loop {
        let p = rng.point(1.0);
        if shape.contains(p, 0.0) {
            return p;
        }
    }
}

#[test]
fn cell_ranges_contain_sampled_values_and_cull_against_brute_force() {
    let mut rng = ihos_testkit::poly::Rng::new(0xC0);
    for (file, iso) in [
        ("pyfr-tgv-hex-p4.vtu", 1.02),
        ("ngsolve-tet-p4.vtu", 0.5),
        ("ngsolve-prism-p4.vtu", 0.5),
    ] {
        let ds = load(file);
        let ranges = ds.cell_ranges();
        for (c, r) in ds.cells.iter().zip(&ranges) {
            for _ in 0..200 {
                let v = c.poly.value(inside(&mut rng, c.shape));
                assert!(r[0] <= v && v <= r[1], "{file}: {v} outside {r:?}");
            }
        }
        let active = ds.range_tree().query(iso);
        let brute: Vec<usize> = (0..ranges.len())
            .filter(|&i| ranges[i][0] <= iso && iso <= ranges[i][1])
            .collect();
        assert_eq!(active, brute);
        let box_active = ds
            .cells
            .iter()
            .filter(|c| {
                let [lo, hi] = c.poly.bernstein_box().range();
                lo <= iso && iso <= hi
            })
            .count();
        println!(
            "{file}: iso {iso}: {} of {} cells active ({} with box enclosures)",
            active.len(),
            ds.cells.len(),
            box_active
        );
        assert!(active.len() <= box_active);
    }
}

#[test]
fn mfem_l2_tets_prisms_and_h1_probes() {
    // hex-h1-p4: vertex numbers shuffled, so H1 edge and face dofs meet every orientation.
    // Files written by PyMFEM 4.10 (see tests/data/README.md), probes by GridFunction::GetValue.
    for tag in [
        "tet-l2-p3",
        "prism-l2t1-p4",
        "tet-h1-p1",
        "hex-h1-p4",
        "tet-h1-p4",
        "prism-h1-p3",
    ] {
        let ds = ihos_mesh::mfem::read(
            &data(&format!("mfem-{tag}.mesh")),
            &data(&format!("mfem-{tag}.gf")),
            0,
            false,
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let rows = probes(&format!("mfem-{tag}.probes.csv"));
        assert_eq!(rows.len(), 100);
        let range = ds.field_range[1] - ds.field_range[0];
        for (p, cell, want) in rows {
            let got = ds.cells[cell].value_at(p).unwrap();
            assert!(
                (got - want).abs() <= 1e-9 * range,
                "{tag}: cell {cell} at {p:?}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn mfem_order_two_nodes_affine_read_and_curved_are_refused_unless_allowed() {
    // Geometry as H1_3D_P2 nodes (through MFEM's global dof numbering), affine: probes match.
    let ds = ihos_mesh::mfem::read(
        &data("mfem-hex-h1nodes-p2.mesh"),
        &data("mfem-hex-h1nodes-p2.gf"),
        0,
        false,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(ds.geometry_deviation, 0.0);
    let range = ds.field_range[1] - ds.field_range[0];
    for (p, cell, want) in probes("mfem-hex-h1nodes-p2.probes.csv") {
        assert!(
            (ds.cells[cell].value_at(p).unwrap() - want).abs() <= 1e-9 * range,
            "cell {cell} at {p:?}"
        );
    }
    // The same mesh bent by x += 0.08 sin(πy): curved cells of order 2, or with the affine
    // fits allowed, their best affine fits.
    let (mesh, gf) = (data("mfem-hex-curved.mesh"), data("mfem-hex-curved.gf"));
    let ds = ihos_mesh::mfem::read(&mesh, &gf, 0, false).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(ds.curved_cells(), (12, [(2, 12)].into()));
    assert_eq!(ds.geometry_deviation, 0.0);
    let ds = ihos_mesh::mfem::read(&mesh, &gf, 0, true).unwrap_or_else(|e| panic!("{e}"));
    // The same least-squares deviation computed with PyMFEM's element dofs and numpy: 0.1377087…
    assert!(
        (ds.geometry_deviation - 0.137_708_730_873_378).abs() < 1e-9,
        "{}",
        ds.geometry_deviation
    );
}

#[test]
fn mfem_vector_functions_by_component_in_both_orderings() {
    let rows = probes("mfem-vector.probes.csv");
    assert_eq!(rows.len(), 60);
    for ordering in ["bynodes", "byvdim"] {
        let gf = data(&format!("mfem-vector-h1-p3-{ordering}.gf"));
        let ds = ihos_mesh::mfem::read(&data("mfem-vector.mesh"), &gf, 1, false)
            .unwrap_or_else(|e| panic!("{e}"));
        for &(p, cell, want) in &rows {
            assert!(
                (ds.cells[cell].value_at(p).unwrap() - want).abs() < 1e-10,
                "{ordering}: cell {cell}"
            );
        }
        let err = ihos_mesh::mfem::read(&data("mfem-vector.mesh"), &gf, 3, false).unwrap_err();
        assert!(
            err.to_string()
                .contains("component 3 requested of a 3-component function"),
            "{err}"
        );
    }
}
