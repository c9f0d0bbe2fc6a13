//! The straight-line programs of the evaluators: one fully unrolled nested Horner scheme per
//! (family, degree, entry point), shared by the WGSL and Rust back-ends so that both compute the
//! same operations in the same order.
//!
//! The nesting follows the coefficient order of `ihos-family`:
//! `f = Σ_k zᵏ (Σ_j yʲ (Σ_i cᵢⱼₖ xⁱ))`, innermost first. Row results (`a`, with its
//! `x`-derivative `ax`) feed a Horner scheme in `y` (`b`, `bx`, `by`), which feeds one in `z`
//! (`f`, `fx`, `fy`, `fz`). Derivatives use the Horner derivative recurrence `p' ← p'·x + p`,
//! so no integer constants appear. The builder tracks variables known to be zero and folds
//! `0·x + c` to `c` and `a·b + 0` to `a·b`.
//!
//! In the Chebyshev basis ([`Basis::Chebyshev`]) the same nesting runs Clenshaw's recurrence
//! at each level instead of Horner's: `bₘ = cₘ + 2u·bₘ₊₁ − bₘ₊₂`, `f = c₀ + u·b₁ − b₂`, with the
//! derivative from the differentiated recurrence carried at half scale
//! (`eₘ = bₘ₊₁ + 2u·eₘ₊₁ − eₘ₊₂`, `f′ = b₁ + 2(u·e₁ − e₂)`); the derivatives of the inner
//! levels are carried through the outer recurrences like values. The two previous terms of
//! each recurrence live in a pair of slots used alternately (even and odd `m`), so the
//! unrolled code has no copies.
//!
//! The directional derivative is the gradient dotted with `d` at the end. A dual-number form
//! (carrying `∂/∂t` through the `y` and `z` levels: fewer live variables) was measured first and
//! ran 1.3–1.6× slower than the gradient on the CPU for degrees 6 and 10 (in the evaluator
//! bench of then, now `cargo bench -p ihos-bench --bench eval`), and needs more operations per
//! row, so it was dropped.

use ihos_family::{Basis, Family};

/// An evaluator entry point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Entry {
    /// `f(p)`.
    Value,
    /// `(f(p), ∇f(p)·d)`: value and derivative along `d` (Newton along a ray).
    ValueDir,
    /// `(f(p), ∇f(p))`: value and gradient (shading, seed projection).
    ValueGrad,
}

impl Entry {
    /// All entry points.
    pub const ALL: [Entry; 3] = [Entry::Value, Entry::ValueDir, Entry::ValueGrad];

    /// The function name in both back-ends (WGSL prefixes it with `poly_`).
    pub fn name(self) -> &'static str {
        match self {
            Entry::Value => "value",
            Entry::ValueDir => "value_dir",
            Entry::ValueGrad => "value_grad",
        }
    }

    /// The variables the entry point returns, in order.
    pub fn outputs(self) -> &'static [Var] {
        match self {
            Entry::Value => &[Var::F],
            Entry::ValueDir => &[Var::F, Var::Ft],
            Entry::ValueGrad => &[Var::F, Var::Fx, Var::Fy, Var::Fz],
        }
    }
}

