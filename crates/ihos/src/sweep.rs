//! What accuracy costs in time, measured ([`run`]): one dataset, one isovalue, one camera; a
//! grid of methods and settings ([`grid`]) — iHOS around the paper's defaults (one parameter
//! varied at a time: s_q, n_s, n_N2, ε2, the depth test, the coverage, FTLE quad sizing at
//! small quads) on the CPU and on the GPU when a device is given, the exact renderer, the
//! certified method, the linearised baseline at several K — each timed (phase 1 + phase 2
//! from a fresh session, the median of the repetitions after a warm-up whose phase 1, with the
//! one-off costs a dataset keeps — FTLE's quad sizes, GPU pipelines —, is reported too) and
//! compared with the exact frame. Its [`Row`]s as CSV ([`csv`]), as a Markdown table with
//! the Pareto-optimal rows marked ([`markdown`]), and the error's 99th percentile against time
//! on log scales ([`pareto_plot`]). `ihos sweep` and the Python package's `Dataset.sweep` are
//! its clients.

use std::fmt::Write as _;
use std::sync::Arc;
use std::time::Duration;

use ihos_core::metrics::{self, Metrics, WRONG_SHEET_DEPTH};
use ihos_core::{
    Camera, CoreError, Coverage, DepthMode, Frame, Isovalues, NoProgress, Params, Picture,
    PreparedDataset, Progress, RenderSession,
};
use ihos_gpu::GpuContext;

use crate::{AnyBackend, BackendChoice, Error, Method};

/// One setting of the grid: a method, where it runs, and its parameters.
#[derive(Clone, Copy, Debug)]
pub struct Setting {
    /// The method.
    pub method: Method,
    /// Whether iHOS runs on the GPU (the other methods run on the CPU).
    pub on_gpu: bool,
    /// iHOS's parameters (the defaults for the other methods).
    pub params: Params,
    /// iHOS's depth test (exact for the other methods).
    pub depth: DepthMode,
    /// The linearised baseline's sub-cells a side.
    pub subdiv: u32,
}

impl Setting {
    /// `method` on the CPU with the default parameters.
    fn cpu(method: Method) -> Self {
        Self {
            method,
            on_gpu: false,
            params: Params::default(),
            depth: DepthMode::Exact,
            subdiv: crate::settings::DEFAULT_SUBDIV,
        }
    }

    /// The CSV's `method` and `backend` columns.
    pub fn names(&self) -> (&'static str, &'static str) {
        (self.method.name(), if self.on_gpu { "gpu" } else { "cpu" })
    }

    /// The legend's name of the method's series (one of [`SERIES`]).
    pub fn series(&self) -> String {
        let (m, b) = self.names();
        format!("{m} {b}")
    }
}

/// The plot's series (marker and colour by position), one per method and backend.
pub const SERIES: [&str; 5] = [
    "ihos cpu",
    "ihos gpu",
    "exact cpu",
    "linear cpu",
    "certified cpu",
];

