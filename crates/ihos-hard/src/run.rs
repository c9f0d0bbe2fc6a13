//! The runner: one case on every method — the exact renderer, the certified method, iHOS on the
//! CPU backend and, when a device is given (and draws the case's cells), on the GPU backend,
//! each in quad and exact depth —
//! against the case's
//! reference, with its bounds, the cancellation cross-check (GPU against the f64 CPU path), a
//! NaN/Inf check of every output, and the render-time warnings (`ihos_core::hazard`): present on
//! the methods a case's known limitation affects, absent everywhere else.

use std::sync::Arc;
use std::time::Instant;

use ihos::AnyBackend;
use ihos_core::hazard::{Hazard, Setup};
use ihos_core::metrics::{self, Metrics};
use ihos_core::policy::{Conditioning, Precision};
use ihos_core::{
    Backend, DepthMode, Frame, Isovalues, Method, NoProgress, PreparedDataset, RenderSession,
};
use ihos_gpu::GpuRenderer;

use crate::cases::{CANCELLATION_DEPTH, CANCELLATION_HOLES, CERTIFIED_DEPTH, HardCase};

/// The fewest pixels a case's reference must cover for its fractions to mean something.
pub const MIN_REFERENCE_PIXELS: usize = 300;

/// One method's result on a case.
pub struct Row {
    /// The method: `exact`, `cpu quad`, `cpu exact`, `gpu quad`, `gpu exact`.
    pub method: &'static str,
    /// Its frame.
    pub frame: Frame,
    /// Against the reference.
    pub metrics: Metrics,
    /// The fraction of pixels both hit where the surface index agrees (1 when none is).
    pub agreement: f64,
    /// Seconds the render took (phase 1, and pipeline creation on the GPU, included).
    pub seconds: f64,
    /// The warnings `ihos render` prints for this method on this case.
    pub hazards: Vec<Hazard>,
}

impl Row {
    /// The catalogue's table line of this row.
    pub fn table_line(&self, case: &str) -> String {
        let m = &self.metrics;
        format!(
            "| {case} | {} | {:.3}% | {:.3}% | {:.1e} | {:.2}° | {:.2}% | {:.2}% | {:.2} s |",
            self.method,
            100.0 * m.holes,
            100.0 * m.false_hits,
            m.depth_median,
            m.normal_median_deg,
            100.0 * self.agreement,
            100.0 * m.wrong_sheet,
            self.seconds
        )
    }
}

/// The catalogue table's header (two lines).
pub const TABLE_HEADER: &str = "| case | method | holes | false hits | depth median | normal median | surface agreement | wrong sheet | time |\n|---|---|---|---|---|---|---|---|---|";

/// A case's run: the reference, every method's row, and what fell outside the bounds.
pub struct CaseRun {
    /// The conditioning of the case's worst cell (largest monomial `κ`).
    pub conditioning: Conditioning,
    /// The reference frame.
    pub reference: Frame,
    /// One row per method, in the order they ran.
    pub rows: Vec<Row>,
    /// Every bound missed, one line each (empty: the case passes).
    pub failures: Vec<String>,
}

/// One method's render of a case, before it is measured.
struct Run {
    /// As [`Row::method`].
    method: &'static str,
    /// iHOS's depth mode; `None` for the exact renderer.
    ihos: Option<DepthMode>,
    /// The backend's arithmetic.
    precision: Precision,
    /// The frame.
    frame: Frame,
    /// Seconds it took.
    seconds: f64,
}

/// The frame of `case` on `backend` and the seconds it took.
fn frame<B: Backend>(
    backend: B,
    data: &Arc<PreparedDataset>,
    case: &HardCase,
    size: u32,
    depth: DepthMode,
) -> Result<(Frame, f64), String> {
    let started = Instant::now();
    let isos = Isovalues::new(case.isos.clone()).map_err(|e| e.to_string())?;
    let mut session = RenderSession::new(backend, Arc::clone(data)).map_err(|e| e.to_string())?;
    let frame = session
        .render(
            &isos,
            &case.params,
            &case.camera,
            (size, size),
            depth,
            &NoProgress,
        )
        .map_err(|e| format!("{}: {e}", case.name))?
        .0;
    Ok((frame, started.elapsed().as_secs_f64()))
}

