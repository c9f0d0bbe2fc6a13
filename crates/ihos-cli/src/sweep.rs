//! `ihos sweep`: what accuracy costs in time, measured. One dataset, one isovalue, one camera;
//! a grid of methods and settings — iHOS around the paper's defaults (one parameter varied at a
//! time: s_q, n_s, n_N2, ε2, the depth test, the coverage, FTLE quad sizing at small quads) on
//! the CPU and on the GPU when an adapter is found, the exact renderer, the certified method,
//! the linearised baseline at several K — each timed (phase 1 + phase 2 from a fresh session,
//! the median of `--reps` runs after a warm-up whose phase 1, with the one-off costs a
//! dataset keeps — FTLE's quad sizes, GPU pipelines —, is reported too) and compared with the
//! exact frame. Writes `sweep.csv`, `sweep.md` (the Pareto-optimal rows marked) and
//! `pareto.png` (the error's 99th percentile against time, log scales).

use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use ihos::{AnyBackend, Method};
use ihos_core::metrics::{self, Metrics, WRONG_SHEET_DEPTH};
use ihos_core::{
    Camera, Coverage, DepthMode, Frame, Isovalues, NoProgress, Params, PreparedDataset,
    RenderSession,
};
use ihos_gpu::GpuContext;

use crate::input::Input;
use crate::plot;
use ihos::BackendChoice;

/// Arguments of `ihos sweep`.
#[derive(clap::Args)]
pub struct SweepArgs {
    #[command(flatten)]
    input: Input,
    /// The isovalue (default: the middle of the nodal range).
    #[arg(long, allow_negative_numbers = true)]
    iso: Option<f64>,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "256x256")]
    size: String,
    /// The directory for sweep.csv, sweep.md and pareto.png (created if missing).
    #[arg(long, short, default_value = "sweep")]
    out: PathBuf,
    /// Where iHOS runs: auto (the CPU, and the GPU too when any adapter is found, software
    /// ones included), cpu, or gpu (an error without an adapter).
    #[arg(long, value_enum, default_value = "auto")]
    backend: BackendChoice,
    /// A small grid, one repetition: a first look (and the tests).
    #[arg(long)]
    quick: bool,
    /// Timed repetitions of each setting after one warm-up run (default 3; 1 with --quick).
    #[arg(long)]
    reps: Option<u32>,
}

/// One setting of the grid: a method, where it runs, and its parameters.
#[derive(Clone, Copy, Debug)]
struct Setting {
    method: Method,
    on_gpu: bool,
    /// iHOS's parameters (the defaults for the other methods).
    params: Params,
    /// iHOS's depth test (exact for the other methods).
    depth: DepthMode,
    /// The linearised baseline's sub-cells a side.
    subdiv: u32,
}

impl Setting {
    /// `method` on the CPU with the default parameters.
    fn cpu(method: Method) -> Self {
        Self {
            method,
            on_gpu: false,
            params: Params::default(),
            depth: DepthMode::Exact,
            subdiv: ihos::settings::DEFAULT_SUBDIV,
        }
    }

    /// The CSV's `method` and `backend` columns.
    fn names(&self) -> (&'static str, &'static str) {
        (self.method.name(), if self.on_gpu { "gpu" } else { "cpu" })
    }

    /// The legend's name of the method's series.
    fn series(&self) -> String {
        let (m, b) = self.names();
        format!("{m} {b}")
    }
}

/// The plot's series (marker and colour by position), one per method and backend.
const SERIES: [&str; 5] = [
    "ihos cpu",
    "ihos gpu",
    "exact cpu",
    "linear cpu",
    "certified cpu",
];

