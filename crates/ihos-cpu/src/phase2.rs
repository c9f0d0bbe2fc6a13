//! Phase 2 on the CPU (image space): every sample's surface-tangent quad is rasterised; each
//! covered pixel's view ray starts at the quad and is refined by `n_N2` directional Newton
//! steps along the ray (Eq. 3) in the cell's local coordinates, and a few steps more where
//! they converge only linearly (a multiple root, see `refine`). A fragment is kept when it
//! converged (`|f − iso| ≤ ε2` of the field's range and the next Newton step shorter than
//! `CONVERGED_STEP`, or a sign change that close, or a step that lands within `SETTLED` of a
//! simple root as its quadratic shrinking shows), lies inside the cell and its gradient is
//! within the angle threshold of the sample's normal (else it jumped to another sheet). Tiles
//! of the image run in parallel. Visibility comes before refinement: a tile first collects
//! every quad's fragments (a ray–plane test each, a row of pixels at a time, across the row's
//! span of the quad's projected outline: `QuadTest::row`, `Footprint::span`;
//! in a cell that one isovalue crosses, a quad is trimmed to within `EXIT_MARGIN` of its cell,
//! see `QuadTest::new`), then refines each pixel's fragments only
//! until the pixel is decided (see `Pass::tile`): the fragment nearest its own sample first
//! (where the tangent quad lies closest to the surface), then, only where a fragment of
//! another cell or sheet lies in front of it, those in quad-depth order (but those like one
//! whose ray's root lay outside its cell: `Pass::fails_like`) — the quad-depth image
//! of the paper's depth test (or the exact-depth one), at about one refinement per covered
//! pixel instead of one per fragment. A refinement whose Newton iterate leaves its cell by
//! more than `EXIT_MARGIN` (5% of the reference cube's half-width) ends there, and so does one
//! whose steps shrink superlinearly while its iterate lies outside by more than its last step
//! (`exit_margin`). Last, a pixel that no fragment hit next to one that was hit, or whose hit
//! lies behind a neighbour's of another sheet, is refined from its neighbours' hits (`mend`).

use ihos_core::constants::{
    CONVERGED_STEP, FRAGMENT_INSIDE_TOL, GRAZING_COS, MULTIPLE_ROOT_RATIO, MULTIPLE_ROOT_STEPS,
};
use ihos_core::policy::field_tolerance;
use ihos_core::shade::BACKGROUND;
use ihos_core::vec3::{add_scaled, dot, normalize, sub};
use ihos_core::{
    Camera, ClipPlanes, CoreError, DepthMode, Frame, Isovalues, Layer, Layers, Params, PixelRays,
    Ray, Sample, Samples,
};
use ihos_mesh::{Dataset, Shape};
use ihos_poly::Poly;
use rayon::prelude::*;

/// Work counts of a phase-2 pass.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Fragments: pixels covered by quads (the overdraw), each tested against its quad.
    pub fragments: u64,
    /// Fragments refined by Newton's method (per pixel the central one first, then others in
    /// quad-depth order, until the pixel is decided).
    pub refined: u64,
    /// Pixels that no fragment hit, filled from a neighbour's hit (the mending, `mend`; its
    /// refinements are counted in `refined`).
    pub filled: u64,
    /// Pixels whose hit was replaced by a nearer one of a neighbour's sheet (`mend`).
    pub nearer: u64,
}

/// The side of a tile (pixels): one worker's unit, its fragments generated and grouped
/// together (16² measured within the noise of 32²).
const TILE: u32 = 32;

/// How far outside its cell (local units; the reference hexahedron is 2 wide) a fragment's
/// Newton iterate may land before its refinement is given up. Newton's method converges
/// quadratically from a quad point near the surface, so an iterate this far out is heading
/// for a root outside the cell (of the polynomial's extension beyond it), which the test after
/// convergence refuses: on the PyFR scene at s_q 1.5, 0.007% of the fragments that converge
/// inside the cell have an iterate this far out and 55% of those that fail do — the silhouette
/// fringes, where the quads overhang the surface and every fragment of a pixel fails.
const EXIT_MARGIN: f64 = 0.05;

/// How far outside its cell a Newton iterate may land before its refinement ends, after a
/// step `len` long (local units) that is `ratio` times the one before: [`EXIT_MARGIN`], or,
/// where the steps shrink faster than [`MULTIPLE_ROOT_RATIO`]'s window (a simple root, Newton
/// converging superlinearly, each step a fraction of the last), the inside tolerance plus
/// this step's length, more than all the steps still to come cover: the root lies outside the
/// cell, and the test after convergence would refuse it. On the PyFR scene at s_q 1.5, a
/// third of the refinements that converged were refused there, most of them 0.01–0.05
/// outside their cell, each after two evaluations more.
fn exit_margin(ratio: f64, len: f64) -> f64 {
    if ratio.abs() < MULTIPLE_ROOT_RATIO[0] {
        (FRAGMENT_INSIDE_TOL + len).min(EXIT_MARGIN)
    } else {
        EXIT_MARGIN
    }
}

/// The largest predicted error (local units) of a root taken after a Newton step without
/// the convergence test at the point it reaches ([`settled`]): far below the hard cases'
/// depth bounds (10⁻⁸ of the diameter), far above the rounding of the polynomial's values.
const SETTLED: f64 = 1e-10;

/// Whether a Newton step `len` long (local units), `ratio` times the one before, brings the
/// iterate to within [`SETTLED`] of a simple root: the steps shrinking quadratically
/// (`ratio` below [`MULTIPLE_ROOT_RATIO`]'s window), the error after it, `ratio²·len`, is at
/// most that (and the step no longer than [`CONVERGED_STEP`]). Such a step needs no
/// evaluation at its end: on the PyFR scene at s_q 1.5, 31% of the refinements that converge
/// end so, each one `value_grad` and one `value` sooner.
fn settled(ratio: f64, len: f64) -> bool {
    ratio.abs() < MULTIPLE_ROOT_RATIO[0] && len <= CONVERGED_STEP && ratio * ratio * len <= SETTLED
}

/// The multiplicity of the root that Newton steps of ratio `ratio` (this step over the last)
/// approach: `m` steps of `1 − 1/m` ratio at an `m`-fold root; 1 for a ratio below
/// [`MULTIPLE_ROOT_RATIO`]'s window (a simple root, converging faster than linearly), 0
/// above it (no convergence to speak of).
fn multiplicity(ratio: f64) -> f64 {
    if ratio.abs() < MULTIPLE_ROOT_RATIO[0] {
        1.0
    } else if (MULTIPLE_ROOT_RATIO[0]..MULTIPLE_ROOT_RATIO[1]).contains(&ratio) {
        (1.0 / (1.0 - ratio)).round()
    } else {
        0.0
    }
}

/// Why a fragment's refinement gave no hit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Failure {
    /// A Newton iterate left the cell by more than [`exit_margin`]: the root it was heading
    /// for lies outside the cell.
    Left,
    /// The convergence test refused the last iterate.
    Unconverged,
    /// It converged to a root outside the cell, behind the eye or beyond a clip plane.
    Outside,
    /// It converged to a root whose normal lies beyond the angle threshold of the sample's (of
    /// another sheet).
    Turned,
}

impl Failure {
    /// Whether the refinements of the fragments like this one's ([`Pass::fails_like`]) fail
    /// too: where the ray's root near the quads lies outside the cell (the iterate left it, or
    /// converged there). On the PyFR scene at s_q 1.5, 19 of 68 000 such fragments passed after
    /// the central one had failed so (74 of 12 000 after it had not converged; in
    /// `cancel-product-q8`, 162 of 39 000 against 1 600 of 49 000 and, after a root of another
    /// sheet, 580 of 1 900).
    fn shared(self) -> bool {
        matches!(self, Self::Left | Self::Outside)
    }
}

/// The directional Newton refinement of one fragment along `d` from the local point `p0`, and
/// its convergence test: the parameter along `d` of the root and the local gradient there, or
/// why it did not converge.
///
/// `n` Newton steps (Eq. 3); then, where the field is already within `tol` of `iso` but the
/// steps shrink only linearly — a root of multiplicity `m` (a flat gradient on the surface),
/// where each step covers `1/m` of the distance — up to [`MULTIPLE_ROOT_STEPS`] steps
/// lengthened by the `m` their ratio shows (`ρ = (m − 1)/m`), which converge quadratically
/// again. The point converged when `|f − iso| ≤ tol` and either the next Newton step is at
/// most [`CONVERGED_STEP`] long, or — at a multiple root, where the gradient is rounding and
/// the next step meaningless — `f − iso` changes sign across `±CONVERGED_STEP` along the ray: a
/// crossing is then proven that close, and the gradient at the bracket's ends gives the normal.
/// A point converged by the step test moves by that last step too, lengthened by the
/// [`multiplicity`] its ratio shows, where this brings the field closer to the isovalue.
/// Where a step of the `n` is [`settled`] — it lands within [`SETTLED`] of a simple root, as
/// the quadratic shrinking of the steps shows — at a point where `|f − iso| ≤ tol`, the point
/// it lands on is the root, with the gradient where the step was computed (a step of at most
/// [`CONVERGED_STEP`] away).
///
/// A Newton iterate that lands outside `shape` by more than [`exit_margin`] ends the
/// refinement ([`Failure::Left`]): the root it is heading for lies outside the cell, and the test that
/// follows convergence would refuse it.
fn refine(
    poly: &Poly,
    shape: Shape,
    p0: [f64; 3],
    d: [f64; 3],
    iso: f64,
    n: u32,
    tol: f64,
) -> Result<(f64, [f64; 3]), Failure> {
    let (mut u, mut last) = (0.0, f64::NAN);
    let length = dot(d, d).sqrt();
    for _ in 0..n {
        // value_grad and a dot product: cheaper than the generated value_dir (which computes
        // the whole gradient too, with one more argument's registers).
        let (v, g) = poly.value_grad(add_scaled(p0, u, d));
        let dv = dot(g, d);
        if dv == 0.0 || !dv.is_finite() {
            break;
        }
        let step = (v - iso) / dv;
        let ratio = step / last;
        let margin = exit_margin(ratio, step.abs() * length);
        last = step;
        u -= last;
        if !shape.contains(add_scaled(p0, u, d), margin) {
            return Err(Failure::Left);
        }
        if settled(ratio, step.abs() * length) && (v - iso).abs() <= tol {
            return Ok((u, g));
        }
        if last.abs() * length <= CONVERGED_STEP {
            break; // converging: the test below takes the next step
        }
    }
    for k in 0..=MULTIPLE_ROOT_STEPS {
        let (v, g) = poly.value_grad(add_scaled(p0, u, d));
        if v.is_nan() || (v - iso).abs() > tol {
            return Err(Failure::Unconverged);
        }
        // The next Newton step: a converged root when short. That step is taken too (it is
        // computed already), lengthened by the multiplicity its ratio to the last shows,
        // where it brings the field closer to the isovalue: at a simple root the hit's error
        // goes from the step's length to about its square (1e-8 → 1e-14 of the diameter on the
        // hard cases), at a triple root from a third of the distance to rounding; where value
        // and gradient are both rounding the step is noise and the check refuses it.
        let step = (v - iso) / dot(g, d);
        let ratio = step / last;
        if step.abs() * length <= CONVERGED_STEP {
            let polished = u - multiplicity(ratio) * step;
            let closer = (poly.value(add_scaled(p0, polished, d)) - iso).abs() < (v - iso).abs();
            return Ok((if closer { polished } else { u }, g));
        }
        if k == MULTIPLE_ROOT_STEPS
            || !(MULTIPLE_ROOT_RATIO[0]..MULTIPLE_ROOT_RATIO[1]).contains(&ratio)
        {
            break;
        }
        u -= multiplicity(ratio) * step;
        last = step;
    }
    let h = CONVERGED_STEP / length;
    let (a, ga) = poly.value_grad(add_scaled(p0, u - h, d));
    let (b, gb) = poly.value_grad(add_scaled(p0, u + h, d));
    if (a - iso) * (b - iso) < 0.0 {
        Ok((u, [0, 1, 2].map(|i| ga[i] + gb[i])))
    } else {
        Err(Failure::Unconverged)
    }
}

