//! The Rust back-end: one module per (family, degree) with the three evaluators, generic over
//! `ihos_poly::Real`, built with `quote`, parsed with `syn` and pretty-printed.

use ihos_family::wgsl::all_pieces;
use ihos_family::{Basis, Family, all_family_degrees};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

use crate::program::{self, Entry, Op, Operand, Program, Var};

fn ident(v: Var) -> Ident {
    Ident::new(v.ident(), Span::call_site())
}

fn operand(o: Operand) -> TokenStream {
    match o {
        Operand::Var(v) => {
            let i = ident(v);
            quote!(#i)
        }
        Operand::Coeff(k) => {
            let k = Literal::usize_unsuffixed(k);
            quote!(c[#k])
        }
    }
}

fn function(prog: &Program) -> TokenStream {
    let counts = prog.assignments();
    let mut declared: Vec<Var> = Vec::new();
    let body = prog.ops.iter().map(|op| {
        let d = op.dst();
        let rhs = match *op {
            Op::Copy(_, a) => operand(a),
            Op::Mul(_, a, b) => {
                let (a, b) = (operand(a), operand(b));
                quote!(#a * #b)
            }
            Op::MulAdd(_, a, b, c) => {
                let (a, b, c) = (operand(a), operand(b), operand(c));
                quote!(#a * #b + #c)
            }
            Op::Add(_, a, b) => {
                let (a, b) = (operand(a), operand(b));
                quote!(#a + #b)
            }
            Op::Sub(_, a, b) => {
                let (a, b) = (operand(a), operand(b));
                quote!(#a - #b)
            }
            Op::MulSub(_, a, b, c) => {
                let (a, b, c) = (operand(a), operand(b), operand(c));
                quote!(#a * #b - #c)
            }
            Op::MulAddSub(_, a, b, c, e) => {
                let (a, b, c, e) = (operand(a), operand(b), operand(c), operand(e));
                quote!(#a * #b + (#c - #e))
            }
        };
        let di = ident(d);
        if declared.contains(&d) {
            quote!(#di = #rhs;)
        } else {
            declared.push(d);
            let writes = counts.iter().find(|(v, _)| *v == d).map_or(1, |c| c.1);
            if writes > 1 {
                quote!(let mut #di = #rhs;)
            } else {
                quote!(let #di = #rhs;)
            }
        }
    });
    let body: Vec<_> = body.collect();
    let name = Ident::new(prog.entry.name(), Span::call_site());
    let fam = prog.family.to_string();
    let n = prog.degree;
    let count = prog.family.count(n);
    let expect = format!("a {fam}({n}) polynomial has {count} coefficients");
    let (extra_param, ret, result, doc) = match prog.entry {
        Entry::Value => (
            quote!(),
            quote!(T),
            quote!(f),
            format!("The value of the {fam}({n}) polynomial with coefficients `c` at `p`."),
        ),
        Entry::ValueDir => (
            quote!(, d: [T; 3]),
            quote!((T, T)),
            quote!((f, ft)),
            format!(
                "The value of the {fam}({n}) polynomial at `p` and its derivative along `d` (`∇f(p)·d`)."
            ),
        ),
        Entry::ValueGrad => (
            quote!(),
            quote!((T, [T; 3])),
            quote!((f, [fx, fy, fz])),
            format!("The value and the gradient of the {fam}({n}) polynomial at `p`."),
        ),
    };
    let dir = if prog.entry == Entry::ValueDir {
        quote!(let [dx, dy, dz] = d;)
    } else {
        quote!()
    };
    let doc = [
        format!(" {doc}"),
        String::new(),
        " # Panics".to_owned(),
        format!(" When `c` holds fewer than {count} coefficients."),
    ];
    quote! {
        #(#[doc = #doc])*
        pub fn #name<T: Real>(c: &[T], p: [T; 3] #extra_param) -> #ret {
            let c: &[T; COUNT] = c.first_chunk().expect(#expect);
            let [x, y, z] = p;
            #dir
            #(#body)*
            #result
        }
    }
}

fn pretty(tokens: TokenStream, header: &str) -> String {
    let file: syn::File = syn::parse2(tokens).expect("generated Rust parses");
    format!("// {header}\n{}", prettyplease::unparse(&file))
}

/// The module of `(family, degree)`.
pub fn module(family: Family, degree: u32, header: &str) -> String {
    let count = family.count(degree);
    let moddoc = format!(
        " Evaluators of {family}({degree}): {count} coefficients, fully unrolled nested Horner."
    );
    let count = Literal::usize_unsuffixed(count);
    let fns = Entry::ALL.map(|e| function(&program::build(family, degree, e, Basis::Monomial)));
    pretty(
        quote! {
            #![doc = #moddoc]
            use crate::Real;
            /// The number of coefficients.
            pub const COUNT: usize = #count;
            #(#fns)*
        },
        header,
    )
}

/// The `mod.rs` that declares every module and maps `(family, degree)` to its evaluators.
pub fn registry(header: &str) -> String {
    let mods: Vec<Ident> = all_family_degrees()
        .map(|(f, n)| Ident::new(&f.module_name(n), Span::call_site()))
        .collect();
    let arms = all_family_degrees().zip(&mods).map(|((f, n), m)| {
        let fam = Ident::new(&f.to_string(), Span::call_site());
        let n = Literal::u32_unsuffixed(n);
        quote! {
            (Family::#fam, #n) => Evaluators {
                family: Family::#fam,
                degree: #n,
                count: #m::COUNT,
                value: #m::value::<T>,
                value_dir: #m::value_dir::<T>,
                value_grad: #m::value_grad::<T>,
            },
        }
    });
    pretty(
        quote! {
            //! The generated evaluators, one module per (family, degree).
            #(mod #mods;)*
            use crate::{Evaluators, Family, Real};
            /// The generated evaluators of `(family, degree)`, or `None` for an unsupported degree.
            pub fn evaluators<T: Real>(family: Family, degree: u32) -> Option<Evaluators<T>> {
                Some(match (family, degree) {
                    #(#arms)*
                    _ => return None,
                })
            }
        },
        header,
    )
}

/// The GPU shader registry: `(family, degree, basis)` → its evaluators, the shared constants
/// and the hand-written pieces, embedded; `ihos_gpu::module_source` composes them.
pub fn shader_registry(header: &str) -> String {
    let arms = all_family_degrees().flat_map(|(f, n)| {
        Basis::ALL.map(|basis| {
            let fam = Ident::new(&f.to_string(), Span::call_site());
            let b = Ident::new(&format!("{basis:?}"), Span::call_site());
            let path = format!(
                "../../../shaders/generated/{}.wgsl",
                basis.module_name(f, n)
            );
            let n = Literal::u32_unsuffixed(n);
            quote!((Family::#fam, #n, Basis::#b) => include_str!(#path),)
        })
    });
    let geometry = all_family_degrees().map(|(f, n)| {
        let fam = Ident::new(&f.to_string(), Span::call_site());
        let path = format!(
            "../../../shaders/generated/{}.wgsl",
            crate::codegen::geometry_module_name(f, n)
        );
        let n = Literal::u32_unsuffixed(n);
        quote!((Family::#fam, #n) => include_str!(#path),)
    });
    let names = all_pieces();
    let pieces = names.iter().map(|name| {
        let path = format!("../../../shaders/common/{name}");
        quote!((#name, include_str!(#path)),)
    });
    let count = Literal::usize_unsuffixed(names.len());
    pretty(
        quote! {
            //! The WGSL parts embedded in the binary: the generated evaluators, one file per
            //! (family, degree, basis), a curved cell's geometry evaluators, one file per
            //! (family, order), the shared constants, and the hand-written pieces of
            //! `shaders/common/` (`crate::module_source` composes them).
            use ihos_poly::{Basis, Family};
            /// The evaluators of `(family, degree)` in `basis`, or `None` for an unsupported
            /// degree.
            pub fn evaluators(family: Family, degree: u32, basis: Basis) -> Option<&'static str> {
                Some(match (family, degree, basis) {
                    #(#arms)*
                    _ => return None,
                })
            }
            /// The geometry evaluators of a curved `family` cell of geometry order `order`, or
            /// `None` for an unsupported order.
            pub fn geometry(family: Family, order: u32) -> Option<&'static str> {
                Some(match (family, order) {
                    #(#geometry)*
                    _ => return None,
                })
            }
            /// The constants shared with the CPU backend.
            pub const SHARED: &str = include_str!("../../../shaders/generated/shared.wgsl");
            /// Every hand-written piece of `shaders/common/`: (name, text).
            pub const PIECES: [(&str, &str); #count] = [#(#pieces)*];
        },
        header,
    )
}
