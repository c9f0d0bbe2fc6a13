//! `ihos render`.

use std::path::PathBuf;
use std::time::Instant;

use ihos_gpu::{GpuContext, GpuRenderer};
use ihos_render::bvh::Bvh;
use ihos_render::phase2::{self, DepthMode};
use ihos_render::{Camera, Params, exact, metrics, phase1};

use crate::input::Input;

/// How to render.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// The two-phase iHOS method (seed projection, then quad refinement along view rays).
    Ihos,
    /// The exact f64 ray caster (robust root isolation per cell): slow, final quality.
    Exact,
}

/// Where to compute.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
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

/// Arguments of `ihos render`.
#[derive(clap::Args)]
pub struct RenderArgs {
    #[command(flatten)]
    input: Input,
    /// Isovalues, one coloured surface each (default: the middle of the field's range).
    #[arg(long, allow_negative_numbers = true)]
    iso: Vec<f64>,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "512x512")]
    size: String,
    /// The PNG to write.
    #[arg(long, short, default_value = "ihos.png")]
    out: PathBuf,
    /// The method.
    #[arg(long, value_enum, default_value = "ihos")]
    method: Method,
    /// Parameter preset: paper (default), paper-large, fast. Flags below override it.
    #[arg(long, default_value = "paper")]
    preset: String,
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
    /// Depth test of the iHOS method.
    #[arg(long, value_enum, default_value = "quad")]
    depth: Depth,
    /// Where to compute.
    #[arg(long, value_enum, default_value = "auto")]
    backend: Backend,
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
    /// Also render the exact reference and print the accuracy metrics.
    #[arg(long)]
    reference: bool,
    /// With --reference: write an image of where the frame differs (holes red, false hits blue).
    #[arg(long)]
    error_image: Option<PathBuf>,
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("--size {s}: expected WIDTHxHEIGHT, e.g. 512x512");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u32, u32) = (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
    // A frame costs about 30 bytes per pixel (colour, depth, normal, cell, surface).
    if w == 0 || h == 0 || w > 8192 || h > 8192 {
        return Err(format!("--size {s}: each side must be 1..=8192"));
    }
    Ok((w, h))
}

