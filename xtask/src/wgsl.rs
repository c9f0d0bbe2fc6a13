//! The WGSL back-end: the evaluator functions of each degree, and the shared constants.
//!
//! Every field evaluator reads coefficients as `coeffs[base + K]` with constant `K` from the
//! global storage buffer `coeffs` declared in `shaders/common/coefficients.wgsl`, its rows
//! through helpers ([`crate::rows`]) that read `coeffs[o + K]`; a curved cell's geometry
//! evaluators (`geom_*`, [`geometry_evaluators`]) read `geom_coeffs` of
//! `shaders/common/geometry_curved.wgsl` the same way. [`crate::shader_check`] enforces that,
//! and the absence of loops and branches, on the parsed module.

use std::fmt::Write as _;

use ihos_family::{Basis, Family, constants};

use crate::program::{self, Entry, Op, Operand, Program, Var};
use crate::rows::{self, Helper, Stmt};

pub use ihos_family::wgsl::{COMMON_PIECES, PASS_MODULES, all_pieces, pieces};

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

/// What one set of evaluators is called and reads: the field's (`poly_*` of `coeffs`) or a
/// curved cell's geometry (`geom_*` of `geom_coeffs`).
#[derive(Clone, Copy, Debug)]
struct Naming {
    /// The prefix of every function name.
    prefix: &'static str,
    /// The storage buffer the coefficients are read from.
    buffer: &'static str,
}

/// The field's evaluators.
const FIELD: Naming = Naming {
    prefix: "poly_",
    buffer: "coeffs",
};

/// A curved cell's geometry evaluators.
const GEOMETRY: Naming = Naming {
    prefix: "geom_",
    buffer: "geom_coeffs",
};

/// `o` in WGSL, coefficients read from `naming`'s buffer at `base` plus their offset.
fn operand(o: Operand, base: &str, naming: Naming) -> String {
    let buf = naming.buffer;
    match o {
        Operand::Var(v) => v.ident().to_owned(),
        Operand::Coeff(0) => format!("{buf}[{base}]"),
        Operand::Coeff(k) => format!("{buf}[{base} + {k}u]"),
    }
}

/// The WGSL statement of one operation.
fn statement(op: Op, base: &str, naming: Naming) -> String {
    let o = |x| operand(x, base, naming);
    match op {
        Op::Copy(d, a) => format!("{} = {};", d.ident(), o(a)),
        Op::Mul(d, a, b) => format!("{} = {} * {};", d.ident(), o(a), o(b)),
        Op::MulAdd(d, a, b, c) => format!("{} = {} * {} + {};", d.ident(), o(a), o(b), o(c)),
        Op::Add(d, a, b) => format!("{} = {} + {};", d.ident(), o(a), o(b)),
        Op::Sub(d, a, b) => format!("{} = {} - {};", d.ident(), o(a), o(b)),
        Op::MulSub(d, a, b, c) => format!("{} = {} * {} - {};", d.ident(), o(a), o(b), o(c)),
        Op::MulAddSub(d, a, b, c, e) => format!(
            "{} = {} * {} + ({} - {});",
            d.ident(),
            o(a),
            o(b),
            o(c),
            o(e)
        ),
    }
}

/// The WGSL type holding `n` results.
fn result_type(n: usize) -> String {
    match n {
        1 => "f32".to_owned(),
        n => format!("vec{n}<f32>"),
    }
}

/// `return` of `outputs`: the variable itself, or a vector of them.
fn return_statement(outputs: &[Var]) -> String {
    let names: Vec<&str> = outputs.iter().map(|v| v.ident()).collect();
    match names.as_slice() {
        [one] => format!("    return {one};\n}}\n"),
        many => format!(
            "    return {}({});\n}}\n",
            result_type(many.len()),
            many.join(", ")
        ),
    }
}

/// The declarations of the variables `assigned`, in [`Var`] order.
fn declarations(s: &mut String, mut assigned: Vec<Var>) {
    assigned.sort();
    assigned.dedup();
    for var in assigned {
        let _ = writeln!(s, "    var {}: f32;", var.ident());
    }
}

/// The WGSL function of one row helper.
fn helper_function(h: &Helper, naming: Naming) -> String {
    let mut s = String::new();
    let names: Vec<&str> = h.outputs.iter().map(|v| v.ident()).collect();
    let _ = writeln!(
        s,
        "// A row of {} coefficients from {}[o]: ({}).",
        h.len,
        naming.buffer,
        names.join(", ")
    );
    let params: String = h
        .inputs
        .iter()
        .map(|v| format!(", {}: f32", v.ident()))
        .collect();
    let _ = writeln!(
        s,
        "fn {}{}(o: u32{params}) -> {} {{",
        naming.prefix,
        h.name,
        result_type(h.outputs.len())
    );
    declarations(&mut s, h.ops.iter().map(|op| op.dst()).collect());
    for &op in &h.ops {
        let _ = writeln!(s, "    {}", statement(op, "o", naming));
    }
    s.push_str(&return_statement(&h.outputs));
    s
}

