//! The numbers both backends must agree on, written once.
//!
//! The CPU backend reads these constants directly; `cargo xtask codegen` writes every entry of
//! [`SHARED`] as a WGSL `const` at the top of each generated module, and the hand-written
//! shaders (`shaders/common/`) use those names. Changing a value here and rerunning the
//! generator changes both backends together; `cargo xtask codegen --check` fails until it is
//! rerun. They live in this crate, which has no generated parts, so that the generator can
//! depend on them.
//!
//! Lengths in local coordinates are in the units of the reference element (`[-1,1]³`).

/// Ambient term of the two-sided Blinn–Phong shading (fraction of the base colour).
pub const SHADE_AMBIENT: f64 = 0.12;
/// Diffuse term, times `|n·l|` (the light sits at the eye).
pub const SHADE_DIFFUSE: f64 = 0.88;
/// Strength of the white highlight.
pub const SHADE_SPECULAR: f64 = 0.35;
/// Blinn–Phong exponent of the highlight (an integer: the CPU raises to it by `powi`).
pub const SHADE_SHININESS: u32 = 48;

/// The most lights a GPU pass shades with (its view uniform's `array<vec4<f32>, MAX_LIGHTS>`,
/// the composition's shadow maps' `array<ShadowLight, MAX_LIGHTS>`); a scene with more is
/// shaded on the host.
pub const MAX_LIGHTS: usize = 32;

/// The samples of a colour map (`ihos_scene::Colormap`'s tables, interpolated linearly); the GPU
/// receives the map of a field-coloured frame in its view uniform
/// (`array<vec4<f32>, COLORMAP_SAMPLES>`).
pub const COLORMAP_SAMPLES: usize = 17;

/// How much of its colour a pixel on a cell edge keeps (the scene effect `cell_edges`).
pub const CELL_EDGE_SHADE: f64 = 0.35;

/// The number of default surface colours.
pub const PALETTE_LEN: usize = 6;

/// Default surface colours (RGB in `[0, 1]`), one per isovalue in order, then repeated. The
/// GPU receives each surface's in its looks (`view.wgsl`'s `SurfaceLook`).
pub const PALETTE: [[f64; 3]; PALETTE_LEN] = [
    [0.90, 0.55, 0.25],
    [0.30, 0.60, 0.90],
    [0.45, 0.80, 0.45],
    [0.85, 0.40, 0.60],
    [0.80, 0.80, 0.35],
    [0.55, 0.50, 0.85],
];

/// Phase 1's gradient-guided integration: up to `n_i` Euler steps of the damped Newton flow,
/// each step taking this fraction times `1/n_i` of a full Newton step (at most a whole one),
/// and at most [`INTEGRATION_MAX_STEP`] spacings long. At the paper's 50 steps, half a Newton
/// step each: a seed a spacing from the surface arrives within ε1 in about ten, and stops
/// there (with a gain of 4, the flow over unit time, every seed took all 50: on 2026-12-14
/// phase 1 cost 2.7× as much on PyFR p4 and 3× on `large` for the same samples, within 0.3%, and the same
/// holes).
pub const INTEGRATION_GAIN: f64 = 25.0;
/// The longest integration step, in seed spacings.
pub const INTEGRATION_MAX_STEP: f64 = 1.0;
/// A projected seed is accepted once within ε1 of the isovalue *and* its last Newton step moved
/// it at most this many seed spacings: near an extremum ε1 of the field's range can exceed the
/// isovalue's distance from it (`near-extremum`: 3e-3 against 4e-4), and seeds accepted on ε1
/// alone lay up to twice the sphere's radius off it (on 2026-12-18, holes 0.054% → 0.38% on that case once
/// seeds stopped integrating within ε1). One or two more full Newton steps for the seeds that
/// arrive from afar; `large`'s phase 1 7–12% longer.
pub const PROJECTED_STEP: f64 = 0.01;
/// The longest directional Newton step of the seed projection (Eq. 2), in seed spacings.
pub const PROJECTION_MAX_STEP: f64 = 2.0;

