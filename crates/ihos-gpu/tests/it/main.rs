//! The integration tests of ihos-gpu, one module per area, built as one test binary (one link
//! instead of one per file).

mod curved;
mod device_loss;
mod embedded;
mod gpu_vs_cpu;
mod pipelines;

/// The device for a GPU test, named in the log, or `None` (skip) where there is none and
/// `IHOS_REQUIRE_GPU=1` is not set.
fn gpu_context() -> Option<ihos_gpu::GpuContext> {
    ihos_testkit::device_or_skip(ihos_gpu::GpuContext::new, ihos_gpu::GpuContext::describe)
}
