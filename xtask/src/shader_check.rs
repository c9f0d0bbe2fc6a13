//! Parsing, validation and linting of WGSL modules with naga, shared by the generator and the
//! tests: nothing is written unless every module passes.

use naga::valid::{Capabilities, ValidationFlags, Validator};
use naga::{BinaryOperator, Block, Expression, Function, Literal, Module, Statement};

/// Parses and validates `source` with every validation flag, then lints its evaluators.
///
/// `name` names the module in the error, which carries naga's diagnostic.
pub fn check_module(name: &str, source: &str) -> Result<Module, String> {
    let module = validate_module(name, source)?;
    lint_evaluators(&module)
        .map_err(|errs| format!("{name}: evaluator lint\n  {}", errs.join("\n  ")))?;
    Ok(module)
}

/// Parses and validates `source` with every validation flag (a module without evaluators).
pub fn validate_module(name: &str, source: &str) -> Result<Module, String> {
    let module = naga::front::wgsl::parse_str(source).map_err(|e| {
        format!(
            "{name}: WGSL parse error\n{}",
            e.emit_to_string_with_path(source, name)
        )
    })?;
    Validator::new(ValidationFlags::all(), Capabilities::empty())
        .validate(&module)
        .map_err(|e| {
            format!(
                "{name}: naga validation error\n{}",
                e.emit_to_string_with_path(source, name)
            )
        })?;
    Ok(module)
}

/// Rejects loops, branches and dynamic indexing in every evaluator and row helper (functions
/// named `poly_*`, and a curved module's geometry evaluators `geom_*`).
///
/// The only indexing allowed is into the evaluators' own global buffer (`coeffs`, or
/// `geom_coeffs` for `geom_*`) at `base` or `base + K` for a constant `K`, where `base` is the
/// function's first argument (a row helper's `o`): the evaluators are the paper's fully
/// unrolled per-degree variants.
pub fn lint_evaluators(module: &Module) -> Result<(), Vec<String>> {
    let mut errs = Vec::new();
    let mut evaluators = 0;
    for (_, f) in module.functions.iter() {
        let Some(name) = f.name.as_deref() else {
            continue;
        };
        let buffer = if name.starts_with("poly_") {
            evaluators += 1;
            "coeffs"
        } else if name.starts_with("geom_") {
            "geom_coeffs"
        } else {
            continue;
        };
        lint_block(name, &f.body, &mut errs);
        lint_indexing(module, name, f, buffer, &mut errs);
    }
    if evaluators == 0 {
        errs.push("no evaluator functions (poly_*) found".to_owned());
    }
    if errs.is_empty() { Ok(()) } else { Err(errs) }
}

fn lint_block(name: &str, block: &Block, errs: &mut Vec<String>) {
    for stmt in block.iter() {
        match stmt {
            Statement::Loop { .. } => errs.push(format!("{name}: contains a loop")),
            Statement::If { .. } | Statement::Switch { .. } => {
                errs.push(format!("{name}: contains a branch"));
            }
            Statement::Block(inner) => lint_block(name, inner, errs),
            _ => {}
        }
    }
}

fn lint_indexing(module: &Module, name: &str, f: &Function, buffer: &str, errs: &mut Vec<String>) {
    let is_base = |h| matches!(f.expressions[h], Expression::FunctionArgument(0));
    let is_const = |h| matches!(f.expressions[h], Expression::Literal(Literal::U32(_)));
    for (_, expr) in f.expressions.iter() {
        let Expression::Access { base, index } = *expr else {
            continue;
        };
        let into_coeffs = match f.expressions[base] {
            Expression::GlobalVariable(g) => {
                module.global_variables[g].name.as_deref() == Some(buffer)
            }
            _ => false,
        };
        let constant_offset = match f.expressions[index] {
            Expression::FunctionArgument(0) => true,
            Expression::Binary {
                op: BinaryOperator::Add,
                left,
                right,
            } => is_base(left) && is_const(right),
            _ => false,
        };
        if !into_coeffs {
            errs.push(format!(
                "{name}: dynamic indexing into something other than `{buffer}`"
            ));
        } else if !constant_offset {
            errs.push(format!(
                "{name}: `{buffer}` indexed at other than `base + constant`"
            ));
        }
    }
}
