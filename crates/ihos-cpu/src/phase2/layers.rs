//! Translucency's phase 2: every crossing along each pixel's ray, front to back, through the
//! first opaque one ([`layers`]).

use ihos_core::shade::facing;
use ihos_core::{Camera, CoreError, DepthMode, Isovalues, Layer, Layers, Params, Ray, Samples};
use ihos_mesh::Dataset;

use super::{Fragment, Hit, Output, Phase2, Stats, bins, count, nearest_to_front, render_tiles};

impl Phase2<'_> {
    /// A pixel's layers: its fragments refined in quad-depth order until the next one's quad
    /// lies farther behind the nearest opaque hit than its half-diagonal (those of a crossing
    /// already found skipped, see the loop); the hits sorted by
    /// depth, a hit within `merge` of a kept one of the same surface dropped (the same root
    /// found from another quad or cell), and nothing kept behind the first opaque hit.
    pub(super) fn layers(
        &self,
        group: &mut [Fragment],
        ray: &Ray,
        stats: &mut Stats,
        opaque: &[bool],
        merge: f64,
    ) -> Vec<Hit> {
        let mut hits: Vec<Hit> = Vec::new();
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
        let mut kept: Vec<Hit> = Vec::with_capacity(hits.len());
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
    let mut pass = Phase2::new(
        ds,
        samples,
        isos,
        camera,
        (width, height),
        params,
        DepthMode::Exact,
    );
    pass.output = Output::Layers { opaque, merge };
    let bins = bins(&pass);
    let tiles = render_tiles(&pass, &bins, 0..bins.len());
    let mut stats = Stats::default();
    count(&mut stats, &tiles);
    let mut pixels: Vec<Vec<Layer>> = vec![Vec::new(); width as usize * height as usize];
    for (hits, _) in tiles {
        for (i, b) in hits {
            pixels[i as usize].push(Layer {
                t: b.t,
                normal: facing(b.normal, b.dir).map(|x| x as f32),
                cell: b.cell,
                surface: b.surface,
            });
        }
    }
    Ok((Layers::from_pixels(width, height, pixels), stats))
}
