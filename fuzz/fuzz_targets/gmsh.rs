//! Any text given to the Gmsh reader produces a dataset or an error, never a panic, a hang or
//! an allocation beyond what the text holds.
#![no_main]

use ihos_mesh::vtu::ReadOptions;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let _ = ihos_mesh::gmsh::read_str("fuzz.msh", &text, 0, &ReadOptions::default());
});