/// The grid: iHOS around the defaults (one parameter varied at a time) on the CPU and, with
/// `gpu`, on the GPU, the exact renderer, the certified method and the linearised baseline;
/// `quick`: a small grid, a first look.
pub fn grid(quick: bool, gpu: bool) -> Vec<Setting> {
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
#[derive(Clone, Copy, Debug)]
pub struct Row {
    /// The setting.
    pub setting: Setting,
    /// Phase 1 of the warm-up run: with what a dataset computes once (FTLE's quad sizes where
    /// no earlier row computed them for the same projection; the GPU's pipelines).
    pub first_phase1: Duration,
    /// Phase 1, the median of the repetitions.
    pub phase1: Duration,
    /// Phase 2, the median of the repetitions.
    pub phase2: Duration,
    /// The last repetition's frame against the exact one.
    pub metrics: Metrics,
    /// The 99th percentile of the per-pixel error over the pixels either frame covers: the
    /// depth error (of the diameter) where both hit, 1 at a hole or a false hit.
    pub error_p99: f64,
    /// Whether no other row is both faster and more accurate (error p99).
    pub pareto: bool,
}

impl Row {
    /// What the setting costs: phase 1 (an isovalue change) plus phase 2 (a frame).
    pub fn time(&self) -> Duration {
        self.phase1 + self.phase2
    }

    /// Holes, false hits and pixels on another sheet ([`Metrics::wrong_sheet`]), percent of
    /// the reference's pixels.
    pub fn wrong_pct(&self) -> f64 {
        let m = &self.metrics;
        100.0 * (m.holes + m.false_hits + m.wrong_sheet)
    }
}

/// One render of `setting` in a fresh session: the frame and the phase times.
fn once(setting: &Setting, sweep: &Sweep) -> Result<(Frame, Duration, Duration), Error> {
    let backend = match (setting.on_gpu, &sweep.gpu) {
        (true, Some(ctx)) => AnyBackend::gpu(ctx.clone()),
        (true, None) => {
            return Err(Error::Settings("a GPU row without a GPU device".to_owned()));
        }
        (false, _) => AnyBackend::cpu(setting.method, setting.subdiv),
    };
    let mut s = RenderSession::new(backend, Arc::clone(&sweep.data))?;
    let (frame, report) = s.render(
        &sweep.isos,
        &setting.params,
        &sweep.camera,
        sweep.size,
        setting.depth,
        &NoProgress,
    )?;
    Ok((frame, report.timings.phase1, report.timings.phase2))
}

/// What a sweep's curved cells cost: iHOS at the defaults (quad depth) on the CPU on the data and on the same data with straight cells
/// ([`ihos_mesh::Dataset::affine_fits`]), the medians of the sweep's repetitions after a
/// warm-up each. Its `Display` is the sweep report's line.
#[derive(Clone, Copy, Debug)]
pub struct CurvedCost {
    /// The curved cells' phase 1 and phase 2.
    pub curved: (Duration, Duration),
    /// Their affine fits' phase 1 and phase 2.
    pub affine: (Duration, Duration),
}

impl CurvedCost {
    /// Phase 1's and phase 2's ratios, curved over affine.
    pub fn ratios(&self) -> (f64, f64) {
        let r = |a: Duration, b: Duration| a.as_secs_f64() / b.as_secs_f64().max(1e-9);
        (
            r(self.curved.0, self.affine.0),
            r(self.curved.1, self.affine.1),
        )
    }
}

impl std::fmt::Display for CurvedCost {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (p1, p2) = self.ratios();
        write!(
            f,
            "Curved cells: iHOS (CPU, defaults) takes {:.3} s in phase 1 and {:.3} s in phase 2, {p1:.2}× and {p2:.2}× the same cells' best affine fits ({:.3} s, {:.3} s).",
            self.curved.0.as_secs_f64(),
            self.curved.1.as_secs_f64(),
            self.affine.0.as_secs_f64(),
            self.affine.1.as_secs_f64(),
        )
    }
}

/// The sweep's report: [`markdown`]'s table, then on curved cells their [`CurvedCost`] line.
pub fn report(rows: &[Row], title: &str, cost: Option<&CurvedCost>) -> String {
    let mut s = markdown(rows, title);
    if let Some(cost) = cost {
        let _ = write!(s, "\n{cost}\n");
    }
    s
}

/// [`CurvedCost`] of `sweep`'s data, or `None` where it has no curved cells.
///
/// # Errors
/// A render's error.
pub fn curved_cost(sweep: &Sweep) -> Result<Option<CurvedCost>, Error> {
    if !sweep.data.dataset().has_curved_cells() {
        return Ok(None);
    }
    let fits = Sweep {
        data: Arc::new(PreparedDataset::new(sweep.data.dataset().affine_fits())),
        isos: sweep.isos.clone(),
        camera: sweep.camera,
        size: sweep.size,
        quick: sweep.quick,
        reps: sweep.reps,
        gpu: None,
    };
    let ihos = Setting {
        depth: DepthMode::Quad,
        ..Setting::cpu(Method::Ihos)
    };
    let phases = |s: &Sweep| timed(&ihos, s).map(|t| (t.phase1, t.phase2));
    Ok(Some(CurvedCost {
        curved: phases(sweep)?,
        affine: phases(&fits)?,
    }))
}

/// One setting measured: its warm-up's phase 1, the medians of the repetitions' phases, and
/// the last repetition's frame.
struct Timed {
    first_phase1: Duration,
    phase1: Duration,
    phase2: Duration,
    frame: Frame,
}

