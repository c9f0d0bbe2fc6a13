//! `ihos`: exact isosurfaces of high-order finite-element data. This binary is thin: every
//! command parses its arguments, calls the libraries, and prints.

#[macro_use]
mod out;

mod bench;
mod frame_diff;
mod gpu_rows;
mod hard;
mod hints;
mod input;
mod precision;
mod probe;
mod progress;
mod render;
mod sweep;
mod view;

use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};

use input::Input;

/// Exact isosurfaces of high-order finite-element data.
#[derive(Parser)]
#[command(name = "ihos", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Summarise a dataset: cells by shape and degree, field range, bounding box, memory, load time.
    Info {
        #[command(flatten)]
        input: Input,
        /// Also report how many cells an isosurface at this value can cross (interval-tree culling).
        #[arg(long, allow_negative_numbers = true)]
        iso: Vec<f64>,
    },
    /// Evaluate the field at points read from a CSV file (`x,y,z` columns, optional `cell`).
    Probe {
        #[command(flatten)]
        input: Input,
        /// The CSV file of points.
        #[arg(long)]
        points: std::path::PathBuf,
    },
    /// Render isosurfaces to a PNG (with no arguments: the built-in dg-flow at a mid-range
    /// isovalue, to ihos.png) with the iHOS method on the GPU or CPU backend, the exact f64
    /// ray caster (--method exact), the certified method or the linearised baseline.
    Render(Box<render::RenderArgs>),
    /// Open the interactive viewer (with no arguments: the built-in dg-flow): drag the
    /// isovalue sliders and orbit while the exact surface follows; idle views are refined by
    /// the exact renderer. Takes render's data, scene, method and camera options.
    View(Box<view::ViewArgs>),
    /// Render the hard-case catalogue (docs/hard-cases.md) on every method against each
    /// case's independent reference, print the table of errors, and fail if a case is outside
    /// its bounds.
    HardCases(hard::HardArgs),
    /// Measure what accuracy costs in time on one dataset: iHOS over its parameters (CPU, and
    /// GPU when an adapter is found), the exact renderer, the certified method and the
    /// linearised baseline, each timed and compared with the exact frame; writes sweep.csv,
    /// sweep.md and pareto.png.
    Sweep(sweep::SweepArgs),
    /// Measure what interaction costs on one backend (the GPU by default): per frame size and
    /// depth test, phase 1, phase 2, an isovalue change and an orbit step, as Markdown table
    /// rows (scripts/bench-device.sh runs it on the benchmark scenes).
    Bench(bench::BenchArgs),
    /// Compare two pictures pixel for pixel: "same frames", or how many pixels differ, where,
    /// and by how much (exit status 1). What "same frames" claims are checked with.
    FrameDiff {
        /// The first PNG.
        a: std::path::PathBuf,
        /// The second PNG.
        b: std::path::PathBuf,
    },
    /// Write a dataset as a VTK Lagrange `.vtu` file that ParaView opens.
    Convert {
        #[command(flatten)]
        input: Input,
        /// The output `.vtu` file.
        #[arg(long, short)]
        out: std::path::PathBuf,
    },
}

/// Keeps Mesa's Vulkan device-selection layer out of adapter probing. The layer (an implicit
/// layer of `mesa-vulkan-drivers`) connects to the Wayland display to rank devices and, with no
/// session (`XDG_RUNTIME_DIR` unset, as on a server or in CI), prints
/// `error: XDG_RUNTIME_DIR is invalid or not set in the environment.` twice on every run,
/// although nothing failed. ihos ranks adapters itself, so the layer adds nothing; a user who
/// sets `MESA_VK_DEVICE_SELECT` (to pick a device through it) or `NODEVICE_SELECT` keeps it.
fn quiet_vulkan_layers() {
    if std::env::var_os("NODEVICE_SELECT").is_none()
        && std::env::var_os("MESA_VK_DEVICE_SELECT").is_none()
    {
        #[expect(
            unsafe_code,
            reason = "set_var is unsafe only with other threads running; main calls this first"
        )]
        // SAFETY: called at the start of `main`, before any other thread exists.
        unsafe {
            std::env::set_var("NODEVICE_SELECT", "1");
        }
    }
}

fn main() -> ExitCode {
    quiet_vulkan_layers();
    let cli = Cli::parse();
    match run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", hints::with_flags(&e));
            ExitCode::FAILURE
        }
    }
}

fn run(cmd: Command) -> Result<(), String> {
    match cmd {
        Command::Info { input, iso } => {
            let t = Instant::now();
            // The data's series (one step for most data), listed once; its first step shown.
            let series =
                ihos_scene::series::Series::open(&input.spec()?).map_err(|e| e.to_string())?;
            let ds =
                input::with_spinner("loading", || series.load(0)).map_err(|e| e.to_string())?;
            let load = t.elapsed();
            out!("{}", input::summary(&ds, load));
            if let Some(line) = input::series_summary(&series) {
                outln!("{line}");
            }
            let t = Instant::now();
            let cells = ds.cells.len();
            let data = input::with_spinner("preparing", || ihos_core::PreparedDataset::new(ds));
            let prepare = t.elapsed();
            out!("{}", precision::summary(&data));
            outln!("prepared (value ranges, interval tree, conditioning) in {prepare:.1?}");
            for v in iso {
                let t = Instant::now();
                let isos = ihos_core::Isovalues::new(vec![v]).map_err(|e| e.to_string())?;
                let active = data.active_any(&isos).len();
                outln!(
                    "iso {v}: {active} of {cells} cells active ({:.1}%), query {:.1?}",
                    100.0 * active as f64 / cells.max(1) as f64,
                    t.elapsed()
                );
            }
            Ok(())
        }
        Command::Probe { input, points } => {
            let ds = input::load_with_spinner(&input)?;
            probe::run(&ds, &points)
        }
        Command::Render(args) => render::run(*args),
        Command::View(args) => view::run(*args),
        Command::HardCases(args) => hard::run(args),
        Command::Sweep(args) => sweep::run(args),
        Command::Bench(args) => bench::run(args),
        Command::FrameDiff { a, b } => {
            outln!("{}", frame_diff::run(&a, &b)?);
            Ok(())
        }
        Command::Convert { input, out } => {
            let t = Instant::now();
            let ds = input::load_with_spinner(&input)?;
            ihos_mesh::vtu::write(&out, &ds).map_err(|e| e.to_string())?;
            eprintln!(
                "wrote {} ({} cells) in {:.1?}",
                out.display(),
                ds.cells.len(),
                t.elapsed()
            );
            Ok(())
        }
    }
}
