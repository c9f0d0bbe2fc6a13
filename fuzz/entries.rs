//! What each fuzz target does with its bytes. The targets (`fuzz_targets/*.rs`, run by
//! `scripts/fuzz.py`) and the replay of the committed corpora (`fuzz/seeds/<target>.seeds`,
//! replayed by `cargo test` in `crates/ihos-cli/tests/it/fuzz_seeds.rs`) both call [`run`], so
//! a seed replays exactly what the fuzzer ran. For any input each gives a value or an error:
//! never a panic, a hang, or an allocation beyond a small multiple of what the input holds.

use std::path::Path;

use ihos_mesh::vtu::{self, ReadOptions};
use ihos_mesh::{gmsh, mfem, pyfr};

/// What a target does with an input.
pub type Target = fn(&[u8]);

/// The targets, by name: the name of the target's file in `fuzz_targets/` and of its seeds
/// (`seeds/<name>.seeds`).
pub const TARGETS: &[(&str, Target)] = &[
    ("vtu", vtu_file),
    ("collection", collection),
    ("mfem", mfem_files),
    ("pyfr", pyfr_files),
    ("gmsh", gmsh_file),
    ("scene", scene),
    ("script", script),
    ("probe", probe),
];

/// Runs target `name` on `data`.
///
/// # Panics
/// For a name not in [`TARGETS`].
pub fn run(name: &str, data: &[u8]) {
    let (_, target) = TARGETS
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap_or_else(|| panic!("no fuzz target {name}"));
    target(data);
}

/// A `.vtu` file.
fn vtu_file(data: &[u8]) {
    let _ = vtu::read_bytes("fuzz.vtu", data, &ReadOptions::default());
}

/// A `.pvd` collection, or (first byte odd) a `.pvtu` file's list of pieces.
fn collection(data: &[u8]) {
    let Some((&which, bytes)) = data.split_first() else {
        return;
    };
    if which % 2 == 1 {
        let _ = vtu::pieces(Path::new("fuzz.pvtu"), bytes);
    } else {
        let _ = vtu::collection_bytes(Path::new("fuzz.pvd"), bytes);
    }
}

/// An MFEM mesh and grid function, split at the first NUL byte.
fn mfem_files(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let (mesh, gf) = text.split_once('\0').unwrap_or((&text, ""));
    let _ = mfem::read_str("fuzz.mesh", mesh, "fuzz.gf", gf, 0, false);
}

/// A PyFR solution of the good mesh in `tests/data/pyfr` or, when the first byte is odd, a
/// mesh with its good solution.
fn pyfr_files(data: &[u8]) {
    const MESH: &[u8] = include_bytes!("../tests/data/pyfr/box3.pyfrm");
    const SOLN: &[u8] = include_bytes!("../tests/data/pyfr/dev-0.50.pyfrs");
    let Some((&which, bytes)) = data.split_first() else {
        return;
    };
    let opts = ReadOptions::default();
    let _ = if which % 2 == 1 {
        pyfr::read_bytes("fuzz.pyfrm", bytes, "good.pyfrs", SOLN, &opts)
    } else {
        pyfr::read_bytes("good.pyfrm", MESH, "fuzz.pyfrs", bytes, &opts)
    };
}

/// A Gmsh `.msh` file, text or binary.
fn gmsh_file(data: &[u8]) {
    let _ = gmsh::read_bytes("fuzz.msh", data, 0, &ReadOptions::default());
}

/// A scene file and, after the first NUL byte, an isovalue list as `--iso` gives it (numbers
/// separated by spaces or commas), resolved into settings and the surfaces' isovalues.
fn scene(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let (toml, isos) = text.split_once('\0').unwrap_or((&text, ""));
    let Ok(iso) = isos
        .split([' ', ',', '\n'])
        .filter(|t| !t.is_empty())
        .map(str::parse::<f64>)
        .collect::<Result<Vec<f64>, _>>()
    else {
        return;
    };
    let Ok(parsed) = ihos::Scene::parse(toml, Path::new("fuzz.toml")) else {
        return;
    };
    let overrides = ihos::Overrides {
        iso,
        ..Default::default()
    };
    if let Ok(settings) = ihos::Settings::resolve_scene(parsed, &overrides, (64, 64)) {
        let _ = ihos_scene::render::isovalues(&settings.scene, [0.0, 1.0]);
    }
}

/// A viewer script (`ihos view --script`).
fn script(data: &[u8]) {
    let _ = ihos_viewer::script::Script::parse(&String::from_utf8_lossy(data));
}

/// A probe CSV (`ihos probe --points`).
fn probe(data: &[u8]) {
    let _ = ihos::probe::parse("fuzz.csv", &String::from_utf8_lossy(data));
}
