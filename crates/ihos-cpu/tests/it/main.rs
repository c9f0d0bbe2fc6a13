//! The integration tests of ihos-cpu, one module per area, built as one test binary (one link
//! instead of one per file).

mod certified;
mod clip;
mod coverage;
mod curved;
mod exact;
mod ftle;
mod ihos_vs_exact;
mod linear;
mod phase1;
mod session;
mod thinning;