/// How far outside its reference element (local units) a projected seed may land and still
/// count as inside its cell: f32 rounding of the GPU's local coordinates, with margin.
pub const SEED_INSIDE_TOL: f64 = 1e-6;
/// The same for a refined fragment (phase 2), whose point carries the rounding of the ray as
/// well.
pub const FRAGMENT_INSIDE_TOL: f64 = 1e-5;
/// How far outside its cell (local units; the reference hexahedron is 2 wide) a fragment's
/// Newton iterate may land before its refinement is given up. Newton's method converges
/// quadratically from a quad point near the surface, so an iterate this far out is heading
/// for a root outside the cell (of the polynomial's extension beyond it), which the test after
/// convergence refuses (the CPU's `refine` and the GPU's `refine_along` alike): counted on 2026-12-18 on the PyFR scene at s_q 1.5, 0.007% of the fragments that converge
/// inside the cell have an iterate this far out and 55% of those that fail do — the silhouette
/// fringes, where the quads overhang the surface and every fragment of a pixel fails.
pub const EXIT_MARGIN: f64 = 0.05;
/// A refined fragment is accepted only when the Newton step that would follow its last one is at
/// most this long (local units): a converged root, not a point near a minimum of the field
/// along a ray that misses the surface, where `|f − iso|` can be within `ε2` as well.
pub const CONVERGED_STEP: f64 = 1e-3;
/// The most extra Newton steps a fragment that converges only linearly (a multiple root: a
/// flat gradient on the surface) takes after its `n_N2`, each lengthened by the multiplicity
/// that the ratio of successive steps shows.
pub const MULTIPLE_ROOT_STEPS: u32 = 3;
/// The ratios of successive Newton steps read as a multiple root: `(m − 1)/m` is 0.5 for a
/// double root and 0.67 for a triple one; below the window a simple root is converging, above
/// it the steps barely shrink (no root near, or one of multiplicity beyond 20).
pub const MULTIPLE_ROOT_RATIO: [f64; 2] = [0.3, 0.95];
/// The most Newton steps of phase 2's refinement in a curved cell, on its three equations
/// (the ray's two normal components and the field; `ihos_cpu::curved::refine`,
/// `shaders/common/geometry_curved.wgsl`), quadratic from a start near the surface. An affine
/// cell's `n_N2` counts steps along the ray, which a curved cell does not have.
pub const CURVED_REFINE_STEPS: u32 = 12;
/// A view ray whose `|cos|` with a quad's normal is below this is taken as parallel to the
/// quad (grazing): the fragment is skipped.
pub const GRAZING_COS: f64 = 1e-6;
/// The tangent frame of a quad with unit normal `n` is built from the x axis when
/// `|n.x|` is below this, else from the y axis (see `ihos_core::policy::tangent_frame`).
pub const TANGENT_HELPER_SWITCH: f64 = 0.9;

/// The most clip planes one render takes (a box is six); the GPU's view uniform holds this
/// many.
pub const MAX_CLIP_PLANES: usize = 6;

/// How far from an isovalue, in seed spacings and to first order (`|f − iso|/|∇f|` at the
/// seed), phase 1 still projects a seed for drawing at `s_q ≥` [`SEED_REACH_S_Q`]; at smaller
/// `s_q`, `SEED_REACH · (SEED_REACH_S_Q/s_q)²` (the sample density small quads need grows as
/// `1/s_q²`). A seed farther off lands where nearer ones do (`ihos_cpu::phase1`).
pub const SEED_REACH: f64 = 1.0;
/// The quad size (`s_q`) at and above which [`SEED_REACH`] holds as it is: the paper's.
pub const SEED_REACH_S_Q: f64 = 1.5;