/// What is not a number in a frame, if anything: depths must be finite or +∞ (a miss), normals
/// finite and of unit length, surface ids within the isovalues.
fn not_finite(f: &Frame, surfaces: usize) -> Option<String> {
    for i in 0..f.depth.len() {
        let d = f.depth[i];
        if d.is_nan() || d == f64::NEG_INFINITY {
            return Some(format!("depth {d} at pixel {i}"));
        }
        if f.hit(i) {
            let n = f.normal[i];
            let len: f32 = n.iter().map(|c| c * c).sum::<f32>().sqrt();
            if !(n.iter().all(|c| c.is_finite()) && (len - 1.0).abs() < 1e-3) {
                return Some(format!("normal {n:?} at pixel {i}"));
            }
            if usize::from(f.surface[i]) >= surfaces {
                return Some(format!("surface {} at pixel {i}", f.surface[i]));
            }
        }
    }
    None
}

/// Runs `case` at `size²` on every method (the GPU ones with `gpu`).
///
/// # Errors
/// When a backend fails outright (the message names the case), or the reference covers fewer
/// than [`MIN_REFERENCE_PIXELS`] pixels at this size.
pub fn run_case(
    case: &HardCase,
    size: u32,
    gpu: Option<&mut GpuRenderer>,
) -> Result<CaseRun, String> {
    let data = Arc::new(PreparedDataset::new(case.dataset.clone()));
    let reference = case.reference(size);
    if reference.hits() < MIN_REFERENCE_PIXELS {
        return Err(format!(
            "{}: the reference covers {} pixels at {size}², fewer than {MIN_REFERENCE_PIXELS}",
            case.name,
            reference.hits()
        ));
    }
    let b = &case.bounds;
    let run = |method, ihos, precision, (frame, seconds)| Run {
        method,
        ihos,
        precision,
        frame,
        seconds,
    };
    let cpu = [
        ("exact", Method::Exact, DepthMode::Exact),
        ("certified", Method::Certified, DepthMode::Quad),
        ("cpu quad", Method::Ihos, DepthMode::Quad),
        ("cpu exact", Method::Ihos, DepthMode::Exact),
    ];
    let mut runs = Vec::new();
    for (name, method, depth) in cpu {
        let backend = AnyBackend::cpu(method, ihos::settings::DEFAULT_SUBDIV);
        let ihos = (method == Method::Ihos).then_some(depth);
        let f = frame(backend, &data, case, size, depth)?;
        runs.push(run(name, ihos, Precision::F64, f));
    }
    if let Some(g) = gpu {
        for (method, depth) in [
            ("gpu quad", DepthMode::Quad),
            ("gpu exact", DepthMode::Exact),
        ] {
            let f = frame(&mut *g, &data, case, size, depth)?;
            runs.push(run(method, Some(depth), Precision::F32, f));
        }
    }
    let isos = Isovalues::new(case.isos.clone()).map_err(|e| e.to_string())?;
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    for Run {
        method,
        ihos,
        precision,
        frame: f,
        seconds,
    } in runs
    {
        let (depth_bound, holes_bound, quad_surfaces, wrong_bound) = match (ihos, precision) {
            (None, _) => (b.depth_exact, b.holes, b.quad_surfaces, b.wrong_sheet),
            (Some(_), Precision::F64) => (b.depth_f64, b.holes, b.quad_surfaces, b.wrong_sheet),
            (Some(_), Precision::F32) => (
                b.depth_f32,
                b.holes_f32,
                b.quad_surfaces_f32,
                b.wrong_sheet_f32,
            ),
        };
        let setup = Setup {
            data: &data,
            isos: &isos,
            camera: &case.camera,
            params: &case.params,
            ihos,
            precision,
        };
        let mut hazards = setup.before();
        hazards.extend(setup.after(&f));
        match (case.warns_on.contains(&method), hazards.is_empty()) {
            (true, true) => failures.push(format!(
                "{} {method}: no warning, where the case's known limitation needs one",
                case.name
            )),
            (false, false) => failures.push(format!(
                "{} {method}: an unexpected warning: {}",
                case.name, hazards[0]
            )),
            _ => {}
        }
        if let Some(what) = not_finite(&f, case.isos.len()) {
            failures.push(format!("{} {method}: {what}", case.name));
        }
        let m = metrics::compare(&f, &reference, data.diameter()).map_err(|e| e.to_string())?;
        let both: Vec<usize> = (0..f.depth.len())
            .filter(|&i| f.hit(i) && reference.hit(i))
            .collect();
        let same = both
            .iter()
            .filter(|&&i| f.surface[i] == reference.surface[i])
            .count();
        // With no pixel hit by both (holes say why), nothing disagrees.
        let agreement = if both.is_empty() {
            1.0
        } else {
            same as f64 / both.len() as f64
        };
        let least_agreement = if ihos == Some(DepthMode::Quad) {
            quad_surfaces
        } else {
            0.99
        };
        if !(m.holes <= holes_bound
            && m.false_hits <= b.false_hits
            && m.depth_median <= depth_bound
            && m.wrong_sheet <= wrong_bound
            && m.normal_median_deg <= b.normal_deg
            && agreement >= least_agreement)
        {
            failures.push(format!(
                "{} {method}: {m}, surface ids agree on {agreement}",
                case.name
            ));
        }
        rows.push(Row {
            method,
            frame: f,
            metrics: m,
            agreement,
            seconds,
            hazards,
        });
    }
    if case.cancellation {
        failures.extend(cancellation_failures(case.name, &rows));
    }
    failures.extend(certified_failures(case.name, &rows, data.diameter())?);
    let conditioning = data
        .conditioning()
        .iter()
        .copied()
        .max_by(|a, b| a.monomial.total_cmp(&b.monomial))
        .ok_or_else(|| format!("{}: no cells", case.name))?;
    Ok(CaseRun {
        conditioning,
        reference,
        rows,
        failures,
    })
}

