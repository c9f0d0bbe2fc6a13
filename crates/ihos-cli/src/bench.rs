//! `ihos bench`: what interaction costs on one backend, measured: per frame size and depth
//! test, phase 1 (a new set of isovalues), phase 2 (a frame), an isovalue change (phase 1 and
//! phase 2 of an isovalue 1% of the field's range away) and an orbit step (phase 2 of a camera
//! turned 10°), each the median of `--reps` after a warm-up that pays the one-off costs
//! (pipelines, shader compilation), wall-clock with the device waited on (every frame is read
//! back). Prints a Markdown table, a row per (size, depth) with the work per pixel hit (from
//! one more frame, untimed, that counts all of it), and the device on stderr; `scripts/bench-device.sh` runs it on the benchmark scenes.

use std::sync::Arc;
use std::time::Duration;

use ihos::{AnyBackend, BackendChoice, GpuVisibility, Method};
use ihos_core::orbit::Orbit;
use ihos_core::{
    Backend, Camera, DepthMode, Isovalues, NoProgress, Params, PreparedDataset, RenderReport,
    RenderSession, units,
};

use crate::input::Input;

/// Arguments of `ihos bench`.
#[derive(clap::Args)]
pub struct BenchArgs {
    #[command(flatten)]
    input: Input,
    /// The isovalue (default: the middle of the nodal range).
    #[arg(long, allow_negative_numbers = true)]
    iso: Option<f64>,
    /// A parameter preset: paper (the default), paper-large, fast.
    #[arg(long, default_value = "paper")]
    preset: String,
    /// Quad half-size in seed spacings (s_q), over the preset's.
    #[arg(long)]
    sq: Option<f64>,
    /// Frame sizes, WIDTHxHEIGHT, comma-separated.
    #[arg(long, default_value = "1024x1024,2048x2048")]
    sizes: String,
    /// Where iHOS runs: gpu (the default; an error without an adapter), cpu, or auto.
    #[arg(long, value_enum, default_value = "gpu")]
    backend: BackendChoice,
    /// Timed repetitions of each measurement after the warm-up.
    #[arg(long, default_value_t = 3)]
    reps: u32,
    /// The table's name for the data (default: its source).
    #[arg(long)]
    name: Option<String>,
    /// On the GPU, how phase 2 chooses the fragments it refines, comma-separated (a row
    /// each): every (every fragment the depth test passes), walk or walk:ROUNDS (the CPU's
    /// order, until each pixel is decided).
    #[arg(long, default_value = "every,walk")]
    visibility: String,
}

/// The table's header, printed with its separator above the rows.
pub const HEADER: &str = "| data | size | depth | phase 2 refines | phase 1 | phase 2 | isovalue change | orbit step | quads | fragments per pixel hit | refined per pixel hit |";

/// The median of `v` (not empty).
fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

/// `n` per pixel hit of `r`'s frame, or "—" where the backend does not count `unit`.
fn per_hit(r: &RenderReport, unit: (&str, &str)) -> String {
    r.phase2.work.get(unit.1).map_or_else(
        || "—".to_owned(),
        |n| format!("{:.1}", n as f64 / r.phase2.hits.max(1) as f64),
    )
}

