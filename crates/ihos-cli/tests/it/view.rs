//! `ihos view` end to end: a scripted run in a real window under Xvfb (the software adapter),
//! its screenshots against `ihos render` of the same views, and its one-line errors.
//!
//! The scripted test needs `xvfb-run` (Debian: `apt-get install xvfb xauth`; `.ci/run`
//! installs it). Without it the test says so and returns, unless `IHOS_REQUIRE_GPU=1` (CI),
//! when it fails.

use std::path::{Path, PathBuf};
use std::process::Command;

fn ihos() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ihos"))
}

fn run(mut c: Command) -> (bool, String, String) {
    let out = c.output().unwrap();
    (
        out.status.success(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ihos-view-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A PNG's RGBA pixels and size.
fn png(path: &Path) -> (u32, u32, Vec<[u8; 4]>) {
    let img = ihos_core::read_png(path).unwrap_or_else(|e| panic!("{e}"));
    (img.width, img.height, img.pixels)
}

/// One screenshot line of the viewer: the file, the view's rectangle in it, and the
/// `ihos render` arguments of the same view.
struct Shot {
    path: PathBuf,
    view: [u32; 4],
    render: Vec<String>,
}

fn shots(stdout: &str) -> Vec<Shot> {
    stdout
        .lines()
        .filter_map(|l| l.strip_prefix("screenshot "))
        .map(|l| {
            let (path, rest) = l.split_once(": ").unwrap();
            let at = rest.split_once("view at ").unwrap().1;
            let (xy, rest) = at.split_once(' ').unwrap();
            let (wh, _) = rest.split_once(';').unwrap();
            let (x, y) = xy.split_once(',').unwrap();
            let (w, h) = wh.split_once('x').unwrap();
            let args = rest.split_once("method options and ").unwrap().1;
            Shot {
                path: PathBuf::from(path),
                view: [x, y, w, h].map(|v| v.parse().unwrap()),
                render: args.split_whitespace().map(str::to_owned).collect(),
            }
        })
        .collect()
}

/// The view's pixels cut out of a screenshot.
fn crop(shot: &Shot) -> Vec<[u8; 4]> {
    let (w, _, px) = png(&shot.path);
    let [x0, y0, vw, vh] = shot.view;
    (y0..y0 + vh)
        .flat_map(|y| (x0..x0 + vw).map(move |x| (y * w + x) as usize))
        .map(|i| px[i])
        .collect()
}

/// `ihos render` of a screenshot's view with `extra` arguments.
fn render(shot: &Shot, dir: &Path, name: &str, extra: &[&str]) -> Vec<[u8; 4]> {
    render_of(&["--builtin", "tangle"], shot, dir, name, extra)
}

/// [`render`] of `input` (the data's arguments).
fn render_of(input: &[&str], shot: &Shot, dir: &Path, name: &str, extra: &[&str]) -> Vec<[u8; 4]> {
    let out = dir.join(name);
    let mut c = ihos();
    c.arg("render")
        .args(input)
        .args(&shot.render)
        .args(extra)
        .arg("-o")
        .arg(&out);
    let (ok, _, err) = run(c);
    assert!(ok, "{err}");
    png(&out).2
}

/// Every picture of the run drawn on the window's device, and none of them read anything back
/// from it: the read-backs the viewer reports stay 0 (phase 1's sample count for the report
/// arrives with the wait that times phase 2).
fn assert_no_read_back_in_the_draws(err: &str) {
    let counts: Vec<u64> = err
        .split("drawn on the window's device (")
        .skip(1)
        .map(|rest| rest.split(' ').next().unwrap().parse().unwrap())
        .collect();
    assert!(!counts.is_empty(), "{err}");
    assert!(counts.iter().all(|&n| n == 0), "{err}");
    assert!(!err.contains("read back and uploaded"), "{err}");
}

/// Pixels farther apart than 1 in some channel (8-bit rounding).
fn differing(a: &[[u8; 4]], b: &[[u8; 4]]) -> usize {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .filter(|(p, q)| (0..3).any(|c| p[c].abs_diff(q[c]) > 1))
        .count()
}

/// Whether `xvfb-run` exists (else the test says so and skips, or fails under
/// `IHOS_REQUIRE_GPU`).
fn have_xvfb() -> bool {
    if Command::new("xvfb-run").arg("--help").output().is_ok() {
        return true;
    }
    assert!(
        std::env::var_os("IHOS_REQUIRE_GPU").is_none(),
        "IHOS_REQUIRE_GPU is set but xvfb-run is missing (apt-get install xvfb xauth)"
    );
    eprintln!("skipping: xvfb-run not found (apt-get install xvfb xauth)");
    false
}

/// `ihos view ARGS --script SCRIPT` under Xvfb.
fn view(args: &[&str], script: &Path) -> Command {
    let mut c = Command::new("xvfb-run");
    c.args(["-a", "-s", "-screen 0 1024x768x24"])
        .arg(env!("CARGO_BIN_EXE_ihos"))
        .arg("view")
        .args(args)
        .arg("--script")
        .arg(script);
    c
}

#[test]
fn a_scripted_view_under_xvfb_matches_ihos_render_of_the_same_views() {
    if !have_xvfb() {
        return;
    }
    let dir = scratch("script");
    let [a, b, c] = ["a.png", "b.png", "c.png"].map(|n| dir.join(n));
    let script = dir.join("demo.txt");
    std::fs::write(
        &script,
        format!(
            "# refinement off: the interactive pictures\nrefine off\nwait\nscreenshot {}\niso 0.3\norbit 35 12\nzoom 1.3\nscreenshot {}\n# the idle refinement: the exact picture\nrefine on\nscreenshot {}\nquit\n",
            a.display(),
            b.display(),
            c.display()
        ),
    )
    .unwrap();
    let mut view = Command::new("xvfb-run");
    view.args(["-a", "-s", "-screen 0 1024x768x24"])
        .arg(env!("CARGO_BIN_EXE_ihos"))
        .args([
            "view",
            "--builtin",
            "tangle",
            "--size",
            "160x120",
            "--script",
        ])
        .arg(&script);
    let (ok, out, err) = run(view);
    assert!(ok, "ihos view failed:\n{out}\n{err}");
    // A healthy run prints no window-system noise.
    assert!(!err.contains("XDG_RUNTIME_DIR"), "{err}");
    let shots = shots(&out);
    assert_eq!(shots.len(), 3, "{out}");
    for s in &shots {
        assert_eq!(&s.view[2..], &[160, 120], "{out}");
    }
    let views: Vec<Vec<[u8; 4]>> = shots.iter().map(crop).collect();
    // Non-trivial: the surface covers part of the view, and an isovalue change shows.
    let background = ihos_core::shade::BACKGROUND;
    let covered = views[0].iter().filter(|p| **p != background).count();
    assert!(covered > views[0].len() / 10, "{covered} pixels drawn");
    assert!(differing(&views[0], &views[1]) > views[0].len() / 20);
    // Each view is `ihos render`'s picture of the same view (iHOS on the CPU, then exact).
    for (k, (shot, extra)) in shots
        .iter()
        .zip([&[][..], &[], &["--method", "exact"]])
        .enumerate()
    {
        let reference = render(shot, &dir, &format!("ref{k}.png"), extra);
        let n = differing(&views[k], &reference);
        assert!(
            n == 0,
            "screenshot {k}: {n} pixels differ from ihos render {:?}",
            shot.render
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn on_the_gpu_a_shadowed_view_with_cell_edges_and_overlays_is_drawn_on_the_windows_device_as_ihos_render_draws_it()
 {
    if !have_xvfb() {
        return;
    }
    let dir = scratch("gpu");
    let shot = dir.join("gpu.png");
    let script = dir.join("gpu.txt");
    std::fs::write(
        &script,
        format!(
            "refine off\niso 0.3\norbit 35 12\nwait\nscreenshot {}\norbit 10 0\nwait\n",
            shot.display()
        ),
    )
    .unwrap();
    // A surface colour, the scene's lights and their shadows, the cell edges, the outline and
    // the axes: the device shades with them and draws the edges and the overlays as the host
    // would.
    let scene = dir.join("blue.toml");
    std::fs::write(
        &scene,
        "[data]\nbuiltin = \"tangle\"\n[[surface]]\niso = 0.3\ncolor = [0.2, 0.6, 0.9]\n\
         [[light]]\ndirection = [0.3, -0.2, -1.0]\nintensity = 0.8\n\
         [[light]]\nheadlight = true\nintensity = 0.4\n[effects]\ncell_edges = true\noutline = true\naxes = true\n\
         shadows = true\n",
    )
    .unwrap();
    let scene = scene.display().to_string();
    let args = ["--scene", &scene, "--size", "96x72", "--backend", "gpu"];
    let (ok, out, err) = run(view(&args, &script));
    assert!(ok, "ihos view failed:\n{out}\n{err}");
    // The GPU backend drew the picture into a texture on the window's device (the embedding
    // API), never read back.
    assert!(err.contains("wait: done; interactive picture"), "{err}");
    assert_no_read_back_in_the_draws(&err);
    let shots = shots(&out);
    assert_eq!(shots.len(), 1, "{out}");
    let reference = render(
        &shots[0],
        &dir,
        "ref.png",
        &["--scene", &scene, "--backend", "gpu"],
    );
    let n = differing(&crop(&shots[0]), &reference);
    assert!(n == 0, "{n} pixels differ from ihos render --backend gpu");
    // The edges and the overlays are there: without each the picture differs.
    let text = std::fs::read_to_string(&scene).unwrap();
    for effect in ["cell_edges", "outline", "axes", "shadows"] {
        let without = dir.join(format!("no-{effect}.toml"));
        std::fs::write(
            &without,
            text.replace(&format!("{effect} = true"), &format!("{effect} = false")),
        )
        .unwrap();
        let without = without.display().to_string();
        let drawn = render(
            &shots[0],
            &dir,
            &format!("no-{effect}.png"),
            &["--scene", &without, "--backend", "gpu"],
        );
        let n = differing(&reference, &drawn);
        assert!(n > 20, "{n} pixels of the {effect}");
    }
    // And it is the colour asked for, not the palette's.
    let blue = crop(&shots[0])
        .iter()
        .filter(|p| u16::from(p[2]) > u16::from(p[0]) + 60)
        .count();
    assert!(blue > 200, "{blue} blue pixels");
    std::fs::remove_dir_all(&dir).ok();
}

/// A translucent surface around an opaque one: the GPU backend peels and composites the layers
/// on the window's device, and the screenshot is `ihos render --backend gpu`'s picture (the
/// layers read back and composited by the scene renderer).
#[test]
fn on_the_gpu_translucent_layers_are_composited_on_the_windows_device_as_ihos_render_draws_them() {
    if !have_xvfb() {
        return;
    }
    let dir = scratch("layers");
    let shot = dir.join("layers.png");
    let script = dir.join("layers.txt");
    std::fs::write(
        &script,
        format!(
            "refine off\norbit 20 10\nwait\nscreenshot {}\n",
            shot.display()
        ),
    )
    .unwrap();
    let scene = dir.join("layers.toml");
    // The outer sheet translucent, the inner one seen through it.
    let text = "[data]\nbuiltin = \"tangle\"\n[[surface]]\niso = 0.0\n\
                [[surface]]\niso = 5.0\nopacity = 0.4\n[effects]\ncell_edges = true\n";
    std::fs::write(&scene, text).unwrap();
    let scene = scene.display().to_string();
    let args = ["--scene", &scene, "--size", "64x48", "--backend", "gpu"];
    let (ok, out, err) = run(view(&args, &script));
    assert!(ok, "ihos view failed:\n{out}\n{err}");
    assert_no_read_back_in_the_draws(&err);
    let shots = shots(&out);
    assert_eq!(shots.len(), 1, "{out}");
    let reference = render(
        &shots[0],
        &dir,
        "ref.png",
        &["--scene", &scene, "--backend", "gpu"],
    );
    let n = differing(&crop(&shots[0]), &reference);
    assert!(n == 0, "{n} pixels differ from ihos render --backend gpu");
    // Opaque, the picture differs: the layer behind shows through.
    let opaque = dir.join("opaque.toml");
    std::fs::write(&opaque, text.replace("opacity = 0.4", "opacity = 1.0")).unwrap();
    let opaque = opaque.display().to_string();
    let drawn = render(
        &shots[0],
        &dir,
        "opaque.png",
        &["--scene", &opaque, "--backend", "gpu"],
    );
    let n = differing(&reference, &drawn);
    assert!(n > 200, "{n} pixels show the translucency");
    std::fs::remove_dir_all(&dir).ok();
}

/// Colour by second fields on the GPU (dg-flow's pressure on one sheet, its density on the
/// other, in maps of their own, with a shadowed light and the colour bar): the device
/// evaluates the fields at each hit and draws the bar, and the
/// screenshot is `ihos render --backend gpu`'s picture (the field evaluated in f64 on the
/// host) within 1/255 but where the f32 colour-map position rounds the other way (at most 1
/// pixel in 500), nothing read back.
#[test]
fn on_the_gpu_colour_by_a_field_is_drawn_on_the_windows_device_as_ihos_render_draws_it() {
    if !have_xvfb() {
        return;
    }
    let dir = scratch("field");
    let shot = dir.join("field.png");
    let script = dir.join("field.txt");
    std::fs::write(
        &script,
        format!(
            "refine off\norbit 15 10\nwait\nscreenshot {}\n",
            shot.display()
        ),
    )
    .unwrap();
    let scene = dir.join("field.toml");
    let text = "[data]\nbuiltin = \"dg-flow\"\n[[surface]]\niso = 0.9\ncolor_by = \"pressure\"\n\
                colormap = \"coolwarm\"\n[[surface]]\niso = 1.1\ncolor_by = \"density\"\n\
                [[light]]\ndirection = [-1.0, 0.3, -0.45]\n[[light]]\nheadlight = true\nintensity = 0.3\n\
                [effects]\nshadows = true\ncolorbar = true\n";
    std::fs::write(&scene, text).unwrap();
    let scene = scene.display().to_string();
    let args = ["--scene", &scene, "--size", "96x72", "--backend", "gpu"];
    let (ok, out, err) = run(view(&args, &script));
    assert!(ok, "ihos view failed:\n{out}\n{err}");
    assert_no_read_back_in_the_draws(&err);
    let shots = shots(&out);
    assert_eq!(shots.len(), 1, "{out}");
    let reference = render_of(
        &["--scene", &scene],
        &shots[0],
        &dir,
        "ref.png",
        &["--backend", "gpu"],
    );
    let n = differing(&crop(&shots[0]), &reference);
    println!(
        "{n} of {} pixels differ from ihos render --backend gpu",
        reference.len()
    );
    assert!(
        n * 500 <= reference.len(),
        "{n} pixels differ from ihos render --backend gpu"
    );
    // The colour bar and the field's colours are there: without each the picture differs.
    let gpu = |name: &str, text: &str| {
        let path = dir.join(format!("{name}.toml"));
        std::fs::write(&path, text).unwrap();
        let path = path.display().to_string();
        render_of(
            &["--scene", &path],
            &shots[0],
            &dir,
            &format!("{name}.png"),
            &["--backend", "gpu"],
        )
    };
    let no_bar = text.replace("colorbar = true", "colorbar = false");
    let no_field = no_bar.replace(
        "color_by = \"pressure\"\ncolormap = \"coolwarm\"",
        "color = [0.3, 0.6, 0.9]",
    );
    let (no_bar, no_field) = (gpu("no-bar", &no_bar), gpu("no-field", &no_field));
    let (bar, field) = (
        differing(&reference, &no_bar),
        differing(&no_bar, &no_field),
    );
    assert!(
        bar > 50 && field > 200,
        "{bar} pixels of the colour bar, {field} of the field"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The window's device lost mid-run (the script's `lose-device` destroys it, as a driver reset
/// would): one line, and the viewer goes on with a new device and the CPU backend, whose
/// picture is `ihos render`'s on the CPU.
#[test]
fn a_lost_device_leaves_the_viewer_on_the_cpu_backend() {
    goes_on_with_the_cpu("lost", "lose-device", "device was lost");
}

/// A device out of memory mid-run (the script's `limit-gpu-memory 0` makes every allocation
/// of the GPU backend fail as on a full device): one line, and the viewer goes on with the CPU
/// backend on the window's device, whose picture is `ihos render`'s on the CPU.
#[test]
fn a_device_out_of_memory_leaves_the_viewer_on_the_cpu_backend() {
    goes_on_with_the_cpu(
        "full",
        "limit-gpu-memory 0\niso 0.35",
        "GPU cannot hold this view",
    );
}

/// Runs a script whose `failure` lines break the GPU backend between two screenshots and
/// checks the fallback: one line containing `says`, the pictures before and after equal to
/// `ihos render`'s on the GPU and on the CPU.
fn goes_on_with_the_cpu(name: &str, failure: &str, says: &str) {
    if !have_xvfb() {
        return;
    }
    let dir = scratch(name);
    let [a, b] = ["gpu.png", "cpu.png"].map(|n| dir.join(n));
    let script = dir.join("script.txt");
    std::fs::write(
        &script,
        format!(
            "refine off\niso 0.3\nwait\nscreenshot {}\n{failure}\nwait\nscreenshot {}\n",
            a.display(),
            b.display()
        ),
    )
    .unwrap();
    let args = ["--builtin", "tangle", "--size", "96x72", "--backend", "gpu"];
    let (ok, out, err) = run(view(&args, &script));
    assert!(ok, "ihos view failed:\n{out}\n{err}");
    let lines: Vec<&str> = err.lines().filter(|l| l.contains(says)).collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(lines[0].contains("goes on with the CPU backend"), "{err}");
    let shots = shots(&out);
    assert_eq!(shots.len(), 2, "{out}");
    for (shot, extra) in shots
        .iter()
        .zip([&["--backend", "gpu"][..], &["--backend", "cpu"]])
    {
        let reference = render(shot, &dir, "ref.png", extra);
        let n = differing(&crop(shot), &reference);
        assert!(n == 0, "{n} pixels differ from ihos render {extra:?}");
    }
    // Before, drawn on the window's device; after, on the CPU and uploaded.
    let waits: Vec<&str> = err.lines().filter(|l| l.contains("wait: done")).collect();
    assert_eq!(waits.len(), 2, "{err}");
    assert!(waits[0].contains("drawn on the window's device"), "{err}");
    assert!(waits[1].contains("read back and uploaded"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Curved cells in the window on the GPU: the curved modules drawing on the window's device
/// give `ihos render --backend gpu`'s picture of the same view, pixel for pixel.
#[test]
fn on_the_gpu_curved_cells_are_drawn_on_the_windows_device_as_ihos_render_draws_them() {
    if !have_xvfb() {
        return;
    }
    let dir = scratch("curved");
    let shot = dir.join("curved.png");
    let script = dir.join("curved.txt");
    std::fs::write(
        &script,
        format!(
            "refine off\norbit 20 10\nwait\nscreenshot {}\n",
            shot.display()
        ),
    )
    .unwrap();
    let data = |f: &str| {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../tests/data/curved")
            .join(f)
            .display()
            .to_string()
    };
    let (mesh, gf) = (data("shell-hex-g3.mesh"), data("shell-hex-g3.gf"));
    let input = [mesh.as_str(), "--gf", &gf, "--iso", "2.5"];
    let mut args = input.to_vec();
    args.extend(["--size", "96x72", "--backend", "gpu"]);
    let (ok, out, err) = run(view(&args, &script));
    assert!(ok, "ihos view failed:\n{out}\n{err}");
    assert_no_read_back_in_the_draws(&err);
    let shots = shots(&out);
    assert_eq!(shots.len(), 1, "{out}");
    let reference = render_of(&input, &shots[0], &dir, "ref.png", &["--backend", "gpu"]);
    let surface = reference.iter().filter(|p| **p != reference[0]).count();
    assert!(surface > 300, "{surface} surface pixels");
    let n = differing(&crop(&shots[0]), &reference);
    assert!(n == 0, "{n} pixels differ from ihos render --backend gpu");
    std::fs::remove_dir_all(&dir).ok();
}

/// A series in the viewer: the step the script (or the time slider) asks for is drawn as
/// `ihos render` draws that step's file alone; a step beyond the last ends the run with its
/// line.
#[test]
fn a_series_steps_through_its_time_steps_as_ihos_render_draws_each_file() {
    if !have_xvfb() {
        return;
    }
    let dir = scratch("series");
    let run_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/pyfr/hexseries");
    let (first, third) = (dir.join("step0.png"), dir.join("step2.png"));
    let played = dir.join("played.png");
    let script = dir.join("series.txt");
    std::fs::write(
        &script,
        format!(
            "refine off\nscreenshot {}\nstep 2\nscreenshot {}\nstep 0\nplay 3\nscreenshot {}\n",
            first.display(),
            third.display(),
            played.display()
        ),
    )
    .unwrap();
    let pattern = run_dir.join("hex-*.pyfrs").display().to_string();
    let args = [
        pattern.as_str(),
        "--iso",
        "1.0",
        "--size",
        "96x72",
        "--backend",
        "cpu",
    ];
    let (ok, out, err) = run(view(&args, &script));
    assert!(ok, "ihos view failed:\n{out}\n{err}");
    let shots = shots(&out);
    assert_eq!(shots.len(), 3, "{out}");
    // Playing three steps from step 0 stops at step 3.
    let files = ["hex-0.00.pyfrs", "hex-0.20.pyfrs", "hex-0.30.pyfrs"];
    for (shot, file) in shots.iter().zip(files) {
        let soln = run_dir.join(file).display().to_string();
        let input = [soln.as_str(), "--iso", "1.0", "--backend", "cpu"];
        let reference = render_of(&input, shot, &dir, "ref.png", &[]);
        let n = differing(&crop(shot), &reference);
        assert!(
            n == 0,
            "{file}: {n} pixels differ from ihos render of the file alone"
        );
    }
    assert!(
        differing(&crop(&shots[0]), &crop(&shots[1])) > 100,
        "the steps look alike"
    );
    std::fs::write(&script, "step 4\n").unwrap();
    let (ok, _, err) = run(view(&args, &script));
    assert!(!ok && err.contains("step 4: the data has 4 steps"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A series coloured by a second field: each step's surface is coloured by that step's field
/// (read from its own file), as `ihos render` colours the step's file alone.
#[test]
fn a_series_colours_each_step_by_that_steps_field() {
    if !have_xvfb() {
        return;
    }
    let dir = scratch("series-field");
    let run_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/pyfr/hexseries");
    let shot = dir.join("step2.png");
    let script = dir.join("series.txt");
    std::fs::write(
        &script,
        format!("refine off\nstep 2\nscreenshot {}\n", shot.display()),
    )
    .unwrap();
    let scene = |name: &str, soln: &str| {
        let path = dir.join(name);
        let text = format!(
            "[data]\nfile = \"{}\"\nsoln = \"{}\"\n[[surface]]\niso = 1.0\ncolor_by = \"p\"\nrange = [7.6, 8.3]\n",
            run_dir.join("box3.pyfrm").display(),
            run_dir.join(soln).display()
        );
        std::fs::write(&path, text).unwrap();
        path.display().to_string()
    };
    let series = scene("series.toml", "hex-*.pyfrs");
    let args = ["--scene", &series, "--size", "96x72", "--backend", "cpu"];
    let (ok, out, err) = run(view(&args, &script));
    assert!(ok, "ihos view failed:\n{out}\n{err}");
    let shots = shots(&out);
    assert_eq!(shots.len(), 1, "{out}");
    let got = crop(&shots[0]);
    let [first, third] = ["hex-0.00.pyfrs", "hex-0.20.pyfrs"].map(|soln| {
        let alone = scene(&format!("{soln}.toml"), soln);
        render_of(
            &["--scene", &alone],
            &shots[0],
            &dir,
            "ref.png",
            &["--backend", "cpu"],
        )
    });
    let n = differing(&got, &third);
    assert!(
        n == 0,
        "{n} pixels differ from ihos render of step 2's file alone"
    );
    let n = differing(&third, &first);
    assert!(n > 100, "{n} pixels: the steps' fields look alike");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn view_errors_are_one_line() {
    let dir = scratch("errors");
    // A bad script line, named before any window opens.
    let script = dir.join("bad.txt");
    std::fs::write(&script, "wait\nspin 3\n").unwrap();
    let mut c = ihos();
    c.args(["view", "--builtin", "tangle", "--script"])
        .arg(&script);
    let (ok, _, err) = run(c);
    assert!(!ok);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains(&format!("{}:2: unknown command \"spin\"", script.display())),
        "{err}"
    );
    // No display: what to do instead.
    let mut c = ihos();
    c.args(["view", "--builtin", "tangle"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY");
    let (ok, _, err) = run(c);
    assert!(!ok);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("cannot open a window") && err.contains("xvfb-run"),
        "{err}"
    );
    // The linearised baseline is render's only.
    let (ok, _, err) = run({
        let mut c = ihos();
        c.args(["view", "--builtin", "tangle", "--method", "linear"]);
        c
    });
    assert!(!ok && err.contains("--method linear"), "{err}");
    // A display but no adapter that can draw into it: what to install.
    if have_xvfb() {
        let script = dir.join("quit.txt");
        std::fs::write(&script, "quit\n").unwrap();
        let mut c = view(&["--builtin", "tangle"], &script);
        c.env("VK_ICD_FILENAMES", dir.join("no-driver.json"));
        let (ok, _, err) = run(c);
        assert!(!ok);
        assert!(
            err.contains("no graphics adapter can draw into the window")
                && err.contains("mesa-vulkan-drivers"),
            "{err}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
