//! The front door against the pieces it stands on: the auto rule, the same frames as a
//! session on the backend directly, the scene file's settings.

use std::sync::Arc;

use ihos::{
    AnyBackend, BackendChoice, BackendError, DataSpec, Fallback, Job, Method, NoProgress,
    Overrides, Renderer,
};
use ihos_core::{DepthMode, Isovalues, Params, PreparedDataset, RenderSession};
use ihos_gpu::{GpuContext, GpuError};

fn no_adapter() -> Result<GpuContext, GpuError> {
    Err(GpuError::NoAdapter {
        backends: "none (a test)".into(),
    })
}

#[test]
fn auto_takes_the_cpu_without_an_adapter_and_cpu_only_methods_never_ask_for_one() {
    let (b, why) = AnyBackend::choose(Method::Ihos, BackendChoice::Auto, 4, no_adapter).unwrap();
    assert!(matches!(b, AnyBackend::Cpu(_)));
    assert!(matches!(why, Some(Fallback::NoAdapter(m)) if m.contains("no GPU adapter")));
    for method in [Method::Exact, Method::Certified, Method::Linear] {
        let asked = || -> Result<GpuContext, GpuError> { panic!("{method:?} asked for a GPU") };
        let (b, why) = AnyBackend::choose(method, BackendChoice::Auto, 3, asked).unwrap();
        assert_eq!((b.method(), why), (method, None));
        let e = AnyBackend::choose(method, BackendChoice::Gpu, 3, asked)
            .err()
            .unwrap();
        assert!(matches!(e, BackendError::CpuOnly(m) if m == method), "{e}");
        assert!(e.to_string().ends_with("runs on the CPU only"), "{e}");
    }
    let e = AnyBackend::choose(Method::Ihos, BackendChoice::Gpu, 4, no_adapter)
        .err()
        .unwrap();
    assert!(
        matches!(e, BackendError::Gpu(GpuError::NoAdapter { .. })),
        "{e}"
    );
    let (b, _) = AnyBackend::choose(Method::Linear, BackendChoice::Cpu, 7, no_adapter).unwrap();
    assert!(matches!(b, AnyBackend::Linear(l) if l.subdiv == 7));
}

#[test]
fn a_software_adapter_is_passed_over_by_auto_and_taken_when_asked_for() {
    let Some(ctx) = ihos_testkit::device_or_skip(GpuContext::new, GpuContext::describe) else {
        return;
    };
    let software = ctx.info.device_type == wgpu::DeviceType::Cpu;
    let (b, why) =
        AnyBackend::choose(Method::Ihos, BackendChoice::Auto, 4, || Ok(ctx.clone())).unwrap();
    assert_eq!(b.gpu_renderer().is_none(), software);
    assert_eq!(
        matches!(why, Some(Fallback::SoftwareAdapter(_))),
        software,
        "{why:?}"
    );
    let (b, why) =
        AnyBackend::choose(Method::Ihos, BackendChoice::Gpu, 4, || Ok(ctx.clone())).unwrap();
    assert!(b.gpu_renderer().is_some() && why.is_none());
}

#[test]
fn the_renderer_draws_what_a_session_on_the_backend_draws() {
    let overrides = Overrides {
        data: Some(DataSpec::builtin("tangle")),
        iso: vec![0.0],
        size: Some((48, 40)),
        backend: Some(BackendChoice::Cpu),
        depth: Some(DepthMode::Exact),
        n_s: Some(343),
        ..Overrides::default()
    };
    let job = Job::open(None, &overrides, (512, 512)).unwrap();
    let request = job.frame_request();
    assert_eq!(request.size, (48, 40));
    assert_eq!(request.params.n_s, 343);
    let mut renderer = Renderer::new(job).unwrap();
    let out = renderer.render(&request, &NoProgress).unwrap();
    let data = Arc::new(PreparedDataset::new(ihos_mesh::builtin::tangle()));
    let mut session = RenderSession::new(ihos_cpu::CpuBackend, data).unwrap();
    let (frame, report) = session
        .render(
            &Isovalues::new(vec![0.0]).unwrap(),
            &Params {
                n_s: 343,
                ..Params::default()
            },
            &request.camera,
            (48, 40),
            DepthMode::Exact,
            &NoProgress,
        )
        .unwrap();
    assert!(report.phase2.hits > 100);
    assert_eq!(out.frame.depth, frame.depth, "the same depths, bit for bit");
    assert_eq!(out.frame.color, frame.color);
    assert_eq!(out.report.phase1, report.phase1);
    assert!(out.warnings.is_empty(), "{:?}", out.warnings);
    // The exact reference of the same request agrees to the depth tolerance.
    let exact = renderer.reference(&request, &NoProgress).unwrap().frame;
    let m = ihos::metrics::compare(&out.frame, &exact, renderer.job().data.diameter()).unwrap();
    assert!(m.holes < 0.01 && m.depth_p99 < 1e-6, "{m}");
}

#[test]
fn an_isovalue_out_of_range_comes_back_as_a_warning_not_an_error() {
    let overrides = Overrides {
        data: Some(DataSpec::builtin("tangle")),
        iso: vec![1e6],
        size: Some((16, 16)),
        method: Some(Method::Exact),
        ..Overrides::default()
    };
    let job = Job::open(None, &overrides, (512, 512)).unwrap();
    let request = job.frame_request();
    let out = Renderer::new(job)
        .unwrap()
        .render(&request, &NoProgress)
        .unwrap();
    assert_eq!(out.report.phase2.hits, 0);
    assert!(
        matches!(out.warnings[..], [ihos::Hazard::OutOfRange { iso, .. }] if iso == 1e6),
        "{:?}",
        out.warnings
    );
}

#[test]
fn errors_keep_their_sources_and_name_the_file_in_one_line() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data");
    let bad = Overrides {
        data: Some(DataSpec::file(root.join("malformed/truncated-xml.vtu"))),
        ..Overrides::default()
    };
    let e = Job::open(None, &bad, (8, 8))
        .err()
        .expect("a reader's error");
    let text = e.to_string();
    assert!(
        text.contains("truncated-xml.vtu: byte 516") && text.lines().count() == 1,
        "{text}"
    );
    assert!(
        matches!(&e, ihos::Error::Scene(ihos_scene::SceneError::Read { .. })),
        "{e:?}"
    );
    let missing = std::env::temp_dir().join("ihos-no-such-scene.toml");
    let e = Job::open(Some(&missing), &Overrides::default(), (8, 8))
        .err()
        .expect("no such file");
    let ihos::Error::Scene(ihos_scene::SceneError::Io { source, .. }) = &e else {
        panic!("{e:?}");
    };
    assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
    assert!(e.to_string().contains("ihos-no-such-scene.toml"), "{e}");
    let e = Job::open(
        None,
        &Overrides {
            n_s: Some(0),
            ..Overrides::default()
        },
        (8, 8),
    )
    .err()
    .expect("a bad parameter");
    assert!(
        matches!(
            e,
            ihos::Error::Core(ihos_core::CoreError::Params(ihos_core::ParamsError::Seeds(
                0
            )))
        ),
        "{e:?}"
    );
}
