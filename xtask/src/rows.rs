//! A program's rows as calls: each innermost recurrence (the row in `x`, which reads only `x`,
//! `2x` and consecutive coefficients) becomes a call of a helper shared by every row of the
//! same shape, so a degree-`n` WGSL module holds about `n²` calls instead of `n³` operations.
//!
//! Nothing is recomputed or reordered: a helper holds exactly the row's operations, with its
//! coefficient offsets taken relative to the row's first coefficient, and the call hands back
//! the variables the rest of the program reads. GPU compilers inline such calls, so the code
//! that runs is the same straight line; only the text is shorter. The Rust back-end emits the
//! flat program.

use crate::program::{Op, Operand, Program, Var};

/// The variables a row writes: the row accumulators and the temporary of Clenshaw's end.
const ROW_VARS: [Var; 7] = [
    Var::A,
    Var::Ax,
    Var::A0,
    Var::A1,
    Var::Ae0,
    Var::Ae1,
    Var::T,
];

/// The inputs a row may read besides its coefficients and its own variables.
const ROW_INPUTS: [Var; 2] = [Var::X, Var::X2];

/// Runs shorter than this stay inline: a call would be no shorter.
const MIN_CALL_OPS: usize = 3;

/// A helper function: one row's operations.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Helper {
    /// The function name without its module's prefix (`row<L>`, `_d` when it also returns
    /// `∂a/∂x`; WGSL names it `poly_row<L>` or `geom_row<L>`).
    pub name: String,
    /// How many consecutive coefficients the row reads.
    pub len: usize,
    /// The inputs it reads (a subset of `x`, `2x`), in [`Var`] order: its parameters after
    /// the coefficient offset.
    pub inputs: Vec<Var>,
    /// The row's operations, coefficients relative to the first.
    pub ops: Vec<Op>,
    /// The variables it returns, in [`Var`] order.
    pub outputs: Vec<Var>,
}

/// One statement of a factored program.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Stmt {
    /// An operation, as in the flat program.
    Op(Op),
    /// A call of `helpers[helper]` on the coefficients from `offset`: its outputs are assigned
    /// to the variables of the same names.
    Call {
        /// Index into the helpers.
        helper: usize,
        /// The coefficient offset of the row's first coefficient.
        offset: usize,
    },
}

/// Factors the rows of `programs` (one module's entry points) into helpers shared by all of
/// them; returns the helpers and each program's statements.
pub fn factor(programs: &[Program]) -> (Vec<Helper>, Vec<Vec<Stmt>>) {
    let mut helpers: Vec<Helper> = Vec::new();
    let bodies = programs
        .iter()
        .map(|prog| factor_one(&prog.ops, &mut helpers))
        .collect();
    (helpers, bodies)
}

fn factor_one(ops: &[Op], helpers: &mut Vec<Helper>) -> Vec<Stmt> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < ops.len() {
        let start = i;
        let mut written: Vec<Var> = Vec::new();
        while i < ops.len() && is_row_op(ops[i], &written) {
            if !written.contains(&ops[i].dst()) {
                written.push(ops[i].dst());
            }
            i += 1;
        }
        if i - start < MIN_CALL_OPS {
            let end = i.max(start + 1);
            out.extend(ops[start..end].iter().map(|&op| Stmt::Op(op)));
            i = end;
            continue;
        }
        let run = &ops[start..i];
        let outputs = read_later(&written, &ops[i..]);
        let (offset, helper) = helper_of(run, outputs);
        let index = match helpers.iter().position(|h| *h == helper) {
            Some(k) => k,
            None => {
                helpers.push(helper);
                helpers.len() - 1
            }
        };
        out.push(Stmt::Call {
            helper: index,
            offset,
        });
    }
    out
}

/// Whether `op` belongs to a row whose variables written so far are `written`.
fn is_row_op(op: Op, written: &[Var]) -> bool {
    ROW_VARS.contains(&op.dst())
        && op.operands().into_iter().all(|o| match o {
            Operand::Coeff(_) => true,
            Operand::Var(v) => ROW_INPUTS.contains(&v) || written.contains(&v),
        })
}

/// The variables of `written` that `rest` reads before writing them, in [`Var`] order.
fn read_later(written: &[Var], rest: &[Op]) -> Vec<Var> {
    let mut pending: Vec<Var> = written.to_vec();
    let mut read = Vec::new();
    for op in rest {
        for o in op.operands() {
            if let Operand::Var(v) = o {
                if pending.contains(&v) {
                    pending.retain(|&p| p != v);
                    read.push(v);
                }
            }
        }
        pending.retain(|&p| p != op.dst());
    }
    read.sort();
    read
}

