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