/// The grid: iHOS around the defaults (one parameter varied at a time) on each backend, the
/// exact renderer, the certified method and the linearised baseline.
fn grid(quick: bool, gpu: bool) -> Vec<Setting> {
    let base = Params::default();
    let mut variants: Vec<(Params, DepthMode)> = vec![(base, DepthMode::Quad)];
    let mut vary = |p: Params| variants.push((p, DepthMode::Quad));
    let (s_qs, n_ss, n_n2s, eps2s): (&[f64], &[u32], &[u32], &[f64]) = if quick {
        (&[0.75], &[216], &[], &[])
    } else {
        (&[0.75, 1.0, 2.0], &[216, 3375], &[1, 5], &[1e-3, 1e-5])
    };
    for &s_q in s_qs {
        vary(Params { s_q, ..base });
    }
    for &n_s in n_ss {
        vary(Params { n_s, ..base });
    }
    for &n_n2 in n_n2s {
        vary(Params { n_n2, ..base });
    }
    for &eps2 in eps2s {
        vary(Params { eps2, ..base });
    }
    vary(Params {
        coverage: Coverage::Fixed,
        ..base
    });
    // FTLE quad sizing at the smaller quads it is for, with either coverage (fixed: the
    // paper's configuration).
    let ftle_s_q = s_qs[0];
    for coverage in [Coverage::Adaptive, Coverage::Fixed] {
        vary(Params {
            ftle: true,
            s_q: ftle_s_q,
            coverage,
            ..base
        });
    }
    if !quick {
        vary(Params {
            coverage: Coverage::Fixed,
            s_q: ftle_s_q,
            ..base
        });
    }
    variants.push((base, DepthMode::Exact));
    let mut out = Vec::new();
    for on_gpu in [false, true] {
        if on_gpu && !gpu {
            continue;
        }
        out.extend(variants.iter().map(|&(params, depth)| Setting {
            params,
            depth,
            on_gpu,
            ..Setting::cpu(Method::Ihos)
        }));
    }
    out.push(Setting::cpu(Method::Exact));
    out.push(Setting::cpu(Method::Certified));
    let ks: &[u32] = if quick { &[1, 4] } else { &[1, 2, 4, 8, 16] };
    out.extend(ks.iter().map(|&subdiv| Setting {
        subdiv,
        ..Setting::cpu(Method::Linear)
    }));
    out
}

/// What one setting cost and got wrong.
struct Row {
    setting: Setting,
    /// Phase 1 of the warm-up run: with what a dataset computes once (FTLE's quad sizes where
    /// no earlier row computed them for the same projection; the GPU's pipelines).
    first_phase1: Duration,
    phase1: Duration,
    phase2: Duration,
    metrics: Metrics,
    /// The 99th percentile of the per-pixel error over the pixels either frame covers: the
    /// depth error (of the diameter) where both hit, 1 at a hole or a false hit.
    error_p99: f64,
    pareto: bool,
}

impl Row {
    /// What the setting costs: phase 1 (an isovalue change) plus phase 2 (a frame).
    fn time(&self) -> Duration {
        self.phase1 + self.phase2
    }

    /// Holes, false hits and pixels on another sheet ([`Metrics::wrong_sheet`]), percent of
    /// the reference's pixels.
    fn wrong_pct(&self) -> f64 {
        let m = &self.metrics;
        100.0 * (m.holes + m.false_hits + m.wrong_sheet)
    }
}

/// The view of one sweep.
struct View<'a> {
    data: &'a Arc<PreparedDataset>,
    isos: &'a Isovalues,
    camera: Camera,
    size: (u32, u32),
}

/// One render of `setting` in a fresh session: the frame and the phase times.
fn once(
    setting: &Setting,
    view: &View<'_>,
    gpu: Option<&GpuContext>,
) -> Result<(Frame, Duration, Duration), String> {
    let backend = match (setting.on_gpu, gpu) {
        (true, Some(ctx)) => AnyBackend::gpu(ctx.clone()),
        (true, None) => return Err("no GPU adapter".into()),
        (false, _) => AnyBackend::cpu(setting.method, setting.subdiv),
    };
    let mut s = RenderSession::new(backend, Arc::clone(view.data)).map_err(|e| e.to_string())?;
    let (frame, report) = s
        .render(
            view.isos,
            &setting.params,
            &view.camera,
            view.size,
            setting.depth,
            &NoProgress,
        )
        .map_err(|e| e.to_string())?;
    Ok((frame, report.timings.phase1, report.timings.phase2))
}