/// `setting` on `sweep`: a warm-up (which pays the one-off costs: GPU pipelines, FTLE's quad
/// sizes), then `sweep.reps` timed repetitions (at least one).
fn timed(setting: &Setting, sweep: &Sweep) -> Result<Timed, Error> {
    let (_, first_phase1, _) = once(setting, sweep)?;
    let (mut p1, mut p2, mut frame) = (Vec::new(), Vec::new(), None);
    for _ in 0..sweep.reps.max(1) {
        let (f, a, b) = once(setting, sweep)?;
        p1.push(a);
        p2.push(b);
        frame = Some(f);
    }
    Ok(Timed {
        first_phase1,
        phase1: median(p1),
        phase2: median(p2),
        frame: frame.expect("at least one repetition"),
    })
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
pub fn mark_pareto(rows: &mut [Row]) {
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
pub const COLUMNS: [&str; 24] = [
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

/// The values of a row, in [`COLUMNS`] order, as the CSV writes them (a setting the method
/// has not: empty).
pub fn cells(r: &Row) -> Vec<String> {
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

/// The rows as a Markdown table titled `title`, fastest first, the Pareto-optimal ones marked
/// (`ihos sweep`'s `sweep.md`).
pub fn markdown(rows: &[Row], title: &str) -> String {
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

/// The GPU device of a sweep's GPU rows where `choice` asks for them (`auto`: a device on any
/// adapter, software ones included): the device, or none and why the GPU rows are left out.
///
/// # Errors
/// [`Error::Settings`] for `gpu` without an adapter.
pub fn device(choice: BackendChoice) -> Result<(Option<GpuContext>, Option<String>), Error> {
    Ok(match choice {
        BackendChoice::Cpu => (None, Some("--backend cpu".to_owned())),
        BackendChoice::Gpu => (
            Some(GpuContext::new().map_err(|e| Error::Settings(format!("--backend gpu: {e}")))?),
            None,
        ),
        BackendChoice::Auto => match GpuContext::new() {
            Ok(ctx) => (Some(ctx), None),
            Err(e) => (None, Some(e.to_string())),
        },
    })
}

/// One sweep's inputs: the dataset, its isovalue, the camera and frame size, the grid and the
/// repetitions, and the GPU device iHOS's GPU rows run on (none: no GPU rows).
pub struct Sweep {
    /// The dataset, prepared.
    pub data: Arc<PreparedDataset>,
    /// The isovalue (one).
    pub isos: Isovalues,
    /// The camera.
    pub camera: Camera,
    /// The frame size.
    pub size: (u32, u32),
    /// The small grid ([`grid`]).
    pub quick: bool,
    /// Timed repetitions of each setting after its warm-up (1..=100).
    pub reps: u32,
    /// The GPU device of the GPU rows, or none.
    pub gpu: Option<GpuContext>,
}

/// Runs `sweep`: the exact reference, then every setting of the [`grid`] (a warm-up and the
/// repetitions), reporting one unit of `progress` ("sweep") per setting and the reference and
/// stopping between settings when it is cancelled; the rows in grid order, the Pareto front
/// marked.
///
/// # Errors
/// [`Error::Settings`] for repetitions out of range or an isovalue the field never reaches;
/// a render's error; [`CoreError::Cancelled`].
pub fn run(sweep: &Sweep, progress: &dyn Progress) -> Result<Vec<Row>, Error> {
    if !(1..=100).contains(&sweep.reps) {
        return Err(Error::Settings(format!(
            "{} repetitions: expected 1..=100",
            sweep.reps
        )));
    }
    if !sweep.data.unreachable(&sweep.isos).is_empty() {
        let isos: Vec<String> = sweep.isos.values().iter().map(f64::to_string).collect();
        return Err(Error::Settings(format!(
            "isovalue {}: outside the field's range, nothing to measure",
            isos.join(", ")
        )));
    }
    let settings = grid(sweep.quick, sweep.gpu.is_some());
    progress.start("sweep", settings.len() as u64 + 1);
    let (reference, ..) = once(&Setting::cpu(Method::Exact), sweep)?;
    progress.advance(1);
    let diameter = sweep.data.diameter();
    let mut rows = Vec::new();
    for setting in settings {
        if progress.cancelled() {
            progress.finish();
            return Err(CoreError::Cancelled.into());
        }
        let t = timed(&setting, sweep)?;
        rows.push(Row {
            setting,
            first_phase1: t.first_phase1,
            phase1: t.phase1,
            phase2: t.phase2,
            metrics: metrics::compare(&t.frame, &reference, diameter)?,
            error_p99: error_p99(&t.frame, &reference, diameter),
            pareto: false,
        });
        progress.advance(1);
    }
    progress.finish();
    mark_pareto(&mut rows);
    Ok(rows)
}

/// The rows as CSV: a header of [`COLUMNS`], then a line of [`cells`] per row.
pub fn csv(rows: &[Row]) -> String {
    let mut out = COLUMNS.join(",") + "\n";
    for r in rows {
        out += &(cells(r).join(",") + "\n");
    }
    out
}

/// The error's 99th percentile against time (phase 1 + phase 2), log scales, one marker per
/// row by its [`Setting::series`], the Pareto front joined, titled `title` (`ihos sweep`'s
/// `pareto.png`).
pub fn pareto_plot(rows: &[Row], title: &str) -> Picture {
    let names: Vec<String> = SERIES.iter().map(|s| s.to_string()).collect();
    let points: Vec<crate::plot::Point> = rows
        .iter()
        .map(|r| crate::plot::Point {
            time: r.time().as_secs_f64().max(1e-6),
            error: r.error_p99,
            series: SERIES
                .iter()
                .position(|n| *n == r.setting.series())
                .expect("every method has a series"),
            pareto: r.pareto,
        })
        .collect();
    crate::plot::draw(
        &points,
        &names,
        title,
        "time: phase 1 + phase 2 (s)",
        "error p99 (of the diameter, a hole counts 1)",
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A row of `method` taking `ms` milliseconds with error p99 `error`.
    fn row(method: Method, ms: u64, error: f64) -> Row {
        let metrics = Metrics {
            covered: 100,
            holes: 0.0,
            false_hits: 0.0,
            wrong_sheet: 0.0,
            depth_median: 0.0,
            depth_p99: 0.0,
            depth_max: 0.0,
            normal_median_deg: 0.0,
            normal_p99_deg: 0.0,
            psnr_db: f64::INFINITY,
        };
        Row {
            setting: Setting::cpu(method),
            first_phase1: Duration::ZERO,
            phase1: Duration::from_millis(ms),
            phase2: Duration::ZERO,
            metrics,
            error_p99: error,
            pareto: false,
        }
    }

    #[test]
    fn the_pareto_front_holds_the_rows_no_other_beats_in_both() {
        let mut rows = vec![
            row(Method::Ihos, 10, 0.5),
            row(Method::Ihos, 20, 0.1),
            // Beaten by the row before: as accurate, slower.
            row(Method::Ihos, 30, 0.1),
            // Beaten by the first: slower and less accurate.
            row(Method::Linear, 15, 0.6),
            row(Method::Exact, 40, 0.0),
            // Equal to another: neither beats the other.
            row(Method::Certified, 40, 0.0),
        ];
        mark_pareto(&mut rows);
        let front: Vec<bool> = rows.iter().map(|r| r.pareto).collect();
        assert_eq!(front, [true, true, false, false, true, true]);
    }

    #[test]
    fn the_csv_has_a_cell_per_column_and_the_settings_of_each_method() {
        let rows = [row(Method::Ihos, 10, 0.5), row(Method::Linear, 5, 0.7)];
        let text = csv(&rows);
        let lines: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
        assert_eq!(lines[0], COLUMNS);
        assert!(lines.iter().all(|l| l.len() == COLUMNS.len()));
        let column = |name: &str| COLUMNS.iter().position(|c| *c == name).unwrap();
        // iHOS has n_s and no sub-cells; the linearised baseline the opposite.
        assert_eq!(lines[1][column("n_s")], Params::default().n_s.to_string());
        assert_eq!(lines[1][column("subdiv")], "");
        assert_eq!(lines[2][column("n_s")], "");
        assert_eq!(
            lines[2][column("subdiv")],
            crate::settings::DEFAULT_SUBDIV.to_string()
        );
        assert_eq!(lines[1][column("time_s")], "0.010000");
    }
}
