//! ihos code generation, run as `cargo xtask codegen [--check]`.
//!
//! One straight-line program per (family, degree, entry point) ([`program`]) is emitted twice:
//! as WGSL functions inside complete per-degree modules ([`wgsl`], validated by
//! [`shader_check`] with naga before anything is written) and as Rust functions generic over
//! `ihos_poly::Real` ([`rust`]). [`codegen`] assembles, compares and writes the files.
//!
//! The generator depends only on `ihos-family`, which has no generated parts, so stale or
//! broken generated files never stop it from building.
#![deny(missing_docs)]

pub mod codegen;
pub mod program;
pub mod rows;
pub mod rust;
pub mod shader_check;
pub mod wgsl;