/// The median of `v` (not empty).
fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

/// The per-pixel error's 99th percentile (see [`Row::error_p99`]).
fn error_p99(frame: &Frame, reference: &Frame, diameter: f64) -> f64 {
    let mut errors: Vec<f64> = (0..frame.depth.len())
        .filter_map(|i| match (frame.hit(i), reference.hit(i)) {
            (true, true) => Some((frame.depth[i] - reference.depth[i]).abs() / diameter),
            (false, false) => None,
            _ => Some(1.0),
        })
        .collect();
    if errors.is_empty() {
        return 0.0;
    }
    errors.sort_by(f64::total_cmp);
    errors[((errors.len() - 1) as f64 * 0.99).round() as usize]
}

/// Marks the rows that no other row beats in both time and error (p99).
fn mark_pareto(rows: &mut [Row]) {
    let cost: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r.time().as_secs_f64(), r.error_p99))
        .collect();
    for (i, r) in rows.iter_mut().enumerate() {
        let (t, e) = cost[i];
        r.pareto = !cost
            .iter()
            .any(|&(t2, e2)| t2 <= t && e2 <= e && (t2 < t || e2 < e));
    }
}

/// The CSV columns, in order.
const COLUMNS: [&str; 24] = [
    "method",
    "backend",
    "n_s",
    "s_q",
    "n_n2",
    "eps2",
    "depth",
    "coverage",
    "ftle",
    "subdiv",
    "time_s",
    "phase1_s",
    "phase2_s",
    "first_phase1_s",
    "holes_pct",
    "false_hits_pct",
    "wrong_pct",
    "error_p99",
    "depth_median",
    "depth_p99",
    "depth_max",
    "normal_p99_deg",
    "psnr_db",
    "pareto",
];

/// The settings columns of a row (empty where the method has no such setting).
fn settings(setting: &Setting) -> [String; 8] {
    let (params, depth) = (&setting.params, setting.depth);
    match setting.method {
        Method::Ihos => [
            params.n_s.to_string(),
            params.s_q.to_string(),
            params.n_n2.to_string(),
            format!("{:e}", params.eps2),
            format!("{depth:?}").to_lowercase(),
            format!("{:?}", params.coverage).to_lowercase(),
            params.ftle.to_string(),
            String::new(),
        ],
        Method::Exact | Method::Certified => Default::default(),
        Method::Linear => {
            let mut s: [String; 8] = Default::default();
            s[7] = setting.subdiv.to_string();
            s
        }
    }
}

/// The values of a row, in [`COLUMNS`] order.
fn cells(r: &Row) -> Vec<String> {
    let (m, b) = r.setting.names();
    let mut out = vec![m.to_string(), b.to_string()];
    out.extend(settings(&r.setting));
    let m = &r.metrics;
    out.extend([
        format!("{:.6}", r.time().as_secs_f64()),
        format!("{:.6}", r.phase1.as_secs_f64()),
        format!("{:.6}", r.phase2.as_secs_f64()),
        format!("{:.6}", r.first_phase1.as_secs_f64()),
        format!("{:.4}", 100.0 * m.holes),
        format!("{:.4}", 100.0 * m.false_hits),
        format!("{:.4}", r.wrong_pct()),
        format!("{:.3e}", r.error_p99),
        format!("{:.3e}", m.depth_median),
        format!("{:.3e}", m.depth_p99),
        format!("{:.3e}", m.depth_max),
        format!("{:.3}", m.normal_p99_deg),
        format!("{:.2}", m.psnr_db),
        r.pareto.to_string(),
    ]);
    out
}