/// The certified method against the exact renderer (not only against the reference): no hole,
/// no false hit, every depth within [`CERTIFIED_DEPTH`] of the diameter.
fn certified_failures(case: &str, rows: &[Row], diameter: f64) -> Result<Vec<String>, String> {
    let find = |method: &str| rows.iter().find(|r| r.method == method).map(|r| &r.frame);
    let (Some(certified), Some(exact)) = (find("certified"), find("exact")) else {
        return Ok(Vec::new());
    };
    let m = metrics::compare(certified, exact, diameter).map_err(|e| e.to_string())?;
    Ok(
        if m.holes > 0.0 || m.false_hits > 0.0 || m.depth_max > CERTIFIED_DEPTH {
            vec![format!(
                "{case} certified: against the exact renderer's frame, {m}, depth max {:.1e}",
                m.depth_max
            )]
        } else {
            Vec::new()
        },
    )
}

/// On a cancellation case, the GPU (f32) against the f64 CPU path at the same seeds, per depth
/// mode: holes within [`CANCELLATION_HOLES`], median depth error at most
/// [`CANCELLATION_DEPTH`].
fn cancellation_failures(case: &str, rows: &[Row]) -> Vec<String> {
    let find = |method: &str| rows.iter().find(|r| r.method == method).map(|r| &r.metrics);
    let mut out = Vec::new();
    for depth in ["quad", "exact"] {
        let (Some(cpu), Some(gpu)) = (find(&format!("cpu {depth}")), find(&format!("gpu {depth}")))
        else {
            continue;
        };
        if gpu.holes > cpu.holes + CANCELLATION_HOLES || gpu.depth_median > CANCELLATION_DEPTH {
            out.push(format!(
                "{case} gpu {depth}: holes {:.3}% against the CPU's {:.3}%, depth median {:.1e}",
                100.0 * gpu.holes,
                100.0 * cpu.holes,
                gpu.depth_median
            ));
        }
    }
    out
}
