//! `ihos hard-cases`: the hard-case catalogue (`docs/hard-cases.md`) on every method at a
//! chosen size, its table on stdout, progress on stderr, the frames as PNGs.

use std::path::PathBuf;

use ihos_core::policy::f32_basis;
use ihos_gpu::GpuRenderer;
use ihos_hard::{TABLE_HEADER, hard_cases, run_case};

/// The arguments of `ihos hard-cases`.
#[derive(clap::Args)]
pub struct HardArgs {
    /// Image size (square), pixels.
    #[arg(long, default_value_t = 256)]
    size: u32,
    /// Write every method's frame and the reference of each case into this directory
    /// (`<case>-<method>.png`, `<case>-reference.png`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Run only the case of this name (see `docs/hard-cases.md`).
    #[arg(long)]
    case: Option<String>,
    /// Leave the GPU backend out (by default it runs on any adapter, software ones included).
    #[arg(long)]
    no_gpu: bool,
}

/// Runs the catalogue; an error lists every case outside its bounds.
pub fn run(args: HardArgs) -> Result<(), String> {
    ihos_core::frame::check_size(args.size, args.size).map_err(|e| format!("--size: {e}"))?;
    let mut cases = hard_cases();
    if let Some(name) = &args.case {
        cases.retain(|c| c.name == name);
        if cases.is_empty() {
            let names: Vec<&str> = hard_cases().iter().map(|c| c.name).collect();
            return Err(format!(
                "--case {name}: no such case (choose from {})",
                names.join(", ")
            ));
        }
    }
    // Why the GPU rows are left out, if they are: said again on the summary line.
    let (gpu, left_out) = if args.no_gpu {
        (None, Some("--no-gpu".to_owned()))
    } else {
        crate::gpu_rows::optional_gpu()
    };
    let mut gpu = gpu.map(GpuRenderer::new);
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    outln!("{TABLE_HEADER}");
    let mut failures = Vec::new();
    let count = cases.len();
    for (k, case) in cases.iter().enumerate() {
        eprintln!("[{}/{count}] {}: {}", k + 1, case.name, case.why);
        let run = run_case(case, args.size, gpu.as_mut())?;
        let c = run.conditioning;
        let chebyshev = c
            .chebyshev
            .map_or_else(|| "not needed".to_owned(), |k| format!("{k:.1e}"));
        eprintln!(
            "    worst cell: κ {:.1e} in monomials, in Chebyshev {chebyshev}; the GPU uses {}",
            c.monomial,
            f32_basis(c)
        );
        for row in &run.rows {
            outln!("{}", row.table_line(case.name));
            for h in &row.hazards {
                eprintln!(
                    "    {}: {}",
                    row.method,
                    crate::hints::with_flags(&h.to_string())
                );
            }
        }
        if let Some(dir) = &args.out {
            let mut frames = vec![("reference".to_owned(), &run.reference)];
            frames.extend(
                run.rows
                    .iter()
                    .map(|r| (r.method.replace(' ', "-"), &r.frame)),
            );
            for (what, frame) in frames {
                frame
                    .write_png(&dir.join(format!("{}-{what}.png", case.name)))
                    .map_err(|e| e.to_string())?;
            }
        }
        failures.extend(run.failures);
    }
    if failures.is_empty() {
        let rows = left_out.map_or_else(String::new, |why| {
            format!(" on every method but the GPU's, whose rows were left out ({why})")
        });
        eprintln!("every case within its bounds{rows}");
        Ok(())
    } else {
        Err(format!(
            "{} outside their bounds:\n{}",
            failures.len(),
            failures.join("\n")
        ))
    }
}
