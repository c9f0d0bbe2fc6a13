//! `ihos render`: the arguments, turned into the library's [`Overrides`], and one
//! [`Renderer`] call; the summary line, the warnings and the PNG.

use std::path::PathBuf;

use ihos::{
    BackendChoice, Coverage, DepthMode, Fallback, GpuVisibility, Job, Method, Overrides,
    RenderReport, Renderer,
};
use ihos_scene::file::CameraSpec;

use crate::input::Input;
use crate::progress::Bar;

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
    /// With --method linear: sub-cells a side of each cell (K, 1..=64, default 4).
    #[arg(long)]
    subdiv: Option<u32>,
    /// Seed placement of phase 1 (default adaptive).
    #[arg(long, value_enum)]
    coverage: Option<Coverage>,
    /// FTLE quad sizing (the paper's Section 4.2): each lattice seed's quad enlarged by how
    /// far its neighbours land from it on the surface over the cell's isolevels (computed
    /// once per cell, then reused). Fewer holes at small --sq, more fragments.
    #[arg(long)]
    ftle: bool,
    /// Depth test of the iHOS method (default quad).
    #[arg(long, value_enum)]
    depth: Option<DepthMode>,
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
    /// The PNG to write (default ihos.png, or the scene file's name with .png); with --time,
    /// the folder of the steps' PNGs (default frames/).
    #[arg(long, short)]
    out: Option<PathBuf>,
    /// Render a series' time steps (a .pvd, or PyFR solutions by pattern, --soln
    /// 'run-*.pyfrs'): all, a step's index, or the steps with times in T0:T1 (an end may be
    /// left out). One PNG per step, step-NNNN.png in --out, each step's time on stdout; the
    /// camera and the isovalues of the first step kept for all.
    #[arg(long)]
    time: Option<String>,
    /// With --time: write each step's time into its picture's top-left corner.
    #[arg(long, requires = "time")]
    label_time: bool,
    /// With --time: also write the steps as one animated PNG (APNG, looping) to this file.
    #[arg(long, requires = "time")]
    animation: Option<PathBuf>,
    /// The animation's frames per second (1..=60).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u16).range(1..=60))]
    fps: u16,
    /// Also render the exact reference and print the accuracy metrics.
    #[arg(long)]
    reference: bool,
    /// With --reference: write an image of where the frame differs (holes red, false hits blue).
    #[arg(long)]
    error_image: Option<PathBuf>,
    /// On the GPU, also count the fragments refined (the summary's "refined"; the CPU always
    /// counts): its fragment shader then writes counters, which makes phase 2 slower.
    #[arg(long)]
    count_work: bool,
    /// On the GPU, how phase 2 chooses the fragments it refines: every (every fragment the
    /// depth test passes, one pass), walk or walk:ROUNDS (the CPU's order, each pixel's
    /// fragments refined only until it is decided, in rounds of passes). The default: every
    /// on a software adapter, walk on a GPU.
    #[arg(long)]
    gpu_visibility: Option<GpuVisibility>,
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

impl Settings {
    /// The flags as the library's overrides (over the scene file, over the preset).
    fn overrides(&self) -> Result<Overrides, String> {
        Ok(Overrides {
            data: self.input.spec_if_given()?,
            iso: self.iso.clone(),
            size: self.size.as_deref().map(parse_size).transpose()?,
            method: self.method,
            backend: self.backend,
            preset: self.preset.clone(),
            n_s: self.ns,
            n_i: self.ni,
            n_n1: self.nn1,
            eps1: self.eps1,
            n_n2: self.nn2,
            eps2: self.eps2,
            s_q: self.sq,
            coverage: self.coverage,
            ftle: self.ftle.then_some(true),
            depth: self.depth,
            subdiv: self.subdiv,
            camera: CameraSpec {
                eye: self.eye,
                target: self.target,
                up: self.up,
                fov: self.fov,
                ortho: self.ortho,
            },
        })
    }
}

/// The settings resolved and the data loaded (with a spinner); `size` is the picture size
/// when neither `--size` nor the scene gives one.
pub fn open(args: &Settings, size: (u32, u32)) -> Result<Job, String> {
    let overrides = args.overrides()?;
    crate::input::with_spinner("loading", || {
        Job::open(args.scene.as_deref(), &overrides, size)
    })
    .map_err(|e| e.to_string())
}

