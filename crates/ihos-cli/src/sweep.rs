//! `ihos sweep`: what accuracy costs in time, measured ([`ihos::sweep`]), written as
//! `sweep.csv`, `sweep.md` (the Pareto-optimal rows marked) and `pareto.png` (the error's 99th
//! percentile against time, log scales).

use std::path::PathBuf;
use std::sync::Arc;

use ihos::sweep::{self, Sweep};
use ihos_core::{Camera, Isovalues, PreparedDataset};

use crate::input::Input;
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

/// Runs the sweep.
pub fn run(args: SweepArgs) -> Result<(), String> {
    let size = crate::render::parse_size(&args.size)?;
    let reps = args.reps.unwrap_or(if args.quick { 1 } else { 3 });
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
    // Why the GPU rows are left out, if they are: said again on the summary line.
    let (gpu, left_out) = sweep::device(args.backend).map_err(|e| e.to_string())?;
    if let Some(ctx) = &gpu {
        eprintln!("gpu: {}", ctx.describe());
    }
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let title = format!(
        "what accuracy costs: {}, iso {iso}, {}x{}",
        data.dataset().source,
        size.0,
        size.1
    );
    let camera = Camera::framing(data.bounds());
    let job = Sweep {
        data,
        isos,
        camera,
        size,
        quick: args.quick,
        reps,
        gpu,
    };
    let rows = sweep::run(&job, &crate::progress::Bar::default()).map_err(|e| e.to_string())?;
    let write = |name: &str, bytes: &[u8]| {
        let path = args.out.join(name);
        std::fs::write(&path, bytes).map_err(|e| format!("{}: {e}", path.display()))
    };
    // On curved cells, what they cost against the same cells straight.
    let cost = sweep::curved_cost(&job).map_err(|e| e.to_string())?;
    if let Some(cost) = &cost {
        eprintln!("{cost}");
    }
    write("sweep.csv", sweep::csv(&rows).as_bytes())?;
    write(
        "sweep.md",
        sweep::report(&rows, &title, cost.as_ref()).as_bytes(),
    )?;
    let plot = sweep::pareto_plot(&rows, &title);
    ihos_core::write_rgba_png(
        &args.out.join("pareto.png"),
        plot.width,
        plot.height,
        &plot.pixels,
    )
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
