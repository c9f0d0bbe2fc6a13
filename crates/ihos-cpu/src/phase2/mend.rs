//! Mending a frame from each pixel's neighbours ([`mend`]): the jobs and the choice of hit
//! are `ihos_core::mend`'s, the refinements the CPU's.

use ihos_core::Frame;
use ihos_core::mend::{Refined, apply, jobs};
use rayon::prelude::*;

use super::{Phase2, Stats};

/// Mends `frame` from each pixel's neighbours (`ihos_core::mend`): each job refined along its
/// pixel's ray by [`Phase2::refine_from`], in the neighbour's cell and surface from its depth.
pub(super) fn mend(pass: &Phase2<'_>, frame: &mut Frame, stats: &mut Stats) {
    let jobs = jobs(frame, &pass.rays);
    let image: &Frame = frame;
    let refined: Vec<Option<Refined>> = jobs
        .par_iter()
        .map(|job| {
            let (i, n) = (job.pixel, job.from as usize);
            let ray = pass.rays.ray(i % image.width, i / image.width);
            pass.refine_from(image.cell[n], image.surface[n], image.depth[n], &ray, None)
                .ok()
                .map(|h| Refined {
                    t: h.t,
                    normal: h.normal,
                })
        })
        .collect();
    stats.refined += jobs.len() as u64;
    let (mended, _) = apply(frame, &pass.rays, &jobs, &refined, pass.cos_max);
    stats.filled += mended.filled;
    stats.nearer += mended.nearer;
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
}
