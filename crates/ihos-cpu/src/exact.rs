//! The exact reference renderer.
//!
//! For every pixel: the cells whose boxes the ray enters ([`Bvh`]), front to back; in each,
//! the ray in the cell's local coordinates (an affine map keeps the ray parameter, so `t` stays
//! the world distance), clipped to the cell's half-spaces; segments on which the field cannot
//! reach any isovalue skipped by four evaluations and the cell's slope bound (`excluded`:
//! rigorous, and it skips most segments, which would otherwise pay for the restriction);
//! on the others the cell's polynomial minus the
//! isovalue restricted to that segment, parametrised from the entry point so that it stays
//! well conditioned ([`ihos_poly::LinePoly`]); its first root isolated by
//! Bernstein subdivision and polished ([`ihos_poly::LinePoly::first_root`]); where that form
//! rounds too much (cells whose monomials cancel), in pieces restricted from their own starts
//! (`RESTRICTION_LIMIT`). The nearest root
//! over all cells and isovalues wins; the normal is the normalised world gradient there.
//! Everything is f64. Curved cells take their own path ([`crate::curved`]): Bernstein
//! subdivision of the reference box on the ray's two normal components and the field.
//!
//! **Tolerance.** Roots are polished to `1e-12` of the scene diameter in `t`. Simple roots
//! are accurate to that or to `rounding / |∂f/∂t|`, whichever is larger; tangential (double)
//! roots and grazing rays to about `√(rounding)` of the scene (≈ 1e-8). Rays through faces and
//! edges are clipped against both cells' half-spaces with no tolerance, so a surface crossing
//! a face is found from whichever side the ray reaches first.

use ihos_core::shade::{BACKGROUND, facing};
use ihos_core::vec3::normalize;
use ihos_core::{
    Camera, ClipPlanes, CoreError, Frame, FrameBand, Isovalues, Layer, Layers, Progress, Ray,
};
use ihos_mesh::Dataset;
use rayon::prelude::*;

use crate::bvh::Bvh;
use ihos_poly::RootSearch;
use ihos_poly::bernstein::SlopeBound;

/// The nearest hit of one ray: distance, world normal (unnormalised gradient), cell, surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance along the ray.
    pub t: f64,
    /// The world-space gradient of the field at the hit.
    pub gradient: [f64; 3],
    /// The cell.
    pub cell: u32,
    /// Which isovalue.
    pub surface: u8,
}

/// The part of a ray inside one cell: its parameter interval, the cell's polynomial restricted
/// to it from the entry point (parameter `0..t1 − t0`), and the ray in local coordinates.
pub struct Segment {
    /// Where the ray enters the cell (at least 0).
    pub t0: f64,
    /// Where it leaves (at most the limit asked for).
    pub t1: f64,
    /// The polynomial along the segment, parameter `t − t0`.
    pub line: ihos_poly::LinePoly,
    /// The ray's origin in local coordinates.
    pub o: [f64; 3],
    /// The ray's direction in local coordinates (an affine map keeps the parameter).
    pub d: [f64; 3],
}

/// The segment of `ray` in `cell` within `window` (`[from, limit]`, `from ≥ 0`: the part the
/// clip planes keep, up to the search's limit), clipped to the cell's half-spaces
/// without tolerance, or `None` where the ray misses it there or the field provably takes
/// none of `isos` on it (`excluded`, with the cell's `slope` bound). The restriction starts
/// at the entry point, so the line polynomial stays well conditioned whatever the distance to
/// the eye.
pub fn segment(
    cell: &ihos_mesh::Cell,
    slope: &SlopeBound,
    isos: &Isovalues,
    ray: &Ray,
    window: (f64, f64),
) -> Option<Segment> {
    let (t0, t1, o, d) = clip(cell, ray, window)?;
    if excluded(cell, slope, isos, (t0, t1), o, d) {
        return None;
    }
    let entry = [0, 1, 2].map(|a| o[a] + t0 * d[a]);
    let line = cell.poly.restrict_to_line(entry, d);
    Some(Segment { t0, t1, line, o, d })
}

/// The ray's parameter interval in `cell` within `[from, limit]` and the ray in local
/// coordinates (origin, direction).
fn clip(
    cell: &ihos_mesh::Cell,
    ray: &Ray,
    (from, limit): (f64, f64),
) -> Option<(f64, f64, [f64; 3], [f64; 3])> {
    let o = cell.to_local.apply(ray.origin);
    let d = cell.to_local.linear(ray.dir);
    let [t0, t1] = cell.shape.clip_line(o, d)?;
    let (t0, t1) = (t0.max(from), t1.min(limit));
    (t0 <= t1).then_some((t0, t1, o, d))
}