/// `sweep.md`: the rows as a table, fastest first, the Pareto-optimal ones marked.
fn markdown(rows: &[Row], title: &str) -> String {
    let mut order: Vec<&Row> = rows.iter().collect();
    order.sort_by_key(|r| r.time());
    let mut s = format!(
        "# {title}\n\nError p99: the 99th percentile over the pixels either frame covers of \
         the depth error (of the scene diameter), a hole or a false hit counting 1. Wrong \
         pixels: holes, false hits and pixels on another sheet (another surface, or a hit more \
         than {WRONG_SHEET_DEPTH:e} of the diameter from the reference's), of the reference's \
         pixels. ★: on \
         the Pareto front of time against error p99 (no other row is both faster and more \
         accurate). First phase 1: the warm-up's, with the one-off costs the dataset then \
         keeps (FTLE's quad sizes, GPU pipelines).\n\n\
         | | method | backend | settings | time | phase 1 | phase 2 | first phase 1 | error p99 | holes | false hits | wrong | depth median / p99 / max | normal p99 | PSNR |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n"
    );
    for r in order {
        let (m, b) = r.setting.names();
        let set = settings(&r.setting);
        let setting = match r.setting.method {
            Method::Ihos => format!(
                "n_s {}, s_q {}, n_N2 {}, ε2 {}, {} depth, {}{}",
                set[0],
                set[1],
                set[2],
                set[3],
                set[4],
                set[5],
                if r.setting.params.ftle { ", FTLE" } else { "" }
            ),
            Method::Exact | Method::Certified => String::new(),
            Method::Linear => format!("K = {}", r.setting.subdiv),
        };
        let x = &r.metrics;
        let _ = writeln!(
            s,
            "| {} | {m} | {b} | {setting} | {:.3} s | {:.3} s | {:.3} s | {:.3} s | {:.1e} | {:.3}% | {:.3}% | {:.3}% | {:.1e} / {:.1e} / {:.1e} | {:.2}° | {:.1} dB |",
            if r.pareto { "★" } else { "" },
            r.time().as_secs_f64(),
            r.phase1.as_secs_f64(),
            r.phase2.as_secs_f64(),
            r.first_phase1.as_secs_f64(),
            r.error_p99,
            100.0 * x.holes,
            100.0 * x.false_hits,
            r.wrong_pct(),
            x.depth_median,
            x.depth_p99,
            x.depth_max,
            x.normal_p99_deg,
            x.psnr_db,
        );
    }
    s
}

