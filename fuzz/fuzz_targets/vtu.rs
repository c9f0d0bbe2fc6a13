//! Any bytes given to the VTU reader produce a dataset or an error, never a panic or a hang.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = ihos_mesh::vtu::read_bytes("fuzz.vtu", data, &Default::default());
});
