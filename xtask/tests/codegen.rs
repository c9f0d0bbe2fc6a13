//! The generated files are up to date, every module validates, and the lint bites.

use ihos_family::wgsl::compose;
use xtask::codegen::{self, Output, Stale};
use xtask::{shader_check, wgsl};

/// The generator's outputs from the workspace's own pieces, made once for the tests that
/// read them (a generation takes seconds in the test build).
fn outputs() -> &'static [Output] {
    static OUTPUTS: std::sync::OnceLock<Vec<Output>> = std::sync::OnceLock::new();
    OUTPUTS
        .get_or_init(|| codegen::generate(&codegen::workspace_root()).expect("generation succeeds"))
}

#[test]
fn generated_files_are_up_to_date() {
    let root = codegen::workspace_root();
    let outputs = outputs();
    let stale = codegen::stale_files(&root, outputs);
    assert!(
        stale.is_empty(),
        "stale generated files, run `cargo xtask codegen`: {stale:?}"
    );
}

#[test]
fn every_generated_file_starts_with_the_header() {
    let outputs = outputs();
    // Per (family, degree): the monomial and Chebyshev WGSL evaluators, the curved geometry's
    // and the Rust module; the shared constants, the Rust registry and the GPU's.
    assert_eq!(outputs.len(), 4 * 30 + 3);
    for o in outputs {
        let first = o.contents.lines().next().unwrap();
        assert_eq!(
            first,
            format!("// {}", codegen::HEADER),
            "{}",
            o.path.display()
        );
    }
}

#[test]
fn committed_wgsl_modules_validate_with_naga() {
    // Each committed evaluator file, composed with the committed shared constants and the
    // common pieces as the GPU backend composes it, is a valid module with its evaluators; each
    // geometry file, so composed after the field's of its family and order with the curved
    // pieces, too.
    let root = codegen::workspace_root();
    let dir = root.join("shaders/generated");
    let read = |p: std::path::PathBuf| {
        std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
    };
    let shared = read(dir.join("shared.wgsl"));
    let pieces: Vec<(&str, String)> = wgsl::all_pieces()
        .into_iter()
        .map(|n| (n, read(root.join("shaders/common").join(n))))
        .collect();
    let piece = |name: &str| -> (&str, &str) {
        let (n, t) = pieces.iter().find(|(n, _)| *n == name).unwrap();
        (n, t.as_str())
    };
    let common: Vec<(&str, &str)> = wgsl::COMMON_PIECES.iter().map(|n| piece(n)).collect();
    let curved: Vec<(&str, &str)> = wgsl::pieces(true).iter().map(|n| piece(n)).collect();
    let has = |module: &naga::Module, f: &str| {
        module
            .functions
            .iter()
            .any(|(_, g)| g.name.as_deref() == Some(f))
    };
    let mut geometries = 0;
    for pass in wgsl::PASS_MODULES {
        let parts: Vec<(&str, &str)> = pass.pieces.iter().map(|n| piece(n)).collect();
        let m = shader_check::validate_module(pass.name, &compose(&[&shared], &parts))
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(
            m.entry_points.iter().any(|e| e.name == pass.entry),
            "{}",
            pass.name
        );
    }
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if name == "shared.wgsl" {
            continue;
        }
        let evaluators = read(path);
        assert!(
            !evaluators.contains("// ---- shaders/common/"),
            "{name}: the common pieces are composed, not committed"
        );
        if let Some(field) = name.strip_prefix("geom-") {
            let field = read(dir.join(field));
            let source = compose(&[&field, &evaluators, &shared], &curved);
            let module =
                shader_check::check_module(&name, &source).unwrap_or_else(|e| panic!("{e}"));
            assert!(has(&module, "geom_value_grad"), "{name}");
            geometries += 1;
            continue;
        }
        let source = compose(&[&evaluators, &shared], &common);
        let module = shader_check::check_module(&name, &source).unwrap_or_else(|e| panic!("{e}"));
        for f in ["poly_value", "poly_value_dir", "poly_value_grad"] {
            assert!(has(&module, f), "{name}: {f}");
        }
        count += 1;
    }
    assert_eq!(geometries, 30, "a geometry file per (family, order)");
    assert_eq!(
        count,
        2 * 30,
        "a monomial and a Chebyshev evaluator file per (family, degree)"
    );
}

const COMMON: &str = "@group(0) @binding(0) var<storage, read> coeffs: array<f32>;\n";

#[test]
fn lint_rejects_a_loop_in_an_evaluator() {
    let src = format!(
        "{COMMON}fn poly_value(base: u32, p: vec3<f32>) -> f32 {{
            var f = 0.0;
            for (var i = 0u; i < 4u; i++) {{ f = f * p.x + coeffs[base + 3u]; }}
            return f;
        }}"
    );
    let err = shader_check::check_module("looped.wgsl", &src).unwrap_err();
    assert!(
        err.contains("looped.wgsl") && err.contains("poly_value: contains a loop"),
        "{err}"
    );
}

#[test]
fn lint_rejects_dynamic_indexing_and_branches() {
    let src = format!(
        "{COMMON}fn poly_value(base: u32, p: vec3<f32>) -> f32 {{
            let k = u32(p.x * 4.0);
            if p.y > 0.0 {{ return 1.0; }}
            return coeffs[base + k];
        }}"
    );
    let err = shader_check::check_module("dynamic.wgsl", &src).unwrap_err();
    assert!(err.contains("contains a branch"), "{err}");
    assert!(
        err.contains("indexed at other than `base + constant`"),
        "{err}"
    );
}

#[test]
fn lint_accepts_constant_offsets() {
    let src = format!(
        "{COMMON}fn poly_value(base: u32, p: vec3<f32>) -> f32 {{
            return coeffs[base + 1u] * p.x + coeffs[base];
        }}"
    );
    shader_check::check_module("ok.wgsl", &src).unwrap();
}

#[test]
fn invalid_wgsl_reports_naga_diagnostic_with_module_name() {
    let err = shader_check::check_module("broken.wgsl", "fn poly_value( -> f32 {}").unwrap_err();
    assert!(err.starts_with("broken.wgsl: WGSL parse error"), "{err}");
    let err = shader_check::check_module(
        "typed.wgsl",
        "fn poly_value(base: u32) -> f32 { return base; }",
    )
    .unwrap_err();
    assert!(
        err.starts_with("typed.wgsl: naga validation error"),
        "{err}"
    );
}

#[test]
fn check_reports_a_changed_and_an_extra_file() {
    // The outputs written into an empty root: stale until written, then up to date.
    let tmp = std::env::temp_dir().join(format!("ihos-codegen-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    let outputs = outputs();
    assert_eq!(codegen::stale_files(&tmp, outputs).len(), outputs.len());
    codegen::write(&tmp, outputs).unwrap();
    assert!(codegen::stale_files(&tmp, outputs).is_empty());
    let q3 = tmp.join("shaders/generated/q3.wgsl");
    std::fs::write(&q3, "// edited by hand\n").unwrap();
    std::fs::write(tmp.join("shaders/generated/old.wgsl"), "").unwrap();
    let stale = codegen::stale_files(&tmp, outputs);
    assert_eq!(
        stale,
        vec![
            Stale::Differs("shaders/generated/q3.wgsl".into()),
            Stale::Extra("shaders/generated/old.wgsl".into())
        ]
    );
    std::fs::remove_dir_all(&tmp).unwrap();
}