/// Runs the measurements and prints the rows (and, on stderr, the device).
pub fn run(args: BenchArgs) -> Result<(), String> {
    if !(1..=100).contains(&args.reps) {
        return Err(format!("--reps {}: expected 1..=100", args.reps));
    }
    let sizes = args
        .sizes
        .split(',')
        .map(crate::render::parse_size)
        .collect::<Result<Vec<_>, _>>()?;
    let mut params = Params::preset(&args.preset).ok_or_else(|| {
        format!(
            "--preset {}: expected paper, paper-large or fast",
            args.preset
        )
    })?;
    if let Some(s_q) = args.sq {
        params.s_q = s_q;
        params.validate().map_err(|e| format!("--sq: {e}"))?;
    }
    let modes = args
        .visibility
        .split(',')
        .map(str::parse::<GpuVisibility>)
        .collect::<Result<Vec<_>, _>>()?;
    let ds = crate::input::load_with_spinner(&args.input.clone().or_builtin("dg-flow"))?;
    let name = args.name.clone().unwrap_or_else(|| ds.source.clone());
    let data = Arc::new(PreparedDataset::new(ds));
    let [f0, f1] = data.dataset().field_range;
    let iso = args.iso.unwrap_or(0.5 * (f0 + f1));
    let isos = |v: f64| Isovalues::new(vec![v]).map_err(|e| e.to_string());
    let (first, changed) = (isos(iso)?, isos(iso + 0.01 * (f1 - f0))?);
    let (backend, fallback) = AnyBackend::choose(
        Method::Ihos,
        args.backend,
        ihos::settings::DEFAULT_SUBDIV,
        ihos_gpu::GpuContext::new,
    )
    .map_err(|e| e.to_string())?;
    if let Some(f) = fallback {
        eprintln!("note: {f}");
    }
    eprintln!("backend: {}", backend.describe());
    outln!("{HEADER}");
    outln!("{}", "|---".repeat(HEADER.matches(" |").count()) + "|");
    let mut session = RenderSession::new(backend, Arc::clone(&data)).map_err(|e| e.to_string())?;
    let framing = Camera::framing(data.bounds());
    let mut turned = Orbit::new(&framing);
    turned.rotate(10.0, 0.0);
    let turned = turned.camera();
    // The visibility modes apply on the GPU alone: the CPU has one row per size and depth.
    let modes: Vec<Option<GpuVisibility>> = if session.backend().gpu_renderer().is_some() {
        modes.into_iter().map(Some).collect()
    } else {
        vec![None]
    };
    for size in sizes {
        for (depth, mode) in [DepthMode::Quad, DepthMode::Exact]
            .into_iter()
            .flat_map(|d| modes.iter().map(move |&m| (d, m)))
        {
            if let Some(m) = mode {
                session.backend_mut().set_gpu_visibility(m);
            }
            let mut frame = |isos: &Isovalues, camera: &Camera| {
                session
                    .render(isos, &params, camera, size, depth, &NoProgress)
                    .map(|(_, report)| report)
                    .map_err(|e| e.to_string())
            };
            // The warm-up: the one-off costs, then the surfaces of `first` for the frames.
            frame(&changed, &framing)?;
            let (mut p1, mut p2, mut change, mut orbit) = (vec![], vec![], vec![], vec![]);
            for _ in 0..args.reps {
                let r = frame(&first, &framing)?;
                p1.push(r.timings.phase1);
                p2.push(r.timings.phase2);
                let c = frame(&changed, &framing)?;
                change.push(c.timings.phase1 + c.timings.phase2);
                let o = frame(&changed, &turned)?;
                orbit.push(o.timings.phase2);
            }
            // The work per pixel hit from one more frame, untimed, that counts all of it (on
            // the GPU the fragments refined too, which slows the frame).
            session.backend_mut().set_count_work(true);
            let r = session
                .render(&first, &params, &framing, size, depth, &NoProgress)
                .map(|(_, report)| report)
                .map_err(|e| e.to_string())?;
            session.backend_mut().set_count_work(false);
            let s = |d: Duration| format!("{:.3} s", d.as_secs_f64());
            outln!(
                "| {name} | {}x{} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                size.0,
                size.1,
                depth.name(),
                mode.map_or_else(|| "—".to_owned(), |m| m.to_string()),
                s(median(p1)),
                s(median(p2)),
                s(median(change)),
                s(median(orbit)),
                r.phase2.quads,
                per_hit(&r, units::FRAGMENTS),
                per_hit(&r, units::REFINED),
            );
        }
    }
    Ok(())
}
