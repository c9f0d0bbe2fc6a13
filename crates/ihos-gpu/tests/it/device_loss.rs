//! A device lost during a session: the next render fails with one line saying so.

use std::sync::Arc;

use ihos_core::{Camera, DepthMode, Isovalues, NoProgress, Params, PreparedDataset, RenderSession};
use ihos_gpu::GpuRenderer;

#[test]
fn a_lost_device_fails_the_next_render_in_one_line() {
    let Some(ctx) = crate::gpu_context() else {
        return;
    };
    let data = Arc::new(PreparedDataset::new(ihos_mesh::builtin::tangle()));
    let camera = Camera::framing(data.bounds());
    let mut session = RenderSession::new(GpuRenderer::new(ctx.clone()), data).unwrap();
    let isos = Isovalues::new(vec![0.0]).unwrap();
    let render = |s: &mut RenderSession<GpuRenderer>, isos: &Isovalues| {
        s.render(
            isos,
            &Params::default(),
            &camera,
            (32, 32),
            DepthMode::Quad,
            &NoProgress,
        )
    };
    assert!(render(&mut session, &isos).is_ok());
    ctx.device.destroy();
    let other = Isovalues::new(vec![0.5]).unwrap();
    let e = render(&mut session, &other).unwrap_err().to_string();
    println!("{e}");
    assert!(
        e.contains("device") && e.contains("lost") && !e.contains('\n'),
        "{e}"
    );
}