/// The WGSL function of one program, named `<prefix><entry>`, its rows calls of `helpers`.
fn function(prog: &Program, body: &[Stmt], helpers: &[Helper], naming: Naming) -> String {
    let outputs = prog.entry.outputs();
    let params = match prog.entry {
        Entry::ValueDir => ", d: vec3<f32>",
        Entry::Value | Entry::ValueGrad => "",
    };
    let doc = match prog.entry {
        Entry::Value => "value f(p)",
        Entry::ValueDir => "(f(p), ∇f(p)·d): value and derivative along d",
        Entry::ValueGrad => "(f(p), ∂f/∂x, ∂f/∂y, ∂f/∂z): value and gradient",
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "// {}({}) {doc}, for the cell whose {} coefficients start at {}[base].",
        prog.family, prog.degree, prog.basis, naming.buffer
    );
    let _ = writeln!(
        s,
        "fn {}{}(base: u32, p: vec3<f32>{params}) -> {} {{",
        naming.prefix,
        prog.entry.name(),
        result_type(outputs.len())
    );
    s.push_str("    let x = p.x;\n    let y = p.y;\n    let z = p.z;\n");
    if prog.entry == Entry::ValueDir {
        s.push_str("    let dx = d.x;\n    let dy = d.y;\n    let dz = d.z;\n");
    }
    let mut assigned = Vec::new();
    let mut vectors = Vec::new();
    for stmt in body {
        match *stmt {
            Stmt::Op(op) => assigned.push(op.dst()),
            Stmt::Call { helper, .. } => {
                let h = &helpers[helper];
                assigned.extend(&h.outputs);
                if h.outputs.len() > 1 {
                    vectors.push(h.outputs.len());
                }
            }
        }
    }
    declarations(&mut s, assigned);
    vectors.sort_unstable();
    vectors.dedup();
    for n in vectors {
        let _ = writeln!(s, "    var r{n}: {};", result_type(n));
    }
    for stmt in body {
        match *stmt {
            Stmt::Op(op) => {
                let _ = writeln!(s, "    {}", statement(op, "base", naming));
            }
            Stmt::Call { helper, offset } => {
                let h = &helpers[helper];
                let args: String = h
                    .inputs
                    .iter()
                    .map(|v| format!(", {}", v.ident()))
                    .collect();
                let at = match offset {
                    0 => "base".to_owned(),
                    k => format!("base + {k}u"),
                };
                let call = format!("{}{}({at}{args})", naming.prefix, h.name);
                if let [one] = h.outputs.as_slice() {
                    let _ = writeln!(s, "    {} = {call};", one.ident());
                } else {
                    let r = format!("r{}", h.outputs.len());
                    let parts: String = h
                        .outputs
                        .iter()
                        .zip(["x", "y", "z", "w"])
                        .map(|(v, c)| format!(" {} = {r}.{c};", v.ident()))
                        .collect();
                    let _ = writeln!(s, "    {r} = {call};{parts}");
                }
            }
        }
    }
    s.push_str(&return_statement(outputs));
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
    let programs: Vec<Program> = Entry::ALL
        .iter()
        .map(|&entry| program::build(family, degree, entry, basis))
        .collect();
    functions(&mut s, &programs, FIELD);
    s
}

/// The functions of `programs` (one module's entry points) and their row helpers.
fn functions(s: &mut String, programs: &[Program], naming: Naming) {
    let (helpers, bodies) = rows::factor(programs);
    for h in &helpers {
        s.push('\n');
        s.push_str(&helper_function(h, naming));
    }
    for (prog, body) in programs.iter().zip(&bodies) {
        s.push('\n');
        s.push_str(&function(prog, body, &helpers, naming));
    }
}

/// The geometry evaluators of a curved cell of `family` at geometry order `order`:
/// `geom_value_grad(base, p)`, one coordinate polynomial's value and gradient (monomial
/// coefficients, normalised world units), the three coordinates' blocks following each other
/// from the cell's base. Composed after a field module's evaluators into a curved module
/// ([`ihos_family::wgsl::CURVED_PIECES`]).
pub fn geometry_evaluators(family: Family, order: u32, header: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "// {header}");
    let _ = writeln!(
        s,
        "// The geometry evaluators of a curved {family}({order}) cell: three coordinate polynomials of {} coefficients each, order of ihos-family.",
        family.count(order)
    );
    s.push_str(
        "// Composed with a field module's evaluators into a curved module (ihos_gpu::module_source).\n\n",
    );
    let _ = writeln!(s, "const GEOM_ORDER: u32 = {order}u;");
    let _ = writeln!(s, "const GEOM_COUNT: u32 = {}u;", family.count(order));
    s.push_str("\n// ---- generated evaluators ----\n");
    let programs = [program::build(
        family,
        order,
        Entry::ValueGrad,
        Basis::Monomial,
    )];
    functions(&mut s, &programs, GEOMETRY);
    s
}
