//! Where a command's dataset comes from: a file (`.vtu`, `.pvtu`, `.pvd`, MFEM `.mesh` with
//! `--gf`) or a built-in dataset.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Duration;

use ihos_mesh::vtu::{Component, ReadOptions};
use ihos_mesh::{Dataset, builtin};

/// The dataset arguments shared by every command.
#[derive(Clone, clap::Args)]
pub struct Input {
    /// The data file: .vtu, .pvtu, .pvd, or an MFEM .mesh (with --gf).
    #[arg(conflicts_with = "builtin")]
    file: Option<PathBuf>,
    /// A built-in dataset instead of a file: tangle, dg-flow or large.
    #[arg(long)]
    builtin: Option<String>,
    /// The MFEM GridFunction file for a .mesh input.
    #[arg(long)]
    gf: Option<PathBuf>,
    /// The point-data array to read (default: the first scalar array).
    #[arg(long)]
    field: Option<String>,
    /// For a vector field: a component index (0, 1, …) or `magnitude`.
    #[arg(long)]
    component: Option<String>,
    /// Accept cells whose geometry is not affine, using each one's best affine fit.
    #[arg(long)]
    allow_non_affine: bool,
}

impl Input {
    /// Whether neither a file nor a built-in dataset was named.
    pub fn is_empty(&self) -> bool {
        self.file.is_none() && self.builtin.is_none()
    }

    /// The same input, with the built-in dataset `name` when none was named.
    pub fn or_builtin(mut self, name: &str) -> Self {
        if self.is_empty() {
            self.builtin = Some(name.to_owned());
        }
        self
    }

    /// Loads the dataset, or says in one line why it cannot.
    pub fn load(&self) -> Result<Dataset, String> {
        if let Some(name) = &self.builtin {
            return builtin::builtin(name).ok_or_else(|| {
                format!(
                    "unknown built-in dataset \"{name}\" (choose from {})",
                    builtin::NAMES.join(", ")
                )
            });
        }
        let file = self
            .file
            .as_ref()
            .ok_or("no input: name a data FILE or --builtin NAME")?;
        let component = match self.component.as_deref() {
            None => Component::Scalar,
            Some("magnitude") => Component::Magnitude,
            Some(c) => Component::Index(
                c.parse()
                    .map_err(|_| format!("--component {c}: expected an index or `magnitude`"))?,
            ),
        };
        let hint = |e: ihos_mesh::ReadError| {
            let mut m = e.to_string();
            if m.contains("not affine") {
                m.push_str(" (--allow-non-affine)");
            }
            m
        };
        let ext = file.extension().and_then(|e| e.to_str()).unwrap_or("");
        match ext {
            "mesh" => {
                let gf = self.gf.as_ref().ok_or_else(|| {
                    format!(
                        "{}: an MFEM mesh needs its field: --gf FILE.gf",
                        file.display()
                    )
                })?;
                let index = match component {
                    Component::Scalar => 0,
                    Component::Index(i) => i,
                    Component::Magnitude => {
                        return Err(
                            "--component magnitude is not supported for MFEM input yet".into()
                        );
                    }
                };
                ihos_mesh::mfem::read(file, gf, index, self.allow_non_affine).map_err(hint)
            }
            "vtu" | "pvtu" | "pvd" => {
                let opts = ReadOptions {
                    field: self.field.clone(),
                    component,
                    allow_non_affine: self.allow_non_affine,
                };
                ihos_mesh::vtu::read(file, &opts).map_err(hint)
            }
            _ => Err(format!(
                "{}: unknown file type (expected .vtu, .pvtu, .pvd or .mesh)",
                file.display()
            )),
        }
    }
}

/// [`Input::load`] with a spinner (see [`with_spinner`]).
pub fn load_with_spinner(input: &Input) -> Result<Dataset, String> {
    with_spinner("loading", || input.load())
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
    let [lo, hi] = ds.bounds();
    let mut s = String::new();
    let _ = writeln!(s, "source: {}", ds.source);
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
    let _ = writeln!(
        s,
        "memory: {coeffs} coefficients, {:.1} MiB in f64, {:.1} MiB as f32 on the GPU",
        (coeffs * 8) as f64 / 1048576.0,
        (coeffs * 4) as f64 / 1048576.0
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
