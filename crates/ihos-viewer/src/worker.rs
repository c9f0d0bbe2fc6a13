//! [`Worker`]: the renders, off the UI thread. The UI sends a [`Request`] whenever what it
//! shows changes (isovalue, camera, size, surfaces, parameters); the worker takes the newest
//! request waiting (stale ones are dropped unrendered), runs phase 1 when the isovalues or its
//! parameters changed and phase 2, with the scene's effects, through one
//! [`ihos_core::RenderSession`], and sends the picture back. The picture on screen stays until
//! the new one arrives.
//!
//! When a request asks for refinement and no newer one arrives for [`REFINE_DELAY`], the worker
//! renders the same view with the exact renderer on the CPU, reporting its progress row by row;
//! a newer request cancels it ([`ihos_core::Progress::cancelled`]) at the next row.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use ihos_core::Method;
use ihos_core::{
    Backend, Camera, DepthMode, Isovalues, Params, PreparedDataset, Progress, RenderReport,
    RenderSession,
};
use ihos_cpu::ExactBackend;
use ihos_scene::data::ColorFields;
use ihos_scene::series::Series;
use ihos_scene::{Plan, Scene};

/// How long the view must stay unchanged before the exact refinement starts.
pub const REFINE_DELAY: Duration = Duration::from_millis(400);

/// What to draw.
#[derive(Clone, Debug)]
pub struct Request {
    /// Increases with every request the UI sends.
    pub generation: u64,
    /// The scene: surfaces (isovalues, colours, opacity), effects, clip planes, lights.
    pub scene: Scene,
    /// The isovalues of the scene's surfaces.
    pub isos: Isovalues,
    /// The iHOS parameters (with the scene's clip planes).
    pub params: Params,
    /// The camera.
    pub camera: Camera,
    /// Picture size in pixels.
    pub size: (u32, u32),
    /// Phase 2's depth mode.
    pub depth: DepthMode,
    /// Refine with the exact renderer once the view stays unchanged (the UI asks only when
    /// the interactive method is not the exact renderer itself).
    pub refine: bool,
    /// The step of the series to draw (0 without one).
    pub step: usize,
}

impl Request {
    /// Whether `other` asks for the same picture (whatever the generations and refinement).
    pub fn same_picture(&self, other: &Request) -> bool {
        self.scene == other.scene
            && self.isos == other.isos
            && self.params == other.params
            && self.camera == other.camera
            && self.size == other.size
            && self.depth == other.depth
            && self.step == other.step
    }
}

/// Which renderer drew a picture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quality {
    /// The interactive method (iHOS on the chosen backend).
    Interactive,
    /// The exact renderer (the idle refinement).
    Exact,
}

/// An RGBA picture, rows top to bottom.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The pixels.
    pub pixels: Vec<[u8; 4]>,
}

/// A finished picture.
#[derive(Clone, Debug)]
pub enum Picture {
    /// Pixels of the scene renderer's frame (uploaded by the window).
    Pixels(Image),
    /// A texture the GPU backend drew on the window's device (shown as it is).
    Texture(wgpu::Texture),
}

/// Why a render failed: one line, and whether the GPU could not hold the work.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Failure {
    /// What went wrong.
    pub message: String,
    /// The GPU backend ran out of device memory or met a limit of the device or of f32
    /// ([`ihos_gpu::GpuError::exceeds_device`]): the CPU backend can draw it.
    pub exceeds_device: bool,
}

impl Failure {
    /// A failure that is not the device's.
    pub fn line(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            exceeds_device: false,
        }
    }
}

impl<E: std::error::Error + 'static> From<E> for Failure {
    fn from(e: E) -> Self {
        Self {
            exceeds_device: ihos::backend::gpu_error(&e)
                .is_some_and(ihos_gpu::GpuError::exceeds_device),
            message: e.to_string(),
        }
    }
}

/// A way of drawing interactive pictures on the device, tried before the scene renderer.
pub trait DeviceDraw<B: Backend>: Send {
    /// The picture of `request` on `data` with its report, or `None` when this scene needs
    /// the scene renderer (its host-side effects); its colouring fields read through the
    /// worker's cache (`data.1`).
    ///
    /// # Errors
    /// The backend's failures.
    fn draw(
        &mut self,
        session: &mut RenderSession<B>,
        data: (&PreparedDataset, &ColorFields),
        request: &Request,
        progress: &dyn Progress,
    ) -> Result<Option<(Picture, RenderReport)>, Failure>;
}

