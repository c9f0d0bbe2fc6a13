//! The device for GPU tests. The kit does not depend on ihos-gpu (so the CPU crates' test
//! binaries neither wait for nor link wgpu): a GPU test passes the constructor it opens, as in
//! `device_or_skip(GpuContext::new, GpuContext::describe)`.

/// Writes a line to the process's stderr handle directly: the test harness captures only the
/// `print!` family, so this stays visible in `cargo test` output.
fn uncaptured(line: &str) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr(), "{line}");
}

/// Opens a device for a test with `open`, printing the adapter (`describe`) it uses.
///
/// Returns `None` (the test should return, i.e. skip) after printing the reason when no
/// adapter exists. Both lines go straight to the process's stderr, past the test harness's
/// output capture, so a CI log always shows which device ran the GPU tests.
///
/// # Panics
/// When no adapter exists and the environment sets `IHOS_REQUIRE_GPU=1` (CI does), so that CI
/// cannot pass without running the GPU tests.
pub fn device_or_skip<C, E: std::fmt::Display>(
    open: impl FnOnce() -> Result<C, E>,
    describe: impl Fn(&C) -> String,
) -> Option<C> {
    let required = std::env::var("IHOS_REQUIRE_GPU").is_ok_and(|v| v == "1");
    match open() {
        Ok(ctx) => {
            uncaptured(&format!("GPU test adapter: {}", describe(&ctx)));
            Some(ctx)
        }
        Err(e) if required => panic!("IHOS_REQUIRE_GPU=1 but no usable adapter: {e}"),
        Err(e) => {
            uncaptured(&format!("skipping GPU test: {e}"));
            None
        }
    }
}
