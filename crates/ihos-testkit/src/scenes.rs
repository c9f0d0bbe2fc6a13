//! Scenes shared by the render tests.

use std::path::PathBuf;

use ihos_mesh::{Dataset, builtin, vtu};

/// A file of the workspace's `tests/data` (real solver output and made test files; see its
/// README for provenance).
pub fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data")
        .join(name)
}

/// The isovalue of [`curved_shell`]'s sphere: `|x|² = 2.5`.
pub const SHELL_ISO: f64 = 2.5;

/// MFEM's bent shell of `shape` (`hex`, `tet` or `prism`; `tests/data/curved/`): curved cells
/// of geometry order 3 carrying `|x|²` exactly, so that [`SHELL_ISO`]'s isosurface is a sphere,
/// which lies inside the shell (`1.22 ≤ r ≤ 1.58` against `1 ≤ r ≤ 2`) and is cut only by its
/// flat faces `x = 0`, `y = 0`, `z = 0`, `z = 1`.
///
/// # Panics
/// When the fixture cannot be read (a test failure).
pub fn curved_shell(shape: &str) -> Dataset {
    let dir = data("curved");
    ihos_mesh::mfem::read(
        &dir.join(format!("shell-{shape}-g3.mesh")),
        &dir.join(format!("shell-{shape}-g3.gf")),
        0,
        false,
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

/// A camera facing [`curved_shell`]'s sphere from outside the shell.
pub fn facing_the_shell() -> ihos_core::Camera {
    ihos_core::Camera {
        eye: [4.2, 3.6, 2.0],
        target: [1.0, 1.0, 0.5],
        ..ihos_core::Camera::framing([[0.0; 3], [2.0, 2.0, 1.0]])
    }
}

/// The built-ins `tangle` and `dg-flow` and the shared PyFR and NGSolve files, each with an
/// isovalue that crosses it.
///
/// # Panics
/// When a file cannot be read (a broken checkout).
pub fn scenes() -> Vec<(Dataset, f64)> {
    let read = |f: &str| vtu::read(&data(f), &Default::default()).unwrap_or_else(|e| panic!("{e}"));
    vec![
        (builtin::builtin("tangle").expect("a built-in"), 0.0),
        (builtin::builtin("dg-flow").expect("a built-in"), 0.9),
        (read("pyfr-tgv-hex-p4.vtu"), 1.02),
        (read("ngsolve-tet-p4.vtu"), 0.5),
        (read("ngsolve-prism-p4.vtu"), 0.5),
    ]
}

/// The thin-sheet field: `T₁₀(x) + y²/10` on one Q(10) hexahedron `[-1,1]³` (the identity
/// map), drawn at 0. Its ten sheets are slightly bent planes near the roots of `T₁₀`,
/// `cos((2k−1)π/20)`, as little as 0.1 apart towards `x = ±1`: closer than the spacing of the
/// paper's 10³ seeds (0.22), so the fixed lattice leaves whole sheets without samples.
///
/// # Panics
/// Never: the polynomial and the map are valid.
pub fn thin_sheets() -> Dataset {
    // T₁₀(x) = 512x¹⁰ − 1280x⁸ + 1120x⁶ − 400x⁴ + 50x² − 1.
    let t10 = [
        (10, 512.0),
        (8, -1280.0),
        (6, 1120.0),
        (4, -400.0),
        (2, 50.0),
        (0, -1.0),
    ];
    let poly = ihos_poly::Poly::from_fn(ihos_poly::Family::Q, 10, |[i, j, k]| {
        let x = t10.iter().find(|&&(e, _)| e == i).map_or(0.0, |&(_, c)| c);
        match (j, k) {
            (0, 0) => x,
            (2, 0) if i == 0 => 0.1,
            _ => 0.0,
        }
    })
    .expect("a Q(10) polynomial");
    unit_cube(poly, "T10(x) + y^2/10", [-1.0, 1.1])
}

/// One hexahedron `[-1,1]³` (the identity map) carrying `poly`, a dataset named for `field`
/// whose nodal range is `field_range`.
///
/// # Panics
/// Never: the identity is a regular map.
pub fn unit_cube(poly: ihos_poly::Poly, field: &str, field_range: [f64; 2]) -> Dataset {
    let cell = ihos_mesh::Cell::new(
        ihos_mesh::Shape::Hexahedron,
        ihos_mesh::Affine::IDENTITY,
        poly,
    )
    .expect("the identity is regular");
    Dataset {
        source: field.into(),
        field: field.into(),
        cells: vec![cell],
        field_range,
        fit_residual: 0.0,
        geometry_deviation: 0.0,
        about: Vec::new(),
    }
}
