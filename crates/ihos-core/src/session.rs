//! [`RenderSession`]: one dataset on one backend, the pipeline run in its order — upload
//! once, phase 1 when the isovalues or its parameters change, phase 2 per frame. The CLI, the
//! tests, and later the sweep, the scene renderer and the viewer drive renders through it.

use std::sync::Arc;
use std::time::Instant;

use crate::backend::{Backend, Phase1Stats, Phase2Stats, Progress, Timings};
use crate::{Camera, CoreError, DepthMode, Frame, Isovalues, Layers, Params, PreparedDataset};

/// What one [`RenderSession::render`] did and how long it took.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RenderReport {
    /// Cells some isovalue can cross.
    pub active_cells: usize,
    /// Phase 1's work (of the surfaces drawn, whether made now or reused).
    pub phase1: Phase1Stats,
    /// Phase 2's work.
    pub phase2: Phase2Stats,
    /// Step times; `phase1` is zero when the surfaces were reused, `upload` is non-zero only
    /// in the first render of a session.
    pub timings: Timings,
}

/// The surfaces of the current isovalues, with what made them.
struct Current<S> {
    isos: Isovalues,
    params: Params,
    surfaces: S,
    /// Phase 1's counts, asked for once, at the first report.
    stats: Option<Phase1Stats>,
    active_cells: usize,
}

/// A dataset on a backend. Phase 1 runs again only when the isovalues or a parameter that
/// phase 1 uses ([`Params::phase1`]) changes; the surfaces are then replaced.
///
/// ```no_run
/// # fn demo<B: ihos_core::Backend>(backend: B, ds: ihos_mesh::Dataset) -> Result<(), ihos_core::CoreError> {
/// use std::sync::Arc;
/// use ihos_core::{Camera, DepthMode, Isovalues, NoProgress, Params, PreparedDataset, RenderSession};
/// let data = Arc::new(PreparedDataset::new(ds));
/// let camera = Camera::framing(data.bounds());
/// let mut session = RenderSession::new(backend, data)?;
/// let isos = Isovalues::new(vec![0.5])?;
/// let (frame, report) =
///     session.render(&isos, &Params::default(), &camera, (512, 512), DepthMode::Quad, &NoProgress)?;
/// # Ok(()) }
/// ```
pub struct RenderSession<B: Backend> {
    backend: B,
    prepared: Arc<PreparedDataset>,
    data: B::Data,
    upload: Option<std::time::Duration>,
    current: Option<Current<B::Surfaces>>,
}

impl<B: Backend> RenderSession<B> {
    /// Puts `prepared` on `backend` (the upload, timed into the first render's report).
    ///
    /// # Errors
    /// [`CoreError::Backend`] when the backend cannot hold the data.
    pub fn new(mut backend: B, prepared: Arc<PreparedDataset>) -> Result<Self, CoreError> {
        let t = Instant::now();
        let data = backend
            .upload(&prepared)
            .map_err(|e| backend_error(&backend, e))?;
        Ok(Self {
            upload: Some(t.elapsed()),
            backend,
            prepared,
            data,
            current: None,
        })
    }

    /// The backend.
    pub fn backend(&self) -> &B {
        &self.backend
    }

    /// The backend, to change how it renders (what it counts, say); the data and surfaces it
    /// holds for this session stay as they are.
    pub fn backend_mut(&mut self) -> &mut B {
        &mut self.backend
    }

    /// Puts `prepared` on the same backend in place of the data (a series' next step: the
    /// backend's device and pipelines kept, the surfaces dropped, phase 1 run again at the
    /// next frame; the upload timed into that frame's report).
    ///
    /// # Errors
    /// [`CoreError::Backend`] when the backend cannot hold the data.
    pub fn set_data(&mut self, prepared: Arc<PreparedDataset>) -> Result<(), CoreError> {
        let t = Instant::now();
        self.current = None;
        self.data = self
            .backend
            .upload(&prepared)
            .map_err(|e| backend_error(&self.backend, e))?;
        self.prepared = prepared;
        self.upload = Some(t.elapsed());
        Ok(())
    }

    /// Runs phase 1 for `isos` unless the current surfaces were made for the same isovalues
    /// and phase-1 parameters. Returns whether it ran.
    ///
    /// # Errors
    /// [`CoreError::Params`] for invalid parameters, [`CoreError::Backend`] on failure.
    pub fn set_isovalues(
        &mut self,
        isos: &Isovalues,
        params: &Params,
        progress: &dyn Progress,
    ) -> Result<bool, CoreError> {
        params.validate()?;
        if let Some(c) = &mut self.current {
            if &c.isos == isos && c.params.phase1() == params.phase1() {
                c.params.clone_from(params);
                return Ok(false);
            }
        }
        let surfaces = self
            .backend
            .phase1(&self.data, isos, params, progress)
            .map_err(|e| backend_error(&self.backend, e))?;
        self.current = Some(Current {
            isos: isos.clone(),
            params: *params,
            stats: None,
            surfaces,
            active_cells: self.prepared.active_any(isos).len(),
        });
        Ok(true)
    }

