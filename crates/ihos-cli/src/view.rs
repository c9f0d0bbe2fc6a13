//! `ihos view`: the interactive viewer (`ihos-viewer`) on the data, scene and settings that
//! `ihos render` takes.

use std::path::PathBuf;

use ihos::{BackendChoice, Method};
use ihos_viewer::script::Script;

use crate::render::Settings;

/// The view's size without `--size` or a scene's `[image] size` (the window adds the panel).
const VIEW_SIZE: (u32, u32) = (960, 720);

/// Arguments of `ihos view`.
#[derive(clap::Args)]
pub struct ViewArgs {
    #[command(flatten)]
    settings: Settings,
    /// Run the commands of this file (one a line: iso V, orbit DEG_X DEG_Y, zoom F,
    /// refine on|off, step I, play N, wait, screenshot PNG, quit), then quit.
    #[arg(long)]
    script: Option<PathBuf>,
    /// Do not refine the view with the exact renderer when it stays still.
    #[arg(long)]
    no_refine: bool,
}

/// Opens the viewer.
pub fn run(args: ViewArgs) -> Result<(), String> {
    // The script is checked before anything loads or a window opens.
    let script = match &args.script {
        Some(path) => Some((path.clone(), Script::read(path)?)),
        None => None,
    };
    // The data's series (one step for most data), listed once; the view opens on step 0.
    let (job, series, _) = crate::render::open_series(&args.settings, VIEW_SIZE, "all")?;
    let s = &job.settings;
    if s.method == Method::Linear {
        return Err(
            "--method linear: the viewer draws iHOS, exact or certified surfaces (ihos render draws the linearised baseline)"
                .into(),
        );
    }
    // The plan's checks (translucency by the certified method, …) before the window opens.
    ihos_scene::Plan::new(&s.scene, s.method, false, s.size).map_err(|e| e.to_string())?;
    if s.backend == BackendChoice::Gpu && !s.method.runs_on_gpu() {
        return Err("--backend gpu: only the iHOS method runs on the GPU".into());
    }
    ihos_viewer::run(ihos_viewer::Config {
        refine: !args.no_refine,
        script,
        // A series (a .pvd, a pattern of solutions): the panel's time slider.
        series: Some(series).filter(|series| series.steps.len() > 1),
        ..ihos_viewer::Config::new(job)
    })
}
