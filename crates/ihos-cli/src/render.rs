//! `ihos render`: the arguments, the backend choice, and one [`RenderSession`] per render.

use std::path::PathBuf;
use std::sync::Arc;

use ihos_core::policy::Precision;
use ihos_core::{
    Backend, Camera, Coverage, DepthMode, Frame, Params, PreparedDataset, Projection, RenderReport,
    RenderSession, hazard, metrics,
};
use ihos_cpu::{CertifiedBackend, CpuBackend, ExactBackend, LinearBackend};
use ihos_gpu::{GpuContext, GpuRenderer};
use ihos_scene::file::CameraSpec;
use ihos_scene::{Method as PlanMethod, Plan, Ran, Scene, Surface};

use crate::input::Input;
use crate::progress::Bar;

/// How to render.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// The two-phase iHOS method (seed projection, then quad refinement along view rays).
    Ihos,
    /// The exact f64 ray caster (robust root isolation per cell): slow, final quality.
    Exact,
    /// iHOS on the CPU with every hit verified and every other pixel traced exactly: the
    /// exact renderer's picture (to 1e-10 of the diameter).
    Certified,
    /// What today's tools show: each cell cut into --subdiv³ sub-cells, marching tetrahedra,
    /// the triangles ray cast (CPU), for comparison.
    Linear,
}

/// Where to compute.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendChoice {
    /// The GPU backend on a hardware adapter; the CPU backend when there is none or only a
    /// software one (lavapipe), which is slower than the CPU backend.
    Auto,
    /// The CPU (rayon), always available.
    Cpu,
    /// The GPU (wgpu: Vulkan, Metal, DX12; Mesa's lavapipe counts), or an error without one.
    Gpu,
}

/// The depth test of the iHOS method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Depth {
    /// The quad's depth (the paper's: early depth rejection).
    Quad,
    /// The refined hit's depth.
    Exact,
}

/// Where phase 1 seeds each active cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum CoverageChoice {
    /// The lattice where the cell's polynomial is monotone along an axis; elsewhere seeds in
    /// the sub-boxes of a Bernstein subdivision that can hold the surface (thin sheets,
    /// small closed surfaces).
    Adaptive,
    /// The paper's: n_s seeds in every active cell.
    Fixed,
}

/// What `ihos render` and `ihos view` share: the data, the scene, the method and its
/// parameters, the backend, the camera and the size.
#[derive(clap::Args)]
pub struct Settings {
    #[command(flatten)]
    input: Input,
    /// Isovalues, one coloured surface each (default: the middle of the field's range).
    #[arg(long, allow_negative_numbers = true)]
    iso: Vec<f64>,
    /// A scene file (TOML: data, camera, surfaces, clip planes, lights, effects, method; see
    /// docs/guide.md, "Scene files"). The flags given override it.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Image size, WIDTHxHEIGHT (default: the scene's, else 512x512 for render, 960x720 for view).
    #[arg(long)]
    size: Option<String>,
    /// The method (default ihos).
    #[arg(long, value_enum)]
    method: Option<Method>,
    /// Parameter preset: paper (default), paper-large, fast. Flags below override it.
    #[arg(long)]
    preset: Option<String>,
    /// Seeds per cell (n_s).
    #[arg(long)]
    ns: Option<u32>,
    /// Gradient-guided integration steps (n_i).
    #[arg(long)]
    ni: Option<u32>,
    /// Newton steps of the seed projection (n_N1).
    #[arg(long)]
    nn1: Option<u32>,
    /// Seed projection tolerance, relative to the field range (ε1).
    #[arg(long)]
    eps1: Option<f64>,
    /// Newton steps along the view ray (n_N2).
    #[arg(long)]
    nn2: Option<u32>,
    /// Fragment tolerance, relative to the field range (ε2).
    #[arg(long)]
    eps2: Option<f64>,
    /// Quad half-size in seed spacings (s_q).
    #[arg(long)]
    sq: Option<f64>,
    /// With --method linear: sub-cells a side of each cell (K, 1..=64).
    #[arg(long, default_value_t = 4)]
    subdiv: u32,
    /// Seed placement of phase 1 (default adaptive).
    #[arg(long, value_enum)]
    coverage: Option<CoverageChoice>,
    /// FTLE quad sizing (the paper's Section 4.2): each lattice seed's quad enlarged by how
    /// far its neighbours land from it on the surface over the cell's isolevels (computed
    /// once per cell, then reused). Fewer holes at small --sq, more fragments.
    #[arg(long)]
    ftle: bool,
    /// Depth test of the iHOS method (default quad).
    #[arg(long, value_enum)]
    depth: Option<Depth>,
    /// Where to compute (default auto).
    #[arg(long, value_enum)]
    backend: Option<BackendChoice>,
    /// Camera position X,Y,Z (default: a three-quarter view framing the data).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    eye: Option<[f64; 3]>,
    /// The point looked at, X,Y,Z (default: the centre of the data).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    target: Option<[f64; 3]>,
    /// The up direction, X,Y,Z (default: +z).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    up: Option<[f64; 3]>,
    /// Vertical field of view in degrees (perspective; default 30).
    #[arg(long, conflicts_with = "ortho")]
    fov: Option<f64>,
    /// Orthographic projection showing this height in world units.
    #[arg(long)]
    ortho: Option<f64>,
}

