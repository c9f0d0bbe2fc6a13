//! Any bytes given to the PyFR reader as a solution (of the good mesh in tests/data/pyfr) or,
//! when the first byte is odd, as a mesh (with its good solution), produce a dataset or an
//! error, never a panic, a hang or an allocation beyond what the input holds.
#![no_main]

use ihos_mesh::pyfr;
use ihos_mesh::vtu::ReadOptions;
use libfuzzer_sys::fuzz_target;

const MESH: &[u8] = include_bytes!("../../tests/data/pyfr/box3.pyfrm");
const SOLN: &[u8] = include_bytes!("../../tests/data/pyfr/dev-0.50.pyfrs");

fuzz_target!(|data: &[u8]| {
    let Some((&which, bytes)) = data.split_first() else {
        return;
    };
    let opts = ReadOptions::default();
    let _ = if which % 2 == 1 {
        pyfr::read_bytes("fuzz.pyfrm", bytes, "good.pyfrs", SOLN, &opts)
    } else {
        pyfr::read_bytes("good.pyfrm", MESH, "fuzz.pyfrs", bytes, &opts)
    };
});
