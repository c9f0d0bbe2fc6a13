//! Any bytes given to the Gmsh reader (text or binary) produce a dataset or an error, never a panic, a hang or
//! an allocation beyond what the text holds.
#![no_main]

use ihos_mesh::vtu::ReadOptions;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = ihos_mesh::gmsh::read_bytes("fuzz.msh", data, 0, &ReadOptions::default());
});