/// Arguments of `ihos render`.
#[derive(clap::Args)]
pub struct RenderArgs {
    #[command(flatten)]
    settings: Settings,
    /// Print the render plan (each pass, the key that asked for it, what it creates) before
    /// rendering and each pass's measured time after.
    #[arg(long)]
    explain: bool,
    /// The PNG to write (default ihos.png, or the scene file's name with .png).
    #[arg(long, short)]
    out: Option<PathBuf>,
    /// Also render the exact reference and print the accuracy metrics.
    #[arg(long)]
    reference: bool,
    /// With --reference: write an image of where the frame differs (holes red, false hits blue).
    #[arg(long)]
    error_image: Option<PathBuf>,
}

pub(crate) fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("--size {s}: expected WIDTHxHEIGHT, e.g. 512x512");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u32, u32) = (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
    // A frame costs about 30 bytes per pixel (colour, depth, normal, cell, surface).
    if w == 0 || h == 0 || w > 8192 || h > 8192 {
        return Err(format!("--size {s}: each side must be 1..=8192"));
    }
    Ok((w, h))
}

fn parse_vec3(s: &str) -> Result<[f64; 3], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("\"{s}\": expected X,Y,Z"))?;
    match v.as_slice() {
        &[x, y, z] if v.iter().all(|c| c.is_finite()) => Ok([x, y, z]),
        _ => Err(format!("\"{s}\": expected three finite numbers X,Y,Z")),
    }
}

/// The camera: the automatic framing, then the scene's camera keys, then the camera flags.
fn camera(a: &Settings, scene: &CameraSpec, bounds: [[f64; 3]; 2]) -> Result<Camera, String> {
    let mut c = Camera::framing(bounds);
    c.eye = a.eye.or(scene.eye).unwrap_or(c.eye);
    c.target = a.target.or(scene.target).unwrap_or(c.target);
    c.up = a.up.or(scene.up).unwrap_or(c.up);
    // A flag's projection replaces the scene's.
    let (fov, ortho) = if a.fov.is_some() || a.ortho.is_some() {
        (a.fov, a.ortho)
    } else {
        (scene.fov, scene.ortho)
    };
    if let Some(fov) = fov {
        c.projection = Projection::Perspective { fov_y: fov };
    }
    if let Some(h) = ortho {
        c.projection = Projection::Orthographic { height: h };
    }
    c.validate()?;
    Ok(c)
}

/// A choice of the scene's `[method]` table (already checked against the same names).
fn choice<T: clap::ValueEnum>(v: &Option<String>) -> Option<T> {
    v.as_deref().and_then(|v| T::from_str(v, false).ok())
}

/// The parameters: the preset, then the scene's `[method]` values, then the flags; with the
/// scene's clip planes.
fn params(a: &Settings, scene: &Scene) -> Result<Params, String> {
    let m = &scene.method;
    let preset = a
        .preset
        .as_ref()
        .or(m.preset.as_ref())
        .map_or("paper", |p| p);
    let mut p = Params::preset(preset).ok_or_else(|| {
        format!(
            "unknown preset \"{preset}\" (choose from {})",
            ihos_core::params::PRESETS.join(", ")
        )
    })?;
    p.n_s = a.ns.or(m.ns).unwrap_or(p.n_s);
    p.n_i = a.ni.or(m.ni).unwrap_or(p.n_i);
    p.n_n1 = a.nn1.or(m.nn1).unwrap_or(p.n_n1);
    p.eps1 = a.eps1.or(m.eps1).unwrap_or(p.eps1);
    p.n_n2 = a.nn2.or(m.nn2).unwrap_or(p.n_n2);
    p.eps2 = a.eps2.or(m.eps2).unwrap_or(p.eps2);
    p.s_q = a.sq.or(m.sq).unwrap_or(p.s_q);
    p.coverage = match a.coverage.or(choice(&m.coverage)) {
        None | Some(CoverageChoice::Adaptive) => Coverage::Adaptive,
        Some(CoverageChoice::Fixed) => Coverage::Fixed,
    };
    p.ftle = a.ftle || m.ftle.unwrap_or(false);
    p.clip = scene.clip;
    // The flags are the paper's names (--ns is n_s, …), which the message uses.
    p.validate()?;
    Ok(p)
}