/// A worker's buffers, reused from tile to tile.
#[derive(Default)]
struct Scratch {
    /// The tile's rays, row by row.
    rays: Vec<Ray>,
    /// Their directions' components, each in an array of its own (row by row), for the
    /// ray–quad tests of a row of pixels at once ([`QuadTest::row`]).
    dirs: [Vec<f64>; 3],
    /// The same of their origins, where they do not share one.
    origins: [Vec<f64>; 3],
    /// One row's ray–quad tests.
    row: Row,
    /// The tile's fragments, quad by quad.
    fragments: Vec<Fragment>,
    /// The same, pixel by pixel.
    grouped: Vec<Fragment>,
    /// Where each pixel's fragments begin in `grouped` (and, last, their count).
    start: Vec<usize>,
}

/// The ray–quad tests of a row of pixels of a tile ([`QuadTest::row`]), each in an array of
/// its own, of the tile's width: a row of a quad's rectangle in a tile is at most that wide.
#[derive(Default)]
struct Row {
    /// Where each ray meets the quad's plane.
    t: [f64; TILE as usize],
    /// The [`Fragment::offset`] of that point.
    offset: [f64; TILE as usize],
    /// Whether it lies on the quad, in front of the eye, and the ray does not graze it.
    on: [bool; TILE as usize],
    /// Whether the quad's normal points along the ray ([`Fragment::along`]).
    along: [bool; TILE as usize],
}

/// One tile's winning fragments (pixel index, fragment) and its work counts.
type TileResult = (Vec<(u32, Best)>, Stats);

/// One pixel's best fragment so far.
#[derive(Clone, Copy)]
struct Best {
    t: f64,
    normal: [f64; 3],
    cell: u32,
    surface: u8,
    dir: [f64; 3],
}

impl Best {
    /// Whether the normal points along the ray (away from the eye).
    fn along(&self) -> bool {
        dot(self.normal, self.dir) > 0.0
    }
}

/// What decides a sample's fragments beyond their own depth and offset: its cell and
/// isovalue, and its quad's half-diagonal (how far behind its quad a hit of its sheet can
/// lie). Kept apart from the samples, 16 bytes each: a pixel's fragments are tested against
/// them several times.
#[derive(Clone, Copy)]
struct Quad {
    reach: f64,
    cell: u32,
    surface: u8,
}

impl Quad {
    /// The record of sample `s`.
    fn of(s: &Sample) -> Self {
        let [t1, t2] = s.half_axes;
        Self {
            reach: (dot(t1, t1) + dot(t2, t2)).sqrt(),
            cell: s.cell,
            surface: s.surface,
        }
    }
}

/// A quad's fragment: the tile pixel it covers, the side of the quad it sees, the depth along
/// that pixel's ray where the ray meets the quad, and the sample (its index in the
/// front-to-back order). 16 bytes: a tile's fragments are written once and read a few times,
/// and their traffic is much of phase 2's.
#[derive(Clone, Copy)]
struct Fragment {
    slot: u16,
    /// Whether the sample's normal points along the ray (away from the eye): which side of
    /// the sheet the ray meets ([`Pass::same_sheet`]).
    along: bool,
    sample: u32,
    /// The quad's depth, in f32: it orders the fragments and starts the refinement, which
    /// converges from any start that close (the hit's depth is the f64 sum of the two). Its
    /// rounding, 6·10⁻⁸ of the distance from the eye, moves the start along the ray by far
    /// less than a quad unless the view spans some 10⁶ quads.
    t_quad: f32,
    /// How far from its sample the ray meets the quad: `max(|a|, |b|)` of the quad point
    /// `a·t₁ + b·t₂` (0 at the sample, 1 on the quad's edge).
    offset: f32,
}

impl Fragment {
    /// The quad's depth.
    fn depth(&self) -> f64 {
        f64::from(self.t_quad)
    }

    /// The paper's order of a pixel's fragments: by quad depth, ties by the samples' order.
    fn quad_order(&self, other: &Fragment) -> std::cmp::Ordering {
        self.t_quad
            .total_cmp(&other.t_quad)
            .then(self.sample.cmp(&other.sample))
    }
}

/// What phase 2 shares across tiles: the frame's rays and size, the sample order and the
/// per-fragment tests' thresholds.
struct Pass<'a> {
    ds: &'a Dataset,
    isos: &'a Isovalues,
    size: (u32, u32),
    rays: PixelRays,
    order: Vec<&'a Sample>,
    /// What the fragments of each sample's quad (in `order`) are decided by.
    quads: Vec<Quad>,
    /// Whether each cell's quads are trimmed to it ([`QuadTest::new`]): in cells that one
    /// isovalue crosses. Where several cross a cell, which of their sheets a pixel shows in
    /// quad depth hangs on the quads' order, and an overhanging quad is often the front
    /// sheet's first there (`254-isovalues`, hard-case table, before the mending: 83% of its
    /// pixels showed the right surface, 52% with its quads trimmed).
    trim: Vec<bool>,
    /// Each quad's [`Footprint`] (in `order`), `None` for a quad that no pixel can show: off
    /// screen, partly behind the eye, or wholly beyond a clip plane.
    footprints: Vec<Option<Footprint>>,
    n_n2: u32,
    tol: f64,
    cos_max: f64,
    depth: DepthMode,
    clip: ClipPlanes,
    keep: Keep<'a>,
}

/// How far outside its projected quad (in pixels) a pixel's centre may lie and still be
/// tested against the quad ([`Footprint::span`]): the projection and the ray–quad test round
/// differently, by some 10⁻¹² of a pixel.
const SPAN_MARGIN: f64 = 1e-3;

/// Where a quad appears in the frame: the edges of its projection (in continuous pixel
/// coordinates) and the rectangle `[x0, y0, x1, y1)` of the pixels its corners span.
#[derive(Clone, Copy)]
struct Footprint {
    /// Each edge that is not horizontal: `[y0, y1, x0, dx/dy]`, from its end of the least `y`
    /// (`y0 < y1`). A horizontal edge's ends are ends of the edges beside it.
    edges: [[f64; 4]; 4],
    rect: [u32; 4],
}

impl Footprint {
    /// The footprint of the quad of `s` in a `width × height` frame of `rays`, or `None` when
    /// a corner is behind the camera or the quad is off screen.
    fn of(s: &Sample, rays: &PixelRays, width: u32, height: u32) -> Option<Self> {
        let [t1, t2] = s.half_axes;
        let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .map(|(a, b)| [0, 1, 2].map(|i| s.position[i] + a * t1[i] + b * t2[i]));
        let mut px = [[0.0; 2]; 4];
        for (p, c) in px.iter_mut().zip(corners) {
            *p = rays.project(c)?;
        }
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for p in &px {
            (x0, x1, y0, y1) = (x0.min(p[0]), x1.max(p[0]), y0.min(p[1]), y1.max(p[1]));
        }
        if x1 < 0.0 || y1 < 0.0 || x0 >= f64::from(width) || y0 >= f64::from(height) {
            return None;
        }
        let edges = [0, 1, 2, 3].map(|k| {
            let (p, q) = (px[k], px[(k + 1) % 4]);
            let (lo, hi) = if p[1] <= q[1] { (p, q) } else { (q, p) };
            if lo[1] < hi[1] {
                [lo[1], hi[1], lo[0], (hi[0] - lo[0]) / (hi[1] - lo[1])]
            } else {
                [f64::INFINITY, f64::NEG_INFINITY, 0.0, 0.0] // horizontal: matches no row
            }
        });
        Some(Self {
            edges,
            rect: [
                x0.floor().max(0.0) as u32,
                y0.floor().max(0.0) as u32,
                (x1.ceil() as u32).min(width),
                (y1.ceil() as u32).min(height),
            ],
        })
    }

    /// The pixels `x0..x1` of row `y` (of the rectangle) whose centres lie within
    /// [`SPAN_MARGIN`] of the projected quad: the only ones of the row whose rays can meet the
    /// quad. The quad lies in front of the eye whole, so its projection is a convex
    /// quadrilateral, and the row's centre line crosses it in one interval. On PyFR's scene
    /// at s_q 1.5 the quads' rectangles hold 2.4 times as many pixels as their fragments, the
    /// spans 1.3 times (6.2 M ray–quad tests at 1024², 3.4 M with the spans: 3% fewer
    /// instructions in phase 2, the same fragments).
    fn span(&self, y: u32) -> std::ops::Range<u32> {
        let yc = f64::from(y) + 0.5;
        let (mut x0, mut x1) = (f64::INFINITY, f64::NEG_INFINITY);
        for e in &self.edges {
            if (e[0] - SPAN_MARGIN..=e[1] + SPAN_MARGIN).contains(&yc) {
                let x = e[2] + (yc.clamp(e[0], e[1]) - e[0]) * e[3];
                (x0, x1) = (x0.min(x), x1.max(x));
            }
        }
        if x0 > x1 {
            return 0..0;
        }
        // Pixel x's centre is x + 0.5: from the pixel whose centre lies at or left of x0 to
        // the one at or right of x1 (one more where a centre lies on them; conversions
        // truncate non-negative numbers, without the library calls of `floor` and `ceil`).
        let first = (x0 - SPAN_MARGIN - 0.5).max(f64::from(self.rect[0])) as u32;
        let end = (x1 + SPAN_MARGIN + 0.5).min(f64::from(self.rect[2])) as u32;
        first..end.max(first)
    }
}

