//! Every file of the malformed corpus (`tests/data/malformed/`, one per failure class) gets one
//! line naming the file and what is wrong — never a panic — and is refused before the reader
//! holds more memory than a small multiple of what it was given. A test binary of its own: the
//! allocator counting the memory is the process's.

use std::path::{Path, PathBuf};

use ihos_mesh::vtu::{self, ReadOptions};
use ihos_mesh::{Dataset, gmsh, mfem, pyfr};
use peak_alloc::PeakAlloc;

#[global_allocator]
static MEMORY: PeakAlloc = PeakAlloc;

/// The most a reader may hold at once, beyond what it held before, for `input` bytes read.
fn memory_bound(input: usize) -> usize {
    MEMORY_PER_BYTE * input + (256 << 10)
}

const MEMORY_PER_BYTE: usize = 16;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data")
        .join(name)
}

/// Reads `path` by its extension: a PyFR solution with the good mesh, a PyFR mesh with the
/// good solution, an MFEM mesh and grid function in one file (split at a `----GF----` line);
/// the error's text and the bytes given to the reader.
fn read_any(path: &Path) -> (Result<Dataset, String>, usize) {
    let name = path.display().to_string();
    let size = |p: &Path| std::fs::metadata(p).map_or(0, |m| m.len() as usize);
    let opts = ReadOptions::default();
    let (result, partner) = if name.ends_with(".pyfrs") {
        let mesh = data("pyfr/box3.pyfrm");
        (pyfr::read(&mesh, path, &opts), size(&mesh))
    } else if name.ends_with(".pyfrm") {
        let soln = data("pyfr/dev-0.50.pyfrs");
        (pyfr::read(path, &soln, &opts), size(&soln))
    } else if name.ends_with(".msh") {
        (gmsh::read(path, &opts), 0)
    } else if name.ends_with(".mfem") {
        let text = String::from_utf8_lossy(&std::fs::read(path).unwrap()).into_owned();
        let (mesh, gf) = text.split_once("\n----GF----\n").unwrap();
        (mfem::read_str(&name, mesh, &name, gf, 0, false), 0)
    } else {
        (vtu::read(path, &opts), 0)
    };
    (result.map_err(|e| e.to_string()), size(path) + partner)
}

#[test]
fn malformed_corpus_errors_cleanly_within_bounded_memory() {
    let expected = std::fs::read_to_string(data("malformed/EXPECTED")).unwrap();
    let mut checked = 0;
    let mut failures = Vec::new();
    for line in expected.lines().filter(|l| !l.starts_with('#')) {
        let (file, substring) = line.split_once('\t').unwrap();
        let path = data(&format!("malformed/{file}"));
        let before = MEMORY.current_usage();
        MEMORY.reset_peak_usage();
        let result = std::panic::catch_unwind(|| read_any(&path));
        let held = MEMORY.peak_usage().saturating_sub(before);
        let Ok((result, input)) = result else {
            failures.push(format!("{file}: the reader panicked"));
            continue;
        };
        if held > memory_bound(input) {
            failures.push(format!(
                "{file}: held {held} bytes reading {input} ({:.1} per byte)",
                held as f64 / input as f64
            ));
        }
        let Err(msg) = result else {
            failures.push(format!("{file}: read without error"));
            continue;
        };
        if !msg.starts_with(&path.display().to_string())
            || msg.contains('\n')
            || !msg.contains(substring)
        {
            failures.push(format!(
                "{file}: expected one line naming the file and containing \"{substring}\": {msg}"
            ));
        }
        println!(
            "{file}: {held} bytes held for {input} read: {}",
            msg.rsplit_once(".vtu: ")
                .or(msg.rsplit_once(".mfem: "))
                .or(msg.rsplit_once(".pyfrs: "))
                .or(msg.rsplit_once(".pyfrm: "))
                .or(msg.rsplit_once(".msh: "))
                .map_or(&*msg, |m| m.1)
        );
        checked += 1;
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert_eq!(checked, 70);
}
