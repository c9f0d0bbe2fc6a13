//! The render session on the CPU backends: phase 1 runs only when the isovalues or a phase-1
//! parameter change, frames of one session equal fresh ones, surfaces stay with their dataset,
//! and bad input is an error, not a panic.

use std::sync::Arc;

use ihos_core::{
    Backend, Camera, CoreError, DepthMode, Isovalues, NoProgress, Params, PreparedDataset,
    Projection, RenderSession,
};
use ihos_cpu::{CpuBackend, CpuError, ExactBackend};
use ihos_mesh::builtin;

fn tangle() -> Arc<PreparedDataset> {
    Arc::new(PreparedDataset::new(builtin::builtin("tangle").unwrap()))
}

fn isos(v: &[f64]) -> Isovalues {
    Isovalues::new(v.to_vec()).unwrap()
}

#[test]
fn phase1_reruns_only_when_isovalues_or_its_parameters_change() {
    let data = tangle();
    let camera = Camera::framing(data.bounds());
    let params = Params::preset("fast").unwrap();
    let mut s = RenderSession::new(CpuBackend, Arc::clone(&data)).unwrap();
    let (first, r1) = s
        .render(
            &isos(&[0.0]),
            &params,
            &camera,
            (48, 48),
            DepthMode::Quad,
            &NoProgress,
        )
        .unwrap();
    assert!(r1.phase1.samples > 0 && r1.phase2.hits > 100, "{r1:?}");
    // A new camera and phase-2 parameters only: the same surfaces.
    let mut side = camera;
    side.eye = [side.eye[1], -side.eye[0], side.eye[2]];
    let phase2_only = Params { n_n2: 5, ..params };
    assert!(
        !s.set_isovalues(&isos(&[0.0]), &phase2_only, &NoProgress)
            .unwrap()
    );
    let (_, r2) = s
        .render(
            &isos(&[0.0]),
            &phase2_only,
            &side,
            (48, 48),
            DepthMode::Quad,
            &NoProgress,
        )
        .unwrap();
    assert_eq!(r2.phase1, r1.phase1);
    assert!(r2.timings.phase1.is_zero() && r2.timings.upload.is_zero());
    // s_q shapes the samples: phase 1 again; so does a new isovalue.
    let bigger = Params { s_q: 1.0, ..params };
    assert!(
        s.set_isovalues(&isos(&[0.0]), &bigger, &NoProgress)
            .unwrap()
    );
    assert!(
        s.set_isovalues(&isos(&[0.1]), &bigger, &NoProgress)
            .unwrap()
    );
    // Back to the first settings: the same frame as the first render.
    let (again, _) = s
        .render(
            &isos(&[0.0]),
            &params,
            &camera,
            (48, 48),
            DepthMode::Quad,
            &NoProgress,
        )
        .unwrap();
    assert_eq!(again, first);
}

#[test]
fn exact_backend_is_a_session_too_and_ignores_the_ihos_parameters() {
    let data = tangle();
    let camera = Camera::framing(data.bounds());
    let mut s = RenderSession::new(ExactBackend, Arc::clone(&data)).unwrap();
    let render = |s: &mut RenderSession<ExactBackend>, p: &Params| {
        s.render(
            &isos(&[0.0]),
            p,
            &camera,
            (32, 32),
            DepthMode::Exact,
            &NoProgress,
        )
        .unwrap()
        .0
    };
    let a = render(&mut s, &Params::default());
    let b = render(&mut s, &Params::preset("fast").unwrap());
    assert_eq!(a, b);
    assert!(a.hits() > 100);
}

#[test]
fn surfaces_stay_with_their_dataset() {
    let (a, b) = (tangle(), tangle());
    let mut cpu = CpuBackend;
    let (da, db) = (cpu.upload(&a).unwrap(), cpu.upload(&b).unwrap());
    let params = Params::preset("fast").unwrap();
    let surfaces = cpu
        .phase1(&da, &isos(&[0.0]), &params, &NoProgress)
        .unwrap();
    let camera = Camera::framing(a.bounds());
    let draw = |cpu: &mut CpuBackend, d| {
        cpu.phase2(
            d,
            &surfaces,
            &camera,
            (16, 16),
            &params,
            DepthMode::Quad,
            &NoProgress,
        )
    };
    assert!(matches!(draw(&mut cpu, &db), Err(CpuError::WrongDataset)));
    assert!(draw(&mut cpu, &da).is_ok());
}