/// A scalar variable of a program.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Var {
    /// Point coordinates (inputs).
    X,
    /// Point coordinate `y`.
    Y,
    /// Point coordinate `z`.
    Z,
    /// Direction components (inputs of [`Entry::ValueDir`]).
    Dx,
    /// Direction component `y`.
    Dy,
    /// Direction component `z`.
    Dz,
    /// Row accumulator (Horner in `x`).
    A,
    /// `∂a/∂x`.
    Ax,
    /// Slab accumulator (Horner in `y`).
    B,
    /// `∂b/∂x`.
    Bx,
    /// `∂b/∂y`.
    By,
    /// Result accumulator (Horner in `z`).
    F,
    /// `∂f/∂x`.
    Fx,
    /// `∂f/∂y`.
    Fy,
    /// `∂f/∂z`.
    Fz,
    /// Derivative of `f` along `d`.
    Ft,
    /// Temporary.
    T,
    /// `2x` (Clenshaw).
    X2,
    /// `2y` (Clenshaw).
    Y2,
    /// `2z` (Clenshaw).
    Z2,
    /// Row recurrence slots (Clenshaw in `x`): even and odd terms.
    A0,
    /// Odd row slot.
    A1,
    /// Row derivative slots (half scale), even.
    Ae0,
    /// Odd row derivative slot.
    Ae1,
    /// Slab recurrence slots (Clenshaw in `y`), even.
    B0,
    /// Odd slab slot.
    B1,
    /// Slab slots of the carried `∂/∂x`, even.
    Bx0,
    /// Odd carried `∂/∂x` slab slot.
    Bx1,
    /// Slab derivative slots (half scale), even.
    Be0,
    /// Odd slab derivative slot.
    Be1,
    /// Result recurrence slots (Clenshaw in `z`), even.
    F0,
    /// Odd result slot.
    F1,
    /// Result slots of the carried `∂/∂x`, even.
    Fx0,
    /// Odd carried `∂/∂x` result slot.
    Fx1,
    /// Result slots of the carried `∂/∂y`, even.
    Fy0,
    /// Odd carried `∂/∂y` result slot.
    Fy1,
    /// Result derivative slots (half scale), even.
    Fe0,
    /// Odd result derivative slot.
    Fe1,
}

impl Var {
    /// The identifier in generated code.
    pub fn ident(self) -> &'static str {
        match self {
            Var::X => "x",
            Var::Y => "y",
            Var::Z => "z",
            Var::Dx => "dx",
            Var::Dy => "dy",
            Var::Dz => "dz",
            Var::A => "a",
            Var::Ax => "ax",
            Var::B => "b",
            Var::Bx => "bx",
            Var::By => "by",
            Var::F => "f",
            Var::Fx => "fx",
            Var::Fy => "fy",
            Var::Fz => "fz",
            Var::Ft => "ft",
            Var::T => "t",
            Var::X2 => "x2",
            Var::Y2 => "y2",
            Var::Z2 => "z2",
            Var::A0 => "a0",
            Var::A1 => "a1",
            Var::Ae0 => "ae0",
            Var::Ae1 => "ae1",
            Var::B0 => "b0",
            Var::B1 => "b1",
            Var::Bx0 => "bx0",
            Var::Bx1 => "bx1",
            Var::Be0 => "be0",
            Var::Be1 => "be1",
            Var::F0 => "f0",
            Var::F1 => "f1",
            Var::Fx0 => "fx0",
            Var::Fx1 => "fx1",
            Var::Fy0 => "fy0",
            Var::Fy1 => "fy1",
            Var::Fe0 => "fe0",
            Var::Fe1 => "fe1",
        }
    }
}

/// An operand: a variable or a coefficient at a constant offset from the cell's base.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Operand {
    /// A variable.
    Var(Var),
    /// The coefficient at this offset.
    Coeff(usize),
}

/// One straight-line operation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    /// `dst = src`.
    Copy(Var, Operand),
    /// `dst = a · b`.
    Mul(Var, Operand, Operand),
    /// `dst = a · b + c`.
    MulAdd(Var, Operand, Operand, Operand),
    /// `dst = a + b`.
    Add(Var, Operand, Operand),
    /// `dst = a − b`.
    Sub(Var, Operand, Operand),
    /// `dst = a · b − c`.
    MulSub(Var, Operand, Operand, Operand),
    /// `dst = a · b + (c − e)`.
    MulAddSub(Var, Operand, Operand, Operand, Operand),
}

impl Op {
    /// The variable the operation assigns.
    pub fn dst(self) -> Var {
        match self {
            Op::Copy(d, _)
            | Op::Mul(d, _, _)
            | Op::MulAdd(d, _, _, _)
            | Op::Add(d, _, _)
            | Op::Sub(d, _, _)
            | Op::MulSub(d, _, _, _)
            | Op::MulAddSub(d, _, _, _, _) => d,
        }
    }