/// Whether each of `cells` cells holds samples of one surface only (of the `samples`; a cell
/// without any: `true`, unused).
fn one_surface(cells: usize, samples: &[&Sample]) -> Vec<bool> {
    let mut first = vec![None; cells];
    let mut one = vec![true; cells];
    for s in samples {
        let c = s.cell as usize;
        match first[c] {
            None => first[c] = Some(s.surface),
            Some(f) if f != s.surface => one[c] = false,
            Some(_) => {}
        }
    }
    one
}

/// How many of a pixel's fragments are brought to the front one by one (a scan for the
/// nearest each) before the rest is sorted: most pixels are decided by their first fragment
/// or two, and sorting them all cost more than refining.
const SCANNED: usize = 4;

/// Puts the `k`-th nearest of a pixel's fragments (by quad depth; ties: the cell order) at
/// `group[k]`, where `group[..k]` holds the `k` nearest in order: by a scan for the nearest of
/// the rest for the first [`SCANNED`], by sorting the rest at the next.
fn nearest_to_front(group: &mut [Fragment], k: usize) {
    if k < SCANNED {
        let nearest = (k..group.len())
            .min_by(|&a, &b| group[a].quad_order(&group[b]))
            .unwrap_or(k);
        group.swap(k, nearest);
    } else if k == SCANNED {
        group[k..].sort_unstable_by(Fragment::quad_order);
    }
}

/// A row of rays, each component of their directions (and, where they do not share one, of
/// their origins) in an array of its own: what [`QuadTest::row`] runs over.
#[derive(Clone, Copy)]
struct RowRays<'r> {
    dir: [&'r [f64]; 3],
    origin: Origins<'r>,
}

/// Where a row's rays start.
#[derive(Clone, Copy)]
enum Origins<'r> {
    /// All at one point ([`PixelRays::shared_origin`]).
    Shared([f64; 3]),
    /// Each at its own, by component.
    PerRay([&'r [f64]; 3]),
}

/// The `span` of each of three arrays.
fn columns<'c>(arrays: &'c [Vec<f64>; 3], span: &std::ops::Range<usize>) -> [&'c [f64]; 3] {
    arrays.each_ref().map(|c| &c[span.clone()])
}

/// The ray–quad test of one sample's quad, set up once for the rays of a tile.
struct QuadTest {
    position: [f64; 3],
    normal: [f64; 3],
    /// The half-axes over their squared lengths: `q·sᵢ` is the quad point `q`'s coordinate
    /// along `tᵢ`, ±1 on the quad's edges.
    s: [[f64; 3]; 2],
    /// The cell's local coordinates of the quad point `position + α·t₁ + β·t₂`, affine in
    /// `α` and `β`: `local[0] + α·local[1] + β·local[2]`.
    local: [[f64; 3]; 3],
    /// The cell's shape, where the quad is trimmed to it ([`QuadTest::new`]) and overhangs it.
    trim: Option<Shape>,
}

impl QuadTest {
    /// The test of the quad of `s`, in `cell`; with `trim`, of the part of the quad within
    /// [`EXIT_MARGIN`] of the cell. A quad point is its refinement's first Newton iterate, and
    /// a refinement ends where an iterate lies that far out: such a fragment would start
    /// beyond the margin, and on PyFR's scene 0.07% of those passed (they made 34% of the
    /// refinements, almost every one failing at its first step). A quad that lies within the
    /// margin whole (most quads) is tested as untrimmed.
    fn new(s: &Sample, cell: &ihos_mesh::Cell, trim: bool) -> Self {
        let mut test = Self {
            position: s.position,
            normal: s.normal,
            s: s.half_axes.map(|t| t.map(|x| x / dot(t, t))),
            local: [[0.0; 3]; 3],
            trim: None,
        };
        if trim {
            let [t1, t2] = s.half_axes;
            let local @ [l0, la, lb] = [
                cell.to_local.apply(s.position),
                cell.to_local.linear(t1),
                cell.to_local.linear(t2),
            ];
            // The quad's farthest point along each face's normal `n`: `n·l0 + |n·la| + |n·lb|`.
            let overhangs = cell.shape.half_spaces().iter().any(|h| {
                let n = h.normal;
                dot(n, l0) + dot(n, la).abs() + dot(n, lb).abs() > h.offset + EXIT_MARGIN
            });
            test.local = local;
            test.trim = overhangs.then_some(cell.shape);
        }
        test
    }

    /// `(p − o)·n` and `(p − o)·sᵢ` for rays from `o`.
    #[inline(always)]
    fn at_origin(&self, o: [f64; 3]) -> [f64; 3] {
        let w = sub(self.position, o);
        [dot(w, self.normal), dot(w, self.s[0]), dot(w, self.s[1])]
    }

    /// The test of the ray along `d` for which [`QuadTest::at_origin`] is `at`: the depth
    /// along the ray where it meets the quad's plane, the [`Fragment::offset`] of that point,
    /// and whether it lies on the quad in front of the eye, the ray does not graze it and
    /// the point's local coordinates are `inside`; last, whether the normal points along the
    /// ray.
    #[inline(always)]
    fn test(
        &self,
        d: [f64; 3],
        at: [f64; 3],
        inside: impl Fn([f64; 3]) -> bool,
    ) -> (f64, f64, bool, bool) {
        let dn = dot(d, self.normal);
        let t_quad = at[0] / dn;
        let (a, b) = (
            t_quad * dot(d, self.s[0]) - at[1],
            t_quad * dot(d, self.s[1]) - at[2],
        );
        let [l0, la, lb] = self.local;
        let local = [0, 1, 2].map(|i| l0[i] + a * la[i] + b * lb[i]);
        let on = dn.abs() >= GRAZING_COS
            && t_quad > 0.0
            && a.abs() <= 1.0
            && b.abs() <= 1.0
            && inside(local);
        (t_quad, a.abs().max(b.abs()), on, dn > 0.0)
    }

    /// The tests of a row of rays, into `out`: plain loops over the components' arrays, which
    /// the compiler runs two rays at a time (SSE2; 5% faster phase 2 than a test per
    /// fragment on PyFR), one loop for each way of trimming.
    #[inline]
    fn row(&self, rays: RowRays<'_>, out: &mut Row) {
        // One loop per shape, each with its shape's test inlined (no match in the loop).
        let within = |shape: Shape| move |p| shape.contains(p, EXIT_MARGIN);
        match self.trim {
            None => self.row_inside(rays, out, |_| true),
            Some(Shape::Hexahedron) => self.row_inside(rays, out, within(Shape::Hexahedron)),
            Some(Shape::Tetrahedron) => self.row_inside(rays, out, within(Shape::Tetrahedron)),
            Some(Shape::Wedge) => self.row_inside(rays, out, within(Shape::Wedge)),
        }
    }

    /// [`QuadTest::row`] with the points' local coordinates tested by `inside`.
    #[inline(always)]
    fn row_inside(
        &self,
        rays: RowRays<'_>,
        out: &mut Row,
        inside: impl Fn([f64; 3]) -> bool + Copy,
    ) {
        let [x, y, z] = rays.dir;
        let n = x.len().min(y.len()).min(z.len());
        let (t, off, on, along) = (
            &mut out.t[..n],
            &mut out.offset[..n],
            &mut out.on[..n],
            &mut out.along[..n],
        );
        match rays.origin {
            Origins::Shared(o) => {
                let at = self.at_origin(o);
                for i in 0..n {
                    (t[i], off[i], on[i], along[i]) = self.test([x[i], y[i], z[i]], at, inside);
                }
            }
            Origins::PerRay([ox, oy, oz]) => {
                for i in 0..n.min(ox.len()).min(oy.len()).min(oz.len()) {
                    let at = self.at_origin([ox[i], oy[i], oz[i]]);
                    (t[i], off[i], on[i], along[i]) = self.test([x[i], y[i], z[i]], at, inside);
                }
            }
        }
    }

    /// Where `ray` meets the quad, the [`Fragment::offset`] of that point and whether the
    /// normal points along the ray, or `None` where it misses the quad (or its trimmed part),
    /// grazes it, or meets it behind the eye.
    #[cfg(test)]
    fn hit(&self, ray: &Ray) -> Option<(f64, f32, bool)> {
        let mut out = Row::default();
        let ([x, y, z], [ox, oy, oz]) = (ray.dir, ray.origin);
        let rays = RowRays {
            dir: [&[x], &[y], &[z]],
            origin: Origins::PerRay([&[ox], &[oy], &[oz]]),
        };
        self.row(rays, &mut out);
        out.on[0].then_some((out.t[0], out.offset[0] as f32, out.along[0]))
    }
}