#[test]
fn bad_input_is_an_error_naming_what_is_wrong() {
    let data = tangle();
    let camera = Camera::framing(data.bounds());
    let mut s = RenderSession::new(CpuBackend, Arc::clone(&data)).unwrap();
    let p = Params::default();
    let one = isos(&[0.0]);
    let err = |r: Result<_, CoreError>| r.err().map(|e| e.to_string()).unwrap_or_default();
    let cases: Vec<(String, &str)> = vec![
        (
            err(s
                .render(&one, &p, &camera, (0, 10), DepthMode::Quad, &NoProgress)
                .map(|_| ())),
            "a 0x10 frame: each side must be 1..=16384 pixels",
        ),
        (
            err(s
                .render(&one, &p, &camera, (20000, 10), DepthMode::Quad, &NoProgress)
                .map(|_| ())),
            "a 20000x10 frame",
        ),
        (
            err(s
                .render(
                    &one,
                    &Params { n_s: 0, ..p },
                    &camera,
                    (8, 8),
                    DepthMode::Quad,
                    &NoProgress,
                )
                .map(|_| ())),
            "n_s = 0",
        ),
        (
            err(s
                .render(
                    &one,
                    &Params {
                        eps2: f64::NAN,
                        ..p
                    },
                    &camera,
                    (8, 8),
                    DepthMode::Quad,
                    &NoProgress,
                )
                .map(|_| ())),
            "ε2 = NaN",
        ),
        (
            err(s
                .render(
                    &one,
                    &p,
                    &Camera {
                        target: camera.eye,
                        ..camera
                    },
                    (8, 8),
                    DepthMode::Quad,
                    &NoProgress,
                )
                .map(|_| ())),
            "the eye must differ from the target",
        ),
        (
            err(s
                .render(
                    &one,
                    &p,
                    &Camera {
                        projection: Projection::Orthographic { height: -1.0 },
                        ..camera
                    },
                    (8, 8),
                    DepthMode::Quad,
                    &NoProgress,
                )
                .map(|_| ())),
            "orthographic height -1",
        ),
        (
            err(Isovalues::new(vec![f64::NAN]).map(|_| ())),
            "isovalue NaN: isovalues must be finite",
        ),
        (
            err(Isovalues::new(vec![0.0; 255]).map(|_| ())),
            "255 isovalues: at most 254 surfaces per render",
        ),
    ];
    for (got, want) in cases {
        assert!(got.contains(want), "{got:?} should contain {want:?}");
    }
    // The most surfaces a frame can name still render.
    let many = Isovalues::new((0..254).map(|k| -0.5 + f64::from(k) / 254.0).collect()).unwrap();
    let (f, _) = s
        .render(
            &many,
            &Params::preset("fast").unwrap(),
            &camera,
            (16, 16),
            DepthMode::Quad,
            &NoProgress,
        )
        .unwrap();
    assert!(f.surface.iter().all(|&x| x == u8::MAX || x < 254));
}

#[test]
fn an_isovalue_no_cell_reaches_is_reported_and_draws_nothing() {
    let data = tangle();
    let [lo, hi] = data.value_range();
    assert!(lo < 0.0 && hi > 0.0);
    let both = isos(&[0.0, hi + 1.0]);
    assert_eq!(data.unreachable(&both), vec![hi + 1.0]);
    assert!(data.active_any(&isos(&[hi + 1.0])).is_empty());
    assert_eq!(data.active_any(&both), data.active_any(&isos(&[0.0])));
    let camera = Camera::framing(data.bounds());
    let mut s = RenderSession::new(CpuBackend, Arc::clone(&data)).unwrap();
    let (f, _) = s
        .render(
            &isos(&[hi + 1.0]),
            &Params::default(),
            &camera,
            (16, 16),
            DepthMode::Quad,
            &NoProgress,
        )
        .unwrap();
    assert_eq!(f.hits(), 0);
}