/// What the worker sends back.
#[derive(Clone, Debug)]
pub enum Reply {
    /// A finished picture of a request.
    Frame {
        /// The request's generation.
        generation: u64,
        /// Who drew it.
        quality: Quality,
        /// The picture.
        picture: Picture,
        /// Phase 1 and 2's counts and times (boxed: replies of other kinds are small).
        report: Box<RenderReport>,
        /// Wall time of the whole render, effects included.
        took: Duration,
    },
    /// A request whose interactive picture is the last one sent (it changed only whether to
    /// refine): that picture stands for it.
    Unchanged {
        /// The request's generation.
        generation: u64,
    },
    /// Progress of long work of a request.
    Progress {
        /// The request's generation.
        generation: u64,
        /// What runs (`phase 1`, `exact reference`, …).
        what: &'static str,
        /// Fraction done, 0 to 1.
        fraction: f64,
    },
    /// A render failed.
    Failed {
        /// The request's generation.
        generation: u64,
        /// What went wrong.
        failure: Failure,
    },
}

/// The UI's handle on the render thread.
pub struct Worker {
    /// `None` only while dropping: the closed channel ends the thread's loop.
    requests: Option<Sender<Request>>,
    replies: Receiver<Reply>,
    newest: Arc<AtomicU64>,
    /// The render thread, joined on drop.
    thread: Option<std::thread::JoinHandle<()>>,
    /// How the worker names its backend (`cpu (2 threads)`, `gpu: …`).
    pub backend: String,
}

impl Drop for Worker {
    /// Stops the render thread and waits for it, so that none of its GPU work outlives the
    /// window and the device (a process that exits while the thread draws can crash in the
    /// driver): a refinement in progress stops at its next row (no request is newer than
    /// `u64::MAX`), and the closed channel ends the thread's loop.
    fn drop(&mut self) {
        self.newest.store(u64::MAX, Ordering::SeqCst);
        self.requests = None;
        if let Some(thread) = self.thread.take() {
            // A thread that panicked has reported it; nothing is left to stop.
            let _ = thread.join();
        }
    }
}

impl Worker {
    /// Starts the render thread on `backend` for `data`. `wake` is called after every reply
    /// is sent (the UI's event loop wakes up to read it).
    ///
    /// # Errors
    /// When the backend cannot hold the data (the session's message).
    pub fn start(
        backend: ihos::AnyBackend,
        data: Data,
        wake: impl Fn() + Send + Sync + 'static,
    ) -> Result<Self, Failure> {
        let (method, on_gpu) = (backend.method(), backend.gpu_renderer().is_some());
        Self::spawn(backend, method, on_gpu, None, data, wake)
    }

    /// Starts the render thread on the GPU backend, drawing the pictures of scenes without
    /// host-side effects (surface colours aside) through its embedding API into textures on
    /// `renderer`'s device (`embed`), which must be the window's.
    ///
    /// # Errors
    /// When the device cannot hold the data.
    pub fn start_embedded(
        renderer: ihos_gpu::GpuRenderer,
        data: Data,
        wake: impl Fn() + Send + Sync + 'static,
    ) -> Result<Self, Failure> {
        Self::spawn(
            renderer,
            Method::Ihos,
            true,
            Some(Box::new(crate::embed::Embedded::default())),
            data,
            wake,
        )
    }

    fn spawn<B>(
        backend: B,
        method: Method,
        gpu: bool,
        device: Option<Box<dyn DeviceDraw<B>>>,
        Data { prepared, series }: Data,
        wake: impl Fn() + Send + Sync + 'static,
    ) -> Result<Self, Failure>
    where
        B: Backend + Send + 'static,
        B::Data: Send,
        B::Surfaces: Send,
    {
        let describe = backend.describe();
        let session = RenderSession::new(backend, Arc::clone(&prepared))?;
        let (requests, inbox) = mpsc::channel();
        let (outbox, replies) = mpsc::channel();
        let newest = Arc::new(AtomicU64::new(0));
        let state = Thread {
            session,
            device,
            method,
            gpu,
            exact: None,
            data: prepared,
            fields: ColorFields::default(),
            series,
            step: 0,
            inbox,
            link: Link {
                outbox: Mutex::new(outbox),
                newest: Arc::clone(&newest),
                wake: Box::new(wake),
            },
        };
        let thread = std::thread::Builder::new()
            .name("ihos render".into())
            .spawn(move || state.serve())
            .map_err(|e| Failure::line(format!("cannot start the render thread: {e}")))?;
        Ok(Self {
            requests: Some(requests),
            replies,
            newest,
            thread: Some(thread),
            backend: describe,
        })
    }