/// The pieces a segment is cut into for [`excluded`]: one evaluation each.
const EXCLUSION_PIECES: usize = 4;

/// Whether no isovalue of `isos` is taken on the segment `[t0, t1]` of the local ray `o + t·d`
/// in `cell`: on each of [`EXCLUSION_PIECES`] equal pieces the field at the midpoint is
/// farther from every isovalue than the cell's [`SlopeBound`] lets it change over half the
/// piece, plus what the rounding of the midpoint (`o + t·d`, whose terms can be far larger
/// than their sum: the slivers hard case's local origin is 5·10⁴ from a point near 0) and of
/// the value can account for. Rigorous (a root is never excluded); four evaluations instead of
/// the restriction (`O(n⁴)`) and the root isolation.
fn excluded(
    cell: &ihos_mesh::Cell,
    slope: &SlopeBound,
    isos: &Isovalues,
    (t0, t1): (f64, f64),
    o: [f64; 3],
    d: [f64; 3],
) -> bool {
    let piece = (t1 - t0) / EXCLUSION_PIECES as f64;
    (0..EXCLUSION_PIECES).all(|k| {
        let t = t0 + (k as f64 + 0.5) * piece;
        let v = cell.poly.value([0, 1, 2].map(|a| o[a] + t * d[a]));
        // Each coordinate of the midpoint is off by at most 2u(|oₐ| + |t·dₐ|), and the
        // field by the slope times that.
        let point: f64 = (0..3)
            .map(|a| slope.slope[a] * 2.0 * f64::EPSILON * (o[a].abs() + (t * d[a]).abs()))
            .sum();
        isos.values().iter().all(|&iso| {
            let slack = point + f64::EPSILON * (v.abs() + iso.abs());
            slope.excludes(v - iso, d, 0.5 * piece, slack)
        })
    })
}

/// The nearest intersection of `ray` with the isosurfaces `isos` of `ds` within
/// `(from, t_max)` (`from ≥ 0`; [`window`] gives it for a render's clip planes).
pub fn trace(
    ds: &Dataset,
    bvh: &Bvh,
    isos: &Isovalues,
    ray: &Ray,
    (from, t_max): (f64, f64),
    tol: f64,
) -> Option<Hit> {
    let mut best: Option<Hit> = None;
    for (t_enter, c) in bvh.candidates(ray, t_max) {
        let limit = best.map_or(t_max, |b| b.t);
        if t_enter > limit {
            break; // sorted by entry: nothing later can be nearer
        }
        if let Some(h) = cell_hit(ds, bvh, c, isos, ray, (from, limit), tol)
            && best.is_none_or(|b| h.t < b.t)
        {
            best = Some(h);
        }
    }
    best
}

/// The nearest intersection of `ray` with `isos` in member cell `c` of `bvh` within
/// `(from, limit)`: on an affine cell the first root of the restriction to the ray's segment
/// in it, on a curved one [`crate::curved::first_hit`].
pub fn cell_hit(
    ds: &Dataset,
    bvh: &Bvh,
    c: u32,
    isos: &Isovalues,
    ray: &Ray,
    (from, limit): (f64, f64),
    tol: f64,
) -> Option<Hit> {
    let cell = &ds.cells[c as usize];
    if let (Some(map), Some(forms)) = (&cell.curved, bvh.curved(c)) {
        return crate::curved::first_hit(cell, map, forms, isos, ray, (from, limit)).map(|h| Hit {
            t: h.t,
            gradient: h.gradient,
            cell: c,
            surface: h.surface,
        });
    }
    let slope = bvh.slope(c);
    let Segment { t0, t1, line, o, d } = segment(cell, slope, isos, ray, (from, limit))?;
    let mut best: Option<Hit> = None;
    for (s, iso) in isos.surfaces() {
        let limit = best.map_or(t1, |b| b.t.min(t1));
        let found = match line
            .minus(iso)
            .first_root_within(0.0, limit - t0, tol, RESTRICTION_LIMIT)
        {
            RootSearch::Root(u) => Some(t0 + u),
            RootSearch::NoRoot => None,
            RootSearch::TooRounded => {
                first_root_in_pieces(cell, slope, iso, o, d, (t0, limit), tol)
            }
        };
        if let Some(t) = found {
            if best.is_none_or(|b| t < b.t) {
                let p = [0, 1, 2].map(|a| o[a] + t * d[a]);
                let (_, g) = cell.poly.value_grad(p);
                best = Some(Hit {
                    t,
                    gradient: cell.world_gradient(g),
                    cell: c,
                    surface: s,
                });
            }
        }
    }
    best
}