impl<'a> Pass<'a> {
    /// The pass of `samples` (of `ds` and `isos`): samples ordered cell by cell front to back
    /// (the paper's order; it breaks quad-depth ties).
    fn new(
        ds: &'a Dataset,
        samples: &'a Samples,
        isos: &'a Isovalues,
        camera: &Camera,
        size: (u32, u32),
        params: &Params,
        depth: DepthMode,
    ) -> Self {
        // Each sample's key computed once (the cell's squared distance, the cell, the sample's
        // place: the stable order of the cells' distances), sorted in parallel.
        let mut keyed: Vec<(f64, u32, usize)> = samples
            .samples
            .par_iter()
            .enumerate()
            .map(|(i, s)| {
                let c = sub(ds.cells[s.cell as usize].to_world.b, camera.eye);
                (dot(c, c), s.cell, i)
            })
            .collect();
        keyed.par_sort_unstable_by(|a, b| {
            a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2))
        });
        let order: Vec<&Sample> = keyed.par_iter().map(|k| &samples.samples[k.2]).collect();
        let rays = camera.pixel_rays(size.0, size.1);
        let quads: Vec<Quad> = order.par_iter().map(|s| Quad::of(s)).collect();
        // The footprints in parallel (four projections each); quads wholly beyond a clip plane
        // have none (no fragment of theirs could be kept).
        let footprints = order
            .par_iter()
            .zip(&quads)
            .map(|(s, q)| {
                if !params.clip.is_empty() && params.clip.margin(s.position) < -q.reach {
                    return None;
                }
                Footprint::of(s, &rays, size.0, size.1)
            })
            .collect();
        Self {
            ds,
            isos,
            size,
            rays,
            quads,
            footprints,
            trim: one_surface(ds.cells.len(), &order),
            order,
            n_n2: params.n_n2,
            tol: field_tolerance(params.eps2, ds.field_range),
            cos_max: params.max_angle_deg.to_radians().cos(),
            depth,
            clip: params.clip,
            keep: Keep::Nearest,
        }
    }

    /// The refined hit of one fragment, or the test it failed: Newton along the ray
    /// (Eq. 3) in local coordinates from the quad point (so that no large local coordinate
    /// cancels, as on the GPU), converged, in front of the eye, inside the cell, its gradient
    /// within the angle threshold of the sample's normal (else it jumped to another sheet), and
    /// on the kept side of every clip plane.
    fn refine(&self, f: &Fragment, ray: &Ray) -> Result<Best, Failure> {
        let s = self.order[f.sample as usize];
        let hit = self.refine_from(s.cell, s.surface, f.depth(), ray)?;
        if dot(hit.normal, s.normal) >= self.cos_max {
            Ok(hit)
        } else {
            Err(Failure::Turned)
        }
    }

    /// The hit of isovalue `surface` in cell `cell` along `ray`, refined from the depth `t0`:
    /// [`Pass::refine`]'s tests but the normal's, which the caller makes.
    fn refine_from(&self, cell: u32, surface: u8, t0: f64, ray: &Ray) -> Result<Best, Failure> {
        let c = &self.ds.cells[cell as usize];
        let iso = self.isos.values()[usize::from(surface)];
        let p0 = c.to_local.apply(add_scaled(ray.origin, t0, ray.dir));
        let d = c.to_local.linear(ray.dir);
        let (u, g) = refine(&c.poly, c.shape, p0, d, iso, self.n_n2, self.tol)?;
        let t = t0 + u;
        if !t.is_finite()
            || t <= 0.0
            || !self.clip.keeps(add_scaled(ray.origin, t, ray.dir))
            || !c.shape.contains(add_scaled(p0, u, d), FRAGMENT_INSIDE_TOL)
        {
            return Err(Failure::Outside);
        }
        let normal = normalize(c.world_gradient(g));
        Ok(Best {
            t,
            normal,
            cell,
            surface,
            dir: ray.dir,
        })
    }

    /// One tile: every quad's fragments in it first (the ray–quad test only), then, pixel by
    /// pixel, the fragments refined until the pixel is decided ([`Pass::nearest`]) — with
    /// quad depth (the paper's) the first in quad-depth order that passes every test wins;
    /// with exact depth the nearest hit wins, and refinement stops at the first fragment whose
    /// quad lies farther behind the best hit than its own half-diagonal (a refinement that
    /// moves back farther than its quad's size has left its sample's sheet).
    fn tile(&self, tile: usize, list: &[u32], tx: u32, scratch: &mut Scratch) -> TileResult {
        if list.is_empty() {
            return (Vec::new(), Stats::default()); // no quad covers the tile: its rays unused
        }
        let (width, height) = self.size;
        let (bx, by) = (tile as u32 % tx, tile as u32 / tx);
        let (ox, oy) = (bx * TILE, by * TILE);
        let (tw, th) = (TILE.min(width - ox), TILE.min(height - oy));
        let Scratch {
            rays,
            dirs,
            origins,
            row,
            fragments,
            grouped,
            start,
        } = scratch;
        rays.clear();
        for y in oy..oy + th {
            for x in ox..ox + tw {
                rays.push(self.rays.ray(x, y));
            }
        }
        let shared = self.rays.shared_origin();
        for (i, (d, o)) in dirs.iter_mut().zip(origins.iter_mut()).enumerate() {
            d.clear();
            d.extend(rays.iter().map(|r| r.dir[i]));
            o.clear();
            if shared.is_none() {
                o.extend(rays.iter().map(|r| r.origin[i]));
            }
        }
        fragments.clear();
        for &k in list {
            let s = self.order[k as usize];
            let Some(footprint) = &self.footprints[k as usize] else {
                continue; // not binned
            };
            let rect = footprint.rect;
            let quad = QuadTest::new(
                s,
                &self.ds.cells[s.cell as usize],
                self.trim[s.cell as usize],
            );
            for y in rect[1].max(oy)..rect[3].min(oy + th) {
                let xs = footprint.span(y);
                let (x0, x1) = (xs.start.max(ox), xs.end.min(ox + tw));
                if x0 >= x1 {
                    continue;
                }
                let (x0, x1) = (x0 - ox, x1 - ox);
                let first = ((y - oy) * tw + x0) as usize;
                let span = first..first + (x1 - x0) as usize;
                let rays = RowRays {
                    dir: columns(dirs, &span),
                    origin: shared
                        .map_or_else(|| Origins::PerRay(columns(origins, &span)), Origins::Shared),
                };
                quad.row(rays, row);
                for (i, slot) in span.enumerate() {
                    if row.on[i] {
                        fragments.push(Fragment {
                            slot: slot as u16,
                            along: row.along[i],
                            sample: k,
                            t_quad: row.t[i] as f32,
                            offset: row.offset[i] as f32,
                        });
                    }
                }
            }
        }
        let mut stats = Stats {
            fragments: fragments.len() as u64,
            ..Stats::default()
        };
        // The fragments of each pixel together (a counting sort by pixel, in quad order).
        let n = (tw * th) as usize;
        start.clear();
        start.resize(n + 1, 0);
        for f in fragments.iter() {
            start[f.slot as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        // Every place of `grouped[..len]` is written below: it only grows (from the first
        // fragment's copies), what a former tile left there is overwritten.
        if let Some(&f) = fragments.first() {
            grouped.resize(grouped.len().max(fragments.len()), f);
        }
        for f in fragments.iter() {
            // `start[slot]` walks through the slot's range, to its end.
            grouped[start[f.slot as usize]] = *f;
            start[f.slot as usize] += 1;
        }
        // Each start moved to its range's end, the next range's beginning: shift back.
        start.copy_within(0..n, 1);
        start[0] = 0;
        // A frame's tile keeps at most one hit per pixel: room for all, no growing.
        let mut pixels = Vec::with_capacity(match self.keep {
            Keep::Nearest => n,
            Keep::Layers { .. } => 0,
        });
        for slot in 0..n {
            let group = &mut grouped[start[slot]..start[slot + 1]];
            let ray = &rays[slot];
            let index = (oy + slot as u32 / tw) * width + ox + slot as u32 % tw;
            match self.keep {
                Keep::Nearest => {
                    if let Some(b) = self.nearest(group, ray, &mut stats) {
                        pixels.push((index, b));
                    }
                }
                Keep::Layers { opaque, merge } => {
                    let layers = self.layers(group, ray, &mut stats, opaque, merge);
                    pixels.extend(layers.into_iter().map(|b| (index, b)));
                }
            }
        }
        (pixels, stats)
    }

    /// The half-diagonal of the quad of fragment `f`: how far behind its quad a hit of its
    /// sample's sheet can lie.
    fn reach(&self, f: &Fragment) -> f64 {
        self.quads[f.sample as usize].reach
    }

    /// Whether fragment `f` belongs to the sheet of `hit`: a quad of the same
    /// cell and surface within its reach of the hit, whose normal lies on the same side of the
    /// ray (a fold's other crossing, where the ray leaves the surface it entered, has the
    /// gradient on the other side). Along a ray the crossings of one isovalue alternate sides,
    /// so such a fragment, where it converges, converges to that crossing again — unless the
    /// surface folds twice within the quad's reach, finer than the quad sizing resolves. A
    /// neighbouring cell's sheet is another: in discontinuous (DG) data the two differ at
    /// their common face.
    fn same_sheet(&self, f: &Fragment, hit: &Best) -> bool {
        let q = &self.quads[f.sample as usize];
        q.surface == hit.surface
            && q.cell == hit.cell
            && (f.depth() - hit.t).abs() <= q.reach
            && f.along == hit.along()
    }

    /// Whether fragment `f` is like `g`, along the same ray: a quad of the same cell, surface
    /// and side of the ray, met no nearer its sample than `g`'s (where the tangent quad lies
    /// no closer to the surface), its depth within half the larger quad's half-diagonal of
    /// `g`'s — both quads stand on the sheet near where the ray passes, and Newton's method
    /// from either start heads for the same root. Where `g`'s failed with a failure its like
    /// share ([`Failure::shared`]: the root lies outside the cell), `f` is not refined: on the
    /// PyFR scene at s_q 1.5, 16% of the refinements were of such fragments, and 0.03% of them
    /// passed (of those like a central fragment that failed in any way 0.13%, 105 of 81 000;
    /// without the offset and half-diagonal conditions 0.26%).
    fn fails_like(&self, f: &Fragment, g: &Fragment) -> bool {
        let (a, b) = (
            &self.quads[f.sample as usize],
            &self.quads[g.sample as usize],
        );
        a.cell == b.cell
            && a.surface == b.surface
            && f.along == g.along
            && f.offset >= g.offset
            && (f.depth() - g.depth()).abs() <= 0.5 * a.reach.max(b.reach)
    }

    /// The fragment of a pixel refined first (its index in `group`): of the fragments within
    /// the nearest one's reach of it (the front sheet's quads), the one that meets its quad
    /// nearest its sample, where the tangent quad lies closest to the surface and Newton's
    /// method converges in a step. The nearest fragment by quad depth is of the quad that lies
    /// most in front: on a convex sheet that of the farthest sample, whose refinement most
    /// often fails.
    fn central(&self, group: &[Fragment]) -> usize {
        let front = (0..group.len())
            .min_by(|&a, &b| group[a].quad_order(&group[b]))
            .unwrap_or(0);
        let end = group[front].depth() + self.reach(&group[front]);
        (0..group.len())
            .filter(|&k| group[k].depth() <= end)
            .min_by(|&a, &b| {
                let (fa, fb) = (&group[a], &group[b]);
                fa.offset
                    .total_cmp(&fb.offset)
                    .then(fa.sample.cmp(&fb.sample))
            })
            .unwrap_or(front)
    }

    /// A pixel's hit: its fragments (`group`) refined until it is decided (see
    /// [`Pass::tile`]), the [`Pass::central`] one first.
    ///
    /// With quad depth the first fragment in quad-depth order that passes every test wins.
    /// Where the central fragment converges and every fragment in front of it belongs to its
    /// hit's sheet ([`Pass::same_sheet`]), that first one, wherever it passes, converges to the
    /// same crossing: the central hit is the pixel's, after one refinement. Else the fragments
    /// are refined in quad-depth order (the central one's result reused); where the central
    /// one failed, those like a fragment whose ray's root lay outside its cell
    /// ([`Failure::shared`], [`Pass::fails_like`]) are skipped.
    ///
    /// With exact depth the nearest hit wins: after the central fragment, the rest in
    /// quad-depth order until one's quad lies farther behind the best hit than its
    /// half-diagonal, the fragments of the sheet of a hit already found, and those like a
    /// fragment whose root lay outside its cell, skipped.
    fn nearest(&self, group: &mut [Fragment], ray: &Ray, stats: &mut Stats) -> Option<Best> {
        if group.is_empty() {
            return None;
        }
        let central = group[self.central(group)];
        stats.refined += 1;
        let first = self.refine(&central, ray);
        match self.depth {
            DepthMode::Quad => self.first_passing(group, ray, stats, central, first),
            DepthMode::Exact => self.nearest_hit(group, ray, stats, central, first),
        }
    }

    /// [`Pass::nearest`] with quad depth, the central fragment refined to `first`.
    fn first_passing(
        &self,
        group: &mut [Fragment],
        ray: &Ray,
        stats: &mut Stats,
        central: Fragment,
        first: Result<Best, Failure>,
    ) -> Option<Best> {
        let in_front = |f: &Fragment| f.quad_order(&central).is_lt();
        let hit = match first {
            Ok(hit) => hit,
            Err(why) => {
                // The central fragment failed: the fragments in quad-depth order, but those
                // like one that failed where the ray's root lies outside the cell.
                let mut failed = Recent::default();
                failed.fail(central, why);
                for k in 0..group.len() {
                    nearest_to_front(group, k);
                    let f = group[k];
                    if f.sample == central.sample || failed.any(|g| self.fails_like(&f, g)) {
                        continue;
                    }
                    stats.refined += 1;
                    match self.refine(&f, ray) {
                        Ok(hit) => return Some(hit),
                        Err(why) => failed.fail(f, why),
                    }
                }
                return None;
            }
        };
        // Past the last fragment in front of the central one that is not of its hit's sheet,
        // the first one that passes converges to the central hit: only the fragments up to
        // that one are refined, in quad-depth order (none, mostly).
        let last = group
            .iter()
            .filter(|f| in_front(f) && !self.same_sheet(f, &hit))
            .copied()
            .max_by(Fragment::quad_order);
        let Some(last) = last else {
            return Some(hit);
        };
        let mut m = 0;
        for k in 0..group.len() {
            if group[k].quad_order(&last).is_le() {
                group.swap(k, m);
                m += 1;
            }
        }
        let ahead = &mut group[..m];
        ahead.sort_unstable_by(Fragment::quad_order);
        for f in ahead.iter() {
            stats.refined += 1;
            if let Ok(hit) = self.refine(f, ray) {
                return Some(hit);
            }
        }
        Some(hit)
    }

    /// [`Pass::nearest`] with exact depth, the central fragment refined to `first`.
    fn nearest_hit(
        &self,
        group: &mut [Fragment],
        ray: &Ray,
        stats: &mut Stats,
        central: Fragment,
        first: Result<Best, Failure>,
    ) -> Option<Best> {
        // The hits found and the fragments whose failure their like share (the first few of
        // each: a pixel's fragments reach only a few cells' sheets).
        let (mut found, mut failed) = (Recent::default(), Recent::default());
        let mut best = remember(&mut found, &mut failed, central, first);
        for k in 0..group.len() {
            nearest_to_front(group, k);
            let f = group[k];
            if let Some(b) = best {
                if f.depth() - self.reach(&f) > b.t {
                    break;
                }
            }
            if f.sample == central.sample
                || found.any(|h| self.same_sheet(&f, h))
                || failed.any(|g| self.fails_like(&f, g))
            {
                continue;
            }
            stats.refined += 1;
            if let Some(hit) = remember(&mut found, &mut failed, f, self.refine(&f, ray)) {
                if best.is_none_or(|b| hit.t < b.t) {
                    best = Some(hit);
                }
            }
        }
        best
    }

    /// A pixel's layers: its fragments refined in quad-depth order until the next one's quad
    /// lies farther behind the nearest opaque hit than its half-diagonal (those of a crossing
    /// already found skipped, see the loop); the hits sorted by
    /// depth, a hit within `merge` of a kept one of the same surface dropped (the same root
    /// found from another quad or cell), and nothing kept behind the first opaque hit.
    fn layers(
        &self,
        group: &mut [Fragment],
        ray: &Ray,
        stats: &mut Stats,
        opaque: &[bool],
        merge: f64,
    ) -> Vec<Best> {
        let mut hits: Vec<Best> = Vec::new();
        let mut stop = f64::INFINITY;
        for k in 0..group.len() {
            nearest_to_front(group, k);
            let f = group[k];
            let reach = self.reach(&f);
            if f.depth() - reach > stop {
                break;
            }
            // A quad of a surface this ray already crosses within the quad's reach, in the same
            // direction (the field's gradient on the same side of the ray): its fragment
            // converges to that crossing again (a sheet's neighbouring quads overlap about
            // n_s^(1/3) deep), so it is not refined. A fold's other crossing, where the ray
            // leaves the surface it entered, has the gradient on the other side.
            if hits.iter().any(|h| self.same_sheet(&f, h)) {
                continue;
            }
            stats.refined += 1;
            let Ok(hit) = self.refine(&f, ray) else {
                continue;
            };
            if Layers::is_opaque(opaque, hit.surface) {
                stop = stop.min(hit.t);
            }
            hits.push(hit);
        }
        hits.sort_by(|a, b| a.t.total_cmp(&b.t));
        let mut kept: Vec<Best> = Vec::with_capacity(hits.len());
        for h in hits {
            if h.t > stop {
                break;
            }
            if !kept
                .iter()
                .any(|k| k.surface == h.surface && h.t - k.t <= merge)
            {
                kept.push(h);
            }
        }
        kept
    }
}

/// The first [`RECENT`] hits (or failed fragments) of a pixel's refinements; the rest are
/// not remembered (a fragment of their sheet is refined again, at a cost and to the same
/// result).
struct Recent<T> {
    items: [Option<T>; RECENT],
    len: usize,
}

/// How many hits, or failed fragments, a pixel's refinements remember ([`Recent`]): a pixel's
/// fragments reach only a few cells' sheets.
const RECENT: usize = 8;

impl<T: Copy> Default for Recent<T> {
    fn default() -> Self {
        Self {
            items: [None; RECENT],
            len: 0,
        }
    }
}

impl<T: Copy> Recent<T> {
    /// Remembers `item`, where it is one and there is room.
    fn push(&mut self, item: Option<T>) {
        if item.is_some() && self.len < RECENT {
            self.items[self.len] = item;
            self.len += 1;
        }
    }

    /// Whether any remembered item satisfies `p`.
    fn any(&self, p: impl Fn(&T) -> bool) -> bool {
        self.items[..self.len].iter().flatten().any(p)
    }
}

impl Recent<Fragment> {
    /// Remembers fragment `f`, whose refinement failed with `why`, where the fragments like
    /// it share that failure ([`Failure::shared`]).
    fn fail(&mut self, f: Fragment, why: Failure) {
        self.push(why.shared().then_some(f));
    }
}

/// Remembers the refinement of fragment `f` to `hit`: a hit in `found`, a failure that the
/// fragments like `f` share ([`Failure::shared`]) in `failed`; the hit, if any.
fn remember(
    found: &mut Recent<Best>,
    failed: &mut Recent<Fragment>,
    f: Fragment,
    hit: Result<Best, Failure>,
) -> Option<Best> {
    if let Err(why) = hit {
        failed.fail(f, why);
    }
    found.push(hit.ok());
    hit.ok()
}

/// What a pixel keeps: its nearest hit (a frame), or every crossing through the first opaque
/// one (layers, for translucency).
#[derive(Clone, Copy)]
enum Keep<'o> {
    Nearest,
    Layers { opaque: &'o [bool], merge: f64 },
}

/// Every quad's screen rectangle binned into the image's tiles (row by row of tiles): each
/// tile's list of samples whose [`Footprint`] it overlaps.
fn bins(pass: &Pass<'_>) -> Vec<Vec<u32>> {
    let (width, height) = pass.size;
    let (tx, ty) = (width.div_ceil(TILE), height.div_ceil(TILE));
    let mut bins: Vec<Vec<u32>> = vec![Vec::new(); (tx * ty) as usize];
    for (k, footprint) in pass.footprints.iter().enumerate() {
        let Some(Footprint { rect, .. }) = footprint else {
            continue;
        };
        for by in rect[1] / TILE..rect[3].div_ceil(TILE).min(ty) {
            for bx in rect[0] / TILE..rect[2].div_ceil(TILE).min(tx) {
                bins[(by * tx + bx) as usize].push(k as u32);
            }
        }
    }
    bins
}

/// Runs `pass` over the tiles `tiles` of `bins` in parallel: each tile's kept fragments
/// (pixel index, hit; a pixel's in front-to-back order) and its work counts.
fn run(pass: &Pass<'_>, bins: &[Vec<u32>], tiles: std::ops::Range<usize>) -> Vec<TileResult> {
    let tx = pass.size.0.div_ceil(TILE);
    tiles
        .into_par_iter()
        .map_init(Scratch::default, |scratch, tile| {
            pass.tile(tile, &bins[tile], tx, scratch)
        })
        .collect()
}

/// Adds the work counts of `tiles` to `stats`.
fn count(stats: &mut Stats, tiles: &[TileResult]) {
    for (_, st) in tiles {
        stats.fragments += st.fragments;
        stats.refined += st.refined;
    }
}

/// A hit's normal turned to face the viewer.
fn facing(b: &Best) -> [f64; 3] {
    if dot(b.normal, b.dir) > 0.0 {
        b.normal.map(|x| -x)
    } else {
        b.normal
    }
}

/// Renders the samples of phase 1 (of `ds` and `isos`): the frame of their quads' fragments
/// (each tile's decided pixel by pixel, `Pass::tile`), then mended from each pixel's
/// neighbours' hits (`mend`); the [module docs](self) tell how.
///
/// # Errors
/// [`CoreError::FrameSize`] for an impossible frame size.
pub fn render(
    ds: &Dataset,
    samples: &Samples,
    isos: &Isovalues,
    camera: &Camera,
    (width, height): (u32, u32),
    params: &Params,
    depth: DepthMode,
) -> Result<(Frame, Stats), CoreError> {
    ihos_core::frame::check_size(width, height)?;
    let pass = Pass::new(ds, samples, isos, camera, (width, height), params, depth);
    let (mut frame, mut stats) = draw(&pass)?;
    mend(&pass, &mut frame, &mut stats);
    Ok((frame, stats))
}

/// The frame of `pass`'s fragments, each pixel decided by its own ([`Pass::tile`]).
///
/// # Errors
/// [`CoreError::FrameSize`] for an impossible frame size.
fn draw(pass: &Pass<'_>) -> Result<(Frame, Stats), CoreError> {
    let (width, height) = pass.size;
    let bins = bins(pass);
    // A band of the frame is a row of tiles, run (in parallel) and written by the band's
    // worker as soon as they are done: their hits are still in the cache, and the memory they
    // took is reused by the next band's.
    let tx = width.div_ceil(TILE) as usize;
    let stats = std::sync::Mutex::new(Stats::default());
    let frame = Frame::from_bands(width, height, BACKGROUND, TILE, |k, band| {
        let tiles = run(pass, &bins, k * tx..(k + 1) * tx);
        for (pixels, _) in &tiles {
            for &(i, b) in pixels {
                band.show(
                    i as usize - band.first,
                    b.t,
                    facing(&b),
                    b.cell,
                    b.surface,
                    b.dir,
                );
            }
        }
        count(&mut stats.lock().unwrap_or_else(|e| e.into_inner()), &tiles);
    })?;
    let stats = stats.into_inner().unwrap_or_else(|e| e.into_inner());
    Ok((frame, stats))
}

/// One row's mended pixels (index, hit, whether it replaced a hit) and the refinements tried.
type MendedRow = (Vec<(usize, Best, bool)>, u64);

/// How much nearer than a pixel's hit a neighbour's must lie, as a fraction of the pixel's
/// depth, for [`mend`] to look for the neighbour's sheet along the pixel's ray, and the
/// sheet's hit found there to replace the pixel's: far more than the hits' own error (about
/// 10⁻¹⁴ of the diameter), far less than the gap between two sheets.
const NEARER: f64 = 1e-6;

/// Whether depth `a` lies nearer than depth `t` by more than [`NEARER`] of `t`.
fn nearer(a: f64, t: f64) -> bool {
    a < t * (1.0 - NEARER)
}

/// Whether the tangent plane of the hit of pixel `n` of `image` (`width` wide) meets `ray`
/// (another pixel's) nearer than that pixel's hit at depth `t`, by more than [`NEARER`] of
/// `t` (or not at all: a plane along the ray): whether the neighbour's sheet, continued
/// across to this ray, passes in front of this pixel's hit. Where two cells' pieces of one
/// smooth sheet meet, a neighbour's hit lies nearer along its own ray wherever the sheet
/// slopes towards the eye, but its plane meets this ray within the sheet's curvature of this
/// hit: on `large`, 28 000 of the 48 000 refinements the mending tried were of such
/// neighbours (none of them found a nearer hit).
fn plane_nearer(pass: &Pass<'_>, image: &Frame, n: usize, width: usize, ray: &Ray, t: f64) -> bool {
    let theirs = pass.rays.ray((n % width) as u32, (n / width) as u32);
    let normal = image.normal[n].map(f64::from);
    let at = add_scaled(theirs.origin, image.depth[n], theirs.dir);
    let meets = dot(sub(at, ray.origin), normal) / dot(ray.dir, normal);
    !meets.is_finite() || nearer(meets, t)
}

/// Mends `frame` from each pixel's neighbours (left, right, above, below): a pixel that no
/// fragment hit but a neighbour did (a hole), and a pixel whose hit lies behind a neighbour's
/// of another cell or isovalue by more than [`NEARER`] of its depth, both along their own
/// rays and along its own by the neighbour's tangent plane ([`plane_nearer`]) — a sheet
/// behind, seen where the nearer one's quads left it uncovered — gets, of those neighbours' hits refined
/// along its own ray — in the neighbour's cell, towards its isovalue, from its depth (a start
/// as close as the surface is smooth) — the nearest that passes [`Pass::refine`]'s tests with
/// its normal within the angle threshold of the neighbour's, where it is nearer than the
/// pixel's own. Such a hit is a root of the cell's polynomial on the pixel's ray, inside the
/// cell, as any other: where the quads left a pixel of a sheet uncovered, or covered it only
/// with fragments whose refinement failed (at a silhouette, where the rays graze the surface),
/// it shows the sheet; where the ray misses that sheet (past a silhouette, or past the edge
/// of a cell's sheet where the next cell's lies behind) the refinement fails and the pixel
/// keeps what it had. The frame as it was is mended, not what the mending changes (one pass).
/// On the five benchmark scenes the thinning's coarser rule for cells of one surface
/// ([`crate::thinning::ONE_SURFACE`]) left up to 0.012% of the pixels holes without this,
/// 0.004% with it, and the pixels on another sheet than the exact renderer's 2–20 of 1024²
/// (0–15 before the rule, 2–41 with it and only the holes filled); 3–7 ms of a 1024² frame
/// (docs/perf-history.md).
fn mend(pass: &Pass<'_>, frame: &mut Frame, stats: &mut Stats) {
    let (width, height) = (frame.width as usize, frame.height as usize);
    let image: &Frame = frame;
    // Which pixels are hit, a bit each (64 to a word, rows apart): the scan finds the
    // candidates (hit, or next to a hit) in these, not in the frame's depths.
    let words = width.div_ceil(64);
    let shown: Vec<u64> = (0..height * words)
        .into_par_iter()
        .map(|k| {
            let (y, x0) = (k / words, 64 * (k % words));
            (x0..width.min(x0 + 64))
                .filter(|&x| image.hit(y * width + x))
                .fold(0, |bits, x| bits | 1 << (x - x0))
        })
        .collect();
    let found: Vec<MendedRow> = (0..height)
        .into_par_iter()
        .map(|y| {
            let (mut hits, mut refined) = (Vec::new(), 0);
            let row = |y: usize| &shown[y * words..(y + 1) * words];
            let (this, above, below) = (
                row(y),
                (y > 0).then(|| row(y - 1)),
                (y + 1 < height).then(|| row(y + 1)),
            );
            for w in 0..words {
                // The pixels hit and those with a hit neighbour: left, right (across the
                // words' edges), above, below.
                let left = this[w] << 1 | w.checked_sub(1).map_or(0, |v| this[v] >> 63);
                let right = this[w] >> 1 | this.get(w + 1).map_or(0, |v| v << 63);
                let near = left | right | above.map_or(0, |r| r[w]) | below.map_or(0, |r| r[w]);
                let mut pixels = near | this[w];
                while pixels != 0 {
                    let x = 64 * w + pixels.trailing_zeros() as usize;
                    pixels &= pixels - 1;
                    if x >= width {
                        break;
                    }
                    let i = y * width + x;
                    let shows = |n: usize| (image.cell[n], image.surface[n]);
                    // Most hit pixels: inside a sheet, all four neighbours showing its cell's.
                    if (1..width - 1).contains(&x)
                        && (1..height - 1).contains(&y)
                        && [i - 1, i + 1, i - width, i + width]
                            .iter()
                            .all(|&n| shows(n) == shows(i))
                        && image.hit(i)
                    {
                        continue;
                    }
                    let own = image.hit(i).then(|| image.depth[i]);
                    let ray = std::cell::OnceCell::new();
                    let ray = || *ray.get_or_init(|| pass.rays.ray(x as u32, y as u32));
                    let behind = |n: usize| match own {
                        None => true,
                        Some(t) => {
                            shows(n) != shows(i)
                                && nearer(image.depth[n], t)
                                && plane_nearer(pass, image, n, width, &ray(), t)
                        }
                    };
                    let neighbours = [
                        (x > 0).then(|| i - 1),
                        (x + 1 < width).then(|| i + 1),
                        (y > 0).then(|| i - width),
                        (y + 1 < height).then(|| i + width),
                    ]
                    .map(|n| n.filter(|&n| image.hit(n) && behind(n)));
                    if neighbours.iter().all(Option::is_none) {
                        continue;
                    }
                    let ray = ray();
                    let mut best: Option<Best> = None;
                    for n in neighbours.into_iter().flatten() {
                        refined += 1;
                        let kept = image.normal[n].map(f64::from);
                        let hit = pass
                            .refine_from(image.cell[n], image.surface[n], image.depth[n], &ray)
                            .ok()
                            .filter(|h| dot(facing(h), kept) >= pass.cos_max);
                        if let Some(h) = hit {
                            if best.is_none_or(|b| h.t < b.t) {
                                best = Some(h);
                            }
                        }
                    }
                    if let Some(t) = own {
                        best = best.filter(|b| nearer(b.t, t));
                    }
                    hits.extend(best.map(|b| (i, b, own.is_some())));
                }
            }
            (hits, refined)
        })
        .collect();
    let mut band = frame.band();
    for (hits, refined) in found {
        stats.refined += refined;
        for (i, b, replaced) in hits {
            if replaced {
                stats.nearer += 1;
            } else {
                stats.filled += 1;
            }
            band.show(i, b.t, facing(&b), b.cell, b.surface, b.dir);
        }
    }
}

/// The layers of the samples of phase 1 (see [`ihos_core::Backend::phase2_layers`]): every
/// crossing along each pixel's ray through the first of a surface with `opaque[surface]`,
/// crossings of one surface within `merge` taken as one.
///
/// # Errors
/// [`CoreError::FrameSize`] for an impossible frame size.
#[expect(
    clippy::too_many_arguments,
    reason = "render's inputs and the layers' rule"
)]
pub fn layers(
    ds: &Dataset,
    samples: &Samples,
    isos: &Isovalues,
    camera: &Camera,
    (width, height): (u32, u32),
    params: &Params,
    opaque: &[bool],
    merge: f64,
) -> Result<(Layers, Stats), CoreError> {
    ihos_core::frame::check_size(width, height)?;
    let mut pass = Pass::new(
        ds,
        samples,
        isos,
        camera,
        (width, height),
        params,
        DepthMode::Exact,
    );
    pass.keep = Keep::Layers { opaque, merge };
    let bins = bins(&pass);
    let tiles = run(&pass, &bins, 0..bins.len());
    let mut stats = Stats::default();
    count(&mut stats, &tiles);
    let mut pixels: Vec<Vec<Layer>> = vec![Vec::new(); width as usize * height as usize];
    for (hits, _) in tiles {
        for (i, b) in hits {
            pixels[i as usize].push(Layer {
                t: b.t,
                normal: facing(&b).map(|x| x as f32),
                cell: b.cell,
                surface: b.surface,
            });
        }
    }
    Ok((Layers::from_pixels(width, height, pixels), stats))
}