    /// One frame of `isos` seen by `camera`: phase 1 first when needed
    /// ([`RenderSession::set_isovalues`]), then phase 2. The report's times exclude pipeline
    /// creation, which it gives apart.
    ///
    /// # Errors
    /// [`CoreError::FrameSize`], [`CoreError::Params`], [`CoreError::Camera`],
    /// [`CoreError::Backend`].
    pub fn render(
        &mut self,
        isos: &Isovalues,
        params: &Params,
        camera: &Camera,
        size: (u32, u32),
        depth: DepthMode,
        progress: &dyn Progress,
    ) -> Result<(Frame, RenderReport), CoreError> {
        self.render_with(isos, params, camera, size, progress, |b, data, surfaces| {
            b.phase2(data, surfaces, camera, size, params, depth, progress)
        })
    }

    /// [`RenderSession::render`] for translucency: every surface crossing along each pixel's
    /// ray, front to back, through the first of a surface with `opaque[surface]`, crossings
    /// of one surface within `merge` taken as one ([`Backend::phase2_layers`]). `None` where
    /// the backend does not draw layers.
    ///
    /// # Errors
    /// As [`RenderSession::render`].
    #[expect(
        clippy::too_many_arguments,
        reason = "render's inputs and the layers' rule"
    )]
    pub fn render_layers(
        &mut self,
        isos: &Isovalues,
        params: &Params,
        camera: &Camera,
        size: (u32, u32),
        opaque: &[bool],
        merge: f64,
        progress: &dyn Progress,
    ) -> Result<Option<(Layers, RenderReport)>, CoreError> {
        let (layers, report) =
            self.render_with(isos, params, camera, size, progress, |b, data, s| {
                Ok(
                    match b.phase2_layers(data, s, camera, size, params, opaque, merge)? {
                        Some((layers, stats)) => (Some(layers), stats),
                        None => (None, Phase2Stats::default()),
                    },
                )
            })?;
        Ok(layers.map(|l| (l, report)))
    }

    /// Phase 1 when needed, then the caller's own `phase2` on the backend, its data and the
    /// current surfaces (e.g. the GPU backend drawing into an application's texture through
    /// its embedding API), timed (without pipeline creation) into the report as
    /// [`RenderSession::render`] times its own. Phase 1's counts for the report are asked for
    /// before `phase2` ([`Backend::request_phase1_stats`]) and taken after it: where `phase2`
    /// waits for the device (to time it), they arrive with it, without a wait of their own.
    ///
    /// # Errors
    /// As [`RenderSession::render`], and `phase2`'s own.
    pub fn render_with<T>(
        &mut self,
        isos: &Isovalues,
        params: &Params,
        camera: &Camera,
        size: (u32, u32),
        progress: &dyn Progress,
        phase2: impl FnOnce(&mut B, &B::Data, &B::Surfaces) -> Result<(T, Phase2Stats), B::Error>,
    ) -> Result<(T, RenderReport), CoreError> {
        crate::frame::check_size(size.0, size.1)?;
        camera.validate()?;
        let pipelines0 = self.backend.pipeline_time();
        let t = Instant::now();
        let ran = self.set_isovalues(isos, params, progress)?;
        let pipelines1 = self.backend.pipeline_time();
        let phase1 = if ran {
            t.elapsed().saturating_sub(pipelines1 - pipelines0)
        } else {
            std::time::Duration::ZERO
        };
        let current = self.current.as_mut().expect("set_isovalues made surfaces");
        // Phase 1's counts read while the caller's phase 2 runs, not waited for apart.
        if current.stats.is_none() {
            self.backend
                .request_phase1_stats(&current.surfaces)
                .map_err(|e| backend_error(&self.backend, e))?;
        }
        let t = Instant::now();
        let (out, phase2_stats) = phase2(&mut self.backend, &self.data, &current.surfaces)
            .map_err(|e| backend_error(&self.backend, e))?;
        let pipelines2 = self.backend.pipeline_time();
        let phase2 = t.elapsed().saturating_sub(pipelines2 - pipelines1);
        let stats = match current.stats {
            Some(s) => s,
            None => {
                // Arrived where the caller waited for its phase 2; else read now.
                let ready = self
                    .backend
                    .phase1_stats_ready(&current.surfaces)
                    .map_err(|e| backend_error(&self.backend, e))?;
                let s = match ready {
                    Some(s) => s,
                    None => self
                        .backend
                        .phase1_stats(&current.surfaces)
                        .map_err(|e| backend_error(&self.backend, e))?,
                };
                *current.stats.insert(s)
            }
        };
        let report = RenderReport {
            active_cells: current.active_cells,
            phase1: stats,
            phase2: phase2_stats,
            timings: Timings {
                upload: self.upload.take().unwrap_or_default(),
                phase1,
                phase2,
                pipelines: pipelines2 - pipelines0,
            },
        };
        Ok((out, report))
    }
}