/// Runs the sweep.
pub fn run(args: SweepArgs) -> Result<(), String> {
    let size = crate::render::parse_size(&args.size)?;
    let reps = args.reps.unwrap_or(if args.quick { 1 } else { 3 });
    if reps == 0 || reps > 100 {
        return Err(format!("--reps {reps}: expected 1..=100"));
    }
    let ds = crate::input::load_with_spinner(&args.input.clone().or_builtin("dg-flow"))?;
    let data = Arc::new(crate::input::with_spinner("preparing", || {
        PreparedDataset::new(ds)
    }));
    let [f0, f1] = data.dataset().field_range;
    let iso = args.iso.unwrap_or(0.5 * (f0 + f1));
    if !iso.is_finite() {
        return Err(format!("--iso {iso}: expected a finite number"));
    }
    let isos = Isovalues::new(vec![iso]).map_err(|e| e.to_string())?;
    if !data.unreachable(&isos).is_empty() {
        return Err(format!(
            "--iso {iso}: outside the field's range, nothing to measure"
        ));
    }
    // Why the GPU rows are left out, if they are: said again on the summary line.
    let curved = data.dataset().has_curved_cells();
    const CURVED: &str = "curved cells, which the GPU backend does not draw yet";
    let (gpu, left_out) = match args.backend {
        BackendChoice::Cpu => (None, Some("--backend cpu".to_owned())),
        BackendChoice::Gpu if curved => return Err(format!("--backend gpu: {CURVED}")),
        BackendChoice::Auto if curved => (None, Some(CURVED.to_owned())),
        BackendChoice::Gpu => {
            let ctx = GpuContext::new().map_err(|e| format!("--backend gpu: {e}"))?;
            eprintln!("gpu: {}", ctx.describe());
            (Some(ctx), None)
        }
        BackendChoice::Auto => crate::gpu_rows::optional_gpu(),
    };
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let view = View {
        data: &data,
        isos: &isos,
        camera: Camera::framing(data.bounds()),
        size,
    };
    let settings_grid = grid(args.quick, gpu.is_some());
    let bar = indicatif::ProgressBar::new(settings_grid.len() as u64 + 1);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("sweep [{bar:30}] {pos}/{len} {msg}, {eta} left")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message("the exact reference");
    let (reference, ..) = once(&Setting::cpu(Method::Exact), &view, gpu.as_ref())?;
    bar.inc(1);
    let mut rows = Vec::new();
    for setting in settings_grid {
        bar.set_message(setting.series());
        // The warm-up pays the one-off costs: GPU pipelines, FTLE's quad sizes.
        let (_, first_phase1, _) = once(&setting, &view, gpu.as_ref())?;
        let (mut p1, mut p2, mut frame) = (Vec::new(), Vec::new(), None);
        for _ in 0..reps {
            let (f, a, b) = once(&setting, &view, gpu.as_ref())?;
            p1.push(a);
            p2.push(b);
            frame = Some(f);
        }
        let frame = frame.expect("at least one repetition");
        rows.push(Row {
            setting,
            first_phase1,
            phase1: median(p1),
            phase2: median(p2),
            metrics: metrics::compare(&frame, &reference, data.diameter())
                .map_err(|e| e.to_string())?,
            error_p99: error_p99(&frame, &reference, data.diameter()),
            pareto: false,
        });
        bar.inc(1);
    }
    bar.finish_and_clear();
    mark_pareto(&mut rows);
    let title = format!(
        "what accuracy costs: {}, iso {iso}, {}x{}",
        data.dataset().source,
        size.0,
        size.1
    );
    let write = |name: &str, bytes: &[u8]| {
        let path = args.out.join(name);
        std::fs::write(&path, bytes).map_err(|e| format!("{}: {e}", path.display()))
    };
    let mut csv = COLUMNS.join(",") + "\n";
    for r in &rows {
        csv += &(cells(r).join(",") + "\n");
    }
    write("sweep.csv", csv.as_bytes())?;
    write("sweep.md", markdown(&rows, &title).as_bytes())?;
    let names: Vec<String> = SERIES.iter().map(|s| s.to_string()).collect();
    let points: Vec<plot::Point> = rows
        .iter()
        .map(|r| plot::Point {
            time: r.time().as_secs_f64().max(1e-6),
            error: r.error_p99,
            series: SERIES
                .iter()
                .position(|n| *n == r.setting.series())
                .expect("every method has a series"),
            pareto: r.pareto,
        })
        .collect();
    let png = args.out.join("pareto.png");
    let plot = plot::draw(
        &points,
        &names,
        &title,
        "time: phase 1 + phase 2 (s)",
        "error p99 (of the diameter, a hole counts 1)",
    );
    ihos_core::write_rgba_png(&png, plot.width, plot.height, &plot.pixels)
        .map_err(|e| e.to_string())?;
    let best = rows.iter().filter(|r| r.pareto).count();
    let gpu_rows = left_out.map_or_else(String::new, |why| {
        format!(", the GPU rows left out ({why})")
    });
    outln!(
        "{} settings measured ({reps} repetitions each after a warm-up){gpu_rows}, {best} on the Pareto front: {}",
        rows.len(),
        args.out.display()
    );
    Ok(())
}
