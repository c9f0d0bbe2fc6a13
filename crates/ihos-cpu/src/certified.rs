//! The certified method: the iHOS frame (quad depth: a wrong sheet fails verification like any
//! other wrong hit), every hit verified, every pixel that
//! fails verification or has no hit drawn by the exact renderer's root isolation. The result
//! equals the exact renderer's to [`CERTIFIED_DEPTH`] of the scene diameter.
//!
//! A hit at distance `t` in cell `c` of surface `s` is verified when
//! - it lies in `c` and `f_c − iso_s` changes sign across `[t − δ, t + δ]` along the ray
//!   (`δ` = [`CERTIFIED_DEPTH`] of the diameter): a crossing is proven within `δ`; and
//! - no isosurface is crossed before `t − δ`: in every active cell the ray passes first, the
//!   field provably takes no isovalue on the ray's segment in the cell (the exact renderer's
//!   slope-bound exclusion, then [`ihos_poly::LinePoly::first_root`] on the restriction, whose
//!   Bernstein exclusion settles most of the rest at once; in a curved cell, the exact
//!   renderer's subdivision of the reference box, [`crate::curved::first_hit`], finds none).
//!
//! On a curved cell the hit's points are mapped back to the reference element by the map's
//! Newton inverse ([`ihos_mesh::Cell::local`]); where it does not converge, the hit is not
//! verified and the pixel is traced exactly.
//!
//! Then the exact renderer's first root lies within `δ` of `t`. The work is the exact
//! renderer's in front of the hit (one restriction per cell and a Bernstein test) plus two
//! evaluations at the hit, in place of the root isolation and polishing there; pixels without
//! a hit cost a full exact ray.

use ihos_core::shade::BACKGROUND;
use ihos_core::{Camera, ClipPlanes, Frame, Isovalues, Ray};
use ihos_mesh::Dataset;
use rayon::prelude::*;

use crate::bvh::Bvh;
use crate::exact::{Hit, cell_hit, paint, search_range, trace, window};

/// How close to the exact renderer's depth a certified hit is, relative to the diameter.
pub const CERTIFIED_DEPTH: f64 = 1e-10;

/// Whether the hit at `t` in `cell` on `surface` is the first crossing of `ray` within `delta`
/// after `from` (where the clip planes start keeping the ray).
#[expect(
    clippy::too_many_arguments,
    reason = "the hit and what it is checked against"
)]
fn verified(
    ds: &Dataset,
    bvh: &Bvh,
    isos: &Isovalues,
    ray: &Ray,
    from: f64,
    (t, cell, surface): (f64, u32, u8),
    delta: f64,
    tol: f64,
) -> bool {
    let c = &ds.cells[cell as usize];
    let iso = isos.values()[usize::from(surface)];
    let local = |s: f64| c.local([0, 1, 2].map(|a| ray.origin[a] + s * ray.dir[a]));
    let at = |s: f64| local(s).map(|xi| c.poly.value(xi) - iso);
    // In the cell (as the exact renderer clips, without tolerance), and a proven crossing (a
    // curved cell's map inverted at each point: where it cannot be, nothing is proven).
    let inside = local(t).is_some_and(|xi| c.shape.contains(xi, 0.0));
    let crosses = matches!((at(t - delta), at(t + delta)), (Some(a), Some(b)) if a * b < 0.0);
    if !(inside && crosses) {
        return false;
    }
    let before = t - delta;
    // No crossing in any cell before: the exact renderer's search there, which a Bernstein
    // exclusion ends at once where none is.
    bvh.candidates(ray, before)
        .into_iter()
        .take_while(|&(t_enter, _)| t_enter <= before)
        .all(|(_, k)| cell_hit(ds, bvh, k, isos, ray, (from, before), tol).is_none())
}

/// A pixel traced exactly: index, hit (`None`: background), ray direction.
type Traced = (usize, Option<Hit>, [f64; 3]);

/// Certifies `frame` (the iHOS method's, of `isos` seen by `camera`, cut by `clip`) in
/// place: each hit verified, each other pixel traced exactly. Returns the pixels drawn by
/// exact root isolation.
pub fn certify(
    ds: &Dataset,
    bvh: &Bvh,
    isos: &Isovalues,
    camera: &Camera,
    clip: &ClipPlanes,
    frame: &mut Frame,
) -> u64 {
    let (width, height) = (frame.width, frame.height);
    let (t_max, tol) = search_range(ds, camera);
    let delta = CERTIFIED_DEPTH * ds.diameter();
    let view: &Frame = frame;
    // Per row: the pixels traced exactly, with their hits.
    let rows: Vec<Vec<Traced>> = (0..height)
        .into_par_iter()
        .map(|y| {
            (0..width)
                .filter_map(|x| {
                    let i = (y * width + x) as usize;
                    let ray = camera.ray(x, y, width, height);
                    let Some(w) = window(clip, &ray, t_max) else {
                        // Nothing of the ray is kept: background.
                        return view.hit(i).then_some((i, None, ray.dir));
                    };
                    let hit = (view.depth[i], view.cell[i], view.surface[i]);
                    let ok = view.hit(i) && verified(ds, bvh, isos, &ray, w.0, hit, delta, tol);
                    (!ok).then(|| (i, trace(ds, bvh, isos, &ray, w, tol), ray.dir))
                })
                .collect()
        })
        .collect();
    let mut traced = 0;
    for (i, hit, dir) in rows.into_iter().flatten() {
        traced += 1;
        match hit {
            Some(h) => paint(frame, i, &h, dir),
            None => frame.clear(i, BACKGROUND),
        }
    }
    traced
}