/// Thinning (`ihos_cpu::thinning`, `shaders/common/thinning.wgsl`): the voxel's side as a
/// fraction of its samples' quad half-size: with two samples per voxel, at least 32 samples'
/// worth of quads may overlap each quad's area before any is dropped.
pub const THIN_VOXEL: f64 = 0.5;
/// Thinning's steps of the voxel size per octave: samples whose quads differ in size by more
/// than 2^(1/8) (FTLE's scales, adaptive coverage's finer leaves) fall in different grids,
/// each voxel within 9% below [`THIN_VOXEL`] of its samples' half-size.
pub const THIN_LEVELS_PER_OCTAVE: f64 = 8.0;
/// A quad size within this fraction of a level below a level's boundary takes that level:
/// sizes that are exact powers of 2^(1/8) — the wedge's default lattice gives
/// `s_q·h = 1.5/6 = 1/4` — would otherwise fall on either side by rounding, cell by cell, and
/// the CPU's f64 and the GPU's f32 apart.
pub const THIN_LEVEL_SLACK: f64 = 1e-3;
/// Voxels a side of a cell's thinning grid: samples on finer grids (quads below 2⁻¹³ of the
/// cell) are never thinned.
pub const THIN_MAX_VOXELS: f64 = 16384.0;
/// The size of a quad drawn where the kept samples are dense, as a fraction of its half-size:
/// 0.9 seed spacings at `s_q = 1.5`, so that neighbouring quads still overlap on all sides,
/// and each pixel lies in about 0.36 as many of them.
pub const THIN_DENSE_SCALE: f64 = 0.6;
/// In a cell that one isovalue crosses: the samples of one voxel kept...
pub const ONE_SURFACE_PER_VOXEL: u32 = 1;
/// ... and the kept samples in a voxel's 3 × 3 × 3 neighbourhood at which its quads shrink.
pub const ONE_SURFACE_DENSE: u32 = 5;
/// In a cell that several isovalues cross: the samples of one voxel kept...
pub const SEVERAL_SURFACES_PER_VOXEL: u32 = 2;
/// ... and the kept samples in a voxel's neighbourhood at which its quads shrink.
pub const SEVERAL_SURFACES_DENSE: u32 = 8;

/// Invocations per workgroup of phase 1's compute pass.
pub const PHASE1_WORKGROUP: u32 = 64;
/// Invocations per workgroup of the batch evaluator.
pub const EVAL_WORKGROUP: u32 = 64;
/// Invocations per workgroup of the GPU's mending refinements (`phase2_mend`, one job each).
pub const MEND_WORKGROUP: u32 = 64;
/// The counters the GPU's headless phase 2 counts its refined fragments in, a pixel's by its
/// coordinates (fewer fragment threads contend for each atomic); the host sums them.
pub const REFINED_COUNTERS: u32 = 64;
/// Invocations of a workgroup of the GPU's pass modules (a power of two): the one that builds
/// a batch's draw order, each that thins one (cell, isovalue) pair's samples.
pub const PASS_WORKGROUP: u32 = 256;

/// The value of a shared constant, as WGSL spells its type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    /// An `f32`.
    F32(f64),
    /// A `u32`.
    U32(u32),
}

/// One constant shared with WGSL.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Constant {
    /// Its name, the same in Rust and WGSL.
    pub name: &'static str,
    /// Its value.
    pub value: Value,
}

const fn f32c(name: &'static str, v: f64) -> Constant {
    Constant {
        name,
        value: Value::F32(v),
    }
}

const fn u32c(name: &'static str, v: u32) -> Constant {
    Constant {
        name,
        value: Value::U32(v),
    }
}