/// The helper computing `run` with `outputs`, and the offset of its first coefficient.
fn helper_of(run: &[Op], outputs: Vec<Var>) -> (usize, Helper) {
    let coeffs = || {
        run.iter()
            .flat_map(|op| op.operands())
            .filter_map(|o| match o {
                Operand::Coeff(k) => Some(k),
                Operand::Var(_) => None,
            })
    };
    let offset = coeffs().min().expect("a row reads coefficients");
    let len = coeffs().max().expect("a row reads coefficients") - offset + 1;
    let relative = |o: Operand| match o {
        Operand::Coeff(k) => Operand::Coeff(k - offset),
        var => var,
    };
    let ops: Vec<Op> = run
        .iter()
        .map(|&op| match op {
            Op::Copy(d, a) => Op::Copy(d, relative(a)),
            Op::Mul(d, a, b) => Op::Mul(d, relative(a), relative(b)),
            Op::MulAdd(d, a, b, c) => Op::MulAdd(d, relative(a), relative(b), relative(c)),
            Op::Add(d, a, b) => Op::Add(d, relative(a), relative(b)),
            Op::Sub(d, a, b) => Op::Sub(d, relative(a), relative(b)),
            Op::MulSub(d, a, b, c) => Op::MulSub(d, relative(a), relative(b), relative(c)),
            Op::MulAddSub(d, a, b, c, e) => {
                Op::MulAddSub(d, relative(a), relative(b), relative(c), relative(e))
            }
        })
        .collect();
    let mut inputs: Vec<Var> = ROW_INPUTS
        .into_iter()
        .filter(|v| {
            run.iter()
                .any(|op| op.operands().contains(&Operand::Var(*v)))
        })
        .collect();
    inputs.sort();
    let suffix = if outputs.contains(&Var::Ax) { "_d" } else { "" };
    let helper = Helper {
        name: format!("row{len}{suffix}"),
        len,
        inputs,
        ops,
        outputs,
    };
    (offset, helper)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::program::{Entry, build};
    use ihos_family::Basis;

    /// Runs `ops` in f64 with `vars`, coefficients `c[offset + k]`.
    fn exec(ops: &[Op], vars: &mut Vec<(Var, f64)>, c: &[f64], offset: usize) {
        let get = |vars: &Vec<(Var, f64)>, o: Operand| match o {
            Operand::Var(v) => {
                vars.iter()
                    .rev()
                    .find(|(w, _)| *w == v)
                    .unwrap_or_else(|| panic!("{} read before written", v.ident()))
                    .1
            }
            Operand::Coeff(k) => c[offset + k],
        };
        for &op in ops {
            let r = op.eval(|o| get(vars, o));
            vars.push((op.dst(), r));
        }
    }

    fn inputs(p: [f64; 3], d: [f64; 3]) -> Vec<(Var, f64)> {
        vec![
            (Var::X, p[0]),
            (Var::Y, p[1]),
            (Var::Z, p[2]),
            (Var::Dx, d[0]),
            (Var::Dy, d[1]),
            (Var::Dz, d[2]),
        ]
    }

    fn outputs(vars: &[(Var, f64)], entry: Entry) -> Vec<f64> {
        entry
            .outputs()
            .iter()
            .map(|o| vars.iter().rev().find(|(v, _)| v == o).expect("output").1)
            .collect()
    }

    /// Every factored program computes bit for bit what its flat program computes, with each
    /// call running in its own scope (only its inputs in, only its outputs out, as a WGSL
    /// function does), and the modules of degree ≥ 2 call helpers.
    #[test]
    fn factored_programs_compute_the_flat_programs_bit_for_bit() {
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for (family, n) in ihos_family::all_family_degrees() {
            let c: Vec<f64> = (0..family.count(n)).map(|_| next()).collect();
            for basis in Basis::ALL {
                let programs: Vec<Program> = Entry::ALL
                    .iter()
                    .map(|&e| build(family, n, e, basis))
                    .collect();
                let (helpers, bodies) = factor(&programs);
                assert!(
                    n < 2 || !helpers.is_empty(),
                    "{family}{n} {basis}: no helpers"
                );
                let p = [next(), next(), next()];
                let d = [next(), next(), next()];
                for (prog, body) in programs.iter().zip(&bodies) {
                    let mut flat = inputs(p, d);
                    exec(&prog.ops, &mut flat, &c, 0);
                    let mut vars = inputs(p, d);
                    for stmt in body {
                        match stmt {
                            Stmt::Op(op) => exec(&[*op], &mut vars, &c, 0),
                            Stmt::Call { helper, offset } => {
                                let h = &helpers[*helper];
                                let mut scope: Vec<(Var, f64)> = vars
                                    .iter()
                                    .filter(|(v, _)| h.inputs.contains(v))
                                    .copied()
                                    .collect();
                                exec(&h.ops, &mut scope, &c, *offset);
                                for o in &h.outputs {
                                    let value = scope.iter().rev().find(|(v, _)| v == o);
                                    vars.push((*o, value.expect("helper output").1));
                                }
                            }
                        }
                    }
                    let (want, got) = (outputs(&flat, prog.entry), outputs(&vars, prog.entry));
                    assert!(
                        want.iter()
                            .zip(&got)
                            .all(|(a, b)| a.to_bits() == b.to_bits()),
                        "{family}{n} {basis} {}: {got:?} vs {want:?}",
                        prog.entry.name()
                    );
                }
            }
        }
    }

    #[test]
    fn helpers_have_distinct_names() {
        for (family, n) in ihos_family::all_family_degrees() {
            for basis in Basis::ALL {
                let programs: Vec<Program> = Entry::ALL
                    .iter()
                    .map(|&e| build(family, n, e, basis))
                    .collect();
                let (helpers, _) = factor(&programs);
                for (i, h) in helpers.iter().enumerate() {
                    assert!(
                        helpers[..i].iter().all(|g| g.name != h.name),
                        "{family}{n} {basis}: two helpers named {}",
                        h.name
                    );
                }
            }
        }
    }
}
