//! PyFR's native files read as PyFR 3.1 wrote them (`tests/data/pyfr/`, README there), checked
//! against PyFR's own evaluation: `pyfr export -p double` of the same solution at its native
//! order holds the same polynomials at equispaced nodes.

use ihos_mesh::vtu::{self, Component, ReadOptions};
use ihos_mesh::{Cell, Dataset, Shape, pyfr};
use ihos_testkit::Rng;

use crate::shared_files::data;

fn native(field: &str, component: Component) -> Dataset {
    let opts = ReadOptions {
        field: Some(field.into()),
        component,
        allow_non_affine: false,
    };
    pyfr::read(
        &data("pyfr/box3.pyfrm"),
        &data("pyfr/dev-0.50.pyfrs"),
        &opts,
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

fn exported(field: &str, component: Component) -> Dataset {
    let opts = ReadOptions {
        field: Some(field.into()),
        component,
        allow_non_affine: false,
    };
    vtu::read(&data("pyfr/dev-0.50.vtu"), &opts).unwrap_or_else(|e| panic!("{e}"))
}

/// The native cell holding the exported cell `c` (located by its centre: no point is shared).
fn holding<'a>(ds: &'a Dataset, c: &Cell) -> &'a Cell {
    let k = ds
        .locate(c.world([0.0; 3]), 1e-9)
        .expect("the centre lies in a native cell");
    &ds.cells[k]
}

/// The value of `c`'s polynomial at world point `x` (through its local coordinates, which may
/// lie on the element's boundary).
fn at(c: &Cell, x: [f64; 3]) -> f64 {
    c.poly.value(c.local(x).expect("an affine cell inverts"))
}

#[test]
fn density_is_the_exported_polynomial_at_random_points() {
    let ds = native("rho", Component::Scalar);
    let vtu = exported("Density", Component::Scalar);
    assert_eq!(ds.cells.len(), 27);
    assert_eq!((ds.field.as_str(), vtu.cells.len()), ("rho", 27));
    let mut rng = Rng::new(33);
    let mut worst: f64 = 0.0;
    for c in &vtu.cells {
        let mine = holding(&ds, c);
        for _ in 0..20 {
            let xi = [0; 3].map(|_| rng.uniform(-0.95, 0.95));
            let (x, want) = (c.world(xi), c.poly.value(xi));
            let err = (at(mine, x) - want).abs() / want.abs();
            worst = worst.max(err);
        }
    }
    println!("density against pyfr export: {worst:.1e} relative");
    assert!(
        worst <= 1e-10,
        "density differs from pyfr export by {worst:.1e} relative"
    );
}

#[test]
fn primitives_are_the_exported_polynomials_at_random_points() {
    // pyfr export converts to primitive variables at the solution points and interpolates
    // those: velocity and pressure derived and fitted there are its polynomials.
    let pairs = [
        ("u", Component::Scalar, "Velocity", Component::Index(0)),
        ("v", Component::Scalar, "Velocity", Component::Index(1)),
        (
            "velocity",
            Component::Index(2),
            "Velocity",
            Component::Index(2),
        ),
        ("p", Component::Scalar, "Pressure", Component::Scalar),
    ];
    let mut rng = Rng::new(34);
    for (name, c, export, ec) in pairs {
        let (ds, vtu) = (native(name, c), exported(export, ec));
        let scale = vtu.field_range[1].abs().max(vtu.field_range[0].abs());
        let mut worst: f64 = 0.0;
        for c in &vtu.cells {
            let mine = holding(&ds, c);
            for _ in 0..10 {
                let xi = [0; 3].map(|_| rng.uniform(-0.95, 0.95));
                let err = (at(mine, c.world(xi)) - c.poly.value(xi)).abs() / scale;
                worst = worst.max(err);
            }
        }
        println!("{name} against pyfr export's {export}: {worst:.1e}");
        assert!(
            worst <= 1e-10,
            "{name}: differs from pyfr export's {export} by {worst:.1e}"
        );
    }
}