/// A progress bar on stderr, drawn only when stderr is a terminal and the work lasts.
fn progress_bar(len: u64, what: &'static str, unit: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len).with_message(what);
    let template = format!("{{msg}} [{{bar:30}}] {{pos}}/{{len}} {unit}, {{eta}} left");
    bar.set_style(
        indicatif::ProgressStyle::with_template(&template)
            .expect("a valid template")
            .progress_chars("=> "),
    );
    bar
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

/// The camera: the automatic framing, with any of the camera flags applied.
fn camera(a: &RenderArgs, bounds: [[f64; 3]; 2]) -> Result<Camera, String> {
    let mut c = Camera::framing(bounds);
    c.eye = a.eye.unwrap_or(c.eye);
    c.target = a.target.unwrap_or(c.target);
    c.up = a.up.unwrap_or(c.up);
    if let Some(fov) = a.fov {
        if !(fov > 0.0 && fov < 180.0) {
            return Err(format!("--fov {fov}: expected degrees in (0, 180)"));
        }
        c.projection = ihos_render::Projection::Perspective { fov_y: fov };
    }
    if let Some(h) = a.ortho {
        if !(h > 0.0 && h.is_finite()) {
            return Err(format!("--ortho {h}: expected a positive height"));
        }
        c.projection = ihos_render::Projection::Orthographic { height: h };
    }
    let f = [0, 1, 2].map(|i| c.target[i] - c.eye[i]);
    let cr = [
        f[1] * c.up[2] - f[2] * c.up[1],
        f[2] * c.up[0] - f[0] * c.up[2],
        f[0] * c.up[1] - f[1] * c.up[0],
    ];
    if f.iter().all(|&x| x == 0.0) || cr.iter().all(|&x| x.abs() < 1e-12) {
        return Err(
            "camera: the eye must differ from the target, and up must not be parallel to the view"
                .into(),
        );
    }
    Ok(c)
}

fn params(a: &RenderArgs) -> Result<Params, String> {
    let mut p = Params::preset(&a.preset).ok_or_else(|| {
        format!(
            "unknown preset \"{}\" (choose from {})",
            a.preset,
            ihos_render::params::PRESETS.join(", ")
        )
    })?;
    p.n_s = a.ns.unwrap_or(p.n_s);
    p.n_i = a.ni.unwrap_or(p.n_i);
    p.n_n1 = a.nn1.unwrap_or(p.n_n1);
    p.eps1 = a.eps1.unwrap_or(p.eps1);
    p.n_n2 = a.nn2.unwrap_or(p.n_n2);
    p.eps2 = a.eps2.unwrap_or(p.eps2);
    p.s_q = a.sq.unwrap_or(p.s_q);
    let positive = |x: f64| x > 0.0 && x.is_finite();
    if p.n_s == 0 || !positive(p.eps1) || !positive(p.eps2) || !positive(p.s_q) {
        return Err("--ns, --eps1, --eps2 and --sq must be positive".into());
    }
    if p.n_s > 1_000_000 || p.n_i > 10_000 || p.n_n1 > 10_000 || p.n_n2 > 10_000 {
        return Err(
            "--ns is limited to 10⁶ seeds per cell and --ni, --nn1, --nn2 to 10⁴ steps".into(),
        );
    }
    Ok(p)
}

/// Loads, culls, renders, writes the PNG and prints one summary line (and the metrics with
/// `--reference`).
pub fn run(args: RenderArgs) -> Result<(), String> {
    let (width, height) = parse_size(&args.size)?;
    let params = params(&args)?;
    if args.error_image.is_some() && !args.reference {
        return Err("--error-image needs --reference".into());
    }
    let input = args.input.clone().or_builtin("dg-flow");
    let ds = crate::input::load_with_spinner(&input)?;
    if let Some(v) = args.iso.iter().find(|v| !v.is_finite()) {
        return Err(format!("--iso {v}: isovalues must be finite"));
    }
    let isos = if args.iso.is_empty() {
        vec![0.5 * (ds.field_range[0] + ds.field_range[1])]
    } else {
        args.iso.clone()
    };
    if isos.len() > 254 {
        return Err("at most 254 isovalues".into());
    }
    let tree = ds.range_tree();
    let mut active: Vec<u32> = Vec::new();
    for &iso in &isos {
        tree.stab(iso, |c| active.push(c as u32));
    }
    active.sort_unstable();
    active.dedup();
    let camera = camera(&args, ds.bounds())?;
    let isos_text: Vec<String> = isos.iter().map(|v| format!("{v}")).collect();
    let head = format!(
        "{}: {} cells, {} active at iso {}",
        ds.source,
        ds.cells.len(),
        active.len(),
        isos_text.join(",")
    );
    let threads = rayon::current_num_threads();
    let gpu = match (args.method, args.backend) {
        (Method::Exact, Backend::Gpu) => {
            return Err("--backend gpu: the exact renderer runs on the CPU only".into());
        }
        (Method::Exact, _) | (_, Backend::Cpu) => None,
        (Method::Ihos, Backend::Gpu) => {
            Some(GpuContext::new().map_err(|e| format!("--backend gpu: {e}"))?)
        }
        (Method::Ihos, Backend::Auto) => match GpuContext::new() {
            Ok(ctx) if ctx.info.device_type != wgpu::DeviceType::Cpu => Some(ctx),
            Ok(ctx) => {
                // A software device runs the same shaders several times slower than the CPU
                // backend's native code (README, rendering benchmark).
                eprintln!(
                    "only a software adapter was found ({}): using the CPU backend, which is faster on this machine (--backend gpu forces the adapter)",
                    ctx.describe()
                );
                None
            }
            Err(e) => {
                eprintln!("{e}; using the CPU backend");
                None
            }
        },
    };
    let backend = format!("backend cpu ({threads} threads)");
    // The exact renderer takes seconds at large sizes: a progress bar (drawn only on a
    // terminal).
    let reference = || {
        let bar = indicatif::ProgressBar::new(u64::from(height)).with_message("exact reference");
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{msg} [{bar:30}] {pos}/{len} rows, {eta} left",
            )
            .expect("a valid template")
            .progress_chars("=> "),
        );
        let bvh = Bvh::over(&ds.cells, active.clone());
        let frame =
            exact::render_with_progress(&ds, &bvh, &isos, &camera, width, height, &|| bar.inc(1));
        bar.finish_and_clear();
        frame
    };
    let frame = match args.method {
        Method::Exact => {
            let t = Instant::now();
            let frame = reference();
            println!(
                "{head}, method exact, {width}x{height}, {} pixels hit, render {:.2?}, {backend}",
                frame.hits(),
                t.elapsed()
            );
            frame
        }
        Method::Ihos => {
            let depth = if args.depth == Depth::Quad {
                DepthMode::Quad
            } else {
                DepthMode::Exact
            };
            if let Some(ctx) = gpu {
                let adapter = ctx.describe();
                let mut renderer = GpuRenderer::new(ctx);
                let (frame, _, t) = crate::input::with_spinner("rendering on the GPU", || {
                    ihos_gpu::render_dataset(
                        &mut renderer,
                        &ds,
                        &isos,
                        &camera,
                        (width, height),
                        &params,
                        depth,
                    )
                })
                .map_err(|e| format!("GPU backend ({adapter}): {e}"))?;
                println!(
                    "{head}, {} seeds, {} samples, upload {:.2?}, phase 1 {:.2?}, phase 2 {:.2?} ({width}x{height}, {} pixels hit), backend gpu: {adapter} ({} pipelines created in {:.2?})",
                    t.seeds,
                    t.samples,
                    t.upload,
                    t.phase1,
                    t.phase2,
                    frame.hits(),
                    renderer.pipelines().len(),
                    t.pipelines
                );
                frame
            } else {
                let t = Instant::now();
                let bar = progress_bar(active.len() as u64, "phase 1", "cells");
                let samples =
                    phase1::run_with_progress(&ds, &active, &isos, &params, &|| bar.inc(1));
                bar.finish_and_clear();
                let p1 = t.elapsed();
                let t = Instant::now();
                let (frame, stats) = phase2::render(
                    &ds,
                    &samples,
                    &isos,
                    &camera,
                    (width, height),
                    &params,
                    depth,
                );
                let p2 = t.elapsed();
                println!(
                    "{head}, {} seeds, {} samples, phase 1 {p1:.2?}, phase 2 {p2:.2?} ({width}x{height}, {} fragments, {} pixels hit), {backend}",
                    samples.seeds,
                    samples.samples.len(),
                    stats.fragments,
                    frame.hits()
                );
                frame
            }
        }
    };
    frame.write_png(&args.out)?;
    if args.reference {
        let t = Instant::now();
        let exact_frame = reference();
        let diameter = ds.diameter();
        let m = metrics::compare(&frame, &exact_frame, diameter);
        println!("against the exact reference ({:.2?}): {m}", t.elapsed());
        if let Some(path) = &args.error_image {
            metrics::error_image(&frame, &exact_frame, diameter).write_png(path)?;
        }
    }
    Ok(())
}
