//! How a WGSL module is put together from its parts, written once for the generator (which
//! validates every composed module with naga before it writes the parts) and the GPU backend
//! (which composes a module when it creates a pipeline): the generated parts first (a
//! degree's evaluators, the shared constants), then the hand-written pieces of
//! `shaders/common/`, each under a line naming it.

/// The hand-written pieces of an evaluator module for affine cells, in order, in
/// `shaders/common/`.
pub const COMMON_PIECES: [&str; 11] = [
    "coefficients.wgsl",
    "cells.wgsl",
    "element.wgsl",
    "geometry_affine.wgsl",
    "samples.wgsl",
    "eval_batch.wgsl",
    "phase1.wgsl",
    "view.wgsl",
    "color_field.wgsl",
    "phase2.wgsl",
    "visibility.wgsl",
];

/// The pieces of a module for curved cells (after its field and geometry evaluators): the
/// [`COMMON_PIECES`] with the curved map's geometry in place of the affine one.
pub const CURVED_PIECES: [&str; 11] = [
    "coefficients.wgsl",
    "cells.wgsl",
    "element.wgsl",
    "geometry_curved.wgsl",
    "samples.wgsl",
    "eval_batch.wgsl",
    "phase1.wgsl",
    "view.wgsl",
    "color_field.wgsl",
    "phase2.wgsl",
    "visibility.wgsl",
];

/// The pieces of an evaluator module: for curved cells or affine ones.
pub fn pieces(curved: bool) -> [&'static str; 11] {
    if curved { CURVED_PIECES } else { COMMON_PIECES }
}

/// A module of the shared constants and hand-written pieces alone (no evaluators): one
/// pipeline for every family and degree.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PassModule {
    /// The module's name.
    pub name: &'static str,
    /// Its entry point: the compute one, or a render module's fragment one.
    pub entry: &'static str,
    /// Its pieces, in order, in `shaders/common/`.
    pub pieces: &'static [&'static str],
}

/// Phase 2's draw order, built on the device from phase 1's counters.
pub const DRAW_ORDER: PassModule = PassModule {
    name: "draw_order",
    entry: "draw_order",
    pieces: &["scan.wgsl", "draw_order.wgsl"],
};

/// The thinning of phase 1's samples on the device.
pub const THINNING: PassModule = PassModule {
    name: "thinning",
    entry: "thin_pair",
    pieces: &["cells.wgsl", "samples.wgsl", "scan.wgsl", "thinning.wgsl"],
};

/// The composition of a headless phase-2 frame into a caller's targets — each hit shaded anew
/// with the shadow maps where there are any, the cell edges — and the overlay marks over it (a
/// render module: `compose_vertex`, `compose_fragment`; `marks_vertex`, `marks_fragment`).
pub const COMPOSE: PassModule = PassModule {
    name: "compose",
    entry: "compose_fragment",
    pieces: &["view.wgsl", "compose.wgsl"],
};

/// Every [`PassModule`].
pub const PASS_MODULES: [PassModule; 3] = [DRAW_ORDER, THINNING, COMPOSE];

/// Every hand-written piece, each once: the [`COMMON_PIECES`], then the [`CURVED_PIECES`]'
/// and the pass modules' others.
pub fn all_pieces() -> Vec<&'static str> {
    let mut all = COMMON_PIECES.to_vec();
    for list in [&CURVED_PIECES[..]]
        .into_iter()
        .chain(PASS_MODULES.map(|m| m.pieces))
    {
        for p in list {
            if !all.contains(p) {
                all.push(p);
            }
        }
    }
    all
}

/// The module of the `generated` parts and the hand-written `pieces` (name, text), in order.
pub fn compose(generated: &[&str], pieces: &[(&str, &str)]) -> String {
    let len = generated.iter().map(|g| g.len() + 1).sum::<usize>()
        + pieces
            .iter()
            .map(|(n, t)| n.len() + t.len() + 32)
            .sum::<usize>();
    let mut s = String::with_capacity(len);
    for g in generated {
        s.push_str(g);
        if !g.ends_with('\n') {
            s.push('\n');
        }
    }
    for (name, text) in pieces {
        s.push_str("\n// ---- shaders/common/");
        s.push_str(name);
        s.push_str(" ----\n");
        s.push_str(text);
        if !text.ends_with('\n') {
            s.push('\n');
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_in_order_each_piece_under_its_name_each_ending_a_line() {
        let m = compose(
            &["a", "b\n"],
            &[("x.wgsl", "fn x() {}"), ("y.wgsl", "fn y() {}\n")],
        );
        assert_eq!(
            m,
            "a\nb\n\n// ---- shaders/common/x.wgsl ----\nfn x() {}\n\n// ---- shaders/common/y.wgsl ----\nfn y() {}\n"
        );
    }
}