fn backend_error<B: Backend>(backend: &B, e: B::Error) -> CoreError {
    CoreError::Backend {
        backend: backend.describe(),
        source: Box::new(e),
    }
}

#[cfg(test)]
mod tests {
    use std::cell::Cell;
    use std::rc::Rc;

    use super::*;
    use crate::{Coverage, NoProgress};

    /// Counts phase 1's runs; draws empty frames.
    struct Counting(Rc<Cell<u32>>);

    impl Backend for Counting {
        type Data = ();
        type Surfaces = ();
        type Error = CoreError;

        fn describe(&self) -> String {
            "counting".into()
        }
        fn upload(&mut self, _: &Arc<PreparedDataset>) -> Result<(), CoreError> {
            Ok(())
        }
        fn phase1(
            &mut self,
            _: &(),
            _: &Isovalues,
            _: &Params,
            _: &dyn Progress,
        ) -> Result<(), CoreError> {
            self.0.set(self.0.get() + 1);
            Ok(())
        }
        fn phase1_stats(&mut self, _: &()) -> Result<Phase1Stats, CoreError> {
            Ok(Phase1Stats::default())
        }
        fn phase2(
            &mut self,
            _: &(),
            _: &(),
            _: &Camera,
            (w, h): (u32, u32),
            _: &Params,
            _: DepthMode,
            _: &dyn Progress,
        ) -> Result<(Frame, Phase2Stats), CoreError> {
            Ok((Frame::new(w, h, [0; 4])?, Phase2Stats::default()))
        }
    }

    #[test]
    fn every_phase_1_parameter_reruns_phase_1_and_no_phase_2_parameter_does() {
        let runs = Rc::new(Cell::new(0));
        let data = Arc::new(PreparedDataset::new(ihos_mesh::builtin::tangle()));
        let camera = Camera::framing(data.bounds());
        let mut session = RenderSession::new(Counting(Rc::clone(&runs)), data).unwrap();
        let isos = Isovalues::new(vec![0.0]).unwrap();
        let base = Params::default();
        let mut render = |p: &Params| {
            session
                .render(&isos, p, &camera, (8, 8), DepthMode::Quad, &NoProgress)
                .unwrap();
            runs.get()
        };
        assert_eq!(render(&base), 1);
        assert_eq!(render(&base), 1, "the same settings reuse the surfaces");
        let phase1: [(&str, Params); 7] = [
            ("n_s", Params { n_s: 8, ..base }),
            ("n_i", Params { n_i: 7, ..base }),
            ("n_N1", Params { n_n1: 4, ..base }),
            ("ε1", Params { eps1: 1e-2, ..base }),
            ("s_q", Params { s_q: 0.75, ..base }),
            (
                "coverage",
                Params {
                    coverage: Coverage::Fixed,
                    ..base
                },
            ),
            ("ftle", Params { ftle: true, ..base }),
        ];
        for (k, (name, p)) in phase1.iter().enumerate() {
            // Each change from the defaults and back runs phase 1 twice.
            assert_eq!(render(p), 2 * k as u32 + 2, "{name} did not rerun phase 1");
            assert_eq!(
                render(&base),
                2 * k as u32 + 3,
                "{name} back did not rerun phase 1"
            );
        }
        let n = runs.get();
        let clip = crate::ClipPlanes::new(&[crate::Plane {
            point: [0.0; 3],
            normal: [1.0, 0.0, 0.0],
        }])
        .unwrap();
        for (name, p) in [
            ("n_N2", Params { n_n2: 9, ..base }),
            ("ε2", Params { eps2: 1e-6, ..base }),
            (
                "angle",
                Params {
                    max_angle_deg: 30.0,
                    ..base
                },
            ),
            ("clip", Params { clip, ..base }),
        ] {
            assert_eq!(render(&p), n, "{name} reran phase 1");
        }
    }
}