/// The scene of these arguments: the scene file's (or a plain one), with the data, the
/// isovalues and the flags' overrides applied.
fn scene(args: &Settings) -> Result<Scene, String> {
    let mut scene = match &args.scene {
        Some(path) => Scene::read(path)?,
        None => Scene::default(),
    };
    if !args.input.is_empty() || args.scene.is_none() {
        scene.data = args.input.clone().or_builtin("dg-flow").spec()?;
    } else if args.input.names_a_field() {
        return Err(
            "--field, --gf and --component with --scene need a data FILE or --builtin too (else the scene's [data] names the field)"
                .into(),
        );
    }
    if !args.iso.is_empty() {
        scene.surfaces.truncate(args.iso.len());
        for (k, &iso) in args.iso.iter().enumerate() {
            match scene.surfaces.get_mut(k) {
                Some(s) => s.iso = iso,
                None => scene.surfaces.push(Surface::plain(iso)),
            }
        }
    }
    Ok(scene)
}

/// What one render needs besides the backend.
struct Job<'a> {
    scene: ihos_scene::render::Job<'a>,
    plan: Plan,
}

/// Which backend a render uses.
enum Chosen {
    Cpu,
    Exact,
    Certified,
    Linear(u32),
    Gpu(Box<GpuContext>),
}

/// The backend of `method` on `choice`; with `auto`, a hardware GPU or else the CPU (saying
/// why on stderr).
fn choose(method: Method, choice: BackendChoice, subdiv: u32) -> Result<Chosen, String> {
    Ok(match (method, choice) {
        (Method::Exact, BackendChoice::Gpu) => {
            return Err("--backend gpu: the exact renderer runs on the CPU only".into());
        }
        (Method::Linear, BackendChoice::Gpu) => {
            return Err("--backend gpu: the linearised baseline runs on the CPU only".into());
        }
        (Method::Certified, BackendChoice::Gpu) => {
            return Err("--backend gpu: the certified method runs on the CPU only".into());
        }
        (Method::Exact, _) => Chosen::Exact,
        (Method::Certified, _) => Chosen::Certified,
        (Method::Linear, _) => Chosen::Linear(subdiv),
        (Method::Ihos, BackendChoice::Cpu) => Chosen::Cpu,
        (Method::Ihos, BackendChoice::Gpu) => Chosen::Gpu(Box::new(
            GpuContext::new().map_err(|e| format!("--backend gpu: {e}"))?,
        )),
        (Method::Ihos, BackendChoice::Auto) => match GpuContext::new() {
            Ok(ctx) if ctx.info.device_type != wgpu::DeviceType::Cpu => Chosen::Gpu(Box::new(ctx)),
            Ok(ctx) => {
                // A software device runs the same shaders several times slower than the CPU
                // backend's native code (docs/perf-history.md).
                eprintln!(
                    "only a software adapter was found ({}): using the CPU backend, which is faster on this machine (--backend gpu forces the adapter)",
                    ctx.describe()
                );
                Chosen::Cpu
            }
            Err(e) => {
                eprintln!("note: {e}; using the CPU backend");
                Chosen::Cpu
            }
        },
    })
}

/// One frame of `job` on `backend` with the scene's effects, with a progress bar for long
/// work (terminal only); the session is returned for what the backend can tell after.
fn render_on<B: Backend>(
    backend: B,
    job: &Job<'_>,
) -> Result<(Frame, RenderReport, Vec<Ran>, RenderSession<B>), String> {
    let mut session =
        RenderSession::new(backend, Arc::clone(job.scene.data)).map_err(|e| e.to_string())?;
    let (frame, report, ran) =
        ihos_scene::render::run(&job.scene, &job.plan, &mut session, &Bar::default())?;
    Ok((frame, report, ran, session))
}