    /// The operation's result in f64, its operands read by `get` (the tests' interpreter).
    #[cfg(test)]
    pub(crate) fn eval(self, get: impl Fn(Operand) -> f64) -> f64 {
        match self {
            Op::Copy(_, a) => get(a),
            Op::Mul(_, a, b) => get(a) * get(b),
            Op::MulAdd(_, a, b, c) => get(a) * get(b) + get(c),
            Op::Add(_, a, b) => get(a) + get(b),
            Op::Sub(_, a, b) => get(a) - get(b),
            Op::MulSub(_, a, b, c) => get(a) * get(b) - get(c),
            Op::MulAddSub(_, a, b, c, e) => get(a) * get(b) + (get(c) - get(e)),
        }
    }

    /// The operands the operation reads.
    pub fn operands(self) -> Vec<Operand> {
        match self {
            Op::Copy(_, a) => vec![a],
            Op::Mul(_, a, b) | Op::Add(_, a, b) | Op::Sub(_, a, b) => vec![a, b],
            Op::MulAdd(_, a, b, c) | Op::MulSub(_, a, b, c) => vec![a, b, c],
            Op::MulAddSub(_, a, b, c, e) => vec![a, b, c, e],
        }
    }
}

/// A complete evaluator program.
#[derive(Clone, Debug)]
pub struct Program {
    /// The family.
    pub family: Family,
    /// The degree.
    pub degree: u32,
    /// The entry point.
    pub entry: Entry,
    /// The basis the coefficients are in.
    pub basis: Basis,
    /// The operations, in order.
    pub ops: Vec<Op>,
}

impl Program {
    /// How many times each assigned variable is written, sorted by variable.
    pub fn assignments(&self) -> Vec<(Var, usize)> {
        let mut out: Vec<(Var, usize)> = Vec::new();
        for op in &self.ops {
            match out.iter_mut().find(|(v, _)| *v == op.dst()) {
                Some((_, n)) => *n += 1,
                None => out.push((op.dst(), 1)),
            }
        }
        out.sort();
        out
    }
}

/// Builds programs while tracking which variables are known to be zero.
struct Builder {
    ops: Vec<Op>,
    zero: Vec<Var>,
}

impl Builder {
    fn is_zero(&self, o: Operand) -> bool {
        matches!(o, Operand::Var(v) if self.zero.contains(&v))
    }

    fn set_zero(&mut self, v: Var) {
        if !self.zero.contains(&v) {
            self.zero.push(v);
        }
    }

    fn assigned(&mut self, v: Var) {
        self.zero.retain(|&z| z != v);
    }

    /// `dst = src`.
    fn copy(&mut self, dst: Var, src: Operand) {
        if self.is_zero(src) {
            self.set_zero(dst);
        } else if src != Operand::Var(dst) {
            self.ops.push(Op::Copy(dst, src));
            self.assigned(dst);
        }
    }

    /// `dst = a · b`, folding known zeros.
    fn mul(&mut self, dst: Var, a: Operand, b: Operand) {
        if self.is_zero(a) || self.is_zero(b) {
            self.set_zero(dst);
        } else {
            self.ops.push(Op::Mul(dst, a, b));
            self.assigned(dst);
        }
    }

    /// `dst = a · b + c`, folding known zeros.
    fn mul_add(&mut self, dst: Var, a: Operand, b: Operand, c: Operand) {
        if self.is_zero(a) || self.is_zero(b) {
            self.copy(dst, c);
        } else if self.is_zero(c) {
            self.mul(dst, a, b);
        } else {
            self.ops.push(Op::MulAdd(dst, a, b, c));
            self.assigned(dst);
        }
    }