#[cfg(test)]
mod tests {
    use super::*;
    use ihos_core::{NoProgress, PreparedDataset, Projection};
    use ihos_poly::Family;

    /// Every fragment refined, in the paper's order, the accepted one of least test depth
    /// winning each pixel (the quad's, or the hit's): what refining front to back until the
    /// pixel is decided must reproduce.
    fn refine_everything(pass: &Pass<'_>) -> Vec<Option<(f64, Best)>> {
        let pixels = every_fragment(pass);
        let mut best: Vec<Option<(f64, Best)>> = vec![None; pixels.len()];
        for (i, group) in pixels.into_iter().enumerate() {
            let ray = pixel_ray(pass, i);
            for f in group {
                let Ok(hit) = pass.refine(&f, &ray) else {
                    continue;
                };
                let test = if pass.depth == DepthMode::Quad {
                    f.depth()
                } else {
                    hit.t
                };
                if best[i].is_none_or(|(d, _)| test < d) {
                    best[i] = Some((test, hit));
                }
            }
        }
        best
    }

    /// The ray of pixel `i` (row-major) of `pass`'s frame.
    fn pixel_ray(pass: &Pass<'_>, i: usize) -> Ray {
        let w = pass.size.0 as usize;
        pass.rays.ray((i % w) as u32, (i / w) as u32)
    }

