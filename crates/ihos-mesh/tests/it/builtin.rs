//! The built-in datasets: right shapes and degrees, right fields, DG-like discontinuity.

use std::collections::BTreeSet;

use ihos_mesh::{Shape, builtin};
use ihos_testkit::poly::Rng;

#[test]
fn tangle_is_the_exact_polynomial() {
    let ds = builtin::builtin("tangle").unwrap();
    assert_eq!(ds.cells.len(), 64);
    let mut rng = Rng::new(1);
    for _ in 0..500 {
        let p = rng.point(3.0);
        let c = ds.locate(p, 1e-12).expect("the grid covers [-3,3]³");
        let [x, y, z] = p;
        let want =
            x.powi(4) - 5.0 * x * x + y.powi(4) - 5.0 * y * y + z.powi(4) - 5.0 * z * z + 11.8;
        assert!(
            (ds.cells[c].value_at(p).unwrap() - want).abs() < 1e-10,
            "at {p:?}"
        );
    }
}

#[test]
fn dg_flow_mixes_shapes_degrees_and_frames_and_is_discontinuous() {
    let ds = builtin::builtin("dg-flow").unwrap();
    let shapes: BTreeSet<_> = ds.cells.iter().map(|c| format!("{:?}", c.shape)).collect();
    assert_eq!(shapes.len(), 3, "{shapes:?}");
    let degrees: BTreeSet<u32> = ds.cells.iter().map(|c| c.poly.degree()).collect();
    assert_eq!(degrees, (3..=6).collect());
    assert!(
        ds.cells.iter().any(|c| c.to_world.det() < 0.0),
        "some frames reflected"
    );
    assert!(
        ds.cells
            .iter()
            .any(|c| c.shape == Shape::Hexahedron && c.to_world.a[0][0] == 0.0),
        "some rotated"
    );
    let sizes: BTreeSet<u64> = ds
        .cells
        .iter()
        .map(|c| (c.to_world.det().abs() * 1e6).round() as u64)
        .collect();
    assert!(sizes.len() > 1, "h-adaptive: cells of different sizes");
    // Near the analytic density, but not continuous: two cells sharing a point disagree.
    let mut rng = Rng::new(2);
    let mut jumps = 0;
    for _ in 0..400 {
        let p = [
            rng.uniform(0.0, 2.0),
            rng.uniform(0.0, 1.0),
            rng.uniform(0.0, 1.0),
        ];
        let owners: Vec<usize> = (0..ds.cells.len())
            .filter(|&i| ds.cells[i].contains(p, 1e-9))
            .collect();
        assert!(!owners.is_empty(), "{p:?} is covered");
        let v = ds.cells[owners[0]].value_at(p).unwrap();
        assert!((0.5..1.3).contains(&v), "density {v} at {p:?}");
    }
    // Vertices shared by two cells: the two polynomials disagree there.
    for (i, c) in ds.cells.iter().enumerate() {
        for v in c.world_vertices() {
            for d in ds.cells.iter().skip(i + 1) {
                if d.contains(v, 1e-9)
                    && (c.value_at(v).unwrap() - d.value_at(v).unwrap()).abs() > 1e-9
                {
                    jumps += 1;
                }
            }
        }
        if i > 40 {
            break;
        }
    }
    assert!(jumps > 0, "DG data jumps across cells");
}

#[test]
fn large_has_about_35000_cells_of_degree_3() {
    let t = std::time::Instant::now();
    let ds = builtin::builtin("large").unwrap();
    println!(
        "large: {} cells built in {:.2?}",
        ds.cells.len(),
        t.elapsed()
    );
    assert!((34_000..36_000).contains(&ds.cells.len()));
    assert!(ds.cells.iter().all(|c| c.poly.degree() == 3));
    for s in Shape::ALL {
        assert!(ds.cells.iter().any(|c| c.shape == s));
    }
    assert!(builtin::builtin("nope").is_none());
}

#[test]
fn a_builtins_second_field_lives_on_the_same_cells() {
    assert_eq!(builtin::fields("dg-flow"), ["density", "pressure"]);
    let density = builtin::builtin("dg-flow").unwrap();
    let pressure = builtin::builtin_field("dg-flow", "pressure").unwrap();
    assert_eq!(pressure.field, "pressure");
    assert_eq!(density.cells.len(), pressure.cells.len());
    for (a, b) in density.cells.iter().zip(&pressure.cells) {
        assert_eq!(a.to_world, b.to_world);
    }
    let p = [0.7, 0.45, 0.2];
    let c = density.locate(p, 0.0).unwrap();
    // Low pressure in the vortex core, below the ambient 1 + 0.12 (x − 1).
    assert!(pressure.cells[c].value_at(p).unwrap() < 0.85);
    assert!(builtin::builtin_field("dg-flow", "nope").is_none());
    assert!(builtin::builtin_field("tangle", "tangle").is_some());
}
