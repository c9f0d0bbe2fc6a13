//! The window: winit's event loop, egui's panels, mouse and keyboard, the script driver. Every
//! change of what is shown becomes a [`Request`] to the [`Worker`]; its pictures are drawn
//! in the view as they arrive.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use ihos_core::{DepthMode, Isovalues, Params, RenderReport};
use ihos_scene::Surface;
use winit::application::ApplicationHandler;
use winit::event::{StartCause, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop, EventLoopProxy};
use winit::window::{Window, WindowId};

pub(crate) mod panel;
mod scripting;

use crate::Config;
use crate::gfx::{Gfx, Rect};
use crate::script::Command;
use crate::worker::{Picture, Quality, Reply, Request, Worker};
use ihos_core::orbit::Orbit;

/// Width of the side panel, in points.
const PANEL_WIDTH: f32 = 300.0;
/// The time between frames while a script runs commands that need no waiting.
const SCRIPT_FRAME: Duration = Duration::from_millis(16);
/// The shortest time between frames of an animation egui asks for (the spinner).
const ANIMATION_FRAME: Duration = Duration::from_millis(33);
/// The window's frame times kept for its numbers.
const FRAME_LOG: usize = 1000;
/// While moving, frames slower than this render at half the resolution.
const SMOOTH_FRAME: Duration = Duration::from_millis(66);
/// While a series plays, the shortest time a step stays on screen (a step that takes longer
/// to draw stays until it is drawn).
const PLAY_STEP: Duration = Duration::from_millis(250);

/// The settings the user changes, from which each request is made.
struct View {
    surfaces: Vec<Surface>,
    orbit: Orbit,
    home: Orbit,
    params: Params,
    depth: DepthMode,
    refine: bool,
    help: bool,
    /// The series' step shown (0 without a series), whether it plays, and when the step
    /// shown last changed.
    step: usize,
    playing: bool,
    stepped: Instant,
    /// The steps a script's `play N` still plays before pausing.
    play_left: Option<usize>,
}

/// The picture on screen.
struct Shown {
    generation: u64,
    quality: Quality,
    report: RenderReport,
    took: Duration,
    /// Whether the report counts the pixels hit (not for pictures drawn into a texture on the
    /// device, which are never read back).
    counted: bool,
}

/// A reply's news for the status line.
enum Status {
    Idle,
    Working { what: &'static str, fraction: f64 },
    Failed(String),
}

/// The viewer's state across events.
struct App {
    config: Config,
    proxy: EventLoopProxy<()>,
    gfx: Option<Gfx>,
    egui: Option<egui_winit::State>,
    worker: Option<Worker>,
    view: View,
    /// The last request sent and whether it was sent while moving.
    sent: Option<Request>,
    shown: Option<Shown>,
    /// The generation of the last picture that answered the last request for good (its
    /// refinement, when asked for).
    settled: Option<u64>,
    status: Status,
    /// Why the GPU backend could not hold a render, until the viewer goes on with the CPU.
    exceeded: Option<String>,
    /// The view's rectangle in window pixels (from the last layout).
    view_rect: Rect,
    /// Frame times of the UI, for its fps.
    frames: Vec<Instant>,
    /// How long the window's own work took per frame (panels, picture, present), newest last,
    /// at most [`FRAME_LOG`] of them.
    work: Vec<Duration>,
    /// Time of the request the current picture answers, for "change to picture" latency.
    asked: Option<(u64, Instant)>,
    /// The time from a request to its interactive picture, with the request's generation.
    latency: Option<(u64, Duration)>,
    script: Option<Runner>,
    shots: u32,
    /// How the run ends.
    result: Result<(), String>,
}

/// A script being run.
struct Runner {
    commands: Vec<(usize, Command)>,
    next: usize,
    path: PathBuf,
}

/// Opens the window and runs until it is closed or the script quits.
///
/// # Errors
/// No display, no adapter that can draw into the window, a backend that cannot hold the data,
/// a script command that fails (e.g. a screenshot that cannot be written).
pub fn run(config: Config) -> Result<(), String> {
    let event_loop = EventLoop::new().map_err(|e| {
        format!("cannot open a window ({e}): is there a display? (DISPLAY unset: run under xvfb-run, or write pictures with `ihos render`)")
    })?;
    event_loop.set_control_flow(ControlFlow::Wait);
    let home = Orbit::new(&config.camera);
    let mut surfaces = config.scene.surfaces.clone();
    if surfaces.is_empty() {
        let [lo, hi] = config.data.dataset().field_range;
        surfaces.push(Surface::plain(0.5 * (lo + hi)));
    }
    let script = config.script.as_ref().map(|(path, s)| Runner {
        commands: s.commands.clone(),
        next: 0,
        path: path.clone(),
    });
    let mut app = App {
        proxy: event_loop.create_proxy(),
        view: View {
            surfaces,
            orbit: home,
            home,
            params: config.params,
            depth: config.depth,
            refine: config.refine,
            help: false,
            step: 0,
            playing: false,
            stepped: Instant::now(),
            play_left: None,
        },
        config,
        gfx: None,
        egui: None,
        worker: None,
        sent: None,
        shown: None,
        settled: None,
        status: Status::Idle,
        exceeded: None,
        view_rect: [0, 0, 1, 1],
        frames: Vec::new(),
        work: Vec::new(),
        asked: None,
        latency: None,
        script,
        shots: 0,
        result: Ok(()),
    };
    let ran = event_loop.run_app(&mut app);
    // The render thread stops before the window and its device go (Worker's drop joins it).
    drop(app.worker.take());
    ran.map_err(|e| format!("the window's event loop failed: {e}"))?;
    app.result
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        if let Err(e) = self.open(event_loop) {
            self.result = Err(e);
            event_loop.exit();
        }
    }

