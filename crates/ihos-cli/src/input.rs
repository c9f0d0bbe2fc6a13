//! Where a command's dataset comes from: a file (`.vtu`, `.pvtu`, `.pvd`, MFEM `.mesh` with
//! `--gf`, PyFR `.pyfrm` with `--soln`, `.pyfrs`) or a built-in dataset.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Duration;

use ihos_mesh::Dataset;
use ihos_scene::DataSpec;
use ihos_scene::file::ComponentSpec;

/// The dataset arguments shared by every command.
#[derive(Clone, clap::Args)]
pub struct Input {
    /// The data file: .vtu, .pvtu, .pvd, an MFEM .mesh (with --gf), a PyFR .pyfrm (with
    /// --soln) or .pyfrs (its .pyfrm found beside it by mesh-uuid), a Gmsh .msh (with a view's
    /// $NodeData).
    #[arg(conflicts_with = "builtin")]
    file: Option<PathBuf>,
    /// A built-in dataset instead of a file: tangle, dg-flow or large (dg-flow and large
    /// also carry --field pressure).
    #[arg(long)]
    builtin: Option<String>,
    /// The MFEM GridFunction file for a .mesh input.
    #[arg(long)]
    gf: Option<PathBuf>,
    /// The PyFR solution file (.pyfrs) for a .pyfrm input.
    #[arg(long)]
    soln: Option<PathBuf>,
    /// The field: a point-data array (default: the first scalar array); for PyFR a stored
    /// variable (rho, rhou, …, E) or u, v, w, p, velocity (default rho); for Gmsh a view's
    /// name (default the first).
    #[arg(long)]
    field: Option<String>,
    /// For a vector field: a component index (0, 1, …) or `magnitude`.
    #[arg(long)]
    component: Option<String>,
    /// Read curved cells (geometry not affine) as their best affine fits instead of as curved
    /// cells: a speed option, approximating the geometry (its cost and error:
    /// docs/performance.md "Curved cells").
    #[arg(long)]
    allow_non_affine: bool,
}

impl Input {
    /// Whether neither a file nor a built-in dataset was named.
    pub fn is_empty(&self) -> bool {
        self.file.is_none() && self.builtin.is_none()
    }

    /// Whether a field, GridFunction or component was named.
    pub fn names_a_field(&self) -> bool {
        self.field.is_some() || self.gf.is_some() || self.soln.is_some() || self.component.is_some()
    }

    /// The same input, with the built-in dataset `name` when none was named.
    pub fn or_builtin(mut self, name: &str) -> Self {
        if self.is_empty() {
            self.builtin = Some(name.to_owned());
        }
        self
    }

    /// The data these arguments name, `None` where they name nothing (the scene's data or the
    /// default built-in then).
    ///
    /// # Errors
    /// As [`Input::spec`].
    pub fn spec_if_given(&self) -> Result<Option<DataSpec>, String> {
        let given = !self.is_empty() || self.names_a_field() || self.allow_non_affine;
        given.then(|| self.spec()).transpose()
    }

    /// The data these arguments name (no check that it exists).
    ///
    /// # Errors
    /// A `--component` that is neither an index nor `magnitude`.
    pub fn spec(&self) -> Result<DataSpec, String> {
        let component = (self.component.as_deref())
            .map(|c| {
                c.parse::<ComponentSpec>()
                    .map_err(|e| format!("--component {e}"))
            })
            .transpose()?;
        Ok(DataSpec {
            file: self.file.clone(),
            builtin: self.builtin.clone(),
            gf: self.gf.clone(),
            soln: self.soln.clone(),
            step: None,
            field: self.field.clone(),
            component,
            allow_non_affine: self.allow_non_affine,
        })
    }
}

/// Loads the dataset of `input` with a spinner (see [`with_spinner`]).
pub fn load_with_spinner(input: &Input) -> Result<Dataset, String> {
    load_spec_with_spinner(&input.spec()?)
}

/// [`ihos_scene::data::load`] with a spinner.
pub fn load_spec_with_spinner(spec: &DataSpec) -> Result<Dataset, String> {
    with_spinner("loading", || ihos_scene::data::load(spec)).map_err(|e| e.to_string())
}