    /// `dst = a + b`, folding known zeros.
    fn add(&mut self, dst: Var, a: Operand, b: Operand) {
        if self.is_zero(a) {
            self.copy(dst, b);
        } else if self.is_zero(b) {
            self.copy(dst, a);
        } else {
            self.ops.push(Op::Add(dst, a, b));
            self.assigned(dst);
        }
    }

    /// `dst = a · b − e`, folding known zeros.
    ///
    /// # Panics
    /// When the product is zero and `e` is not: a negation, which no Clenshaw step needs (a
    /// nonzero older term implies a nonzero newer one).
    fn mul_sub(&mut self, dst: Var, a: Operand, b: Operand, e: Operand) {
        let product = !(self.is_zero(a) || self.is_zero(b));
        match (product, self.is_zero(e)) {
            (_, true) => self.mul(dst, a, b),
            (false, false) => unreachable!("a negation: no Clenshaw step subtracts from nothing"),
            (true, false) => {
                self.ops.push(Op::MulSub(dst, a, b, e));
                self.assigned(dst);
            }
        }
    }

    /// `dst = a · b + (c − e)`, folding known zeros into the shorter operations.
    fn mul_add_sub(&mut self, dst: Var, a: Operand, b: Operand, c: Operand, e: Operand) {
        let product = !(self.is_zero(a) || self.is_zero(b));
        if self.is_zero(e) {
            self.mul_add(dst, a, b, c);
        } else if self.is_zero(c) {
            self.mul_sub(dst, a, b, e);
        } else if product {
            self.ops.push(Op::MulAddSub(dst, a, b, c, e));
            self.assigned(dst);
        } else {
            self.ops.push(Op::Sub(dst, c, e));
            self.assigned(dst);
        }
    }

    /// Marks every slot of a recurrence zero (its start).
    fn reset(&mut self, slots: &[[Var; 2]]) {
        for pair in slots {
            for &v in pair {
                self.set_zero(v);
            }
        }
    }
}

/// One level of the nested Clenshaw scheme: the recurrence in one coordinate over the results
/// of the level inside it.
struct Level {
    /// The coordinate.
    u: Var,
    /// Twice the coordinate.
    u2: Var,
    /// The recurrence's value slots.
    value: [Var; 2],
    /// Slots of the inner levels' derivatives, carried through like values.
    carried: Vec<[Var; 2]>,
    /// Slots of this coordinate's derivative (half scale).
    own: [Var; 2],
}

impl Level {
    /// Every slot.
    fn slots(&self) -> Vec<[Var; 2]> {
        let mut s = vec![self.value, self.own];
        s.extend(&self.carried);
        s
    }

    /// Term `m ≥ 1` of the recurrence, with input `value` and the carried derivatives'
    /// inputs `carried` (in [`Level::carried`] order).
    fn step(&self, bld: &mut Builder, m: u32, value: Operand, carried: &[Operand], derivs: bool) {
        let (s, o) = ((m % 2) as usize, 1 - (m % 2) as usize);
        let u2 = v(self.u2);
        if derivs {
            let e = self.own;
            bld.mul_add_sub(e[s], u2, v(e[o]), v(self.value[o]), v(e[s]));
            for (slot, &input) in self.carried.iter().zip(carried) {
                bld.mul_add_sub(slot[s], u2, v(slot[o]), input, v(slot[s]));
            }
        }
        let b = self.value;
        bld.mul_add_sub(b[s], u2, v(b[o]), value, v(b[s]));
    }

    /// Term 0, the level's results: `out` from `value`, `carried_out` from `carried`, and
    /// `own_out`, this coordinate's derivative.
    #[expect(
        clippy::too_many_arguments,
        reason = "inputs and outputs of one recurrence end"
    )]
    fn finish(
        &self,
        bld: &mut Builder,
        value: Operand,
        out: Var,
        carried: &[Operand],
        carried_out: &[Var],
        own_out: Var,
        derivs: bool,
    ) {
        let u = v(self.u);
        if derivs {
            let e = self.own;
            bld.mul_sub(Var::T, u, v(e[1]), v(e[0]));
            bld.add(Var::T, v(Var::T), v(Var::T));
            bld.add(own_out, v(Var::T), v(self.value[1]));
            for ((slot, &input), &dst) in self.carried.iter().zip(carried).zip(carried_out) {
                bld.mul_add_sub(dst, u, v(slot[1]), input, v(slot[0]));
            }
        }
        let b = self.value;
        bld.mul_add_sub(out, u, v(b[1]), value, v(b[0]));
    }
}