/// The settings resolved, the series their data is (one step for most data, listed once) and
/// the job on the first step that `time` (`--time`'s text: `all`, `I`, `T0:T1`) chooses,
/// loaded with a spinner, with the steps chosen.
///
/// # Errors
/// As [`open`]; a series that cannot be listed; a bad or empty `--time`.
pub fn open_series(
    args: &Settings,
    size: (u32, u32),
    time: &str,
) -> Result<(Job, ihos_scene::series::Series, Vec<usize>), String> {
    let selection: ihos_scene::series::TimeSelection =
        time.parse().map_err(|e| format!("--time {e}"))?;
    let overrides = args.overrides()?;
    let mut settings = ihos::Settings::resolve(args.scene.as_deref(), &overrides, size)
        .map_err(|e| e.to_string())?;
    let series =
        ihos_scene::series::Series::open(&settings.scene.data).map_err(|e| e.to_string())?;
    let chosen = series
        .select(selection)
        .map_err(|e| format!("--time {time}: {e}"))?;
    settings.scene.data = series.steps[chosen[0]].spec.clone();
    let ds = crate::input::with_spinner("loading", || series.load(chosen[0]))
        .map_err(|e| e.to_string())?;
    let job = Job::with_dataset(settings, ds).map_err(|e| e.to_string())?;
    Ok((job, series, chosen))
}

/// The backend of `job`; the reason on stderr when `auto` took the CPU.
pub fn renderer(job: Job) -> Result<Renderer, String> {
    let forced = job.settings.backend == BackendChoice::Gpu;
    let r = Renderer::new(job).map_err(|e| {
        if forced {
            format!("--backend gpu: {e}")
        } else {
            e.to_string()
        }
    })?;
    match r.fallback() {
        Some(f @ Fallback::SoftwareAdapter(_)) => {
            eprintln!("{}", crate::hints::with_flags(&f.to_string()));
        }
        Some(f) => eprintln!("note: {f}"),
        None => {}
    }
    Ok(r)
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
            r.phase2.work.get(ihos_cpu::TRACED_EXACTLY.1).unwrap_or(0)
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
            // Overdraw: the backend's first work count (the CPU's fragments, the GPU's
            // refinements) per pixel hit, then its other counts.
            let mut work = r.phase2.work.iter();
            let fragments = work
                .next()
                .map(|lead| {
                    let per = lead.n as f64 / hits.max(1) as f64;
                    let rest: String = work.map(|c| format!(", {c}")).collect();
                    format!("{lead} ({per:.1} per pixel hit{rest}), ")
                })
                .unwrap_or_default();
            format!(
                "{} seeds, {} samples, {upload}phase 1 {:.2?}, phase 2 {:.2?} ({w}x{h}, {} quads, {fragments}{hits} pixels hit)",
                r.phase1.seeds, r.phase1.samples, t.phase1, t.phase2, r.phase2.quads
            )
        }
    }
}

/// Loads, renders on the chosen backend (with the scene's effects), writes the PNG and prints
/// one summary line (the plan and the passes' times with `--explain`, the metrics against the
/// exact reference with `--reference`).
pub fn run(args: RenderArgs) -> Result<(), String> {
    if args.error_image.is_some() && !args.reference {
        return Err("--error-image needs --reference".into());
    }
    if let Some(time) = &args.time {
        return run_series(&args, time);
    }
    let job = open(&args.settings, (512, 512))?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| match &args.settings.scene {
            Some(p) => PathBuf::from(p.file_stem().unwrap_or_default()).with_extension("png"),
            None => PathBuf::from("ihos.png"),
        });
    let request = job.frame_request();
    let mut renderer = renderer(job)?;
    renderer.set_count_work(args.count_work);
    if let Some(v) = args.gpu_visibility {
        renderer.set_gpu_visibility(v);
    }
    let gpu = renderer.backend().gpu_renderer().is_some();
    let rendered = if gpu {
        crate::input::with_spinner("rendering on the GPU", || {
            renderer.render(&request, &Bar::default())
        })
    } else {
        renderer.render(&request, &Bar::default())
    }
    .map_err(|e| e.to_string())?;
    if args.explain {
        out!("{}", rendered.plan);
    }
    let job = renderer.job();
    let data = &job.data;
    let isos_text: Vec<String> = job.isos.values().iter().map(|v| format!("{v}")).collect();
    outln!(
        "{}: {} cells, {} active at iso {}, {}, backend {}",
        data.dataset().source,
        data.dataset().cells.len(),
        rendered.report.active_cells,
        isos_text.join(","),
        summary(
            renderer.backend().method(),
            &rendered.report,
            request.size,
            gpu
        ),
        renderer.describe(),
    );
    if args.explain {
        out!("{}", ihos_scene::plan::report(&rendered.passes));
    }
    for h in &rendered.warnings {
        eprintln!("{}", crate::hints::with_flags(&h.to_string()));
    }
    rendered.write_png(&out).map_err(|e| e.to_string())?;
    if args.reference {
        let t = std::time::Instant::now();
        // The exact method's frame is its own reference: not rendered twice.
        let exact = match renderer.backend().method() {
            Method::Exact => rendered.frame.clone(),
            Method::Ihos | Method::Certified | Method::Linear => {
                renderer
                    .reference(&request, &Bar::default())
                    .map_err(|e| e.to_string())?
                    .frame
            }
        };
        let diameter = data.diameter();
        let m =
            ihos::metrics::compare(&rendered.frame, &exact, diameter).map_err(|e| e.to_string())?;
        outln!("against the exact reference ({:.2?}): {m}", t.elapsed());
        if let Some(path) = &args.error_image {
            ihos::metrics::error_image(&rendered.frame, &exact, diameter)
                .map_err(|e| e.to_string())?
                .write_png(path)
                .map_err(|e| e.to_string())?;
        }
    }
    Ok(())
}