/// Every constant the WGSL modules receive, in the order they are written.
pub const SHARED: &[Constant] = &[
    f32c("SHADE_AMBIENT", SHADE_AMBIENT),
    f32c("SHADE_DIFFUSE", SHADE_DIFFUSE),
    f32c("SHADE_SPECULAR", SHADE_SPECULAR),
    f32c("SHADE_SHININESS", SHADE_SHININESS as f64),
    u32c("MAX_LIGHTS", MAX_LIGHTS as u32),
    u32c("COLORMAP_SAMPLES", COLORMAP_SAMPLES as u32),
    f32c("CELL_EDGE_SHADE", CELL_EDGE_SHADE),
    f32c("INTEGRATION_GAIN", INTEGRATION_GAIN),
    f32c("INTEGRATION_MAX_STEP", INTEGRATION_MAX_STEP),
    f32c("PROJECTED_STEP", PROJECTED_STEP),
    f32c("PROJECTION_MAX_STEP", PROJECTION_MAX_STEP),
    f32c("SEED_INSIDE_TOL", SEED_INSIDE_TOL),
    f32c("FRAGMENT_INSIDE_TOL", FRAGMENT_INSIDE_TOL),
    f32c("EXIT_MARGIN", EXIT_MARGIN),
    f32c("GRAZING_COS", GRAZING_COS),
    f32c("CONVERGED_STEP", CONVERGED_STEP),
    u32c("MULTIPLE_ROOT_STEPS", MULTIPLE_ROOT_STEPS),
    u32c("CURVED_REFINE_STEPS", CURVED_REFINE_STEPS),
    f32c("MULTIPLE_ROOT_RATIO_MIN", MULTIPLE_ROOT_RATIO[0]),
    f32c("MULTIPLE_ROOT_RATIO_MAX", MULTIPLE_ROOT_RATIO[1]),
    f32c("TANGENT_HELPER_SWITCH", TANGENT_HELPER_SWITCH),
    u32c("MAX_CLIP_PLANES", MAX_CLIP_PLANES as u32),
    u32c("PHASE1_WORKGROUP", PHASE1_WORKGROUP),
    u32c("EVAL_WORKGROUP", EVAL_WORKGROUP),
    u32c("MEND_WORKGROUP", MEND_WORKGROUP),
    u32c("REFINED_COUNTERS", REFINED_COUNTERS),
    u32c("PASS_WORKGROUP", PASS_WORKGROUP),
    f32c("SEED_REACH", SEED_REACH),
    f32c("SEED_REACH_S_Q", SEED_REACH_S_Q),
    f32c("THIN_VOXEL", THIN_VOXEL),
    f32c("THIN_LEVELS_PER_OCTAVE", THIN_LEVELS_PER_OCTAVE),
    f32c("THIN_LEVEL_SLACK", THIN_LEVEL_SLACK),
    f32c("THIN_MAX_VOXELS", THIN_MAX_VOXELS),
    f32c("THIN_DENSE_SCALE", THIN_DENSE_SCALE),
    u32c("ONE_SURFACE_PER_VOXEL", ONE_SURFACE_PER_VOXEL),
    u32c("ONE_SURFACE_DENSE", ONE_SURFACE_DENSE),
    u32c("SEVERAL_SURFACES_PER_VOXEL", SEVERAL_SURFACES_PER_VOXEL),
    u32c("SEVERAL_SURFACES_DENSE", SEVERAL_SURFACES_DENSE),
];

/// The WGSL declaration of one constant, e.g. `const GRAZING_COS: f32 = 1e-6;`.
pub fn wgsl_declaration(c: &Constant) -> String {
    match c.value {
        // `{:?}` keeps a decimal point or an exponent, which WGSL needs to read an f32.
        Value::F32(x) => format!("const {}: f32 = {x:?};", c.name),
        Value::U32(x) => format!("const {}: u32 = {x}u;", c.name),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn declarations_are_wgsl_literals() {
        let d: Vec<String> = SHARED.iter().map(wgsl_declaration).collect();
        assert!(
            d.contains(&"const GRAZING_COS: f32 = 1e-6;".to_owned()),
            "{d:?}"
        );
        assert!(d.contains(&"const PHASE1_WORKGROUP: u32 = 64u;".to_owned()));
        assert!(d.contains(&"const SHADE_SHININESS: f32 = 48.0;".to_owned()));
        let names: std::collections::BTreeSet<&str> = SHARED.iter().map(|c| c.name).collect();
        assert_eq!(names.len(), SHARED.len(), "names are unique");
    }
}
