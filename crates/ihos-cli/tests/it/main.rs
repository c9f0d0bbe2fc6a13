//! The integration tests of ihos-cli, one module per area, built as one test binary (one link
//! instead of one per file).

mod cli;
mod doc_tables;
mod fuzz_seeds;
mod pyfr;
mod view;

/// The device for a GPU test, named in the log, or `None` (skip) where there is none and
/// `IHOS_REQUIRE_GPU=1` is not set.
fn gpu_context() -> Option<ihos_gpu::GpuContext> {
    ihos_testkit::device_or_skip(ihos_gpu::GpuContext::new, ihos_gpu::GpuContext::describe)
}