/// The largest rounding of a restriction's Bernstein form, relative to its largest
/// coefficient, at which its roots are isolated on the whole segment. Restricted from the
/// entry point, a cell's polynomial of degree `m` along a segment of local length `L` has
/// coefficients that grow like `Lᵏ`, and where the cell's monomials cancel (the cancellation
/// hard cases, monomial terms 10³–10⁸ times the range) the form rounds by more than the
/// field's values along the segment (measured up to 1: the whole segment within rounding of
/// the isovalue, its entry point taken for a root). On the real datasets it measured at most
/// 1e-11 (2026-12-24: six datasets' exact frames, built-ins and `tests/data` files, the same
/// bit for bit by `ihos frame-diff` before and after [`first_root_in_pieces`] was added).
const RESTRICTION_LIMIT: f64 = 1e-9;

/// The shortest piece [`first_root_in_pieces`] restricts again, in local units (the cell
/// spans 2): below it the form's rounding is the monomials' own, which shorter pieces do not
/// reduce.
const SHORTEST_PIECE: f64 = 1.0 / 64.0;

/// The first root of `f − iso` on the local ray `o + t·d`, `t ∈ [ta, tb]`, where the
/// restriction from `ta` rounds too much ([`RESTRICTION_LIMIT`]): the segment halved, each
/// half (left first) skipped where the cell's slope bound excludes the isovalue on it, else
/// restricted again from its own start and searched, or halved again while it rounds too much
/// and is longer than [`SHORTEST_PIECE`].
fn first_root_in_pieces(
    cell: &ihos_mesh::Cell,
    slope: &SlopeBound,
    iso: f64,
    o: [f64; 3],
    d: [f64; 3],
    (ta, tb): (f64, f64),
    tol: f64,
) -> Option<f64> {
    let one = Isovalues::new(vec![iso]).ok()?;
    let local = (0..3).map(|a| d[a] * d[a]).sum::<f64>().sqrt();
    // A stack of pieces, the left one on top: the two halves of the segment whose
    // restriction rounded too much.
    let m = 0.5 * (ta + tb);
    let mut stack = vec![(m, tb), (ta, m)];
    while let Some((a, b)) = stack.pop() {
        if excluded(cell, slope, &one, (a, b), o, d) {
            continue;
        }
        let start = [0, 1, 2].map(|k| o[k] + a * d[k]);
        let line = cell.poly.restrict_to_line(start, d).minus(iso);
        let short = (b - a) * local <= SHORTEST_PIECE;
        let limit = if short {
            f64::INFINITY
        } else {
            RESTRICTION_LIMIT
        };
        match line.first_root_within(0.0, b - a, tol, limit) {
            RootSearch::Root(u) => return Some(a + u),
            RootSearch::NoRoot => {}
            RootSearch::TooRounded => {
                let m = 0.5 * (a + b);
                stack.push((m, b));
                stack.push((a, m));
            }
        }
    }
    None
}

/// Renders the isosurfaces `isos` of `ds` seen by `camera` at `width × height`, exactly, on
/// the side of the `clip` planes they keep, reporting each image row done to `progress` (from
/// worker threads; `&NoProgress` for none). Rows not yet started when `progress` reports
/// [`Progress::cancelled`] are skipped.
///
/// # Errors
/// [`CoreError::FrameSize`] for an impossible frame size, [`CoreError::Cancelled`].
pub fn render(
    ds: &Dataset,
    bvh: &Bvh,
    isos: &Isovalues,
    camera: &Camera,
    (width, height): (u32, u32),
    clip: &ClipPlanes,
    progress: &dyn Progress,
) -> Result<Frame, CoreError> {
    ihos_core::frame::check_size(width, height)?;
    let (t_max, tol) = search_range(ds, camera);
    progress.start("exact reference", u64::from(height));
    // A row's hits: pixel index, hit, ray direction. Rows left once the caller cancels are
    // skipped (`None`) and not counted as done.
    type Row = Vec<(usize, Hit, [f64; 3])>;
    let rows: Vec<Option<Row>> = (0..height)
        .into_par_iter()
        .map(|y| {
            if progress.cancelled() {
                return None;
            }
            let row = (0..width)
                .filter_map(|x| {
                    let ray = camera.ray(x, y, width, height);
                    trace(ds, bvh, isos, &ray, window(clip, &ray, t_max)?, tol)
                        .map(|h| ((y * width + x) as usize, h, ray.dir))
                })
                .collect::<Vec<_>>();
            progress.advance(1);
            Some(row)
        })
        .collect();
    if progress.cancelled() {
        return Err(CoreError::Cancelled);
    }
    progress.finish();
    let rows: Vec<_> = rows.into_iter().flatten().collect();
    // Each row's hits painted by one worker (a band of one row).
    let frame = Frame::from_bands(width, height, BACKGROUND, 1, |y, band| {
        for &(i, hit, dir) in &rows[y] {
            paint_band(band, i - band.first, &hit, dir);
        }
    })?;
    Ok(frame)
}

