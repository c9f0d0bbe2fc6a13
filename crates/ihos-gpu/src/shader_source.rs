//! The WGSL module of each pipeline, composed from the parts embedded in the binary (the
//! generated evaluators of its degree, the shared constants, the hand-written pieces of
//! `shaders/common/`) by the rule the generator validated every module with
//! ([`ihos_family::wgsl::compose`]).

use ihos_poly::{Basis, Family};

use crate::generated;

/// The complete WGSL module of `(family, degree)` with evaluators in `basis`, or `None` for
/// an unsupported degree. `IHOS_SHADER_DUMP` writes this text beside each pipeline it makes.
pub fn module_source(family: Family, degree: u32, basis: Basis) -> Option<String> {
    let evaluators = generated::evaluators(family, degree, basis)?;
    Some(ihos_family::wgsl::compose(
        &[evaluators, generated::SHARED],
        &generated::COMMON,
    ))
}

/// The draw-order module of phase 2 (one for every family and degree).
pub(crate) fn draw_order_source() -> String {
    ihos_family::wgsl::compose(&[generated::SHARED], &[generated::DRAW_ORDER])
}
