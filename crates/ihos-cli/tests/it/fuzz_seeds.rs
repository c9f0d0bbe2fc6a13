//! The committed fuzz corpora (`fuzz/seeds/<target>.seeds`, each a target's inputs one after
//! another as a little-endian u32 length and the bytes, merged by `scripts/fuzz.py`) replayed
//! through the very code the fuzz targets run (`fuzz/entries.rs`): every parser a user's file
//! reaches — the readers, `.pvd`/`.pvtu` lists, scene files with isovalue lists, viewer
//! scripts, probe CSVs — still takes each input the fuzzer once found interesting without a
//! panic.

use std::path::Path;

#[path = "../../../../fuzz/entries.rs"]
mod entries;

/// The inputs of a `.seeds` file.
fn inputs(bytes: &[u8]) -> Vec<&[u8]> {
    let mut out = Vec::new();
    let mut rest = bytes;
    while !rest.is_empty() {
        let (len, tail) = rest.split_at_checked(4).expect("a length");
        let n = u32::from_le_bytes(len.try_into().unwrap()) as usize;
        let (input, tail) = tail.split_at_checked(n).expect("the bytes of a length");
        out.push(input);
        rest = tail;
    }
    out
}

#[test]
fn every_committed_fuzz_input_replays_without_a_panic() {
    let seeds = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/seeds");
    let mut failed = Vec::new();
    for (name, _) in entries::TARGETS {
        let file = seeds.join(format!("{name}.seeds"));
        let bytes = std::fs::read(&file)
            .unwrap_or_else(|e| panic!("{}: {e} (every target has seeds)", file.display()));
        let all = inputs(&bytes);
        assert!(all.len() >= 10, "{}: {} seeds", file.display(), all.len());
        for (k, data) in all.into_iter().enumerate() {
            if std::panic::catch_unwind(|| entries::run(name, data)).is_err() {
                failed.push(format!("{name} seed {k}"));
            }
        }
    }
    assert!(failed.is_empty(), "panicked on: {failed:?}");
}