    /// Queues `request` (newer than every one before: its generation is larger); a refinement
    /// in progress stops at its next row.
    pub fn send(&self, request: Request) {
        self.newest.store(request.generation, Ordering::SeqCst);
        // A closed channel means the thread ended (it reported why); nothing to do here.
        if let Some(requests) = &self.requests {
            let _ = requests.send(request);
        }
    }

    /// The replies that have arrived, oldest first.
    pub fn replies(&self) -> Vec<Reply> {
        self.replies.try_iter().collect()
    }

    /// Blocks up to `timeout` for the next reply.
    pub fn wait(&self, timeout: Duration) -> Option<Reply> {
        self.replies.recv_timeout(timeout).ok()
    }
}

/// The way back to the UI: the replies, the newest generation sent, the wake-up call.
struct Link {
    outbox: Mutex<Sender<Reply>>,
    newest: Arc<AtomicU64>,
    wake: Box<dyn Fn() + Send + Sync>,
}

impl Link {
    fn send(&self, reply: Reply) {
        let sent = self
            .outbox
            .lock()
            .map(|out| out.send(reply).is_ok())
            .unwrap_or(false);
        if sent {
            (self.wake)();
        }
    }

    /// Whether a request newer than `generation` has been sent.
    fn superseded(&self, generation: u64) -> bool {
        self.newest.load(Ordering::SeqCst) != generation
    }
}

/// The render thread's state.
struct Thread<B: Backend> {
    session: RenderSession<B>,
    /// The device's own way of drawing, tried first for interactive pictures.
    device: Option<Box<dyn DeviceDraw<B>>>,
    method: Method,
    /// Whether the interactive method runs on the GPU.
    gpu: bool,
    /// The exact renderer's session, made on the first refinement.
    exact: Option<RenderSession<ExactBackend>>,
    data: Arc<PreparedDataset>,
    /// The colouring fields read so far (each once per dataset), for the scene renderer and
    /// the device alike.
    fields: ColorFields,
    /// The series `data` is a step of, and which step.
    series: Option<Series>,
    step: usize,
    inbox: Receiver<Request>,
    link: Link,
}

impl<B: Backend> Thread<B> {
    /// Serves requests until the UI hangs up.
    fn serve(mut self) {
        let mut next: Option<Request> = None;
        // The last request whose interactive picture was sent.
        let mut drawn: Option<Request> = None;
        loop {
            let Some(first) = next.take().or_else(|| self.inbox.recv().ok()) else {
                return;
            };
            // The newest request waiting wins; the others are dropped unrendered.
            let request = self.inbox.try_iter().last().unwrap_or(first);
            if drawn.as_ref().is_some_and(|d| d.same_picture(&request)) {
                self.link.send(Reply::Unchanged {
                    generation: request.generation,
                });
            } else if self.render(&request, Quality::Interactive) {
                drawn = Some(request.clone());
            } else {
                drawn = None;
            }
            if !request.refine {
                continue;
            }
            match self.inbox.recv_timeout(REFINE_DELAY) {
                Ok(newer) => next = Some(newer),
                Err(RecvTimeoutError::Timeout) => {
                    self.render(&request, Quality::Exact);
                }
                Err(RecvTimeoutError::Disconnected) => return,
            }
        }
    }

