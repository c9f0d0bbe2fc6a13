//! Any text given to the MFEM reader (mesh and grid function split at the first NUL byte)
//! produces a dataset or an error, never a panic or a hang.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let (mesh, gf) = text.split_once('\0').unwrap_or((&text, ""));
    let _ = ihos_mesh::mfem::read_str("fuzz.mesh", mesh, "fuzz.gf", gf, 0, false);
});