/// The operations of `ops` that contribute to `outputs` (straight-line liveness, backwards).
fn live_ops(ops: Vec<Op>, outputs: &[Var]) -> Vec<Op> {
    let mut live: Vec<Var> = outputs.to_vec();
    let mut kept = Vec::with_capacity(ops.len());
    for op in ops.into_iter().rev() {
        let d = op.dst();
        if !live.contains(&d) {
            continue;
        }
        live.retain(|&x| x != d);
        for o in op.operands() {
            if let Operand::Var(x) = o {
                if !live.contains(&x) {
                    live.push(x);
                }
            }
        }
        kept.push(op);
    }
    kept.reverse();
    kept
}

fn v(var: Var) -> Operand {
    Operand::Var(var)
}

/// The coefficient operand of `xⁱyʲzᵏ`.
fn coeff(family: Family, n: u32, ijk: [u32; 3]) -> Operand {
    Operand::Coeff(ihos_family::index(family, n, ijk).expect("exponent in family"))
}

/// Nested Horner (monomial basis): leaves `f` and, with `derivs`, `fx`, `fy`, `fz`.
fn horner(bld: &mut Builder, family: Family, n: u32, derivs: bool) {
    let coeff = |i, j, k| coeff(family, n, [i, j, k]);
    for k in (0..=n).rev() {
        let j_max = family.j_max(n, k);
        for j in (0..=j_max).rev() {
            // Row: a = Σ_i c_ijk xⁱ and ax = ∂a/∂x.
            let i_max = family.i_max(n, j, k);
            bld.copy(Var::A, coeff(i_max, j, k));
            if derivs {
                bld.set_zero(Var::Ax);
            }
            for i in (0..i_max).rev() {
                if derivs {
                    bld.mul_add(Var::Ax, v(Var::Ax), v(Var::X), v(Var::A));
                }
                bld.mul_add(Var::A, v(Var::A), v(Var::X), coeff(i, j, k));
            }
            // Slab: fold the row into b (Horner in y).
            let first = j == j_max;
            if first {
                bld.set_zero(Var::B);
                bld.set_zero(Var::Bx);
                bld.set_zero(Var::By);
            }
            if derivs {
                bld.mul_add(Var::By, v(Var::By), v(Var::Y), v(Var::B));
                bld.mul_add(Var::Bx, v(Var::Bx), v(Var::Y), v(Var::Ax));
            }
            bld.mul_add(Var::B, v(Var::B), v(Var::Y), v(Var::A));
        }
        // Result: fold the slab into f (Horner in z).
        if k == n {
            bld.set_zero(Var::F);
            bld.set_zero(Var::Fx);
            bld.set_zero(Var::Fy);
            bld.set_zero(Var::Fz);
        }
        if derivs {
            bld.mul_add(Var::Fz, v(Var::Fz), v(Var::Z), v(Var::F));
            bld.mul_add(Var::Fx, v(Var::Fx), v(Var::Z), v(Var::Bx));
            bld.mul_add(Var::Fy, v(Var::Fy), v(Var::Z), v(Var::By));
        }
        bld.mul_add(Var::F, v(Var::F), v(Var::Z), v(Var::B));
    }
}