/// The most crossings [`layers`] keeps per pixel: a bound on the work of a ray that runs along
/// a surface's folds, far beyond what a composite shows.
pub const MAX_LAYERS: usize = 1024;

/// Every crossing along each pixel's ray, front to back, through the first of a surface with
/// `opaque[surface]` (see [`ihos_core::Backend::phase2_layers`]): the nearest hit, then the
/// nearest beyond it by more than `merge`, and so on, each exactly.
///
/// # Errors
/// [`CoreError::FrameSize`] for an impossible frame size.
#[expect(
    clippy::too_many_arguments,
    reason = "render's inputs and the layers' rule"
)]
pub fn layers(
    ds: &Dataset,
    bvh: &Bvh,
    isos: &Isovalues,
    camera: &Camera,
    (width, height): (u32, u32),
    clip: &ClipPlanes,
    opaque: &[bool],
    merge: f64,
) -> Result<Layers, CoreError> {
    ihos_core::frame::check_size(width, height)?;
    let (t_max, tol) = search_range(ds, camera);
    let pixels: Vec<Vec<Layer>> = (0..width * height)
        .into_par_iter()
        .map(|i| {
            let ray = camera.ray(i % width, i / width, width, height);
            let mut out = Vec::new();
            let Some((mut from, to)) = window(clip, &ray, t_max) else {
                return out;
            };
            while let Some(h) = trace(ds, bvh, isos, &ray, (from, to), tol) {
                let n = unit_facing(&h, ray.dir);
                out.push(Layer {
                    t: h.t,
                    normal: n.map(|x| x as f32),
                    cell: h.cell,
                    surface: h.surface,
                });
                if Layers::is_opaque(opaque, h.surface) || out.len() >= MAX_LAYERS {
                    break;
                }
                from = h.t + merge;
            }
            out
        })
        .collect();
    Ok(Layers::from_pixels(width, height, pixels))
}

/// The part `(from, to)` of `ray` within `t_max` that the `clip` planes keep, or `None` where
/// they keep nothing of it.
pub fn window(clip: &ClipPlanes, ray: &Ray, t_max: f64) -> Option<(f64, f64)> {
    let (t0, t1) = clip.window(ray)?;
    (t0 <= t_max).then_some((t0, t1.min(t_max)))
}

/// The farthest distance a ray from `camera` needs to search in `ds`, and the root tolerance
/// in `t` (1e-12 of the diameter).
pub fn search_range(ds: &Dataset, camera: &Camera) -> (f64, f64) {
    let [lo, hi] = ds.bounds();
    let diameter = ds.diameter();
    let eye_distance = (0..3)
        .map(|a| (camera.eye[a] - 0.5 * (lo[a] + hi[a])).powi(2))
        .sum::<f64>()
        .sqrt();
    (eye_distance + diameter, 1e-12 * diameter)
}

/// The unit normal of `hit` facing the viewer along `dir` (the ray's reverse at a critical
/// point).
fn unit_facing(hit: &Hit, dir: [f64; 3]) -> [f64; 3] {
    let n = normalize(hit.gradient);
    if n.iter().any(|x| !x.is_finite()) {
        return dir.map(|x| -x);
    }
    facing(n, dir)
}

/// Writes `hit` of the ray along `dir` into pixel `i` of `frame`: depth, the normal facing the
/// viewer (the ray's reverse at a critical point), cell, surface and the shaded colour.
pub fn paint(frame: &mut Frame, i: usize, hit: &Hit, dir: [f64; 3]) {
    paint_band(&mut frame.band(), i, hit, dir);
}

/// [`paint`] into pixel `j` of a band of a frame.
fn paint_band(band: &mut FrameBand<'_>, j: usize, hit: &Hit, dir: [f64; 3]) {
    band.show(j, hit.t, unit_facing(hit, dir), hit.cell, hit.surface, dir);
}
