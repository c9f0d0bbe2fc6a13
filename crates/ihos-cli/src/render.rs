//! `ihos render`.

use std::path::PathBuf;
use std::time::Instant;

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
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        return Err(format!("--size {s}: each side must be 1..=16384"));
    }
    Ok((w, h))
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
    let input = args.input.or_builtin("dg-flow");
    let ds = input.load()?;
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
    let camera = Camera::framing(ds.bounds());
    let isos_text: Vec<String> = isos.iter().map(|v| format!("{v}")).collect();
    let head = format!(
        "{}: {} cells, {} active at iso {}",
        ds.source,
        ds.cells.len(),
        active.len(),
        isos_text.join(",")
    );
    let threads = rayon::current_num_threads();
    let reference = || {
        exact::render(
            &ds,
            &Bvh::over(&ds.cells, active.clone()),
            &isos,
            &camera,
            width,
            height,
        )
    };
    let frame = match args.method {
        Method::Exact => {
            let t = Instant::now();
            let frame = reference();
            println!(
                "{head}, method exact, {width}x{height}, {} pixels hit, render {:.2?}, backend cpu ({threads} threads)",
                frame.hits(),
                t.elapsed()
            );
            frame
        }
        Method::Ihos => {
            let t = Instant::now();
            let samples = phase1::run(&ds, &active, &isos, &params);
            let p1 = t.elapsed();
            let t = Instant::now();
            let depth = if args.depth == Depth::Quad {
                DepthMode::Quad
            } else {
                DepthMode::Exact
            };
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
                "{head}, {} seeds, {} samples, phase 1 {p1:.2?}, phase 2 {p2:.2?} ({width}x{height}, {} fragments, {} pixels hit), backend cpu ({threads} threads)",
                samples.seeds,
                samples.samples.len(),
                stats.fragments,
                frame.hits()
            );
            frame
        }
    };
    frame.write_png(&args.out)?;
    if args.reference {
        let t = Instant::now();
        let exact_frame = reference();
        let [lo, hi] = ds.bounds();
        let diameter = (0..3).map(|a| (hi[a] - lo[a]).powi(2)).sum::<f64>().sqrt();
        let m = metrics::compare(&frame, &exact_frame, diameter);
        println!("against the exact reference ({:.2?}): {m}", t.elapsed());
        if let Some(path) = &args.error_image {
            metrics::error_image(&frame, &exact_frame, diameter).write_png(path)?;
        }
    }
    Ok(())
}