/// Nested Clenshaw (Chebyshev basis): leaves `f` and, with `derivs`, `fx`, `fy`, `fz`.
fn clenshaw(bld: &mut Builder, family: Family, n: u32, derivs: bool) {
    let coeff = |i, j, k| coeff(family, n, [i, j, k]);
    let row = Level {
        u: Var::X,
        u2: Var::X2,
        value: [Var::A0, Var::A1],
        carried: Vec::new(),
        own: [Var::Ae0, Var::Ae1],
    };
    let slab = Level {
        u: Var::Y,
        u2: Var::Y2,
        value: [Var::B0, Var::B1],
        carried: vec![[Var::Bx0, Var::Bx1]],
        own: [Var::Be0, Var::Be1],
    };
    let result = Level {
        u: Var::Z,
        u2: Var::Z2,
        value: [Var::F0, Var::F1],
        carried: vec![[Var::Fx0, Var::Fx1], [Var::Fy0, Var::Fy1]],
        own: [Var::Fe0, Var::Fe1],
    };
    for (u, u2) in [(Var::X, Var::X2), (Var::Y, Var::Y2), (Var::Z, Var::Z2)] {
        bld.add(u2, v(u), v(u));
    }
    bld.reset(&result.slots());
    for k in (0..=n).rev() {
        bld.reset(&slab.slots());
        for j in (0..=family.j_max(n, k)).rev() {
            // Row: a = Σ_i c_ijk Tᵢ(x) and ax = ∂a/∂x.
            bld.reset(&row.slots());
            for i in (1..=family.i_max(n, j, k)).rev() {
                row.step(bld, i, coeff(i, j, k), &[], derivs);
            }
            row.finish(bld, coeff(0, j, k), Var::A, &[], &[], Var::Ax, derivs);
            // Slab: the row is term j of the recurrence in y.
            let (a, ax) = (v(Var::A), v(Var::Ax));
            if j > 0 {
                slab.step(bld, j, a, &[ax], derivs);
            } else {
                slab.finish(bld, a, Var::B, &[ax], &[Var::Bx], Var::By, derivs);
            }
        }
        // Result: the slab is term k of the recurrence in z.
        let (b, bx, by) = (v(Var::B), v(Var::Bx), v(Var::By));
        if k > 0 {
            result.step(bld, k, b, &[bx, by], derivs);
        } else {
            result.finish(
                bld,
                b,
                Var::F,
                &[bx, by],
                &[Var::Fx, Var::Fy],
                Var::Fz,
                derivs,
            );
        }
    }
}

