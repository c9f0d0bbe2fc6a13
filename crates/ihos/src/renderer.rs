//! [`Renderer`]: a [`Job`] on its backend, chosen at run time; frames with their report, the
//! scene's passes and the hazard warnings ([`Rendered`]).

use ihos_core::hazard::{Hazard, Setup};
use ihos_core::policy::Precision;
use ihos_core::{Frame, Isovalues, Method, Progress, RenderReport, RenderSession};
use ihos_gpu::GpuContext;
use ihos_scene::{Plan, Ran};

use crate::backend::{AnyBackend, Fallback};
use crate::{Error, FrameRequest, Job};

/// One rendered frame and what it took.
pub struct Rendered {
    /// The frame: colour, depth, normal, cell and surface per pixel.
    pub frame: Frame,
    /// Phase 1's and phase 2's work counts and times.
    pub report: RenderReport,
    /// The hard cases this render falls into (isovalues out of range, ill-conditioned cells,
    /// close sheets, small surfaces, flat gradients, …): warnings to show the user.
    pub warnings: Vec<Hazard>,
    /// The scene's passes as planned.
    pub plan: Plan,
    /// What each pass did (time, buffers).
    pub passes: Vec<Ran>,
}

/// A job on a backend: phase 1 once per isovalue set (and phase-1 parameters), phase 2 per
/// frame.
pub struct Renderer {
    job: Job,
    session: RenderSession<AnyBackend>,
    fallback: Option<Fallback>,
    /// The colouring fields read so far (each once per dataset).
    fields: ihos_scene::data::ColorFields,
}

impl Renderer {
    /// The job on the backend its settings choose ([`AnyBackend::choose`]: with `auto`, a
    /// hardware GPU, else the CPU, the reason kept in [`Renderer::fallback`]).
    ///
    /// # Errors
    /// A GPU asked for that cannot be opened or that cannot run the method; the upload.
    pub fn new(job: Job) -> Result<Self, Error> {
        let s = &job.settings;
        let (backend, fallback) =
            AnyBackend::choose(s.method, s.backend, s.subdiv, GpuContext::new)?;
        let mut r = Self::with_backend(job, backend)?;
        r.fallback = fallback;
        Ok(r)
    }

    /// The job on `backend` (the settings' method and backend choice are not consulted).
    ///
    /// # Errors
    /// The upload.
    pub fn with_backend(job: Job, backend: AnyBackend) -> Result<Self, Error> {
        let session = RenderSession::new(backend, std::sync::Arc::clone(&job.data))?;
        Ok(Self {
            job,
            session,
            fallback: None,
            fields: Default::default(),
        })
    }

    /// The job.
    pub fn job(&self) -> &Job {
        &self.job
    }

    /// The backend.
    pub fn backend(&self) -> &AnyBackend {
        self.session.backend()
    }

    /// Whether frames count every piece of their work ([`AnyBackend::set_count_work`]: on the
    /// GPU the fragments refined, at a cost).
    pub fn set_count_work(&mut self, on: bool) {
        self.session.backend_mut().set_count_work(on);
    }

    /// On the GPU, how phase 2 chooses the fragments it refines
    /// ([`AnyBackend::set_gpu_visibility`]).
    pub fn set_gpu_visibility(&mut self, visibility: ihos_gpu::Visibility) {
        self.session.backend_mut().set_gpu_visibility(visibility);
    }

    /// Why `auto` chose the CPU, when it did.
    pub fn fallback(&self) -> Option<&Fallback> {
        self.fallback.as_ref()
    }

    /// Draws `isos` from now on (phase 1 runs at the next frame).
    pub fn set_isovalues(&mut self, isos: Isovalues) {
        self.job.isos = isos;
    }

    /// Draws `dataset`, read from `spec`, from now on, on the same backend, with the same
    /// isovalues and camera (a series' next step: each step prepared and uploaded only when it
    /// is drawn).
    ///
    /// # Errors
    /// The upload.
    pub fn set_dataset(
        &mut self,
        spec: ihos_scene::DataSpec,
        dataset: ihos_mesh::Dataset,
    ) -> Result<(), Error> {
        let data = std::sync::Arc::new(ihos_core::PreparedDataset::new(dataset));
        self.session.set_data(std::sync::Arc::clone(&data))?;
        self.job.data = data;
        self.job.settings.scene.data = spec;
        Ok(())
    }

    /// One frame of the job's scene (its surfaces, clip planes and effects), as `request`
    /// asks: with the report, the passes and the warnings.
    ///
    /// # Errors
    /// An impossible frame, invalid parameters, a backend failure, a scene pass that cannot
    /// run (a translucent surface on a backend without layers, a colour field that cannot be
    /// read).
    pub fn render(
        &mut self,
        request: &FrameRequest,
        progress: &dyn Progress,
    ) -> Result<Rendered, Error> {
        let job = &self.job;
        let backend = self.session.backend();
        let method = backend.method();
        let gpu = backend.gpu_renderer().is_some();
        let plan = Plan::new(&job.settings.scene, method, gpu, request.size)?;
        let scene_job = ihos_scene::render::Job {
            scene: &job.settings.scene,
            data: &job.data,
            isos: job.isos.clone(),
            params: request.params,
            camera: request.camera,
            size: request.size,
            depth: request.depth,
            fields: &self.fields,
        };
        let setup = Setup {
            data: &job.data,
            isos: &job.isos,
            camera: &request.camera,
            params: &request.params,
            ihos: (method == Method::Ihos).then_some(request.depth),
            precision: if gpu { Precision::F32 } else { Precision::F64 },
        };
        let mut warnings = setup.before();
        let (frame, report, passes) =
            ihos_scene::render::render_plan(&scene_job, &plan, &mut self.session, progress)?;
        warnings.extend(setup.after(&frame));
        Ok(Rendered {
            frame,
            report,
            warnings,
            plan,
            passes,
        })
    }

    /// The exact renderer's frame of the same request and scene: the reference the accuracy
    /// metrics compare with ([`ihos_core::metrics`]). Of the data as its file holds it: where
    /// the settings read a file's curved cells as their best affine fits (`allow_non_affine`),
    /// the file is read again with its curved cells, so that the metrics measure the fits'
    /// error too.
    ///
    /// # Errors
    /// As [`Renderer::render`]; reading the file again.
    pub fn reference(
        &self,
        request: &FrameRequest,
        progress: &dyn Progress,
    ) -> Result<Rendered, Error> {
        let exact = AnyBackend::Exact(ihos_cpu::ExactBackend);
        let data = &self.job.settings.scene.data;
        let job = if data.allow_non_affine && data.file.is_some() {
            let mut settings = self.job.settings.clone();
            settings.scene.data.allow_non_affine = false;
            Job::load(settings)?
        } else {
            self.job.clone()
        };
        Renderer::with_backend(job, exact)?.render(request, progress)
    }

    /// One line naming the backend and device (on the GPU, with the pipelines created).
    pub fn describe(&self) -> String {
        self.session.backend().describe_with_pipelines()
    }
}
