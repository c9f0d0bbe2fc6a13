//! The solvers' own files on the command line (PyFR's, Gmsh's): `info`, a render equal to the
//! render of PyFR's own export of the same solution, series, and the errors of a mesh without
//! its solution.

use crate::cli::{data, ihos};

#[test]
fn info_reports_the_run_and_a_solution_alone_finds_its_mesh() {
    let (ok, out, err) = ihos(&["info", &data("pyfr/dev-0.50.pyfrs")]);
    assert!(ok, "{err}");
    for want in [
        "PyFR: pyfr 3.1, system euler, order 2, t = 0.5, fields rho, rhou, rhov, rhow, E, u, v, w, p, velocity",
        "eles/hex: 27 of 27 elements, order 2, solution points gauss-legendre, geometry order 1",
        "cells: 27 (27 hexahedron of degree 2)",
    ] {
        assert!(out.contains(want), "{want}\n{out}");
    }
    let (ok, out, err) = ihos(&[
        "info",
        &data("pyfr/curved/annulus.pyfrm"),
        "--soln",
        &data("pyfr/curved/curved-0.02.pyfrs"),
        "--field",
        "p",
    ]);
    assert!(ok, "{err}");
    assert!(
        out.contains("field: p,") && out.contains("12 of 12 cells curved (12 of order 2)"),
        "{out}"
    );
}