/// Builds the program of one (family, degree, entry point) in `basis`.
pub fn build(family: Family, degree: u32, entry: Entry, basis: Basis) -> Program {
    let n = degree;
    let derivs = entry != Entry::Value;
    let mut bld = Builder {
        ops: Vec::new(),
        zero: Vec::new(),
    };
    match basis {
        Basis::Monomial => horner(&mut bld, family, n, derivs),
        Basis::Chebyshev => clenshaw(&mut bld, family, n, derivs),
    }
    if entry == Entry::ValueDir {
        // ft = ∇f·d
        bld.mul(Var::T, v(Var::Fx), v(Var::Dx));
        bld.mul_add(Var::T, v(Var::Fy), v(Var::Dy), v(Var::T));
        bld.mul_add(Var::Ft, v(Var::Fz), v(Var::Dz), v(Var::T));
    }
    for out in entry.outputs() {
        assert!(
            !bld.zero.contains(out),
            "{family}{n} {}: output {} is identically zero",
            entry.name(),
            out.ident()
        );
    }
    Program {
        family,
        degree,
        entry,
        basis,
        ops: live_ops(bld.ops, entry.outputs()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs `prog` in f64 on coefficients `c`, point `p` and direction `d`.
    fn run(prog: &Program, c: &[f64], p: [f64; 3], d: [f64; 3]) -> Vec<f64> {
        let mut vars: std::collections::HashMap<&'static str, f64> = [
            ("x", p[0]),
            ("y", p[1]),
            ("z", p[2]),
            ("dx", d[0]),
            ("dy", d[1]),
            ("dz", d[2]),
        ]
        .into();
        let get = |vars: &std::collections::HashMap<&str, f64>, o: Operand| match o {
            Operand::Var(v) => *vars
                .get(v.ident())
                .unwrap_or_else(|| panic!("{} read before written", v.ident())),
            Operand::Coeff(k) => c[k],
        };
        for &op in &prog.ops {
            let r = op.eval(|o| get(&vars, o));
            vars.insert(op.dst().ident(), r);
        }
        prog.entry
            .outputs()
            .iter()
            .map(|&o| get(&vars, Operand::Var(o)))
            .collect()
    }

    /// `(φ₀(u)..φₙ(u), φ₀′(u)..φₙ′(u))` of the basis: powers or Chebyshev polynomials.
    fn basis_values(basis: Basis, n: u32, u: f64) -> (Vec<f64>, Vec<f64>) {
        let n = n as usize;
        let (mut f, mut df) = (vec![1.0], vec![0.0]);
        for m in 1..=n {
            let (next, dnext) = match (basis, m) {
                (Basis::Monomial, _) => (f[m - 1] * u, df[m - 1] * u + f[m - 1]),
                (Basis::Chebyshev, 1) => (u, 1.0),
                (Basis::Chebyshev, _) => (
                    2.0 * u * f[m - 1] - f[m - 2],
                    2.0 * f[m - 1] + 2.0 * u * df[m - 1] - df[m - 2],
                ),
            };
            f.push(next);
            df.push(dnext);
        }
        (f, df)
    }

    /// The naive sum `Σ c φᵢ(x)φⱼ(y)φₖ(z)` and its gradient.
    fn naive(family: Family, n: u32, basis: Basis, c: &[f64], p: [f64; 3]) -> [f64; 4] {
        let b = p.map(|u| basis_values(basis, n, u));
        let mut out = [0.0; 4];
        for (pos, [i, j, k]) in ihos_family::exponents(family, n).enumerate() {
            let [i, j, k] = [i, j, k].map(|e| e as usize);
            let (fx, fy, fz) = (&b[0], &b[1], &b[2]);
            out[0] += c[pos] * fx.0[i] * fy.0[j] * fz.0[k];
            out[1] += c[pos] * fx.1[i] * fy.0[j] * fz.0[k];
            out[2] += c[pos] * fx.0[i] * fy.1[j] * fz.0[k];
            out[3] += c[pos] * fx.0[i] * fy.0[j] * fz.1[k];
        }
        out
    }

    #[test]
    fn programs_compute_the_naive_sums_in_both_bases() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for (family, n) in ihos_family::all_family_degrees() {
            let c: Vec<f64> = (0..family.count(n)).map(|_| next()).collect();
            for basis in Basis::ALL {
                for _ in 0..3 {
                    let p = [next(), next(), next()];
                    let d = [next(), next(), next()];
                    let want = naive(family, n, basis, &c, p);
                    let scale: f64 = c.iter().map(|x| x.abs()).sum::<f64>() * 100.0;
                    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * scale;
                    for entry in Entry::ALL {
                        let got = run(&build(family, n, entry, basis), &c, p, d);
                        let expect: Vec<f64> = match entry {
                            Entry::Value => vec![want[0]],
                            Entry::ValueDir => {
                                vec![want[0], want[1] * d[0] + want[2] * d[1] + want[3] * d[2]]
                            }
                            Entry::ValueGrad => want.to_vec(),
                        };
                        for (g, e) in got.iter().zip(&expect) {
                            assert!(
                                close(*g, *e),
                                "{family}{n} {basis} {}: {got:?} vs {expect:?}",
                                entry.name()
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn clenshaw_costs_at_most_twice_horner_per_coefficient() {
        for (family, n) in ihos_family::all_family_degrees() {
            for entry in Entry::ALL {
                let h = build(family, n, entry, Basis::Monomial).ops.len();
                let c = build(family, n, entry, Basis::Chebyshev).ops.len();
                assert!(c <= 2 * h + 12, "{family}{n} {}: {c} vs {h}", entry.name());
            }
        }
    }
}
