//! Mending a frame from each pixel's neighbours, for both backends: holes that no fragment hit
//! next to a hit, and hits behind a neighbour's sheet, refined along the pixel's own ray from
//! the neighbours' hits. Which refinements to make is [`jobs`]; each backend refines them in
//! its own way (the CPU in f64, the GPU in its per-kind shaders); which refined hit a pixel
//! then shows is [`apply`].
//!
//! A pixel that no fragment hit but a neighbour (left, right, above, below) did (a hole), and
//! a pixel whose hit lies behind a neighbour's of another cell or isovalue by more than
//! [`NEARER`] of its depth, both along their own rays and along its own by the neighbour's
//! tangent plane ([`plane_nearer`]) — a sheet behind, seen where the nearer one's quads left it
//! uncovered — gets, of those neighbours' hits refined along its own ray — in the neighbour's
//! cell, towards its isovalue, from its depth (a start as close as the surface is smooth) — the
//! nearest that passes the backend's tests of a root with its normal within the angle
//! threshold of the neighbour's, where it is nearer than the pixel's own. Such a hit is a root
//! of the cell's polynomial on the pixel's ray, inside the cell, as any other: where the quads
//! left a pixel of a sheet uncovered, or covered it only with fragments whose refinement
//! failed (at a silhouette, where the rays graze the surface), it shows the sheet; where the
//! ray misses that sheet (past a silhouette, or past the edge of a cell's sheet where the next
//! cell's lies behind) the refinement fails and the pixel keeps what it had. The frame as it
//! was is mended, not what the mending changes (one pass).
//!
//! On the five benchmark scenes on 2026-12-19 (docs/perf-history.md) the CPU's thinning's
//! coarser rule for cells of one surface left up to 0.012% of the pixels holes without this,
//! 0.004% with it; 3–7 ms of a 1024² frame.

use rayon::prelude::*;

use crate::shade::facing;
use crate::vec3::{add_scaled, dot, sub};
use crate::{Frame, PixelRays, Ray};

/// How much nearer than a pixel's hit a neighbour's must lie, as a fraction of the pixel's
/// depth, for [`jobs`] to look for the neighbour's sheet along the pixel's ray, and the
/// sheet's hit found there to replace the pixel's ([`apply`]): far more than the hits' own
/// error (about 10⁻¹⁴ of the diameter in f64, 10⁻⁷ in the GPU's f32), far less than the gap
/// between two sheets.
pub const NEARER: f64 = 1e-6;

/// Whether depth `a` lies nearer than depth `t` by more than [`NEARER`] of `t`.
pub fn nearer(a: f64, t: f64) -> bool {
    a < t * (1.0 - NEARER)
}

/// Whether the tangent plane of the hit of pixel `n` of `image` meets `ray` (another pixel's)
/// nearer than that pixel's hit at depth `t`, by more than [`NEARER`] of `t` (or not at all: a
/// plane along the ray): whether the neighbour's sheet, continued across to this ray, passes
/// in front of this pixel's hit. Where two cells' pieces of one smooth sheet meet, a
/// neighbour's hit lies nearer along its own ray wherever the sheet slopes towards the eye,
/// but its plane meets this ray within the sheet's curvature of this hit: on `large` (counted
/// 2026-12-20), 28 000 of the 48 000 refinements the mending tried were of such neighbours
/// (none of them found a nearer hit).
pub fn plane_nearer(rays: &PixelRays, image: &Frame, n: usize, ray: &Ray, t: f64) -> bool {
    let width = image.width as usize;
    let theirs = rays.ray((n % width) as u32, (n / width) as u32);
    let normal = image.normal[n].map(f64::from);
    let at = add_scaled(theirs.origin, image.depth[n], theirs.dir);
    let meets = dot(sub(at, ray.origin), normal) / dot(ray.dir, normal);
    !meets.is_finite() || nearer(meets, t)
}