#[test]
fn a_native_render_is_the_render_of_pyfrs_export() {
    let dir = std::env::temp_dir().join(format!("ihos-pyfr-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = |n: &str| dir.join(n).display().to_string();
    for (input, out) in [
        (
            vec![
                data("pyfr/box3.pyfrm"),
                "--soln".into(),
                data("pyfr/dev-0.50.pyfrs"),
            ],
            "native.png",
        ),
        (vec![data("pyfr/dev-0.50.vtu")], "export.png"),
    ] {
        let out = png(out);
        let mut args: Vec<&str> = vec!["render"];
        args.extend(input.iter().map(String::as_str));
        args.extend([
            "--iso",
            "1.0",
            "--size",
            "96x96",
            "--backend",
            "cpu",
            "-o",
            &out,
        ]);
        let (ok, _, err) = ihos(&args);
        assert!(ok, "{err}");
    }
    // The same polynomials in other local coordinates: at most rounding in a few pixels.
    let (same, out, err) = ihos(&["frame-diff", &png("native.png"), &png("export.png")]);
    std::fs::remove_dir_all(&dir).unwrap();
    if !same {
        let differ: usize = err.split(' ').nth(1).unwrap().parse().unwrap();
        assert!(
            differ <= 9 && err.contains("largest channel difference 1/255"),
            "{err}"
        );
    } else {
        assert!(out.starts_with("same frames"), "{out}");
    }
}

#[test]
fn a_mesh_needs_its_solution_and_a_solution_needs_a_mesh() {
    let (ok, _, err) = ihos(&["info", &data("pyfr/box3.pyfrm")]);
    assert!(!ok && err.lines().count() == 1, "{err}");
    assert!(
        err.contains("a PyFR mesh needs its solution") && err.contains("--soln FILE.pyfrs"),
        "{err}"
    );
    let (ok, _, err) = ihos(&[
        "info",
        &data("pyfr-tgv-hex-p4.vtu"),
        "--soln",
        &data("pyfr/dev-0.50.pyfrs"),
    ]);
    assert!(
        !ok && err.contains("goes with a PyFR mesh (.pyfrm)"),
        "{err}"
    );
    let (ok, _, err) = ihos(&[
        "info",
        &data("pyfr/tet/tet.pyfrm"),
        "--soln",
        &data("pyfr/dev-0.50.pyfrs"),
    ]);
    assert!(!ok && err.contains("a solution of another mesh"), "{err}");
}

#[test]
fn a_series_renders_one_picture_per_step_each_the_render_of_its_file() {
    let dir = std::env::temp_dir().join(format!("ihos-series-cli-{}", std::process::id()));
    let frames = dir.join("frames");
    let run = data("pyfr/hexseries");
    let common = ["--iso", "1.0", "--size", "64x64", "--backend", "cpu"];
    let pattern = format!("{run}/hex-*.pyfrs");
    // The steps from t = 0.1 on, into `frames`.
    let series = [
        "render",
        &pattern,
        "--time",
        "0.1:",
        "--out",
        frames.to_str().unwrap(),
    ];
    let mut args = series.to_vec();
    args.extend(common);
    let (ok, out, err) = ihos(&args);
    assert!(ok, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 3, "{out}");
    for (line, (i, t)) in lines.iter().zip([(1, "0.1"), (2, "0.2"), (3, "0.3")]) {
        assert!(line.starts_with(&format!("step {i}, t = {t}: ")), "{line}");
        assert!(
            line.contains(&format!("hex-0.{i}0.pyfrs: 27 cells")),
            "{line}"
        );
    }
    assert!(!frames.join("step-0000.png").exists());
    // Each step's picture is the render of its own file: the same camera (one mesh) and iso.
    let alone = dir.join("alone.png");
    let soln = format!("{run}/hex-0.20.pyfrs");
    let mut args = vec!["render", &soln, "-o", alone.to_str().unwrap()];
    args.extend(common);
    let (ok, _, err) = ihos(&args);
    assert!(ok, "{err}");
    let step = frames.join("step-0002.png");
    let (same, out, err) = ihos(&[
        "frame-diff",
        step.to_str().unwrap(),
        alone.to_str().unwrap(),
    ]);
    assert!(same && out.starts_with("same frames"), "{out}{err}");
    // And the steps differ: the flow moved.
    let other = frames.join("step-0003.png");
    let (same, _, _) = ihos(&[
        "frame-diff",
        step.to_str().unwrap(),
        other.to_str().unwrap(),
    ]);
    assert!(!same);
    // The time in the corner changes the corner only.
    let labelled = dir.join("labelled");
    let mut args = vec![
        "render",
        &pattern,
        "--time",
        "2",
        "--label-time",
        "--out",
        labelled.to_str().unwrap(),
    ];
    args.extend(common);
    let (ok, _, err) = ihos(&args);
    assert!(ok, "{err}");
    let (same, _, err) = ihos(&[
        "frame-diff",
        step.to_str().unwrap(),
        labelled.join("step-0002.png").to_str().unwrap(),
    ]);
    assert!(
        !same && err.contains("within x 8..") && err.contains(", y 8.."),
        "{err}"
    );
    // The steps as one animated PNG: three frames, the first the first step's picture.
    let apng = dir.join("run.png");
    let mut args = series.to_vec();
    args.extend(["--animation", apng.to_str().unwrap(), "--fps", "4"]);
    args.extend(common);
    let (ok, out, err) = ihos(&args);
    assert!(ok && out.contains("(3 frames, 4 per second)"), "{out}{err}");
    let bytes = std::fs::read(&apng).unwrap();
    let actl = bytes
        .windows(4)
        .position(|w| w == b"acTL")
        .expect("an animation chunk");
    assert_eq!(&bytes[actl + 4..actl + 8], &3u32.to_be_bytes(), "frames");
    let first = ihos_core::read_png(&apng).unwrap();
    let step1 = ihos_core::read_png(&frames.join("step-0001.png")).unwrap();
    assert_eq!(first.pixels, step1.pixels);
    let (ok, _, err) = ihos(&[
        "render",
        &pattern,
        "--time",
        "7",
        "--out",
        labelled.to_str().unwrap(),
    ]);
    assert!(
        !ok && err.contains("--time 7: no step 7 (4 steps, t = 0 … 0.3)"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_gmsh_file_reports_its_elements_and_view_and_renders_its_steps() {
    let file = data("gmsh/hex-o3.timeseries.msh");
    let (ok, out, err) = ihos(&["info", &file]);
    assert!(ok, "{err}");
    assert!(
        out.contains(
            "Gmsh: 8 Hexahedron of order 3; view \"hex-o3 timeseries\", step 0 of 3, t = 0"
        ),
        "{out}"
    );
    assert!(out.contains("series: 3 steps, t = 0 … 1.25"), "{out}");
    let dir = std::env::temp_dir().join(format!("ihos-gmsh-cli-{}", std::process::id()));
    let (ok, out, err) = ihos(&[
        "render",
        &file,
        "--time",
        "all",
        "--iso",
        "0.5",
        "--size",
        "48x48",
        "--backend",
        "cpu",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert_eq!(out.lines().count(), 3, "{out}");
    assert!(
        out.lines()
            .nth(2)
            .unwrap()
            .starts_with("step 2, t = 1.25: "),
        "{out}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
    let (ok, out, err) = ihos(&["info", &data("gmsh/hex-o3.nodedata.bin.msh")]);
    assert!(
        ok && out.contains("cells: 8 (8 hexahedron of degree 3)"),
        "{out}{err}"
    );
}