#[test]
fn derived_quantities_are_fitted_at_the_solution_points() {
    // PyFR's hexes here have Gauss–Legendre solution points: the derived polynomials take the
    // derived values exactly there.
    let g = (0.6f64).sqrt();
    let names = ["rho", "rhou", "rhov", "rhow", "E"];
    let q: Vec<Dataset> = names.iter().map(|f| native(f, Component::Scalar)).collect();
    let p = native("p", Component::Scalar);
    let speed = native("velocity", Component::Magnitude);
    let v = native("v", Component::Scalar);
    assert_eq!(speed.field, "velocity magnitude");
    let mut worst: f64 = 0.0;
    for k in 0..p.cells.len() {
        for i in 0..27 {
            let xi = [i % 3, (i / 3) % 3, i / 9].map(|j| (j as f64 - 1.0) * g);
            let s: Vec<f64> = q.iter().map(|d| d.cells[k].poly.value(xi)).collect();
            let m2 = s[1] * s[1] + s[2] * s[2] + s[3] * s[3];
            let want = [
                0.4 * (s[4] - 0.5 * m2 / s[0]),
                m2.sqrt() / s[0],
                s[2] / s[0],
            ];
            for (ds, want) in [&p, &speed, &v].iter().zip(want) {
                let got = ds.cells[k].poly.value(xi);
                worst = worst.max((got - want).abs() / want.abs().max(1.0));
            }
        }
    }
    assert!(
        worst <= 1e-12,
        "derived quantities off by {worst:.1e} at the solution points"
    );
}

#[test]
fn a_solution_alone_finds_its_mesh_and_reports_the_run() {
    let soln = data("pyfr/dev-0.00.pyfrs");
    let mesh = pyfr::find_mesh(&soln).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(mesh.file_name().unwrap(), "box3.pyfrm");
    let ds = pyfr::read(&mesh, &soln, &ReadOptions::default()).unwrap();
    assert_eq!(ds.field, "rho");
    assert!(
        ds.about[0].contains("system euler, order 2, t = 0.0"),
        "{:?}",
        ds.about
    );
    assert!(ds.about[1].contains("27 of 27 elements, order 2, solution points gauss-legendre"));
}

