//! The GPU of a command whose GPU rows are optional (`ihos hard-cases`, `ihos sweep
//! --backend auto`): the device on any adapter, or none and why, which the command says
//! again on its summary line.

use ihos_gpu::GpuContext;

/// The device, named on stderr; or none, with a note and the reason the GPU rows are left out.
pub fn optional_gpu() -> (Option<GpuContext>, Option<String>) {
    match GpuContext::new() {
        Ok(ctx) => {
            eprintln!("gpu: {}", ctx.describe());
            (Some(ctx), None)
        }
        Err(e) => {
            eprintln!("note: {e}; the GPU rows are left out");
            (None, Some(e.to_string()))
        }
    }
}
