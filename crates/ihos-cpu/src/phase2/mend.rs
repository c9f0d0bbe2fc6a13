//! Mending a frame from each pixel's neighbours: holes that no fragment hit next to a hit,
//! and hits behind a neighbour's sheet, refined along the pixel's own ray from the
//! neighbours' hits ([`mend`]).

use ihos_core::vec3::{add_scaled, dot, sub};
use ihos_core::{Frame, Ray};
use rayon::prelude::*;

use super::{Hit, Phase2, Stats, facing};

/// One row's mended pixels (index, hit, whether it replaced a hit) and the refinements tried.
type MendedRow = (Vec<(usize, Hit, bool)>, u64);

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
/// hit: on `large` (counted 2026-12-20), 28 000 of the 48 000 refinements the mending tried were of such
/// neighbours (none of them found a nearer hit).
fn plane_nearer(
    pass: &Phase2<'_>,
    image: &Frame,
    n: usize,
    width: usize,
    ray: &Ray,
    t: f64,
) -> bool {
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
/// as close as the surface is smooth) — the nearest that passes [`Phase2::refine`]'s tests with
/// its normal within the angle threshold of the neighbour's, where it is nearer than the
/// pixel's own. Such a hit is a root of the cell's polynomial on the pixel's ray, inside the
/// cell, as any other: where the quads left a pixel of a sheet uncovered, or covered it only
/// with fragments whose refinement failed (at a silhouette, where the rays graze the surface),
/// it shows the sheet; where the ray misses that sheet (past a silhouette, or past the edge
/// of a cell's sheet where the next cell's lies behind) the refinement fails and the pixel
/// keeps what it had. The frame as it was is mended, not what the mending changes (one pass).
/// On the five benchmark scenes on 2026-12-19 (docs/perf-history.md) the thinning's coarser
/// rule for cells of one surface ([`crate::thinning::ONE_SURFACE`]) left up to 0.012% of the
/// pixels holes without this, 0.004% with it, and the pixels coloured otherwise than the exact
/// renderer's (a colour count, not today's wrong-sheet depth metric) 2–20 of 1024² (0–15
/// before the rule, 2–41 with it and only the holes filled); 3–7 ms of a 1024² frame.
pub(super) fn mend(pass: &Phase2<'_>, frame: &mut Frame, stats: &mut Stats) {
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
                    let mut best: Option<Hit> = None;
                    for n in neighbours.into_iter().flatten() {
                        refined += 1;
                        let kept = image.normal[n].map(f64::from);
                        let hit = pass
                            .refine_from(
                                image.cell[n],
                                image.surface[n],
                                image.depth[n],
                                &ray,
                                None,
                            )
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

#[cfg(test)]
mod tests {
    use super::super::testing::*;
    use super::super::*;
    use super::*;
    use ihos_core::NoProgress;

    #[test]
    fn holes_and_sheets_behind_are_mended_with_the_exact_renderer_s_roots() {
        let size = 96;
        let params = Params::default();
        for (data, isos, samples, camera) in first_scenes() {
            let ds = data.dataset();
            let pass = Phase2::new(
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
}
