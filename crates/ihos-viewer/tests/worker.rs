//! The render thread: its pictures are the scene renderer's, the newest request wins, and the
//! idle refinement is the exact renderer's picture.

use std::sync::Arc;
use std::time::Duration;

use ihos_core::Method;
use ihos_core::{Camera, DepthMode, Isovalues, NoProgress, Params, PreparedDataset, RenderSession};
use ihos_cpu::{CpuBackend, ExactBackend};
use ihos_scene::{Plan, Scene, Surface};
use ihos_viewer::worker::{Image, Picture, Quality, Reply, Request, Worker};

const SIZE: (u32, u32) = (64, 48);

fn tangle() -> Arc<PreparedDataset> {
    Arc::new(PreparedDataset::new(
        ihos_mesh::builtin::builtin("tangle").unwrap(),
    ))
}

fn request(data: &PreparedDataset, generation: u64, iso: f64, refine: bool) -> Request {
    Request {
        generation,
        scene: Scene {
            surfaces: vec![Surface::plain(iso)],
            ..Scene::default()
        },
        isos: Isovalues::new(vec![iso]).unwrap(),
        params: Params::default(),
        camera: Camera::framing(data.bounds()),
        size: SIZE,
        depth: DepthMode::Quad,
        refine,
        step: 0,
    }
}

/// The scene renderer's picture of `r` on `backend`, independently of the worker.
fn direct<B: ihos_core::Backend>(
    backend: B,
    method: Method,
    data: &Arc<PreparedDataset>,
    r: &Request,
) -> Image {
    let mut session = RenderSession::new(backend, Arc::clone(data)).unwrap();
    let job = ihos_scene::render::Job {
        scene: &r.scene,
        data,
        isos: r.isos.clone(),
        params: r.params,
        camera: r.camera,
        size: r.size,
        depth: r.depth,
        fields: &Default::default(),
    };
    let plan = Plan::new(&r.scene, method, false, r.size).unwrap();
    let (frame, _, _) =
        ihos_scene::render::render_plan(&job, &plan, &mut session, &NoProgress).unwrap();
    Image {
        width: frame.width,
        height: frame.height,
        pixels: frame.color,
    }
}

/// Replies until a picture of `generation` with `quality` arrives (or a minute passes).
fn until(worker: &Worker, generation: u64, quality: Quality) -> Vec<Reply> {
    let mut seen = Vec::new();
    while let Some(r) = worker.wait(Duration::from_secs(60)) {
        let done = matches!(&r, Reply::Frame { generation: g, quality: q, .. } if *g == generation && *q == quality);
        assert!(!matches!(r, Reply::Failed { .. }), "{r:?}");
        seen.push(r);
        if done {
            return seen;
        }
    }
    panic!("no {quality:?} picture of request {generation}: {seen:?}");
}

fn frames(replies: &[Reply]) -> Vec<(u64, Quality, &Image)> {
    replies
        .iter()
        .filter_map(|r| match r {
            Reply::Frame {
                generation,
                quality,
                picture: Picture::Pixels(image),
                ..
            } => Some((*generation, *quality, image)),
            Reply::Frame { picture, .. } => panic!("the CPU backend drew {picture:?}"),
            _ => None,
        })
        .collect()
}

#[test]
fn the_newest_request_wins_and_its_picture_is_the_scene_renderers() {
    let data = tangle();
    let worker = Worker::start(
        ihos::AnyBackend::Cpu(CpuBackend),
        Arc::clone(&data).into(),
        || {},
    )
    .unwrap();
    let requests: Vec<Request> = (1..=6)
        .map(|g| request(&data, g, -0.2 + 0.08 * g as f64, false))
        .collect();
    for r in &requests {
        worker.send(r.clone());
    }
    let replies = until(&worker, 6, Quality::Interactive);
    let got = frames(&replies);
    // Pictures arrive oldest first, the last is the newest request's, and all are interactive.
    assert!(
        got.windows(2).all(|w| w[0].0 < w[1].0),
        "{:?}",
        got.iter().map(|g| g.0).collect::<Vec<_>>()
    );
    assert!(got.iter().all(|g| g.1 == Quality::Interactive));
    let newest = direct(CpuBackend, Method::Ihos, &data, &requests[5]);
    assert_eq!(got.last().unwrap().2, &newest);
    assert!(
        newest
            .pixels
            .iter()
            .any(|p| *p != ihos_core::shade::BACKGROUND)
    );
    // The isovalue changed: so did the picture.
    let first = direct(CpuBackend, Method::Ihos, &data, &requests[0]);
    assert_ne!(first, newest);
}

#[test]
fn an_idle_view_is_refined_to_the_exact_picture_and_a_change_cancels_refinement() {
    let data = tangle();
    let worker = Worker::start(
        ihos::AnyBackend::Cpu(CpuBackend),
        Arc::clone(&data).into(),
        || {},
    )
    .unwrap();
    let r = request(&data, 1, 0.05, true);
    worker.send(r.clone());
    let replies = until(&worker, 1, Quality::Exact);
    let got = frames(&replies);
    assert_eq!(
        got.iter().map(|g| (g.0, g.1)).collect::<Vec<_>>(),
        [(1, Quality::Interactive), (1, Quality::Exact)]
    );
    assert_eq!(got[1].2, &direct(ExactBackend, Method::Exact, &data, &r));
    // The refinement reported its rows.
    assert!(replies.iter().any(|r| matches!(r, Reply::Progress { what: "exact reference", fraction, .. } if *fraction > 0.0 && *fraction < 1.0)));

    // A bigger view, refined; a change as soon as the refinement starts.
    let mut big = request(&data, 2, 0.1, true);
    big.size = (320, 240);
    worker.send(big);
    loop {
        match worker
            .wait(Duration::from_secs(60))
            .expect("the refinement of request 2 starts")
        {
            Reply::Progress {
                generation: 2,
                what: "exact reference",
                ..
            } => break,
            Reply::Failed { failure, .. } => panic!("{}", failure.message),
            _ => {}
        }
    }
    worker.send(request(&data, 3, 0.15, false));
    let replies = until(&worker, 3, Quality::Interactive);
    let got = frames(&replies);
    // Request 2's refinement gave way: no exact picture of it came (its interactive one came
    // before its refinement started).
    assert!(
        got.iter().all(|g| g.0 != 2),
        "{:?}",
        got.iter().map(|g| (g.0, g.1)).collect::<Vec<_>>()
    );
}