    fn new_events(&mut self, _: &ActiveEventLoop, cause: StartCause) {
        if let (StartCause::ResumeTimeReached { .. }, Some(g)) = (cause, &self.gfx) {
            g.window.request_redraw();
        }
    }

    fn user_event(&mut self, _: &ActiveEventLoop, (): ()) {
        if let Some(g) = &self.gfx {
            g.window.request_redraw();
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        let (Some(gfx), Some(egui)) = (&mut self.gfx, &mut self.egui) else {
            return;
        };
        let response = egui.on_window_event(&gfx.window, &event);
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                gfx.resize(size.width, size.height);
                gfx.window.request_redraw();
            }
            WindowEvent::RedrawRequested => {
                let t = Instant::now();
                let drawn = self.frame(event_loop);
                if self.work.len() == FRAME_LOG {
                    self.work.remove(0);
                }
                self.work.push(t.elapsed());
                if let Err(e) = drawn {
                    self.result = Err(e);
                    event_loop.exit();
                }
            }
            _ => {
                if response.repaint {
                    gfx.window.request_redraw();
                }
            }
        }
    }
}

impl App {
    /// Opens the window, its device and the render thread.
    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<(), String> {
        let (w, h) = self.config.size;
        let attributes = Window::default_attributes()
            .with_title(format!("ihos — {}", self.config.data.dataset().source))
            .with_inner_size(winit::dpi::PhysicalSize::new(
                w + (PANEL_WIDTH.ceil() as u32),
                h,
            ));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| format!("cannot open a window: {e}"))?,
        );
        self.attach(event_loop, window)
    }

    /// After the window's device was lost (`why`): one line, then the window drawn by a new
    /// device (on any adapter that can present to it) and the render thread on the CPU
    /// backend, which draws the view again.
    fn fall_back(&mut self, event_loop: &ActiveEventLoop, why: &str) -> Result<(), String> {
        eprintln!(
            "the window's GPU device was lost ({why}): the viewer goes on with the CPU backend"
        );
        self.stop_worker_for_cpu();
        self.egui = None;
        let window = match self.gfx.take() {
            Some(gfx) => Arc::clone(&gfx.window),
            None => return Ok(()),
        };
        self.attach(event_loop, window)
    }

    /// After the GPU backend could not hold a render (`why`: out of device memory, or beyond
    /// the device's limits): one line, then the render thread on the CPU backend, which draws
    /// the view again; the window keeps its device for drawing.
    fn exceeded_device(&mut self, why: &str) -> Result<(), String> {
        eprintln!("the GPU cannot hold this view ({why}): the viewer goes on with the CPU backend");
        self.stop_worker_for_cpu();
        self.start_worker()
    }

    /// Stops the render thread and forgets what it was asked and showed, for a new one on the
    /// CPU backend.
    fn stop_worker_for_cpu(&mut self) {
        // The render thread stops before the device it may draw on goes.
        drop(self.worker.take());
        self.config.backend = ihos_core::BackendChoice::Cpu;
        self.sent = None;
        self.shown = None;
        self.settled = None;
        self.status = Status::Idle;
    }

    /// Draws `window` with a device of its own, and starts the render thread.
    fn attach(&mut self, event_loop: &ActiveEventLoop, window: Arc<Window>) -> Result<(), String> {
        let gfx = Gfx::new(Arc::clone(&window), event_loop.owned_display_handle())?;
        let ctx = egui::Context::default();
        let state = egui_winit::State::new(
            ctx,
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gfx.context.device.limits().max_texture_dimension_2d as usize),
        );
        self.egui = Some(state);
        window.request_redraw();
        self.gfx = Some(gfx);
        self.start_worker()
    }

    /// Starts the render thread with the configured method and backend (the GPU's on the
    /// window's device); one that cannot hold the data on the GPU starts on the CPU.
    fn start_worker(&mut self) -> Result<(), String> {
        let Some(gfx) = &self.gfx else {
            return Ok(());
        };
        let proxy = self.proxy.clone();
        let wake = move || {
            let _ = proxy.send_event(());
        };
        let data = crate::worker::Data {
            prepared: Arc::clone(&self.config.data),
            series: self.config.series.clone(),
        };
        let context = gfx.context.clone();
        // The library's rule, on the window's own device.
        let (backend, fallback) = ihos::AnyBackend::choose(
            self.config.method,
            self.config.backend,
            ihos::settings::DEFAULT_SUBDIV,
            || Ok(context),
        )
        .map_err(|e| e.to_string())?;
        let started = match backend {
            ihos::AnyBackend::Gpu(renderer) => Worker::start_embedded(*renderer, data, wake),
            backend => Worker::start(backend, data, wake),
        };
        let worker = match started {
            Ok(worker) => worker,
            Err(f) if f.exceeds_device => return self.exceeded_device(&f.message),
            Err(f) => return Err(f.message),
        };
        if let Some(f) = fallback {
            eprintln!("{f}");
        }
        self.worker = Some(worker);
        gfx.window.request_redraw();
        Ok(())
    }

    /// One frame: the worker's news, the panels, the request for what is shown now, the
    /// drawing, and the script's next commands.
    fn frame(&mut self, event_loop: &ActiveEventLoop) -> Result<(), String> {
        if let Some(why) = self
            .gfx
            .as_ref()
            .and_then(|g| g.context.lost().map(str::to_owned))
        {
            return self.fall_back(event_loop, &why);
        }
        self.receive();
        if let Some(why) = self.exceeded.take() {
            self.exceeded_device(&why)?;
        }
        // A script stops at the first render that fails: its screenshots would be wrong.
        if let (Some(s), Status::Failed(m)) = (&self.script, &self.status) {
            return Err(format!("{}: {m}", s.path.display()));
        }
        let now = Instant::now();
        self.frames
            .retain(|t| now.duration_since(*t) < Duration::from_secs(1));
        self.frames.push(now);
        let (Some(gfx), Some(egui)) = (&self.gfx, &mut self.egui) else {
            return Ok(());
        };
        let input = egui.take_egui_input(&gfx.window);
        let ctx = egui.egui_ctx().clone();
        let mut moving = false;
        let mut quit = false;
        let mut shot_key = false;
        let mut view_rect = egui::Rect::NOTHING;
        let output = ctx.run_ui(input, |ui| {
            egui::Panel::right("ihos panel")
                .exact_size(PANEL_WIDTH)
                .resizable(false)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| {
                        moving |= self.panel(ui);
                    });
                });
            egui::CentralPanel::no_frame().show(ui, |ui| {
                // The view: everything left of the panel.
                let mut rect = ui.ctx().content_rect();
                rect.max.x -= PANEL_WIDTH;
                view_rect = rect;
                let r = ui.allocate_rect(rect, egui::Sense::click_and_drag());
                moving |= self.mouse(ui, &r);
            });
            let (q, s) = self.keys(ui.ctx());
            quit |= q;
            shot_key |= s;
            if self.view.help {
                panel::help(ui.ctx(), &mut self.view.help);
            }
        });
        let Some(gfx) = &mut self.gfx else {
            return Ok(());
        };
        let Some(egui) = &mut self.egui else {
            return Ok(());
        };
        egui.handle_platform_output(&gfx.window, output.platform_output);
        let ppp = output.pixels_per_point;
        self.view_rect = pixel_rect(view_rect, ppp, gfx.size());
        self.play(now);
        self.request(moving);
        // A script's `play N` is settled only once its last step is drawn.
        let settled = self.is_settled() && self.view.play_left.is_none();
        let shot = match self.script.as_ref().and_then(|s| s.commands.get(s.next)) {
            Some((_, Command::Screenshot(path))) if settled => Some(path.clone()),
            _ => None,
        };
        let shot = shot.or_else(|| {
            shot_key.then(|| {
                self.shots += 1;
                PathBuf::from(format!("ihos-view-{}.png", self.shots))
            })
        });
        let Some(gfx) = &mut self.gfx else {
            return Ok(());
        };
        let paint = ctx.tessellate(output.shapes, ppp);
        let background = self
            .config
            .scene
            .background
            .map_or(ihos_core::shade::BACKGROUND, ihos_scene::effects::rgba);
        let image = match gfx.draw(
            background,
            self.view_rect,
            &paint,
            output.textures_delta,
            ppp,
            shot.is_some(),
        ) {
            Ok(image) => image,
            // A surface that gave no frame (resize, occlusion) is drawn again next time.
            Err(e) if shot.is_none() => {
                eprintln!("{e}");
                None
            }
            Err(e) => return Err(e),
        };
        if let (Some(path), Some(image)) = (shot, image) {
            self.screenshot(&path, &image)?;
            if let Some(s) = &mut self.script {
                if matches!(s.commands.get(s.next), Some((_, Command::Screenshot(_)))) {
                    s.next += 1;
                }
            }
        }
        if quit || self.step_script(settled) {
            event_loop.exit();
            return Ok(());
        }
        // The next frame: soon while the script has commands to run; when egui asks (an
        // animation such as the spinner), at most 30 times a second; else on the next input
        // or reply from the worker (which wakes the loop).
        let repaint = output
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .map_or(Duration::MAX, |v| v.repaint_delay);
        let next = if self.script_can_run() {
            Some(SCRIPT_FRAME)
        } else if self.view.playing {
            Some(PLAY_STEP)
        } else if repaint < Duration::from_secs(3600) {
            Some(repaint.max(ANIMATION_FRAME))
        } else {
            None
        };
        event_loop.set_control_flow(match next {
            Some(d) => ControlFlow::WaitUntil(now + d),
            None => ControlFlow::Wait,
        });
        Ok(())
    }

    /// Reads the worker's replies: pictures of the newest request (older ones too while the
    /// newest is not done: a picture stays until the next arrives), progress, failures.
    fn receive(&mut self) {
        let (Some(worker), Some(gfx)) = (&self.worker, &mut self.gfx) else {
            return;
        };
        let newest = self.sent.as_ref().map_or(0, |r| r.generation);
        // Whether the newest request's last picture is its refinement.
        let refine = self.sent.as_ref().is_some_and(|r| r.refine);
        for reply in worker.replies() {
            match reply {
                Reply::Frame {
                    generation,
                    quality,
                    picture,
                    report,
                    took,
                } => {
                    if self
                        .shown
                        .as_ref()
                        .is_some_and(|s| s.generation > generation)
                    {
                        continue;
                    }
                    gfx.set_picture(&picture);
                    if let Some((g, t)) = self.asked {
                        if g == generation && quality == Quality::Interactive {
                            self.latency = Some((g, t.elapsed()));
                        }
                    }
                    if generation == newest && (quality == Quality::Exact || !refine) {
                        self.settled = Some(generation);
                    }
                    self.status = Status::Idle;
                    self.shown = Some(Shown {
                        generation,
                        quality,
                        report: *report,
                        took,
                        counted: matches!(picture, Picture::Pixels(_)),
                    });
                }
                Reply::Progress {
                    generation,
                    what,
                    fraction,
                } if generation == newest => {
                    self.status = Status::Working { what, fraction };
                }
                Reply::Progress { .. } => {}
                Reply::Unchanged { generation } => {
                    if generation == newest && !refine {
                        self.settled = Some(generation);
                    }
                    if let Some(s) = &mut self.shown {
                        s.generation = generation;
                    }
                    self.status = Status::Idle;
                }
                Reply::Failed {
                    generation: _,
                    failure,
                } if failure.exceeds_device => self.exceeded = Some(failure.message),
                Reply::Failed {
                    generation,
                    failure,
                } => {
                    if generation == newest {
                        self.settled = Some(generation);
                    }
                    self.status = Status::Failed(failure.message);
                }
            }
        }
    }

    /// Whether the script's next command can run now (it does not wait for the worker).
    fn script_can_run(&self) -> bool {
        self.script
            .as_ref()
            .is_some_and(|s| match s.commands.get(s.next) {
                Some((_, Command::Wait | Command::Screenshot(_))) | None => self.is_settled(),
                Some(_) => true,
            })
    }

    /// Whether every picture the last request will bring has arrived.
    fn is_settled(&self) -> bool {
        self.sent
            .as_ref()
            .is_some_and(|r| self.settled == Some(r.generation))
    }

    /// While the series plays: the next step (after the last, the first) once the current
    /// step's interactive picture is on screen and has stayed [`PLAY_STEP`].
    fn play(&mut self, now: Instant) {
        let Some(series) = &self.config.series else {
            return;
        };
        let drawn = self
            .shown
            .as_ref()
            .zip(self.sent.as_ref())
            .is_some_and(|(s, r)| s.generation == r.generation && r.step == self.view.step);
        if self.view.playing && drawn && now.duration_since(self.view.stepped) >= PLAY_STEP {
            self.view.step = (self.view.step + 1) % series.steps.len();
            self.view.stepped = now;
            if let Some(left) = &mut self.view.play_left {
                *left -= 1;
                if *left == 0 {
                    self.view.playing = false;
                    self.view.play_left = None;
                }
            }
        }
    }

    /// Sends a request when what should be shown differs from what was last asked for. While
    /// `moving`, slow frames are asked at half the resolution and without refinement.
    fn request(&mut self, moving: bool) {
        let Some(worker) = &self.worker else {
            return;
        };
        let [_, _, w, h] = self.view_rect;
        let slow = self
            .shown
            .as_ref()
            .is_some_and(|s| s.quality == Quality::Interactive && s.took > SMOOTH_FRAME);
        let half = moving && slow;
        let size = if half {
            ((w / 2).max(1), (h / 2).max(1))
        } else {
            (w.max(1), h.max(1))
        };
        let mut scene = self.config.scene.clone();
        scene.surfaces.clone_from(&self.view.surfaces);
        let isos = match Isovalues::new(scene.surfaces.iter().map(|s| s.iso).collect()) {
            Ok(i) => i,
            Err(e) => {
                self.status = Status::Failed(e.to_string());
                return;
            }
        };
        let request = Request {
            generation: self.sent.as_ref().map_or(1, |r| r.generation + 1),
            scene,
            isos,
            params: self.view.params,
            camera: self.view.orbit.camera(),
            size,
            depth: self.view.depth,
            // The exact method's picture is already the refined one.
            refine: self.view.refine && !moving && self.config.method != ihos_core::Method::Exact,
            step: self.view.step,
        };
        if let Some(last) = &self.sent {
            if last.same_picture(&request) && last.refine == request.refine {
                return;
            }
        }
        self.asked = Some((request.generation, Instant::now()));
        self.status = Status::Working {
            what: "rendering",
            fraction: 0.0,
        };
        worker.send(request.clone());
        self.sent = Some(request);
    }
}

/// An egui rectangle (points) as window pixels, within the window.
fn pixel_rect(r: egui::Rect, ppp: f32, (w, h): (u32, u32)) -> Rect {
    if !r.is_positive() {
        return [0, 0, 1, 1];
    }
    let x0 = ((r.min.x * ppp).round().max(0.0) as u32).min(w - 1);
    let y0 = ((r.min.y * ppp).round().max(0.0) as u32).min(h - 1);
    let x1 = ((r.max.x * ppp).round() as u32).clamp(x0 + 1, w);
    let y1 = ((r.max.y * ppp).round() as u32).clamp(y0 + 1, h);
    [x0, y0, x1 - x0, y1 - y0]
}
