//! The `ihos` binary end to end: info, probe, convert, and its errors.

use std::path::PathBuf;
use std::process::{Command, Stdio};

pub(crate) fn data(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data")
        .join(name)
        .display()
        .to_string()
}

pub(crate) fn ihos(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_ihos"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

#[test]
fn info_reports_cells_range_and_active_cells() {
    let (ok, out, err) = ihos(&["info", &data("ngsolve-prism-p4.vtu"), "--iso", "0.5"]);
    assert!(ok, "{err}");
    assert!(out.contains("cells: 250 (250 wedge of degree 4)"), "{out}");
    assert!(out.contains("field: rho, range [-1.47"), "{out}");
    assert!(out.contains("iso 0.5: 196 of 250 cells active"), "{out}");
}

#[test]
fn output_into_a_closed_pipe_ends_quietly() {
    // `ihos info … | head -0`: the reader is gone before ihos writes its first line.
    let mut child = Command::new(env!("CARGO_BIN_EXE_ihos"))
        .args(["info", &data("ngsolve-prism-p4.vtu"), "--iso", "0.5"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(out.status.success(), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn info_reports_conditioning_and_the_cells_the_gpu_holds_in_the_chebyshev_basis() {
    let (ok, out, err) = ihos(&["info", "--builtin", "dg-flow"]);
    assert!(ok, "{err}");
    assert!(out.contains("conditioning κ"), "{out}");
    assert!(
        out.contains("gpu: 3 cells (2.3%) have monomial κ > 16"),
        "{out}"
    );
    assert!(!out.contains("warning"), "{out}");
    let (ok, out, err) = ihos(&["info", &data("pyfr-tgv-hex-p4.vtu")]);
    assert!(ok, "{err}");
    assert!(out.contains("gpu: every cell in monomials"), "{out}");
}

#[test]
fn hard_cases_prints_the_table_and_writes_the_frames() {
    let dir = std::env::temp_dir().join(format!("ihos-hard-{}", std::process::id()));
    let out = dir.to_str().unwrap();
    let (ok, stdout, err) = ihos(&[
        "hard-cases",
        "--case",
        "cancel-product-q6",
        "--size",
        "64",
        "--no-gpu",
        "--out",
        out,
    ]);
    assert!(ok, "{err}");
    assert!(stdout.starts_with("| case | method | holes |"), "{stdout}");
    for method in ["exact", "cpu-quad", "cpu-exact", "reference"] {
        let png = dir.join(format!("cancel-product-q6-{method}.png"));
        assert!(png.is_file(), "{} missing", png.display());
        if method != "reference" {
            let line = format!("| cancel-product-q6 | {} |", method.replace('-', " "));
            assert!(stdout.contains(&line), "{stdout}");
        }
    }
    assert!(err.contains("the GPU uses Chebyshev"), "{err}");
    assert!(
        err.contains("every case within its bounds on every method but the GPU's, whose rows were left out (--no-gpu)"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
    // A curved case where a GPU is present: its GPU rows too, and the plain summary.
    if crate::gpu_context().is_some() {
        let case = "curved-quarter-annulus";
        let (ok, stdout, err) = ihos(&["hard-cases", "--case", case, "--size", "48"]);
        assert!(ok, "{err}");
        for method in ["cpu exact", "gpu quad", "gpu exact"] {
            assert!(
                stdout.contains(&format!("| {case} | {method} |")),
                "{stdout}"
            );
        }
        assert!(err.ends_with("every case within its bounds\n"), "{err}");
    }
    let (ok, _, err) = ihos(&["hard-cases", "--case", "no-such-case"]);
    assert!(!ok);
    assert!(
        err.contains("--case no-such-case: no such case (choose from far-from-origin"),
        "{err}"
    );
}

#[test]
fn probe_reproduces_the_producing_librarys_values() {
    for (file, probes) in [
        ("ngsolve-tet-p4.vtu", "ngsolve-tet-p4.probes.csv"),
        ("pyfr-tgv-hex-p4.vtu", "pyfr-tgv-hex-p4.probes.csv"),
    ] {
        let (ok, out, err) = ihos(&["probe", &data(file), "--points", &data(probes)]);
        assert!(ok, "{err}");
        let want = std::fs::read_to_string(data(probes)).unwrap();
        let want: Vec<&str> = want
            .lines()
            .filter(|l| !l.starts_with('#'))
            .skip(1)
            .collect();
        let got: Vec<&str> = out.lines().skip(1).collect();
        assert_eq!(got.len(), want.len());
        for (g, w) in got.iter().zip(want) {
            let (g, w): (Vec<&str>, Vec<&str>) = (g.split(',').collect(), w.split(',').collect());
            assert_eq!(g[3], w[3], "cell");
            let (a, b): (f64, f64) = (g[4].parse().unwrap(), w[4].parse().unwrap());
            assert!((a - b).abs() < 1e-9, "{file}: {a} vs {b}");
        }
    }
}

#[test]
fn probe_finds_the_cell_or_leaves_the_value_empty() {
    let csv = std::env::temp_dir().join(format!("ihos-probe-{}.csv", std::process::id()));
    std::fs::write(&csv, "# two points\nx,y,z\n0.5,0.5,0.5\n9,9,9\n").unwrap();
    let (ok, out, err) = ihos(&[
        "probe",
        &data("small-ascii.vtu"),
        "--points",
        &csv.display().to_string(),
    ]);
    std::fs::remove_file(&csv).unwrap();
    assert!(ok, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines[0], "x,y,z,cell,value");
    assert_eq!(lines[1], "0.5,0.5,0.5,0,3.25"); // x + 2y + 3z + xy
    assert_eq!(lines[2], "9.0,9.0,9.0,,");
}

#[test]
fn convert_writes_a_file_that_reads_back() {
    let out = std::env::temp_dir().join(format!("ihos-convert-{}.vtu", std::process::id()));
    let out_s = out.display().to_string();
    let (ok, _, err) = ihos(&[
        "convert",
        &data("mfem-tgv-hex-p4.mesh"),
        "--gf",
        &data("mfem-tgv-hex-p4-rho.gf"),
        "-o",
        &out_s,
    ]);
    assert!(ok, "{err}");
    let (ok, info, err) = ihos(&["info", &out_s]);
    std::fs::remove_file(&out).unwrap();
    assert!(ok, "{err}");
    assert!(
        info.contains("cells: 512 (512 hexahedron of degree 4)"),
        "{info}"
    );
}

#[test]
fn bad_input_gets_one_line_naming_the_file() {
    for (args, want) in [
        (
            vec!["info".to_owned(), data("malformed/truncated-xml.vtu")],
            "truncated-xml.vtu: byte 516: file ends inside <DataArray>",
        ),
        (
            vec!["info".to_owned(), "missing.vtu".to_owned()],
            "missing.vtu: No such file",
        ),
        (
            vec!["info".to_owned(), data("small.mesh")],
            "an MFEM mesh needs its field: a GridFunction file (.gf)",
        ),
        (
            vec!["info".to_owned(), "--builtin".to_owned(), "cube".to_owned()],
            "unknown built-in dataset \"cube\"",
        ),
    ] {
        let (ok, out, err) = ihos(&args.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(!ok && out.is_empty(), "{args:?}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.starts_with("error: ") && err.contains(want), "{err}");
    }
}

#[test]
fn render_with_no_arguments_writes_a_picture() {
    let dir = std::env::temp_dir().join(format!("ihos-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // The README's main command, smaller: the built-in dg-flow at a mid-range isovalue.
    let out = Command::new(env!("CARGO_BIN_EXE_ihos"))
        .args(["render", "--size", "96x96"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // A healthy run says nothing that reads like a failure (no windowing-system noise from
    // adapter probing either).
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !stderr.lines().any(|l| l.contains("error")),
        "stderr of a healthy run: {stderr}"
    );
    let line = String::from_utf8(out.stdout).unwrap();
    for part in [
        "builtin:dg-flow: 133 cells,",
        " active at iso ",
        " seeds, ",
        " samples, ",
        "phase 1 ",
        ", phase 2 ",
        "backend ",
    ] {
        assert!(line.contains(part), "{part:?} missing from: {line}");
    }
    // Only what phase 2 draws: the seeds near the surface projected, and of their samples
    // the quads drawn thinned.
    let count = |key: &str| -> usize {
        let at = line
            .find(key)
            .unwrap_or_else(|| panic!("no {key:?}: {line}"));
        line[..at]
            .rsplit([' ', '('])
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    let (seeds, samples, quads) = (count(" seeds, "), count(" samples, "), count(" quads, "));
    assert!(3 * samples < seeds, "{samples} samples of {seeds} seeds");
    assert!(
        quads > 0 && quads < samples,
        "{quads} quads of {samples} samples"
    );
    let img = ihos_core::read_png(&dir.join("ihos.png")).unwrap();
    assert_eq!((img.width, img.height), (96, 96));
    let first = img.pixels[0];
    let differing = img.pixels.iter().filter(|p| **p != first).count();
    assert!(
        differing > 96 * 96 / 10,
        "only {differing} pixels differ from the background"
    );
    let distinct: std::collections::BTreeSet<[u8; 4]> = img.pixels.iter().copied().collect();
    assert!(
        distinct.len() > 50,
        "a shaded surface has many tones, got {}",
        distinct.len()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn render_reference_prints_metrics_and_writes_the_error_image() {
    let dir = std::env::temp_dir().join(format!("ihos-ref-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (png, err_png) = (dir.join("t.png"), dir.join("e.png"));
    let (ok, out, err) = ihos(&[
        "render",
        "--builtin",
        "tangle",
        "--iso",
        "0",
        "--size",
        "64x64",
        "--ns",
        "216",
        "-o",
        &png.display().to_string(),
        "--reference",
        "--error-image",
        &err_png.display().to_string(),
    ]);
    assert!(ok, "{err}");
    let metrics = out.lines().nth(1).unwrap();
    assert!(
        metrics.starts_with("against the exact reference")
            && metrics.contains("holes ")
            && metrics.contains("PSNR"),
        "{out}"
    );
    assert!(png.exists() && err_png.exists());
    std::fs::remove_dir_all(&dir).unwrap();
    let (ok, _, err) = ihos(&["render", "--builtin", "tangle", "--error-image", "x.png"]);
    assert!(
        !ok && err.contains("--error-image needs --reference"),
        "{err}"
    );
    let (ok, _, err) = ihos(&["render", "--builtin", "tangle", "--preset", "slow"]);
    assert!(!ok && err.contains("unknown preset \"slow\""), "{err}");
}

#[test]
fn render_ftle_reports_fewer_holes_for_more_fragments() {
    let dir = std::env::temp_dir().join(format!("ihos-ftle-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("f.png").display().to_string();
    // Holes (percent) and fragments of one run, read from what it prints.
    let run = |ftle: bool| -> (f64, u64) {
        let mut args = vec![
            "render",
            "--builtin",
            "tangle",
            "--iso",
            "0",
            "--size",
            "64x64",
            "--ns",
            "216",
            "--sq",
            "0.3",
            "--coverage",
            "fixed",
            "--backend",
            "cpu",
            "--reference",
            "-o",
            &png,
        ];
        if ftle {
            args.push("--ftle");
        }
        let (ok, out, err) = ihos(&args);
        assert!(ok, "{err}");
        let after = |key: &str| -> &str {
            let at = out.find(key).unwrap_or_else(|| panic!("no {key:?}: {out}"));
            out[..at].rsplit([' ', '(']).next().unwrap()
        };
        assert!(out.contains("per pixel hit"), "{out}");
        let holes = after("%, false hits").parse().unwrap();
        let fragments = after(" fragments").parse().unwrap();
        (holes, fragments)
    };
    let (without, with) = (run(false), run(true));
    assert!(with.0 < without.0, "holes {without:?} → {with:?} with FTLE");
    assert!(
        with.1 > without.1,
        "fragments {without:?} → {with:?} with FTLE"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn render_linear_cuts_the_active_cells_and_measures_against_the_reference() {
    let dir = std::env::temp_dir().join(format!("ihos-linear-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("l.png");
    let (ok, out, err) = ihos(&[
        "render",
        "--builtin",
        "tangle",
        "--iso",
        "0",
        "--size",
        "64x64",
        "--method",
        "linear",
        "--subdiv",
        "3",
        "-o",
        &png.display().to_string(),
        "--reference",
    ]);
    assert!(ok, "{err}");
    let first = out.lines().next().unwrap();
    // "N active …, method linear, 27·N sub-cells, T triangles, …"
    let active: usize = first
        .split(" active")
        .next()
        .and_then(|s| s.rsplit(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{first}"));
    assert!(
        first.contains(&format!("method linear, {} sub-cells", 27 * active)),
        "{first}"
    );
    assert!(out.lines().nth(1).unwrap().contains("holes "), "{out}");
    assert!(png.exists());
    std::fs::remove_dir_all(&dir).unwrap();
    for (args, says) in [
        (&["--subdiv", "0"][..], "subdiv 0: expected 1..=64"),
        (
            &["--backend", "gpu"][..],
            "the linearised baseline runs on the CPU only",
        ),
    ] {
        let mut all = vec!["render", "--builtin", "tangle", "--method", "linear"];
        all.extend_from_slice(args);
        let (ok, _, err) = ihos(&all);
        assert!(
            !ok && err.contains(says) && err.lines().count() == 1,
            "{err}"
        );
    }
}

#[test]
fn an_isovalue_outside_the_field_range_is_named_in_a_warning() {
    let dir = std::env::temp_dir().join(format!("ihos-out-of-range-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("t.png");
    let (ok, out, err) = ihos(&[
        "render",
        "--builtin",
        "tangle",
        "--iso",
        "0",
        "--iso",
        "1e9",
        "--size",
        "32x32",
        "--backend",
        "cpu",
        "-o",
        &png.display().to_string(),
    ]);
    assert!(ok, "{err}");
    let warnings: Vec<&str> = err.lines().filter(|l| l.starts_with("warning:")).collect();
    assert_eq!(warnings.len(), 1, "{err}");
    assert!(
        warnings[0].contains("isovalue 1000000000 lies outside the field's range")
            && warnings[0].contains("nodal values ["),
        "{err}"
    );
    assert!(out.contains("active at iso 0,1000000000"), "{out}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn render_rejects_a_bad_size() {
    let (ok, _, err) = ihos(&["render", "--builtin", "tangle", "--size", "12by4"]);
    assert!(
        !ok && err.contains("--size 12by4: expected WIDTHxHEIGHT"),
        "{err}"
    );
    for (args, want) in [
        (
            &["render", "--size", "9000x10"][..],
            "each side must be 1..=8192",
        ),
        (&["render", "--iso", "nan"][..], "isovalues must be finite"),
        (
            &["render", "--ns", "100000000"][..],
            "n_s = 100000000: expected 1..=10⁶ seeds per cell",
        ),
        (
            &["render", "--fov", "200"][..],
            "field of view 200°: expected degrees in (0, 180)",
        ),
        (
            &["render", "--eye", "1,2"][..],
            "expected three finite numbers",
        ),
        (
            &["render", "--method", "exact", "--backend", "gpu"][..],
            "the exact renderer runs on the CPU only",
        ),
    ] {
        let (ok, _, err) = ihos(args);
        assert!(!ok && err.contains(want), "{args:?}: {err}");
    }
}

#[test]
fn a_distant_eye_on_the_gpu_warns_about_f32_depth_and_a_near_one_does_not() {
    if crate::gpu_context().is_none() {
        return;
    }
    let render = |eye: &str, fov: &str| {
        ihos(&[
            "render",
            "--builtin",
            "tangle",
            "--iso",
            "0",
            "--size",
            "32x32",
            "--backend",
            "gpu",
            "--eye",
            eye,
            "--target",
            "0,0,0",
            "--fov",
            fov,
            "-o",
            std::env::temp_dir()
                .join(format!("ihos-far-{}.png", std::process::id()))
                .to_str()
                .unwrap(),
        ])
    };
    let (ok, _, err) = render("1e6,1e5,2e5", "0.001");
    assert!(ok, "{err}");
    assert!(
        err.contains("diameters from the data: the GPU measures depth in f32"),
        "{err}"
    );
    // The library names the setting; the command line adds its flag.
    assert!(
        err.contains("the CPU backend measures in f64) [flags: --backend cpu]"),
        "{err}"
    );
    let (ok, _, err) = render("8,-6,5", "40");
    assert!(ok, "{err}");
    assert!(!err.contains("warning"), "{err}");
}

#[test]
fn render_on_the_gpu_names_the_adapter_meets_the_reference_and_dumps_its_shaders() {
    let Some(ctx) = crate::gpu_context() else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("ihos-gpu-{}", std::process::id()));
    let shaders = dir.join("shaders");
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("t.png");
    let out = Command::new(env!("CARGO_BIN_EXE_ihos"))
        .args([
            "render",
            "--builtin",
            "tangle",
            "--iso",
            "0",
            "--size",
            "64x64",
        ])
        .args(["--backend", "gpu", "--depth", "exact", "--reference", "-o"])
        .arg(&png)
        .env("IHOS_SHADER_DUMP", &shaders)
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(out.status.success(), "{stderr}");
    let adapter = format!("backend gpu: {}", ctx.describe());
    assert!(
        stdout.contains(&adapter),
        "{adapter:?} missing from: {stdout}"
    );
    // Phase 1, thinning, phase 2 (exact depth), the draw-order pass and the mending's
    // refinements.
    assert!(stdout.contains("5 pipelines created"), "{stdout}");
    // The reference metrics: holes and false hits as percentages, both small.
    let metrics = stdout.lines().nth(1).unwrap();
    let percent = |what: &str| -> f64 {
        let rest = &metrics[metrics.find(what).unwrap() + what.len()..];
        rest[..rest.find('%').unwrap()].parse().unwrap()
    };
    assert!(
        percent("holes ") < 0.5 && percent("false hits ") < 0.5,
        "{metrics}"
    );
    assert!(png.exists());
    // tangle is one (family, degree): exactly its phase-1, exact-depth phase-2 and mending
    // pipelines, and the thinning and draw-order modules every dataset shares.
    for (file, entry) in [
        ("draw_order.wgsl", "fn draw_order("),
        ("thinning.wgsl", "fn thin_pair("),
    ] {
        let pass = std::fs::read_to_string(shaders.join(file)).unwrap();
        assert!(pass.contains(entry), "{pass}");
        std::fs::remove_file(shaders.join(file)).unwrap();
    }
    let mut names: Vec<String> = std::fs::read_dir(&shaders)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names.len(), 3, "{names:?}");
    let module = names[0].strip_suffix("-phase1_project.wgsl").unwrap();
    assert_eq!(names[1], format!("{module}-phase2_fragment_exact.wgsl"));
    assert_eq!(names[2], format!("{module}-phase2_mend.wgsl"));
    let degree: u32 = module.strip_prefix('q').unwrap().parse().unwrap();
    let source = ihos_gpu::module_source(
        ihos_poly::Family::Q,
        degree,
        ihos_poly::Basis::Monomial,
        None,
    )
    .unwrap();
    for n in &names {
        assert_eq!(std::fs::read_to_string(shaders.join(n)).unwrap(), source);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_sweep_of_curved_cells_reports_their_cost_against_their_affine_fits() {
    let dir = std::env::temp_dir().join(format!("ihos-sweep-curved-{}", std::process::id()));
    let (ok, _, err) = ihos(&[
        "sweep",
        &data("curved/shell-hex-g3.mesh"),
        "--gf",
        &data("curved/shell-hex-g3.gf"),
        "--iso",
        "2.5",
        "--size",
        "32x32",
        "--backend",
        "cpu",
        "--quick",
        "--reps",
        "1",
        "--out",
        &dir.display().to_string(),
    ]);
    assert!(ok, "{err}");
    let report = std::fs::read_to_string(dir.join("sweep.md")).unwrap();
    let line = report
        .lines()
        .find(|l| l.starts_with("Curved cells: iHOS (CPU, defaults) takes"))
        .unwrap_or_else(|| panic!("{report}"));
    assert!(err.contains(line), "{err}");
    // Two ratios, finite and positive (their size is a benchmark's, not a test's).
    let ratios: Vec<f64> = line
        .split('×')
        .filter_map(|s| s.rsplit(' ').next()?.parse().ok())
        .collect();
    assert_eq!(ratios.len(), 2, "{line}");
    assert!(ratios.iter().all(|r| r.is_finite() && *r > 0.0), "{line}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sweep_measures_every_method_and_writes_the_table_and_the_plot() {
    let dir = std::env::temp_dir().join(format!("ihos-sweep-{}", std::process::id()));
    let (ok, out, err) = ihos(&[
        "sweep",
        "--builtin",
        "tangle",
        "--iso",
        "0",
        "--size",
        "48x48",
        "--backend",
        "cpu",
        "--quick",
        "--out",
        &dir.display().to_string(),
    ]);
    assert!(ok, "{err}");
    assert!(
        out.contains("after a warm-up), the GPU rows left out (--backend cpu)"),
        "{out}"
    );
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for column in [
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
        "depth_median",
        "depth_p99",
        "depth_max",
        "normal_p99_deg",
        "pareto",
    ] {
        assert!(header.contains(&column), "{column} missing: {header:?}");
    }
    let col = |name: &str| header.iter().position(|c| *c == name).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    for method in ["ihos", "exact", "certified", "linear"] {
        assert!(
            rows.iter().any(|r| r[col("method")] == method),
            "{method}: {csv}"
        );
    }
    assert!(rows.iter().any(|r| r[col("ftle")] == "true"), "{csv}");
    for r in &rows {
        let t: f64 = r[col("time_s")].parse().unwrap();
        assert!(t > 0.0 && t.is_finite(), "{r:?}");
    }
    // Both seed counts are measured; fewer seeds cover less of the surface (a deterministic
    // CPU render, so this is a property, not a timing).
    let holes = |n_s: &str| -> f64 {
        rows.iter()
            .find(|r| {
                r[col("method")] == "ihos"
                    && r[col("n_s")] == n_s
                    && r[col("s_q")] == "1.5"
                    && r[col("depth")] == "quad"
                    && r[col("coverage")] == "adaptive"
                    && r[col("ftle")] == "false"
            })
            .unwrap_or_else(|| panic!("no n_s = {n_s} row: {csv}"))[col("holes_pct")]
        .parse()
        .unwrap()
    };
    assert!(holes("216") > holes("1000"), "{csv}");
    // The exact renderer is the reference, the certified method equals it: nothing wrong.
    for method in ["exact", "certified"] {
        let row = rows.iter().find(|r| r[col("method")] == method).unwrap();
        assert_eq!(row[col("wrong_pct")], "0.0000", "{method}");
    }
    let md = std::fs::read_to_string(dir.join("sweep.md")).unwrap();
    assert!(md.contains("★") && md.contains("| exact |"), "{md}");
    let plot = ihos_core::read_png(&dir.join("pareto.png")).unwrap();
    assert!(plot.width > 300 && plot.height > 200);
    std::fs::remove_dir_all(&dir).unwrap();
    let (ok, _, err) = ihos(&[
        "sweep",
        "--builtin",
        "tangle",
        "--iso",
        "1e6",
        "--quick",
        "--backend",
        "cpu",
    ]);
    assert!(
        !ok && err.contains("isovalue 1000000: outside the field's range"),
        "{err}"
    );
}

/// The shipped example scenes, each rendered small on the CPU backend with its plan.
#[test]
fn every_example_scene_renders_and_explains_its_plan() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenes");
    let tmp = std::env::temp_dir().join(format!("ihos-scenes-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let png = tmp.join(path.file_stem().unwrap()).with_extension("png");
        let (ok, out, err) = ihos(&[
            "render",
            "--scene",
            path.to_str().unwrap(),
            "--size",
            "96x64",
            "--backend",
            "cpu",
            "--explain",
            "-o",
            png.to_str().unwrap(),
        ]);
        assert!(ok, "{}: {err}", path.display());
        assert!(out.starts_with("render plan ("), "{out}");
        assert!(out.contains("passes run:\n  1. Phase1"), "{out}");
        assert!(out.contains("pixels hit"), "{out}");
        let img = ihos_core::read_png(&png).unwrap();
        assert_eq!((img.width, img.height), (96, 64));
        n += 1;
    }
    assert!(n >= 3, "{n} example scenes");
    std::fs::remove_dir_all(&tmp).unwrap();
}

/// Flags override the scene; a bad scene file or a scene asking for what no method draws is
/// one line naming the file, line and key.
#[test]
fn scene_files_are_overridden_by_flags_and_bad_ones_named_in_one_line() {
    let tmp = std::env::temp_dir().join(format!("ihos-scene-errors-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let write = |name: &str, text: &str| {
        let p = tmp.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_owned()
    };
    let good = write(
        "good.toml",
        "[data]\nbuiltin = \"tangle\"\n[image]\nsize = [40, 30]\n[[surface]]\niso = 0.0\ncolor = [1.0, 0.0, 0.0]\n",
    );
    let png = tmp.join("good.png");
    let (ok, out, err) = ihos(&[
        "render",
        "--scene",
        &good,
        "--size",
        "48x32",
        "--iso",
        "1.5",
        "--backend",
        "cpu",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("at iso 1.5") && out.contains("48x32"), "{out}");
    let img = ihos_core::read_png(&png).unwrap();
    assert_eq!((img.width, img.height), (48, 32));
    for (name, text, want) in [
        (
            "typo.toml",
            "[data]\nbuiltin = \"tangle\"\n[effects]\nshadow = true\n",
            ":4: unknown field `shadow`",
        ),
        (
            "range.toml",
            "[data]\nbuiltin = \"tangle\"\n[image]\nsize = [0, 10]\n",
            ":4:",
        ),
        (
            "glass.toml",
            "[data]\nbuiltin = \"tangle\"\n[[surface]]\niso = 0.0\nopacity = 0.5\n[method]\nname = \"certified\"\n",
            "translucent",
        ),
        (
            "field.toml",
            "[data]\nbuiltin = \"tangle\"\n[[surface]]\niso = 0.0\ncolor_by = \"p\"\n",
            "no field \"p\"",
        ),
    ] {
        let path = write(name, text);
        let (ok, _, err) = ihos(&[
            "render",
            "--scene",
            &path,
            "--backend",
            "cpu",
            "-o",
            png.to_str().unwrap(),
        ]);
        assert!(!ok, "{name}");
        let line = err.trim_end();
        assert!(
            !line.contains('\n') && line.contains(want),
            "{name}: {line}"
        );
        assert!(line.contains(name), "{name}: {line}");
    }
    std::fs::remove_dir_all(&tmp).unwrap();
}

/// A scene with a clip plane, a translucent surface and shadows on the GPU: the plan names the
/// clip pipelines and depth peeling, and the picture's surfaces cover what the CPU's cover, in
/// the CPU's colours.
#[test]
fn a_scene_on_the_gpu_matches_the_cpu() {
    let Some(_ctx) = crate::gpu_context() else {
        return;
    };
    let tmp = std::env::temp_dir().join(format!("ihos-scene-gpu-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let scene = tmp.join("s.toml");
    std::fs::write(
        &scene,
        "[data]\nbuiltin = \"dg-flow\"\n[image]\nsize = [96, 64]\nbackground = [1.0, 1.0, 1.0]\n[[surface]]\niso = 0.9\n[[surface]]\niso = 1.1\nopacity = 0.5\n[[clip]]\npoint = [1.0, 0.5, 0.5]\nnormal = [1.0, 0.0, 0.0]\n[[light]]\ndirection = [0.5, 0.5, -1.0]\n[effects]\nshadows = true\n",
    )
    .unwrap();
    let mut images = Vec::new();
    for backend in ["gpu", "cpu"] {
        let png = tmp.join(format!("{backend}.png"));
        let (ok, out, err) = ihos(&[
            "render",
            "--scene",
            scene.to_str().unwrap(),
            "--backend",
            backend,
            "--explain",
            "-o",
            png.to_str().unwrap(),
        ]);
        assert!(ok, "{backend}: {err}");
        if backend == "gpu" {
            assert!(out.contains("CLIPPED pipeline variants"), "{out}");
            assert!(out.contains("depth peeling"), "{out}");
        }
        assert!(out.contains("Shadow"), "{out}");
        images.push(ihos_core::read_png(&png).unwrap().pixels);
    }
    let white = |p: &[u8; 4]| *p == [255, 255, 255, 255];
    let differ = images[0]
        .iter()
        .zip(&images[1])
        .filter(|(a, b)| white(a) != white(b))
        .count();
    assert!(
        differ <= 96 * 64 / 100,
        "{differ} pixels covered by one backend only"
    );
    // Where both cover a pixel, the same colour: the same lights, shadows and compositing.
    let both: Vec<u8> = images[0]
        .iter()
        .zip(&images[1])
        .filter(|(a, b)| !white(a) && !white(b))
        .map(|(a, b)| (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap())
        .collect();
    let off = both.iter().filter(|&&d| d > 1).count();
    println!(
        "{} pixels covered by both, {off} differ by more than 1 level, at most {}",
        both.len(),
        both.iter().max().unwrap()
    );
    assert!(
        both.len() > 400 && off <= both.len() / 100,
        "{off} of {} pixels differ in colour by more than 1 level",
        both.len()
    );
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn frame_diff_says_same_frames_for_a_rerender_and_names_the_pixels_of_another() {
    let dir = std::env::temp_dir().join(format!("ihos-frame-diff-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = |name: &str| dir.join(name).display().to_string();
    let render = |iso: &str, out: &str| {
        let (ok, _, err) = ihos(&[
            "render",
            "--builtin",
            "tangle",
            "--iso",
            iso,
            "--size",
            "40x30",
            "--backend",
            "cpu",
            "-o",
            out,
        ]);
        assert!(ok, "{err}");
    };
    render("0", &png("a.png"));
    render("0", &png("b.png"));
    render("2", &png("c.png"));
    let (ok, out, err) = ihos(&["frame-diff", &png("a.png"), &png("b.png")]);
    assert!(ok && out.starts_with("same frames (40x30"), "{out}{err}");
    let (ok, _, err) = ihos(&["frame-diff", &png("a.png"), &png("c.png")]);
    assert!(
        !ok && err.contains("of 1200 pixels differ") && err.lines().count() == 1,
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn curved_cells_are_read_probed_and_drawn_on_both_backends() {
    let (mesh, gf) = (
        data("curved/shell-hex-g3.mesh"),
        data("curved/shell-hex-g3.gf"),
    );
    let (ok, out, err) = ihos(&["info", &mesh, "--gf", &gf]);
    assert!(ok, "{err}");
    assert!(
        out.contains("geometry: 4 of 4 cells curved (4 of order 3)"),
        "{out}"
    );
    // Probes without a cell column: each point located in the curved cells.
    let csv = std::env::temp_dir().join(format!("ihos-curved-{}.csv", std::process::id()));
    std::fs::write(&csv, "x,y,z\n1.2,0.9,0.5\n0.3,1.6,0.25\n").unwrap();
    let (ok, out, err) = ihos(&[
        "probe",
        &mesh,
        "--gf",
        &gf,
        "--points",
        csv.to_str().unwrap(),
    ]);
    std::fs::remove_file(&csv).unwrap();
    assert!(ok, "{err}");
    assert_eq!(out.lines().count(), 3, "{out}");
    for line in out.lines().skip(1) {
        let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let r2 = f[0] * f[0] + f[1] * f[1] + f[2] * f[2];
        assert!((f[4] - r2).abs() < 1e-10, "{line}: |x|² = {r2}");
    }
    // The GPU backend draws them too (its curved modules), as the exact renderer does.
    if crate::gpu_context().is_some() {
        let (ok, out, err) = ihos(&[
            "render",
            &mesh,
            "--gf",
            &gf,
            "--iso",
            "2.5",
            "--backend",
            "gpu",
            "--size",
            "48x48",
            "--reference",
            "-o",
            "/dev/null",
        ]);
        assert!(ok, "{err}");
        let percent = |what: &str| -> f64 {
            out.split(what)
                .nth(1)
                .and_then(|s| s.split('%').next())
                .and_then(|n| n.trim().parse().ok())
                .unwrap_or_else(|| panic!("{what}: {out}"))
        };
        assert!(out.contains("backend gpu"), "{out}");
        // The reference's metrics (the summary line names the holes the mending filled).
        assert!(
            percent("): holes ") <= 0.05 && percent("false hits ") <= 0.05,
            "{out}"
        );
    }
    // Their best affine fits, measured against the curved cells the file holds: the reference
    // is read again without the fits, so the metrics show the fits' error.
    let depth_median = |reference_line: &str| -> f64 {
        reference_line
            .split("depth error median ")
            .nth(1)
            .and_then(|s| s.split(' ').next())
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("{reference_line}"))
    };
    let mut medians = Vec::new();
    for fits in [false, true] {
        let mut args = vec![
            "render",
            &mesh,
            "--gf",
            &gf,
            "--iso",
            "2.5",
            "--size",
            "48x48",
            "--reference",
            "-o",
            "/dev/null",
        ];
        if fits {
            args.push("--allow-non-affine");
        }
        let (ok, out, err) = ihos(&args);
        assert!(ok, "{err}");
        let line = out
            .lines()
            .find(|l| l.starts_with("against the exact reference"))
            .unwrap_or_else(|| panic!("{out}"));
        medians.push(depth_median(line));
    }
    assert!(
        medians[0] < 1e-12 && medians[1] > 1e-3,
        "depth error median, curved and fitted: {medians:?}"
    );
    // Every method on the CPU draws them (auto keeps curved data there).
    let png = std::env::temp_dir().join(format!("ihos-curved-{}.png", std::process::id()));
    for method in ["ihos", "exact", "certified", "linear"] {
        let (ok, out, err) = ihos(&[
            "render",
            &mesh,
            "--gf",
            &gf,
            "--iso",
            "2.5",
            "--method",
            method,
            "--size",
            "64x64",
            "-o",
            png.to_str().unwrap(),
        ]);
        assert!(ok, "{method}: {err}");
        let hits: usize = out
            .split(" pixels hit")
            .next()
            .and_then(|s| s.rsplit(' ').next())
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("{out}"));
        assert!(hits > 100, "{method}: {out}");
    }
    std::fs::remove_file(&png).unwrap();
}

/// The device benchmark, as CI runs it so that it cannot rot: `scripts/bench-device.sh` on
/// lavapipe at 32², one repetition, over this build's binary, refining every fragment (the
/// walk costs lavapipe several times more: it is measured on one scene, below): the adapter
/// named, a row of the table's columns for every scene and depth test, positive times and
/// quads. And `ihos bench` with both ways on tangle at 16²: a row for each and depth test; a
/// quad size that cannot run refused in one line.
#[test]
fn the_device_benchmark_writes_a_row_per_scene_size_and_depth() {
    let Some(ctx) = crate::gpu_context() else {
        return;
    };
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let out = Command::new("bash")
        .arg(format!("{root}/scripts/bench-device.sh"))
        .arg("32x32")
        .env("IHOS_BIN", env!("CARGO_BIN_EXE_ihos"))
        .env("REPS", "1")
        .env("VISIBILITY", "every")
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(out.status.success(), "{stderr}");
    let lines: Vec<&str> = stdout.lines().collect();
    assert!(lines[0].contains(ctx.info.name.as_str()), "{stdout}");
    let cells = |l: &str| -> Vec<String> {
        l.trim_matches('|')
            .split('|')
            .map(|c| c.trim().to_owned())
            .collect()
    };
    let header = cells(lines[2]);
    assert_eq!(header[0], "data");
    let rows: Vec<Vec<String>> = lines[4..].iter().map(|l| cells(l)).collect();
    assert_eq!(rows.len(), 5 * 2, "{stdout}");
    // The fifth scene is the fourth's file with smaller quads (`ihos bench --sq`).
    assert_eq!(rows[8][0], "PyFR p4, s_q 0.75", "{stdout}");
    let secs = |c: &str| c.strip_suffix(" s").unwrap().parse::<f64>().unwrap();
    for row in &rows {
        assert_eq!(row.len(), header.len(), "{row:?}");
        let [p1, p2, change, orbit] = [4, 5, 6, 7].map(|k| secs(&row[k]));
        assert!(
            p1 > 0.0 && p2 > 0.0 && change > 0.0 && orbit > 0.0,
            "{row:?}"
        );
        assert!(row[8].parse::<u64>().unwrap() > 0, "{row:?}");
    }
    assert!(rows.iter().all(|r| r[3] == "every"), "{stdout}");
    let depths: Vec<&str> = rows.iter().map(|r| r[2].as_str()).collect();
    assert_eq!(
        depths.iter().filter(|d| **d == "quad").count(),
        5,
        "{depths:?}"
    );
    let (ok, stdout, stderr) = ihos(&[
        "bench",
        "--builtin",
        "tangle",
        "--sizes",
        "16x16",
        "--reps",
        "1",
        "--visibility",
        "every,walk:2",
    ]);
    assert!(ok, "{stderr}");
    let modes: Vec<String> = stdout
        .lines()
        .skip(2)
        .map(|l| cells(l)[3].clone())
        .collect();
    assert_eq!(modes, ["every", "walk:2", "every", "walk:2"], "{stdout}");
    let (ok, _, stderr) = ihos(&["bench", "--builtin", "tangle", "--sq", "0"]);
    assert!(!ok && stderr.contains("--sq: s_q = 0"), "{stderr}");
}
