//! The criterion benchmarks of the ihos workspace, in `benches/`: `cargo bench -p ihos-bench
//! --bench eval` (the polynomial evaluators, per family, degree and precision) and `--bench
//! readers` (the readers, the fitting and the interval tree). They live in a package of their
//! own so that `cargo test --workspace` does not build criterion; this library is empty.
