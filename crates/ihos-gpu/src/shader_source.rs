//! The WGSL module of each pipeline, composed from the parts embedded in the binary (the
//! generated evaluators of its degree, the shared constants, the hand-written pieces of
//! `shaders/common/`) by the rule the generator validated every module with
//! ([`ihos_family::wgsl::compose`]).

use ihos_family::wgsl::{PassModule, compose, pieces};
use ihos_poly::{Basis, Family};

use crate::generated;

/// The complete WGSL module of `(family, degree)` with evaluators in `basis`, for affine
/// cells (`geometry` `None`) or curved ones of geometry order `geometry`; `None` for an
/// unsupported degree or order. `IHOS_SHADER_DUMP` writes this text beside each pipeline it
/// makes.
pub fn module_source(
    family: Family,
    degree: u32,
    basis: Basis,
    geometry: Option<u32>,
) -> Option<String> {
    let evaluators = generated::evaluators(family, degree, basis)?;
    let common = pieces(geometry.is_some()).map(|name| (name, piece(name)));
    Some(match geometry {
        None => compose(&[evaluators, generated::SHARED], &common),
        Some(order) => {
            let map = generated::geometry(family, order)?;
            compose(&[evaluators, map, generated::SHARED], &common)
        }
    })
}

/// The module of pass `m` (one for every family and degree).
pub(crate) fn pass_source(m: PassModule) -> String {
    let pieces: Vec<(&str, &str)> = m.pieces.iter().map(|&name| (name, piece(name))).collect();
    compose(&[generated::SHARED], &pieces)
}

/// The text of the hand-written piece `name` (one of [`ihos_family::wgsl::all_pieces`], which
/// the generated registry embeds every one of).
fn piece(name: &str) -> &'static str {
    generated::PIECES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
        .expect("the generated registry embeds every piece")
}