/// The summary line after the dataset's: work counts and times of the method used (the upload
/// only on the GPU, `gpu` true).
fn summary(method: Method, r: &RenderReport, size: (u32, u32), gpu: bool) -> String {
    let t = &r.timings;
    let (w, h) = size;
    let hits = r.phase2.hits;
    match method {
        Method::Exact => format!(
            "method exact, {w}x{h}, {hits} pixels hit, render {:.2?}",
            t.phase2
        ),
        Method::Certified => format!(
            "method certified, {} seeds, {} samples, phase 1 {:.2?}, phase 2 and verification {:.2?} ({w}x{h}, {hits} pixels hit, {} traced exactly)",
            r.phase1.seeds,
            r.phase1.samples,
            t.phase1,
            t.phase2,
            r.phase2.fallback.unwrap_or(0)
        ),
        Method::Linear => format!(
            "method linear, {} sub-cells, {} triangles, triangulation {:.2?}, ray casting {:.2?} ({w}x{h}, {hits} pixels hit)",
            r.phase1.seeds, r.phase1.samples, t.phase1, t.phase2
        ),
        Method::Ihos => {
            let upload = if gpu {
                format!("upload {:.2?}, ", t.upload)
            } else {
                String::new()
            };
            // Overdraw: fragments refined per pixel hit.
            let fragments = r
                .phase2
                .fragments
                .map(|f| {
                    let per = f as f64 / hits.max(1) as f64;
                    let refined = r
                        .phase2
                        .refined
                        .map(|n| format!(", {n} refined"))
                        .unwrap_or_default();
                    let filled = r
                        .phase2
                        .filled
                        .map(|n| format!(", {n} hole{} filled", if n == 1 { "" } else { "s" }))
                        .unwrap_or_default();
                    let nearer = r
                        .phase2
                        .nearer
                        .map(|n| format!(", {n} brought forward"))
                        .unwrap_or_default();
                    format!("{f} fragments ({per:.1} per pixel hit{refined}{filled}{nearer}), ")
                })
                .unwrap_or_default();
            format!(
                "{} seeds, {} samples, {upload}phase 1 {:.2?}, phase 2 {:.2?} ({w}x{h}, {} quads, {fragments}{hits} pixels hit)",
                r.phase1.seeds, r.phase1.samples, t.phase1, t.phase2, r.phase2.quads
            )
        }
    }
}

/// Renders `job` on the chosen backend: the frame, the report, the passes run, and how to
/// name the backend in the summary (with the GPU's pipeline count).
fn render_chosen(
    chosen: Chosen,
    job: &Job<'_>,
) -> Result<(Frame, RenderReport, Vec<Ran>, String), String> {
    Ok(match chosen {
        Chosen::Cpu => {
            let (f, r, ran, s) = render_on(CpuBackend, job)?;
            (f, r, ran, s.backend().describe())
        }
        Chosen::Exact => {
            let (f, r, ran, s) = render_on(ExactBackend, job)?;
            (f, r, ran, s.backend().describe())
        }
        Chosen::Certified => {
            let (f, r, ran, s) = render_on(CertifiedBackend, job)?;
            (f, r, ran, s.backend().describe())
        }
        Chosen::Linear(subdiv) => {
            let (f, r, ran, s) = render_on(LinearBackend { subdiv }, job)?;
            (f, r, ran, s.backend().describe())
        }
        Chosen::Gpu(ctx) => {
            let (f, r, ran, s) = crate::input::with_spinner("rendering on the GPU", || {
                render_on(GpuRenderer::new(*ctx), job)
            })?;
            let created = format!(
                " ({} pipelines created in {:.2?})",
                s.backend().pipeline_count(),
                r.timings.pipelines
            );
            (f, r, ran, s.backend().describe() + &created)
        }
    })
}

/// The settings resolved: the scene with the flags applied, its data loaded and prepared,
/// and each choice with the flag, then the scene, then the default deciding.
pub struct Resolved {
    /// The scene.
    pub scene: Scene,
    /// Image (or view) size.
    pub size: (u32, u32),
    /// The method's parameters (with the scene's clip planes).
    pub params: Params,
    /// The method.
    pub method: Method,
    /// Where to compute.
    pub backend: BackendChoice,
    /// Phase 2's depth mode.
    pub depth: DepthMode,
    /// The data, prepared.
    pub data: Arc<PreparedDataset>,
    /// The camera.
    pub camera: Camera,
}

