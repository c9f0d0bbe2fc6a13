//! The WGSL back-end: the evaluator functions of each degree, and the shared constants.
//!
//! Every evaluator reads coefficients as `coeffs[base + K]` with constant `K` from the global
//! storage buffer `coeffs` declared in `shaders/common/coefficients.wgsl`; [`crate::shader_check`]
//! enforces that, and the absence of loops and branches, on the parsed module.

use std::fmt::Write as _;

use ihos_family::{Basis, Family, constants};

use crate::program::{self, Entry, Op, Operand, Program};

pub use ihos_family::wgsl::{COMMON_PIECES, DRAW_ORDER_PIECE};

/// Every hand-written piece the generator reads.
pub fn pieces() -> impl Iterator<Item = &'static str> {
    COMMON_PIECES.into_iter().chain([DRAW_ORDER_PIECE])
}

/// `shaders/generated/shared.wgsl`: the constants shared with the CPU backend, as WGSL
/// declarations; part of every module.
pub fn shared(header: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "// {header}");
    s.push_str("// The constants shared with the CPU backend (ihos_family::constants): part of every module.\n");
    for c in constants::SHARED {
        let _ = writeln!(s, "{}", constants::wgsl_declaration(c));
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

/// The evaluators of `(family, degree)` in `basis`, with their module's own constants: the
/// part of the module that depends on the degree. [`ihos_family::wgsl::compose`] makes the
/// module of it, [`shared`] and the [`COMMON_PIECES`].
pub fn evaluators(family: Family, degree: u32, basis: Basis, header: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "// {header}");
    let scheme = match basis {
        Basis::Monomial => String::new(),
        Basis::Chebyshev => " in the Chebyshev basis (nested Clenshaw)".to_owned(),
    };
    let _ = writeln!(
        s,
        "// The evaluators of {family}({degree}){scheme}: {} coefficients per cell, order of ihos-family.",
        family.count(degree)
    );
    s.push_str(
        "// Composed with shared.wgsl and shaders/common/ into a module when a pipeline is created (ihos_gpu::module_source).\n\n",
    );
    let _ = writeln!(s, "const POLY_FAMILY: u32 = {}u;", family.code());
    let _ = writeln!(s, "const POLY_DEGREE: u32 = {degree}u;");
    let _ = writeln!(s, "const POLY_BASIS: u32 = {}u;", basis.code());
    let _ = writeln!(s, "const POLY_COUNT: u32 = {}u;", family.count(degree));
    s.push_str("\n// ---- generated evaluators ----\n");
    for entry in Entry::ALL {
        s.push('\n');
        s.push_str(&function(&program::build(family, degree, entry, basis)));
    }
    s
}
