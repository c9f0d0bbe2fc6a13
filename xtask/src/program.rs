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
//! The directional derivative is the gradient dotted with `d` at the end. A dual-number form
//! (carrying `∂/∂t` through the `y` and `z` levels: fewer live variables) was measured first and
//! ran 1.3–1.6× slower than the gradient on the CPU for degrees 6 and 10 (`cargo bench -p
//! ihos-poly`), and needs more operations per row, so it was dropped.

use ihos_family::Family;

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
}

impl Op {
    /// The variable the operation assigns.
    pub fn dst(self) -> Var {
        match self {
            Op::Copy(d, _) | Op::Mul(d, _, _) | Op::MulAdd(d, _, _, _) => d,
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
}

fn v(var: Var) -> Operand {
    Operand::Var(var)
}

/// Builds the program of one (family, degree, entry point).
pub fn build(family: Family, degree: u32, entry: Entry) -> Program {
    let n = degree;
    let coeff = |i, j, k| {
        Operand::Coeff(ihos_family::index(family, n, [i, j, k]).expect("exponent in family"))
    };
    let derivs = entry != Entry::Value;
    let mut bld = Builder {
        ops: Vec::new(),
        zero: Vec::new(),
    };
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
        ops: bld.ops,
    }
}