    /// Renders `request` with the interactive method or the exact renderer and sends the
    /// picture (nothing when a newer request cancelled the refinement); returns whether a
    /// picture was sent.
    fn render(&mut self, request: &Request, quality: Quality) -> bool {
        let t = Instant::now();
        if let Err(failure) = self.show_step(request.step) {
            self.link.send(Reply::Failed {
                generation: request.generation,
                failure,
            });
            return false;
        }
        // A series' step is drawn with the scene's data that step's own (what a colouring
        // field is read from, as `ihos render --time` does).
        let stepped;
        let request = match &self.series {
            Some(series) => {
                let mut r = request.clone();
                r.scene.data = series.steps[self.step].spec.clone();
                stepped = r;
                &stepped
            }
            None => request,
        };
        let progress = Reporter {
            link: &self.link,
            generation: request.generation,
            // A refinement gives way to any newer request; interactive work runs to its end.
            cancellable: quality == Quality::Exact,
            state: Mutex::new(Steps::default()),
        };
        let (method, gpu) = match quality {
            Quality::Interactive => (self.method, self.gpu),
            Quality::Exact => (Method::Exact, false),
        };
        let job = ihos_scene::render::Job {
            scene: &request.scene,
            data: &self.data,
            isos: request.isos.clone(),
            params: request.params,
            camera: request.camera,
            size: request.size,
            depth: request.depth,
            fields: &self.fields,
        };
        let drawn = match (&mut self.device, quality) {
            (Some(d), Quality::Interactive) => d.draw(
                &mut self.session,
                (&self.data, &self.fields),
                request,
                &progress,
            ),
            _ => Ok(None),
        };
        let result = drawn.and_then(|drawn| match drawn {
            Some(d) => Ok(d),
            None => {
                let plan = Plan::new(&request.scene, method, gpu, request.size)?;
                let (frame, report, _) = match quality {
                    Quality::Interactive => {
                        ihos_scene::render::render_plan(&job, &plan, &mut self.session, &progress)?
                    }
                    Quality::Exact => {
                        let exact = match &mut self.exact {
                            Some(s) => s,
                            None => self
                                .exact
                                .insert(RenderSession::new(ExactBackend, Arc::clone(&self.data))?),
                        };
                        ihos_scene::render::render_plan(&job, &plan, exact, &progress)?
                    }
                };
                let image = Image {
                    width: frame.width,
                    height: frame.height,
                    pixels: frame.color,
                };
                Ok((Picture::Pixels(image), report))
            }
        });
        let reply = match result {
            Ok((picture, report)) => Reply::Frame {
                generation: request.generation,
                quality,
                picture,
                report: Box::new(report),
                took: t.elapsed(),
            },
            Err(_) if progress.cancelled() => return false,
            Err(failure) => Reply::Failed {
                generation: request.generation,
                failure,
            },
        };
        let sent = matches!(reply, Reply::Frame { .. });
        self.link.send(reply);
        sent
    }
}

impl<B: Backend> Thread<B> {
    /// Makes step `step` of the series the data drawn (read, prepared and uploaded now, on
    /// this thread; the exact renderer's session made again at its next refinement).
    fn show_step(&mut self, step: usize) -> Result<(), Failure> {
        if step == self.step {
            return Ok(());
        }
        let series = self
            .series
            .as_ref()
            .ok_or_else(|| Failure::line("no series to step through"))?;
        if step >= series.steps.len() {
            return Err(Failure::line(format!(
                "no step {step} (the series has {})",
                series.steps.len()
            )));
        }
        let ds = series.load(step)?;
        let data = Arc::new(PreparedDataset::new(ds));
        self.session.set_data(Arc::clone(&data))?;
        self.exact = None;
        self.data = data;
        self.step = step;
        Ok(())
    }
}

/// What the render thread draws: the prepared data (step 0 of the series, when there is one).
pub struct Data {
    /// The data, prepared.
    pub prepared: Arc<PreparedDataset>,
    /// The series it is the first step of, if any.
    pub series: Option<Series>,
}

impl From<Arc<PreparedDataset>> for Data {
    /// Data of one step.
    fn from(prepared: Arc<PreparedDataset>) -> Self {
        Self {
            prepared,
            series: None,
        }
    }
}

/// Counts of the current step of long work.
#[derive(Default)]
struct Steps {
    what: &'static str,
    total: u64,
    done: u64,
    /// The last percentage sent.
    sent: Option<u64>,
}

/// A request's [`Progress`]: whole percentages sent to the UI as [`Reply::Progress`].
struct Reporter<'a> {
    link: &'a Link,
    generation: u64,
    cancellable: bool,
    state: Mutex<Steps>,
}

impl Reporter<'_> {
    fn update(&self, f: impl FnOnce(&mut Steps)) {
        let Ok(mut s) = self.state.lock() else {
            return;
        };
        f(&mut s);
        let percent = (100 * s.done).checked_div(s.total).unwrap_or(0).min(100);
        if s.sent != Some(percent) {
            s.sent = Some(percent);
            self.link.send(Reply::Progress {
                generation: self.generation,
                what: s.what,
                fraction: percent as f64 / 100.0,
            });
        }
    }
}

impl Progress for Reporter<'_> {
    fn start(&self, what: &'static str, total: u64) {
        self.update(|s| {
            *s = Steps {
                what,
                total,
                ..Steps::default()
            }
        });
    }

    fn advance(&self, n: u64) {
        self.update(|s| s.done += n);
    }

    fn finish(&self) {
        self.update(|s| s.done = s.total);
    }

    fn cancelled(&self) -> bool {
        self.cancellable && self.link.superseded(self.generation)
    }
}