/// Runs `f` with a spinner showing `message` on stderr while it runs (shown only on a
/// terminal, after half a second), so long work without finer progress is visibly at work.
pub fn with_spinner<T>(message: &'static str, f: impl FnOnce() -> T) -> T {
    let spinner = indicatif::ProgressBar::new_spinner().with_message(message);
    let (done, finished) = std::sync::mpsc::channel::<()>();
    std::thread::scope(|s| {
        let spinner = &spinner;
        s.spawn(move || {
            // Start spinning only if the work outlasts half a second.
            if finished.recv_timeout(Duration::from_millis(500)).is_err() {
                spinner.enable_steady_tick(Duration::from_millis(120));
                let _ = finished.recv();
            }
        });
        let out = f();
        let _ = done.send(());
        spinner.finish_and_clear();
        out
    })
}

/// `series` in one line (its steps and times, the step shown), or `None` for data of one step.
pub fn series_summary(series: &ihos_scene::series::Series) -> Option<String> {
    let steps = &series.steps;
    (steps.len() > 1).then(|| {
        format!(
            "series: {} steps, t = {} … {} (step 0 above; `ihos render --time all` draws each)",
            steps.len(),
            steps[0].time,
            steps[steps.len() - 1].time
        )
    })
}

/// The `ihos info` report.
pub fn summary(ds: &Dataset, load: Duration) -> String {
    let mut by: BTreeMap<(String, u32), usize> = BTreeMap::new();
    for c in &ds.cells {
        *by.entry((format!("{:?}", c.shape).to_lowercase(), c.poly.degree()))
            .or_default() += 1;
    }
    let kinds: Vec<String> = by
        .iter()
        .map(|((s, d), n)| format!("{n} {s} of degree {d}"))
        .collect();
    let coeffs: usize = ds.cells.iter().map(|c| c.poly.coeffs().len()).sum();
    let geometry_coeffs: usize = ds
        .cells
        .iter()
        .filter_map(|c| c.curved.as_ref())
        .map(|m| 3 * m.coords()[0].coeffs().len())
        .sum();
    let [lo, hi] = ds.bounds();
    let mut s = String::new();
    let _ = writeln!(s, "source: {}", ds.source);
    for line in &ds.about {
        let _ = writeln!(s, "{line}");
    }
    let _ = writeln!(
        s,
        "field: {}, range [{:.6}, {:.6}]",
        ds.field, ds.field_range[0], ds.field_range[1]
    );
    let _ = writeln!(s, "cells: {} ({})", ds.cells.len(), kinds.join(", "));
    let _ = writeln!(
        s,
        "bounding box: [{:.4}, {:.4}, {:.4}] to [{:.4}, {:.4}, {:.4}]",
        lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]
    );
    let (curved, orders) = ds.curved_cells();
    if curved == 0 {
        let _ = writeln!(s, "geometry: every cell affine");
    } else {
        let orders: Vec<String> = orders
            .iter()
            .map(|(g, n)| format!("{n} of order {g}"))
            .collect();
        let _ = writeln!(
            s,
            "geometry: {curved} of {} cells curved ({}), the others affine",
            ds.cells.len(),
            orders.join(", ")
        );
    }
    let _ = writeln!(
        s,
        "memory: {coeffs} field coefficients{}, {:.1} MiB in f64, {:.1} MiB as f32 on the GPU",
        if geometry_coeffs > 0 {
            format!(" and {geometry_coeffs} of curved geometry")
        } else {
            String::new()
        },
        ((coeffs + geometry_coeffs) * 8) as f64 / 1048576.0,
        ((coeffs + geometry_coeffs) * 4) as f64 / 1048576.0
    );
    let _ = writeln!(
        s,
        "fit residual: {:.1e} (relative, worst cell)",
        ds.fit_residual
    );
    if ds.geometry_deviation > 0.0 {
        let _ = writeln!(
            s,
            "geometry: non-affine cells accepted, nodes up to {:.2e} of the cell size off their affine fit",
            ds.geometry_deviation
        );
    }
    let _ = writeln!(s, "loaded in {load:.1?}");
    s
}