/// One refinement the mending asks for: pixel `pixel`'s ray refined in the cell and towards
/// the surface of the hit of its neighbour `from`, starting at that hit's depth.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Job {
    /// The pixel mended (its index in the frame).
    pub pixel: u32,
    /// The neighbour whose hit it is refined from.
    pub from: u32,
}

/// A job's refined hit: a root on the pixel's ray in the neighbour's cell that passed the
/// backend's tests (converged, in front of the eye, inside the cell, on the kept side of every
/// clip plane).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Refined {
    /// Distance along the pixel's unit ray.
    pub t: f64,
    /// Unit normal (either orientation).
    pub normal: [f64; 3],
}

/// What [`apply`] changed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Mended {
    /// Holes filled.
    pub filled: u64,
    /// Hits replaced by a nearer one of a neighbour's sheet.
    pub nearer: u64,
}

/// The refinements that mend `frame` (whose pixel rays are `rays`), a pixel's jobs together,
/// pixels in order: for every pixel that is a hole next to a hit, or whose hit lies behind a
/// neighbour's sheet, one job per such neighbour (see the [module docs](self)).
pub fn jobs(frame: &Frame, rays: &PixelRays) -> Vec<Job> {
    let (width, height) = (frame.width as usize, frame.height as usize);
    // Which pixels are hit, a bit each (64 to a word, rows apart): the scan finds the
    // candidates (hit, or next to a hit) in these, not in the frame's depths.
    let words = width.div_ceil(64);
    let shown: Vec<u64> = (0..height * words)
        .into_par_iter()
        .map(|k| {
            let (y, x0) = (k / words, 64 * (k % words));
            (x0..width.min(x0 + 64))
                .filter(|&x| frame.hit(y * width + x))
                .fold(0, |bits, x| bits | 1 << (x - x0))
        })
        .collect();
    let rows: Vec<Vec<Job>> = (0..height)
        .into_par_iter()
        .map(|y| {
            let mut jobs = Vec::new();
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
                    pixel_jobs(frame, rays, x, y, &mut jobs);
                }
            }
            jobs
        })
        .collect();
    rows.concat()
}

/// The jobs of pixel `(x, y)` of `frame`, pushed onto `jobs`.
fn pixel_jobs(frame: &Frame, rays: &PixelRays, x: usize, y: usize, jobs: &mut Vec<Job>) {
    let (width, height) = (frame.width as usize, frame.height as usize);
    let i = y * width + x;
    let shows = |n: usize| (frame.cell[n], frame.surface[n]);
    // Most hit pixels: inside a sheet, all four neighbours showing its cell's.
    if (1..width - 1).contains(&x)
        && (1..height - 1).contains(&y)
        && [i - 1, i + 1, i - width, i + width]
            .iter()
            .all(|&n| shows(n) == shows(i))
        && frame.hit(i)
    {
        return;
    }
    let own = frame.hit(i).then(|| frame.depth[i]);
    let ray = std::cell::OnceCell::new();
    let ray = || *ray.get_or_init(|| rays.ray(x as u32, y as u32));
    let behind = |n: usize| match own {
        None => true,
        Some(t) => {
            shows(n) != shows(i)
                && nearer(frame.depth[n], t)
                && plane_nearer(rays, frame, n, &ray(), t)
        }
    };
    let neighbours = [
        (x > 0).then(|| i - 1),
        (x + 1 < width).then(|| i + 1),
        (y > 0).then(|| i - width),
        (y + 1 < height).then(|| i + width),
    ];
    for n in neighbours.into_iter().flatten() {
        if frame.hit(n) && behind(n) {
            jobs.push(Job {
                pixel: i as u32,
                from: n as u32,
            });
        }
    }
}

