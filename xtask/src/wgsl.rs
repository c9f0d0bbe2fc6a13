//! The WGSL back-end: evaluator functions and complete modules.
//!
//! Every evaluator reads coefficients as `coeffs[base + K]` with constant `K` from the global
//! storage buffer `coeffs` declared in `shaders/common/coefficients.wgsl`; [`crate::shader_check`]
//! enforces that, and the absence of loops and branches, on the parsed module.

use std::fmt::Write as _;

use ihos_family::{Basis, Family, constants};

use crate::program::{self, Entry, Op, Operand, Program};

/// The hand-written pieces every module contains, in order, relative to `shaders/common/`.
pub const COMMON_PIECES: [&str; 5] = [
    "coefficients.wgsl",
    "cells.wgsl",
    "eval_batch.wgsl",
    "phase1.wgsl",
    "phase2.wgsl",
];

/// The hand-written piece that is a module of its own (no evaluators): phase 2's draw order.
pub const DRAW_ORDER_PIECE: &str = "draw_order.wgsl";

/// Every hand-written piece the generator reads.
pub fn pieces() -> impl Iterator<Item = &'static str> {
    COMMON_PIECES.into_iter().chain([DRAW_ORDER_PIECE])
}

/// The constants shared with the CPU backend, as WGSL declarations under a heading.
fn shared_constants(s: &mut String) {
    s.push_str("\n// ---- shared with the CPU backend (ihos_family::constants) ----\n");
    for c in constants::SHARED {
        let _ = writeln!(s, "{}", constants::wgsl_declaration(c));
    }
}

/// The draw-order module: the shared constants and [`DRAW_ORDER_PIECE`], whose text is `piece`.
pub fn draw_order_module(piece: &str, header: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "// {header}");
    s.push_str("// Phase 2's draw order (one module for every family and degree).\n");
    shared_constants(&mut s);
    let _ = write!(
        s,
        "\n// ---- shaders/common/{DRAW_ORDER_PIECE} ----\n{piece}"
    );
    if !piece.ends_with('\n') {
        s.push('\n');
    }
    s
}

fn operand(o: Operand) -> String {
    match o {
        Operand::Var(v) => v.ident().to_owned(),
        Operand::Coeff(0) => "coeffs[base]".to_owned(),
        Operand::Coeff(k) => format!("coeffs[base + {k}u]"),
    }
}

/// The WGSL function of one program, named `poly_<entry>`.
pub fn function(prog: &Program) -> String {
    let (params, ret, result) = match prog.entry {
        Entry::Value => ("", "f32", "f".to_owned()),
        Entry::ValueDir => (", d: vec3<f32>", "vec2<f32>", "vec2<f32>(f, ft)".to_owned()),
        Entry::ValueGrad => ("", "vec4<f32>", "vec4<f32>(f, fx, fy, fz)".to_owned()),
    };
    let doc = match prog.entry {
        Entry::Value => "value f(p)",
        Entry::ValueDir => "(f(p), ∇f(p)·d): value and derivative along d",
        Entry::ValueGrad => "(f(p), ∂f/∂x, ∂f/∂y, ∂f/∂z): value and gradient",
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "// {}({}) {doc}, for the cell whose {} coefficients start at coeffs[base].",
        prog.family, prog.degree, prog.basis
    );
    let _ = writeln!(
        s,
        "fn poly_{}(base: u32, p: vec3<f32>{params}) -> {ret} {{",
        prog.entry.name()
    );
    s.push_str("    let x = p.x;\n    let y = p.y;\n    let z = p.z;\n");
    if prog.entry == Entry::ValueDir {
        s.push_str("    let dx = d.x;\n    let dy = d.y;\n    let dz = d.z;\n");
    }
    for (var, _) in prog.assignments() {
        let _ = writeln!(s, "    var {}: f32;", var.ident());
    }
    for op in &prog.ops {
        let line = match *op {
            Op::Copy(d, a) => format!("{} = {};", d.ident(), operand(a)),
            Op::Mul(d, a, b) => format!("{} = {} * {};", d.ident(), operand(a), operand(b)),
            Op::MulAdd(d, a, b, c) => format!(
                "{} = {} * {} + {};",
                d.ident(),
                operand(a),
                operand(b),
                operand(c)
            ),
            Op::Add(d, a, b) => format!("{} = {} + {};", d.ident(), operand(a), operand(b)),
            Op::Sub(d, a, b) => format!("{} = {} - {};", d.ident(), operand(a), operand(b)),
            Op::MulSub(d, a, b, c) => format!(
                "{} = {} * {} - {};",
                d.ident(),
                operand(a),
                operand(b),
                operand(c)
            ),
            Op::MulAddSub(d, a, b, c, e) => format!(
                "{} = {} * {} + ({} - {});",
                d.ident(),
                operand(a),
                operand(b),
                operand(c),
                operand(e)
            ),
        };
        let _ = writeln!(s, "    {line}");
    }
    let _ = writeln!(s, "    return {result};\n}}");
    s
}

/// The complete module of `(family, degree)` in `basis`: its own constants, the constants
/// shared with the CPU backend, the common pieces and the evaluators.
///
/// `common` yields the text of each of [`COMMON_PIECES`], in order.
pub fn module(
    family: Family,
    degree: u32,
    basis: Basis,
    common: &[(&str, &str)],
    header: &str,
) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "// {header}");
    let scheme = match basis {
        Basis::Monomial => String::new(),
        Basis::Chebyshev => " in the Chebyshev basis (nested Clenshaw)".to_owned(),
    };
    let _ = writeln!(
        s,
        "// Complete module for {family}({degree}){scheme}: {} coefficients per cell, order of ihos-family.\n",
        family.count(degree)
    );
    let _ = writeln!(s, "const POLY_FAMILY: u32 = {}u;", family.code());
    let _ = writeln!(s, "const POLY_DEGREE: u32 = {degree}u;");
    let _ = writeln!(s, "const POLY_BASIS: u32 = {}u;", basis.code());
    let _ = writeln!(s, "const POLY_COUNT: u32 = {}u;", family.count(degree));
    shared_constants(&mut s);
    for (name, text) in common {
        let _ = write!(s, "\n// ---- shaders/common/{name} ----\n{text}");
        if !text.ends_with('\n') {
            s.push('\n');
        }
    }
    s.push_str("\n// ---- generated evaluators ----\n");
    for entry in Entry::ALL {
        s.push('\n');
        s.push_str(&function(&program::build(family, degree, entry, basis)));
    }
    s
}