    /// Every quad's fragments, pixel by pixel (row-major), in the samples' order.
    fn every_fragment(pass: &Pass<'_>) -> Vec<Vec<Fragment>> {
        let (width, height) = pass.size;
        let mut pixels = vec![Vec::new(); (width * height) as usize];
        for (k, s) in pass.order.iter().enumerate() {
            let Some(Footprint { rect, .. }) = pass.footprints[k] else {
                continue;
            };
            let cell = s.cell as usize;
            let quad = QuadTest::new(s, &pass.ds.cells[cell], pass.trim[cell]);
            for y in rect[1]..rect[3] {
                for x in rect[0]..rect[2] {
                    let Some((t_quad, offset, along)) = quad.hit(&pass.rays.ray(x, y)) else {
                        continue;
                    };
                    pixels[(y * width + x) as usize].push(Fragment {
                        slot: 0,
                        along,
                        sample: k as u32,
                        t_quad: t_quad as f32,
                        offset,
                    });
                }
            }
        }
        pixels
    }

    /// The quad-depth pass of a scene of [`first_scenes`] at the default parameters, `size`²
    /// pixels.
    fn default_pass<'a>(
        data: &'a PreparedDataset,
        samples: &'a Samples,
        isos: &'a Isovalues,
        camera: &Camera,
        size: u32,
    ) -> Pass<'a> {
        Pass::new(
            data.dataset(),
            samples,
            isos,
            camera,
            (size, size),
            &Params::default(),
            DepthMode::Quad,
        )
    }

    /// The first three test scenes, prepared, with their isovalue, phase 1's samples at the
    /// default parameters and a camera framing each.
    fn first_scenes() -> Vec<(PreparedDataset, Isovalues, Samples, Camera)> {
        let scenes = ihos_testkit::scenes().into_iter().take(3);
        scenes
            .map(|(ds, iso)| {
                let data = PreparedDataset::new(ds);
                let isos = Isovalues::new(vec![iso]).unwrap();
                let samples = crate::phase1::run(&data, &isos, &Params::default(), &NoProgress);
                let camera = Camera::framing(data.bounds());
                (data, isos, samples, camera)
            })
            .collect()
    }

    #[test]
    fn refining_until_decided_equals_refining_every_fragment() {
        let size = 96;
        let params = Params::default();
        for (data, isos, samples, camera) in first_scenes() {
            let ds = data.dataset();
            for depth in [DepthMode::Quad, DepthMode::Exact] {
                let pass = Pass::new(ds, &samples, &isos, &camera, (size, size), &params, depth);
                let (frame, stats) = draw(&pass).unwrap();
                let all = refine_everything(&pass);
                let tag = format!("{} {depth:?}", ds.source);
                // The same pixels hit, at the same crossing: the fragment that decides a pixel
                // may be another of the same sheet (the central one, or the nearest of those
                // refined), whose refinement converged to that crossing within the convergence
                // test's accuracy (steps of CONVERGED_STEP, polished: about its square).
                let tol = 1e-6 * data.diameter();
                let differ = (0..all.len())
                    .filter(|&i| match all[i] {
                        None => frame.hit(i),
                        Some((_, b)) => !frame.hit(i) || (frame.depth[i] - b.t).abs() > tol,
                    })
                    .count();
                println!(
                    "{tag}: {} fragments, {} refined, {differ} pixels differ",
                    stats.fragments, stats.refined
                );
                assert_eq!(differ, 0, "{tag}");
                assert!(stats.refined < stats.fragments, "{tag}");
            }
        }
    }

    #[test]
    fn a_fragment_like_one_whose_root_lies_outside_its_cell_fails_too() {
        // Every fragment of every pixel refined, on the first three test scenes: where one's
        // refinement failed with a failure its like share (`Failure::shared`), nearly every
        // fragment like it (`Pass::fails_like`) fails too — the fragments phase 2 skips (99.7%
        // of 4.4 M such pairs at 96², where the quads are large against the pixels).
        let (mut like, mut passed) = (0, 0);
        for (data, isos, samples, camera) in first_scenes() {
            let pass = default_pass(&data, &samples, &isos, &camera, 96);
            for (i, group) in every_fragment(&pass).into_iter().enumerate() {
                let ray = pixel_ray(&pass, i);
                let results: Vec<_> = group.iter().map(|f| pass.refine(f, &ray)).collect();
                for (g, failed) in group.iter().zip(&results) {
                    if !failed.is_err_and(Failure::shared) {
                        continue;
                    }
                    for (f, result) in group.iter().zip(&results) {
                        if f.sample != g.sample && pass.fails_like(f, g) {
                            like += 1;
                            passed += usize::from(result.is_ok());
                        }
                    }
                }
            }
        }
        assert!(
            like > 10_000,
            "the premise: {like} fragments like a failed one"
        );
        assert!(passed * 200 <= like, "{passed} of {like} passed");
    }

    #[test]
    fn holes_and_sheets_behind_are_mended_with_the_exact_renderer_s_roots() {
        let size = 96;
        let params = Params::default();
        for (data, isos, samples, camera) in first_scenes() {
            let ds = data.dataset();
            let pass = Pass::new(
                ds,
                &samples,
                &isos,
                &camera,
                (size, size),
                &params,
                DepthMode::Quad,
            );
            let (drawn, _) = draw(&pass).unwrap();
            let bvh = crate::bvh::Bvh::new(&ds.cells);
            let exact = crate::exact::render(
                ds,
                &bvh,
                &isos,
                &camera,
                (size, size),
                &params.clip,
                &NoProgress,
            )
            .unwrap();
            let tag = ds.source.clone();
            let diameter = data.diameter();
            // Pixels of the sheets whose four neighbours show the same cell's, none next to
            // another (x + 2y ≡ 0 or 3 mod 7): the first made holes, the second made to show a
            // sheet a tenth of the diameter behind, of another cell.
            let w = size as usize;
            let chosen = |residue| -> Vec<usize> {
                (0..w * w)
                    .filter(|&i| {
                        let (x, y) = (i % w, i / w);
                        (x + 2 * y) % 7 == residue
                            && (1..w - 1).contains(&x)
                            && (1..w - 1).contains(&y)
                            && [i, i - 1, i + 1, i - w, i + w]
                                .iter()
                                .all(|&n| drawn.hit(n) && drawn.cell[n] == drawn.cell[i])
                    })
                    .collect()
            };
            let (punched, hidden) = (chosen(0), chosen(3));
            assert!(punched.len() > 50 && hidden.len() > 50, "{tag}");
            let mut frame = drawn.clone();
            for &i in &punched {
                frame.clear(i, BACKGROUND);
            }
            for &i in &hidden {
                frame.depth[i] += 0.1 * diameter;
                frame.cell[i] = (frame.cell[i] + 1) % ds.cells.len() as u32;
            }
            let before = frame.clone();
            let mut stats = Stats::default();
            mend(&pass, &mut frame, &mut stats);
            let tol = 1e-6 * diameter;
            for &i in punched.iter().chain(&hidden) {
                assert!(frame.hit(i), "{tag}: pixel {i} left a hole");
                assert!(
                    (frame.depth[i] - drawn.depth[i]).abs() <= tol,
                    "{tag}: pixel {i}"
                );
                let shown = |f: &Frame| (f.cell[i], f.surface[i]);
                assert_eq!(shown(&frame), shown(&drawn), "{tag}: pixel {i}");
            }
            // Every pixel mended (the chosen and any the frame had) shows a crossing the exact
            // renderer finds there too, nearer than the pixel's own.
            let mended: Vec<usize> = (0..w * w)
                .filter(|&i| frame.depth[i] != before.depth[i])
                .collect();
            let filled = mended.iter().filter(|&&i| !before.hit(i)).count();
            assert_eq!(filled as u64, stats.filled, "{tag}");
            assert_eq!((mended.len() - filled) as u64, stats.nearer, "{tag}");
            for &i in &mended {
                assert!(exact.hit(i), "{tag}: pixel {i} filled where no surface is");
                let d = (frame.depth[i] - exact.depth[i]).abs();
                assert!(d <= tol, "{tag}: pixel {i} {d:e} off the exact depth");
                assert!(frame.depth[i] < before.depth[i], "{tag}: pixel {i}");
            }
            println!(
                "{tag}: {} punched, {} hidden, {} holes filled, {} brought forward, {} refined",
                punched.len(),
                hidden.len(),
                stats.filled,
                stats.nearer,
                stats.refined
            );
        }
    }

    #[test]
    fn a_neighbour_s_sheet_is_nearer_only_where_its_plane_passes_in_front() {
        // Every pixel of a frame shows the plane through `c` with normal `n` (towards the
        // eye): each neighbour's plane meets each ray at that ray's own hit, never nearer —
        // however much nearer the neighbours' hits lie along their own rays. Where a pixel's
        // hit lies 1% farther, each neighbour's plane passes in front of it.
        let (data, isos, samples, camera) = first_scenes().swap_remove(0);
        let size = 16;
        let pass = default_pass(&data, &samples, &isos, &camera, size);
        let w = size as usize;
        let centre = camera.target;
        let n = normalize(sub(camera.eye, centre));
        let tilted = normalize(add_scaled(n, 0.6, [0.3, -0.8, 0.5]));
        for normal in [n, tilted] {
            let mut frame = Frame::new(size, size, BACKGROUND).unwrap();
            for i in 0..w * w {
                let ray = pixel_ray(&pass, i);
                let t = dot(sub(centre, ray.origin), normal) / dot(ray.dir, normal);
                frame.depth[i] = t;
                frame.normal[i] = normal.map(|x| x as f32);
            }
            let mut nearer_along_own_rays = 0;
            for i in w + 1..w * w - w - 1 {
                let ray = pixel_ray(&pass, i);
                for k in [i - 1, i + 1, i - w, i + w] {
                    nearer_along_own_rays += usize::from(nearer(frame.depth[k], frame.depth[i]));
                    assert!(
                        !plane_nearer(&pass, &frame, k, w, &ray, frame.depth[i]),
                        "pixel {i}, neighbour {k}"
                    );
                    let farther = frame.depth[i] * 1.01;
                    assert!(
                        plane_nearer(&pass, &frame, k, w, &ray, farther),
                        "pixel {i}, neighbour {k}"
                    );
                }
            }
            assert!(
                nearer_along_own_rays > 0,
                "the test's premise: depths differ across pixels"
            );
        }
    }

    #[test]
    fn a_quad_s_span_holds_every_pixel_of_its_row_whose_ray_meets_it() {
        // Every quad's whole rectangle tested pixel by pixel (untrimmed, the widest test):
        // each pixel whose ray meets the quad lies in its row's span, with perspective and
        // orthographic cameras, and the spans leave out much of the rectangles.
        let size = 96;
        let (mut hits, mut spanned, mut rects) = (0, 0, 0);
        for (data, isos, samples, camera) in first_scenes() {
            let [lo, hi] = data.bounds();
            let ortho = Camera {
                projection: Projection::Orthographic {
                    height: 0.8 * ihos_mesh::affine::dist(lo, hi),
                },
                ..camera
            };
            for camera in [camera, ortho] {
                let pass = default_pass(&data, &samples, &isos, &camera, size);
                for (s, footprint) in pass.order.iter().zip(&pass.footprints) {
                    let Some(footprint) = footprint else {
                        continue;
                    };
                    let quad = QuadTest::new(s, &pass.ds.cells[s.cell as usize], false);
                    let r = footprint.rect;
                    rects += (r[2] - r[0]) * (r[3] - r[1]);
                    for y in r[1]..r[3] {
                        let span = footprint.span(y);
                        spanned += span.len() as u32;
                        for x in r[0]..r[2] {
                            if quad.hit(&pass.rays.ray(x, y)).is_some() {
                                hits += 1;
                                assert!(span.contains(&x), "pixel ({x}, {y}) outside {span:?}");
                            }
                        }
                    }
                }
            }
        }
        assert!(
            hits > 10_000,
            "the test's premise: quads cover pixels ({hits})"
        );
        assert!(
            f64::from(spanned) < 0.7 * f64::from(rects),
            "spans {spanned} of rectangles' {rects} pixels ({hits} hit)"
        );
    }

    #[test]
    fn a_quad_is_trimmed_to_within_the_exit_margin_of_its_cell() {
        // A quad in the plane z = 0 of the reference cube (the identity map), over
        // x ∈ [0.4, 1.4], y ∈ [−0.5, 0.5]; rays down z through x: it overhangs the face x = 1.
        let poly = Poly::from_fn(Family::Q, 1, |_| 0.0).unwrap();
        let cube = ihos_mesh::Cell::new(Shape::Hexahedron, ihos_mesh::Affine::IDENTITY, poly);
        let cube = cube.unwrap();
        let sample = |position| Sample {
            position,
            normal: [0.0, 0.0, 1.0],
            half_axes: [[0.5, 0.0, 0.0], [0.0, 0.5, 0.0]],
            cell: 0,
            surface: 0,
        };
        let ray = |x| Ray {
            origin: [x, 0.1, 5.0],
            dir: [0.0, 0.0, -1.0],
        };
        let edge = sample([0.9, 0.0, 0.0]);
        let (trimmed, whole) = (
            QuadTest::new(&edge, &cube, true),
            QuadTest::new(&edge, &cube, false),
        );
        for (x, kept) in [
            (0.5, true),
            (1.0, true),
            (1.0 + 0.9 * EXIT_MARGIN, true),
            (1.0 + 1.1 * EXIT_MARGIN, false),
            (1.3, false),
        ] {
            assert_eq!(trimmed.hit(&ray(x)).is_some(), kept, "x = {x}");
            assert!(whole.hit(&ray(x)).is_some(), "x = {x}");
        }
        // A quad within the cube whole is tested as untrimmed.
        assert!(QuadTest::new(&sample([0.0; 3]), &cube, true).trim.is_none());
        // A tetrahedron's slanted face x + y + z ≤ −1 trims too: the quad over x ∈ [−1, 0] in
        // the plane z = −0.9, at y = 0.1 inside the cell up to x = −0.2.
        let poly = Poly::from_fn(Family::P, 1, |_| 0.0).unwrap();
        let tet = ihos_mesh::Cell::new(Shape::Tetrahedron, ihos_mesh::Affine::IDENTITY, poly);
        let tet = QuadTest::new(&sample([-0.5, 0.0, -0.9]), &tet.unwrap(), true);
        for (x, kept) in [
            (-0.5, true),
            (-0.2 + 0.9 * EXIT_MARGIN, true),
            (-0.2 + 1.1 * EXIT_MARGIN, false),
            (-0.05, false),
        ] {
            assert_eq!(tet.hit(&ray(x)).is_some(), kept, "tetrahedron, x = {x}");
        }
    }

    #[test]
    fn quads_are_trimmed_only_in_cells_of_one_surface() {
        let sample = |cell, surface| Sample {
            position: [0.0; 3],
            normal: [0.0, 0.0, 1.0],
            half_axes: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            cell,
            surface,
        };
        let samples = [sample(0, 0), sample(2, 1), sample(0, 0), sample(2, 0)];
        let order: Vec<&Sample> = samples.iter().collect();
        assert_eq!(one_surface(4, &order), [true, true, false, true]);
    }

    /// `Σ c_k z^k` on a Q(n) polynomial (z the third local coordinate).
    fn in_z(coeffs: &[f64]) -> Poly {
        let n = coeffs.len() as u32 - 1;
        Poly::from_fn(Family::Q, n, |[i, j, k]| {
            if i == 0 && j == 0 {
                coeffs[k as usize]
            } else {
                0.0
            }
        })
        .unwrap()
    }

    #[test]
    fn a_settled_step_lands_within_its_predicted_error_of_the_root() {
        // Newton's method on (z − r)·((z − r − δ)² + ε), a simple root r with a near-double
        // one δ away (seeded): the curvature over the slope is large, the steps shrink slowly
        // at first. Wherever a step is `settled`, it lands within `SETTLED` of r; many short,
        // quadratically shrinking steps land farther (the predicted error refuses them).
        let mut rng = ihos_testkit::Rng::new(7);
        let (mut taken, mut refused) = (0, 0);
        for _ in 0..500 {
            let r = rng.uniform(-0.5, 0.5);
            let side = if rng.uniform(-1.0, 1.0) < 0.0 {
                -1.0
            } else {
                1.0
            };
            let (delta, eps) = (side * rng.uniform(0.03, 0.1), rng.uniform(1e-3, 1e-2));
            let m = r + delta;
            let f = |z: f64| (z - r) * ((z - m) * (z - m) + eps);
            let df = |z: f64| (z - m) * (z - m) + eps + 2.0 * (z - r) * (z - m);
            let (mut z, mut last) = (r + rng.uniform(-0.02, 0.02), f64::NAN);
            for _ in 0..8 {
                let step = f(z) / df(z);
                let ratio = step / last;
                z -= step;
                last = step;
                let error = (z - r).abs();
                if settled(ratio, step.abs()) {
                    taken += 1;
                    assert!(error <= SETTLED, "r {r}, δ {delta}, ε {eps}: {error:e} off");
                } else if ratio.abs() < MULTIPLE_ROOT_RATIO[0]
                    && step.abs() <= CONVERGED_STEP
                    && error > SETTLED
                {
                    refused += 1;
                }
            }
        }
        // The premise: settled steps are common, and so are short ones farther off.
        assert!(
            taken > 300 && refused > 50,
            "{taken} settled, {refused} refused"
        );
    }

    #[test]
    fn a_triple_root_is_reached_and_proven_by_its_bracket() {
        // (z − 0.3)³ = z³ − 0.9 z² + 0.27 z − 0.027; a ray along z from 0.05 above the root.
        let poly = in_z(&[-0.027, 0.27, -0.9, 1.0]);
        let d = normalize([0.2, 0.1, -1.0]);
        let p0 = add_scaled([0.1, 0.2, 0.3], -0.05, d);
        let (u, g) = refine(&poly, Shape::Hexahedron, p0, d, 0.0, 3, 1e-4).expect("converged");
        let z = add_scaled(p0, u, d)[2];
        assert!((z - 0.3).abs() < 1e-9, "z = {z}");
        assert!(g[2] > 0.0 && g[0] == 0.0 && g[1] == 0.0, "{g:?}");
        // Three plain Newton steps alone leave it 0.05·(2/3)³ away, far beyond the test.
        let plain = refine(&poly, Shape::Hexahedron, p0, d, 0.0, 3, 0.0);
        assert_eq!(plain.err(), Some(Failure::Unconverged));
    }

    #[test]
    fn a_ray_passing_a_minimum_within_tolerance_is_not_a_root() {
        // z² + 1e-6 along z: within 1e-5 of 0 near z = 0, but never 0 (no bracket either).
        let poly = in_z(&[1e-6, 0.0, 1.0]);
        let d = [0.0, 0.0, 1.0];
        let hit = refine(&poly, Shape::Hexahedron, [0.0, 0.0, -0.01], d, 0.0, 3, 1e-5);
        assert_eq!(hit.err(), Some(Failure::Unconverged));
        // A simple root converges as before, with the gradient where the last step was
        // computed, that step (here 8e-6) from the root.
        let (u, g) = refine(
            &poly,
            Shape::Hexahedron,
            [0.0, 0.0, 0.45],
            d,
            0.25 + 1e-6,
            3,
            1e-5,
        )
        .unwrap();
        assert!((u - 0.05).abs() < 1e-9 && (g[2] - 1.0).abs() < 1e-4);
    }

    #[test]
    fn a_refinement_heading_out_of_its_cell_ends_at_the_first_step_beyond_the_margin() {
        // z − r along z from z = 0.9: the root r just inside the cell, within the inside
        // tolerance of its face, within the margin (where the second step, zero at this
        // linear field's root, shows Newton converged: the root lies outside), and beyond it.
        let d = [0.0, 0.0, 1.0];
        let p0 = [0.2, -0.3, 0.9];
        for (root, inside) in [
            (0.999, true),
            (1.0 + 0.5 * FRAGMENT_INSIDE_TOL, true),
            (1.0 + 0.5 * EXIT_MARGIN, false),
            (1.2, false),
        ] {
            let poly = in_z(&[-root, 1.0]);
            let hit = refine(&poly, Shape::Hexahedron, p0, d, 0.0, 3, 1e-9);
            assert_eq!(
                hit.err(),
                (!inside).then_some(Failure::Left),
                "root at z = {root}"
            );
            if let Ok((u, _)) = hit {
                assert!(
                    (p0[2] + u - root).abs() < 1e-12,
                    "root at z = {root}: u = {u}"
                );
            }
        }
        // The same in a tetrahedron (x + y + z ≤ −1 is its slanted face): from z = −0.5, the
        // root at z = 0 lies 0.2 beyond it.
        let poly = in_z(&[0.0, 1.0]);
        let tet = refine(
            &poly,
            Shape::Tetrahedron,
            [-0.4, -0.4, -0.5],
            d,
            0.0,
            3,
            1e-9,
        );
        assert_eq!(tet.err(), Some(Failure::Left));
    }
}