/// A time as a solver's output names it, to six significant decimals (`0.1` for
/// 0.09999999999999999).
fn time_text(t: f64) -> String {
    let s = format!("{t:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// `ihos render … --time`: the chosen steps of the series, each read, prepared and drawn only
/// in its turn on one backend, with the first step's camera and isovalues; one progress bar for
/// the series, one line per step on stdout.
fn run_series(args: &RenderArgs, time: &str) -> Result<(), String> {
    use ihos_core::Progress as _;
    if args.reference {
        return Err("--reference measures one frame: render a step without --time".into());
    }
    let (job, series, chosen) = open_series(&args.settings, (512, 512), time)?;
    let dir = args.out.clone().unwrap_or_else(|| PathBuf::from("frames"));
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let load = |i: usize| {
        crate::input::with_spinner("loading", || series.load(i)).map_err(|e| e.to_string())
    };
    let mut renderer = renderer(job)?;
    let mut animation = match &args.animation {
        Some(path) => Some(
            ihos_core::Animation::create(
                path,
                renderer.job().settings.size,
                chosen.len() as u32,
                args.fps,
            )
            .map_err(|e| e.to_string())?,
        ),
        None => None,
    };
    let bar = Bar::default();
    bar.start("series", chosen.len() as u64);
    for (n, &i) in chosen.iter().enumerate() {
        let step = &series.steps[i];
        if n > 0 {
            renderer
                .set_dataset(step.spec.clone(), load(i)?)
                .map_err(|e| e.to_string())?;
        }
        let request = renderer.job().frame_request();
        let mut rendered = renderer
            .render(&request, &ihos_core::NoProgress)
            .map_err(|e| e.to_string())?;
        let t = time_text(step.time);
        if args.label_time {
            ihos_scene::effects::caption(&mut rendered.frame, &format!("t = {t}"));
        }
        let out = dir.join(format!("step-{i:04}.png"));
        rendered.write_png(&out).map_err(|e| e.to_string())?;
        if let Some(a) = &mut animation {
            a.add(&rendered.frame.color).map_err(|e| e.to_string())?;
        }
        let data = renderer.job().data.dataset();
        let r = &rendered.report;
        outln!(
            "step {i}, t = {t}: {} ({}: {} cells, {} active, phase 1 {:.2?}, phase 2 {:.2?})",
            out.display(),
            data.source,
            data.cells.len(),
            r.active_cells,
            r.timings.phase1,
            r.timings.phase2
        );
        for h in &rendered.warnings {
            eprintln!("step {i}: {}", crate::hints::with_flags(&h.to_string()));
        }
        bar.advance(1);
    }
    bar.finish();
    if let (Some(a), Some(path)) = (animation, &args.animation) {
        a.finish().map_err(|e| e.to_string())?;
        outln!(
            "animation: {} ({} frames, {} per second)",
            path.display(),
            chosen.len(),
            args.fps
        );
    }
    Ok(())
}