/// Mends `frame` with the refined hits of its `jobs` ([`jobs`]; `refined[k]` is job `k`'s,
/// `None` where its refinement failed): each pixel shows the nearest of its jobs' hits whose
/// normal lies within `cos_max` of its neighbour's (facing the eye), where nearer than its own
/// hit by more than [`NEARER`], in the neighbour's cell and surface, shaded as
/// [`crate::FrameBand::show`] shades. Every decision reads the frame as it was. Returns what
/// changed and, per pixel mended, the job whose hit it shows.
pub fn apply(
    frame: &mut Frame,
    rays: &PixelRays,
    jobs: &[Job],
    refined: &[Option<Refined>],
    cos_max: f64,
) -> (Mended, Vec<usize>) {
    assert_eq!(jobs.len(), refined.len(), "one refinement per job");
    // Per pixel mended: the job chosen, the ray's direction, whether the pixel had a hit, and
    // the neighbour's cell and surface, all of the frame as it was.
    let mut chosen: Vec<(usize, [f64; 3], bool, u32, u8)> = Vec::new();
    let mut start = 0;
    for group in jobs.chunk_by(|a, b| a.pixel == b.pixel) {
        let i = group[0].pixel as usize;
        let dir = rays.ray(i as u32 % frame.width, i as u32 / frame.width).dir;
        let mut best: Option<(f64, usize)> = None;
        for (k, job) in group.iter().enumerate() {
            let Some(h) = refined[start + k] else {
                continue;
            };
            let kept = frame.normal[job.from as usize].map(f64::from);
            if dot(facing(h.normal, dir), kept) >= cos_max && best.is_none_or(|(t, _)| h.t < t) {
                best = Some((h.t, start + k));
            }
        }
        start += group.len();
        if frame.hit(i) {
            best = best.filter(|&(t, _)| nearer(t, frame.depth[i]));
        }
        if let Some((_, k)) = best {
            let from = jobs[k].from as usize;
            chosen.push((k, dir, frame.hit(i), frame.cell[from], frame.surface[from]));
        }
    }
    let mut mended = Mended::default();
    let mut band = frame.band();
    for &(k, dir, replaced, cell, surface) in &chosen {
        if replaced {
            mended.nearer += 1;
        } else {
            mended.filled += 1;
        }
        let h = refined[k].expect("a chosen job's refinement passed");
        band.show(
            jobs[k].pixel as usize,
            h.t,
            facing(h.normal, dir),
            cell,
            surface,
            dir,
        );
    }
    (mended, chosen.into_iter().map(|c| c.0).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Camera;
    use crate::shade::BACKGROUND;
    use crate::vec3::normalize;

    #[test]
    fn a_pixel_shows_the_nearest_passing_hit_of_its_jobs_nearer_than_its_own() {
        // A 3×1 frame: pixel 0 shows cell 7 at depth 4, pixel 2 cell 9 at depth 2, both
        // facing the eye; pixel 1 is a hole. Its jobs, from either neighbour, refine to depths
        // 3 and 2.5: the nearer one's wins, in its neighbour's cell — unless its normal turns
        // beyond the angle threshold, or the pixel's own hit is nearer.
        let camera = Camera::framing([[-1.0; 3], [1.0; 3]]);
        let rays = camera.pixel_rays(3, 1);
        let dir = rays.ray(1, 0).dir;
        let toward = dir.map(|x| -x);
        let mut frame = Frame::new(3, 1, BACKGROUND).unwrap();
        for (i, t, cell) in [(0, 4.0, 7), (2, 2.0, 9)] {
            frame.depth[i] = t;
            frame.normal[i] = toward.map(|x| x as f32);
            frame.cell[i] = cell;
        }
        let jobs = jobs(&frame, &rays);
        let hole: Vec<Job> = jobs.iter().copied().filter(|j| j.pixel == 1).collect();
        assert_eq!(
            hole,
            [Job { pixel: 1, from: 0 }, Job { pixel: 1, from: 2 }],
            "a hole's jobs: one per neighbour hit"
        );
        let at = |t: f64, normal: [f64; 3]| Some(Refined { t, normal });
        let refined_as = |near: Option<Refined>, far: Option<Refined>| -> Vec<Option<Refined>> {
            jobs.iter()
                .map(|j| match (j.pixel, j.from) {
                    (1, 0) => far,
                    (1, 2) => near,
                    _ => None,
                })
                .collect()
        };
        let cos_max = 0.9;
        let mut f = frame.clone();
        let refined = refined_as(at(2.5, dir), at(3.0, toward));
        let (m, chosen) = apply(&mut f, &rays, &jobs, &refined, cos_max);
        assert_eq!(
            (m, chosen.len()),
            (
                Mended {
                    filled: 1,
                    nearer: 0
                },
                1
            )
        );
        assert_eq!(
            (f.depth[1], f.cell[1]),
            (2.5, 9),
            "the nearer hit, in its cell"
        );
        assert_eq!(
            f.normal[1],
            toward.map(|x| x as f32),
            "turned to face the eye"
        );
        // The nearer one's normal 90° from its neighbour's: the other wins.
        let side = normalize(crate::vec3::cross(dir, [0.0, 0.0, 1.0]));
        let mut f = frame.clone();
        let refined = refined_as(at(2.5, side), at(3.0, toward));
        apply(&mut f, &rays, &jobs, &refined, cos_max);
        assert_eq!((f.depth[1], f.cell[1]), (3.0, 7));
        // The pixel's own hit at depth 2.75, of a third cell: only the nearer job's replaces it.
        let mut own = frame.clone();
        own.depth[1] = 2.75;
        own.normal[1] = toward.map(|x| x as f32);
        own.cell[1] = 11;
        let jobs = super::jobs(&own, &rays);
        let refined: Vec<Option<Refined>> = jobs
            .iter()
            .map(|j| match (j.pixel, j.from) {
                (1, 0) => at(3.0, toward),
                (1, 2) => at(2.5, toward),
                _ => None,
            })
            .collect();
        let mut f = own.clone();
        let (m, _) = apply(&mut f, &rays, &jobs, &refined, cos_max);
        assert_eq!(
            m,
            Mended {
                filled: 0,
                nearer: 1
            }
        );
        assert_eq!((f.depth[1], f.cell[1]), (2.5, 9));
    }

    #[test]
    fn a_neighbour_s_sheet_is_nearer_only_where_its_plane_passes_in_front() {
        // Every pixel of a frame shows the plane through `c` with normal `n` (towards the
        // eye): each neighbour's plane meets each ray at that ray's own hit, never nearer —
        // however much nearer the neighbours' hits lie along their own rays. Where a pixel's
        // hit lies 1% farther, each neighbour's plane passes in front of it.
        let camera = Camera::framing([[-1.0, -0.5, 0.0], [1.0, 2.0, 0.7]]);
        let size = 16;
        let rays = camera.pixel_rays(size, size);
        let w = size as usize;
        let ray = |i: usize| rays.ray((i % w) as u32, (i / w) as u32);
        let centre = camera.target;
        let n = normalize(sub(camera.eye, centre));
        let tilted = normalize(add_scaled(n, 0.6, [0.3, -0.8, 0.5]));
        for normal in [n, tilted] {
            let mut frame = Frame::new(size, size, BACKGROUND).unwrap();
            for i in 0..w * w {
                let r = ray(i);
                frame.depth[i] = dot(sub(centre, r.origin), normal) / dot(r.dir, normal);
                frame.normal[i] = normal.map(|x| x as f32);
            }
            let mut nearer_along_own_rays = 0;
            for i in w + 1..w * w - w - 1 {
                for k in [i - 1, i + 1, i - w, i + w] {
                    nearer_along_own_rays += usize::from(nearer(frame.depth[k], frame.depth[i]));
                    let t = frame.depth[i];
                    assert!(
                        !plane_nearer(&rays, &frame, k, &ray(i), t),
                        "pixel {i}, neighbour {k}"
                    );
                    assert!(
                        plane_nearer(&rays, &frame, k, &ray(i), t * 1.01),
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