/// Checks the settings, reads the scene, loads and prepares the data (with spinners);
/// `size` is the picture size when neither `--size` nor the scene gives one.
pub fn resolve(args: &Settings, size: (u32, u32)) -> Result<Resolved, String> {
    if !(1..=ihos_cpu::linear::MAX_SUBDIV).contains(&args.subdiv) {
        return Err(format!(
            "--subdiv {}: expected 1..={} sub-cells a side",
            args.subdiv,
            ihos_cpu::linear::MAX_SUBDIV
        ));
    }
    if let Some(v) = args.iso.iter().find(|v| !v.is_finite()) {
        return Err(format!("--iso {v}: isovalues must be finite"));
    }
    let scene = scene(args)?;
    let size = match &args.size {
        Some(s) => parse_size(s)?,
        None => scene.size.unwrap_or(size),
    };
    let params = params(args, &scene)?;
    let method = args
        .method
        .or(choice(&scene.method.name))
        .unwrap_or(Method::Ihos);
    let backend = args
        .backend
        .or(choice(&scene.method.backend))
        .unwrap_or(BackendChoice::Auto);
    let depth = match args.depth.or(choice(&scene.method.depth)) {
        None | Some(Depth::Quad) => DepthMode::Quad,
        Some(Depth::Exact) => DepthMode::Exact,
    };
    let ds = crate::input::load_spec_with_spinner(&scene.data)?;
    let data = Arc::new(crate::input::with_spinner("preparing", || {
        PreparedDataset::new(ds)
    }));
    let camera = camera(args, &scene.camera, data.bounds())?;
    Ok(Resolved {
        scene,
        size,
        params,
        method,
        backend,
        depth,
        data,
        camera,
    })
}

/// Loads, renders on the chosen backend (with the scene's effects), writes the PNG and prints
/// one summary line (the plan and the passes' times with `--explain`, the metrics against the
/// exact reference with `--reference`).
pub fn run(args: RenderArgs) -> Result<(), String> {
    if args.error_image.is_some() && !args.reference {
        return Err("--error-image needs --reference".into());
    }
    let Resolved {
        scene,
        size,
        params,
        method,
        backend,
        depth,
        data,
        camera,
    } = resolve(&args.settings, (512, 512))?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| match &args.settings.scene {
            Some(p) => PathBuf::from(p.file_stem().unwrap_or_default()).with_extension("png"),
            None => PathBuf::from("ihos.png"),
        });
    let chosen = choose(method, backend, args.settings.subdiv)?;
    let gpu = matches!(chosen, Chosen::Gpu(_));
    let plan_method = match method {
        Method::Ihos => PlanMethod::Ihos { gpu },
        Method::Exact => PlanMethod::Exact,
        Method::Certified => PlanMethod::Certified,
        Method::Linear => PlanMethod::Linear,
    };
    let job = Job {
        plan: Plan::new(&scene, plan_method, size)?,
        scene: ihos_scene::render::Job {
            scene: &scene,
            data: &data,
            isos: ihos_scene::render::isovalues(&scene, data.dataset().field_range)?,
            camera,
            params,
            size,
            depth,
        },
    };
    if args.explain {
        print!("{}", job.plan);
    }
    let setup = hazard::Setup {
        data: &data,
        isos: &job.scene.isos,
        camera: &job.scene.camera,
        params: &job.scene.params,
        ihos: (method == Method::Ihos).then_some(depth),
        precision: if gpu { Precision::F32 } else { Precision::F64 },
    };
    for h in setup.before() {
        eprintln!("{h}");
    }
    let (frame, report, ran, backend) = render_chosen(chosen, &job)?;
    let isos_text: Vec<String> = job
        .scene
        .isos
        .values()
        .iter()
        .map(|v| format!("{v}"))
        .collect();
    println!(
        "{}: {} cells, {} active at iso {}, {}, backend {backend}",
        data.dataset().source,
        data.dataset().cells.len(),
        report.active_cells,
        isos_text.join(","),
        summary(method, &report, size, gpu),
    );
    if args.explain {
        print!("{}", ihos_scene::plan::report(&ran));
    }
    for h in setup.after(&frame) {
        eprintln!("{h}");
    }
    frame.write_png(&out)?;
    if args.reference {
        let t = std::time::Instant::now();
        // The exact method's frame is its own reference: not rendered twice.
        let exact = match method {
            Method::Exact => frame.clone(),
            Method::Ihos | Method::Certified | Method::Linear => render_on(ExactBackend, &job)?.0,
        };
        let m = metrics::compare(&frame, &exact, data.diameter()).map_err(|e| e.to_string())?;
        println!("against the exact reference ({:.2?}): {m}", t.elapsed());
        if let Some(path) = &args.error_image {
            metrics::error_image(&frame, &exact, data.diameter())
                .map_err(|e| e.to_string())?
                .write_png(path)?;
        }
    }
    Ok(())
}