/// Every probe of `case` (PyFR's own shape and solution bases at random reference points,
/// `probes.py`) against the native read: position inside its cell, value to 1e-10 relative.
fn probes_agree(case: &str, mesh: &str, soln: &str) -> Dataset {
    let dir = format!("pyfr/{case}");
    let ds = pyfr::read(
        &data(&format!("{dir}/{mesh}")),
        &data(&format!("{dir}/{soln}")),
        &ReadOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let rows = crate::shared_files::probes(&format!("{dir}/{case}.probes.csv"));
    assert_eq!(rows.len(), 50);
    let mut worst: f64 = 0.0;
    for (x, cell, want) in rows {
        let c = &ds.cells[cell];
        assert!(
            c.contains(x, 1e-9),
            "{case}: probe {x:?} outside cell {cell}"
        );
        let err = (c.value_at(x).unwrap() - want).abs() / want.abs();
        worst = worst.max(err);
    }
    println!("{case}: worst probe {worst:.1e} relative");
    assert!(
        worst <= 1e-10,
        "{case}: a probe differs by {worst:.1e} relative"
    );
    ds
}

#[test]
fn single_precision_tets_with_shunn_ham_points() {
    let ds = probes_agree("tet", "tet.pyfrm", "tet-0.10.pyfrs");
    assert_eq!(ds.cells.len(), 48);
    assert!(
        ds.cells
            .iter()
            .all(|c| c.shape == Shape::Tetrahedron && c.poly.degree() == 3)
    );
}

#[test]
fn double_precision_tets_of_order_two() {
    let ds = probes_agree("tet2", "tet2.pyfrm", "tet2-0.05.pyfrs");
    assert!(
        ds.cells
            .iter()
            .all(|c| c.shape == Shape::Tetrahedron && c.poly.degree() == 2)
    );
}

#[test]
fn single_precision_prisms_of_order_three_with_gauss_lobatto_lines() {
    let ds = probes_agree("pri3", "pri3.pyfrm", "pri3-0.05.pyfrs");
    assert!(
        ds.cells
            .iter()
            .all(|c| c.shape == Shape::Wedge && c.poly.degree() == 3)
    );
    assert!(
        ds.about[1].contains("williams-shunn~gauss-legendre-lobatto"),
        "{:?}",
        ds.about
    );
}

#[test]
fn prisms_with_williams_shunn_points() {
    let ds = probes_agree("pri", "pri.pyfrm", "pri-0.10.pyfrs");
    assert!(
        ds.cells
            .iter()
            .all(|c| c.shape == Shape::Wedge && c.poly.degree() == 2)
    );
}

#[test]
fn hexes_with_gauss_lobatto_points() {
    let ds = probes_agree("hexseries", "box3.pyfrm", "hex-0.30.pyfrs");
    assert!(
        ds.cells
            .iter()
            .all(|c| c.poly.degree() == 3 && c.curved.is_none())
    );
}

#[test]
fn curved_hexes_keep_their_quadratic_geometry() {
    let ds = probes_agree("curved", "annulus.pyfrm", "curved-0.02.pyfrs");
    assert_eq!(ds.cells.len(), 12);
    assert!(
        ds.cells
            .iter()
            .all(|c| c.curved.as_ref().is_some_and(|m| m.order() == 2))
    );
    // The annulus's walls r = 1 and r = 2 are arcs of 30° per cell: a face whose corners lie
    // on one keeps its points there to the quadratic's interpolation error (2.2e-4, printed), where
    // straight faces would sag by up to R(1 − cos 15°) ≈ 0.07.
    let radius = |x: [f64; 3]| x[0].hypot(x[1]);
    let (mut faces, mut worst) = (0, 0.0f64);
    for c in &ds.cells {
        for (a, side) in [0, 1, 2].into_iter().flat_map(|a| [(a, -1.0), (a, 1.0)]) {
            // The face's point (u, v): `side` on axis `a`, u and v on the two others.
            let on_face = |u: f64, v: f64| {
                let mut p = [0.0; 3];
                p[a] = side;
                p[(a + 1) % 3] = u;
                p[(a + 2) % 3] = v;
                p
            };
            let corners = [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)];
            let r0 = radius(c.world(on_face(-1.0, -1.0)));
            let wall = [1.0, 2.0].into_iter().find(|w| (r0 - w).abs() < 1e-9);
            let Some(wall) = wall else { continue };
            if corners
                .iter()
                .any(|&(u, v)| (radius(c.world(on_face(u, v))) - wall).abs() > 1e-9)
            {
                continue;
            }
            faces += 1;
            for (u, v) in [(0.0, 0.0), (0.5, -0.5), (-0.3, 0.8)] {
                worst = worst.max((radius(c.world(on_face(u, v))) - wall).abs());
            }
        }
    }
    assert_eq!(faces, 12, "faces on the walls r = 1 and r = 2");
    println!("{faces} wall faces, points at most {worst:.1e} off their circle");
    assert!(worst < 1e-3, "a wall point is {worst:.1e} off its circle");
}

/// A solution written by two MPI ranks on a mesh partitioned in two (`pyfr partition add -p
/// scotch`, `mpiexec -n 2 pyfr run -P 2`): the mesh holds `/partitionings`, the solution its
/// rows in `/eles/hex` order with `p3-hex-parts` naming each row's rank (both ranks' rows
/// present) and a `config-0` beside `config` — read as one rank's file, to PyFR's own values at
/// the probes.
#[test]
fn a_solution_written_by_two_ranks_on_a_partitioned_mesh() {
    let ds = probes_agree("parts2", "box3.pyfrm", "parts2-0.00.pyfrs");
    assert_eq!(ds.cells.len(), 27);
    assert!(ds.about[0].contains("t = 0"), "{:?}", ds.about);
}
