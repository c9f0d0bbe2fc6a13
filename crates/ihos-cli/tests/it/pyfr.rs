//! PyFR's own files on the command line: `info`, a render equal to the render of PyFR's own
//! export of the same solution, and the errors of a mesh without its solution.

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
