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
//! until the pixel is decided (see `Phase2::tile`): the fragment nearest its own sample first
//! (where the tangent quad lies closest to the surface), then, only where a fragment of
//! another cell or sheet lies in front of it, those in quad-depth order (but those like one
//! whose ray's root lay outside its cell: `Phase2::fails_like`) — the quad-depth image
//! of the paper's depth test (or the exact-depth one), at about one refinement per covered
//! pixel instead of one per fragment. A refinement whose Newton iterate leaves its cell by
//! more than `EXIT_MARGIN` (5% of the reference cube's half-width) ends there, and so does one
//! whose steps shrink superlinearly while its iterate lies outside by more than its last step
//! (`exit_margin`). Last, a pixel that no fragment hit next to one that was hit, or whose hit
//! lies behind a neighbour's of another sheet, is refined from its neighbours' hits (`mend`).
//!
//! The parts, each in a file of its own: `raster.rs` (the quads' footprints and the ray–quad
//! tests of a row of pixels), `newton.rs` (one fragment's refinement along its ray and its
//! convergence test), the per-pixel visibility here (`Phase2::tile`: which fragments a pixel
//! refines, in which order), `mend.rs` (holes and sheets behind, from the neighbours' hits)
//! and `layers.rs` (every crossing per pixel, for translucency).

mod layers;
mod mend;
mod newton;
mod raster;

use ihos_core::constants::FRAGMENT_INSIDE_TOL;
use ihos_core::policy::field_tolerance;
use ihos_core::shade::{BACKGROUND, facing};
use ihos_core::vec3::{add_scaled, dot, normalize, sub};
use ihos_core::{
    Camera, ClipPlanes, CoreError, DepthMode, Frame, Isovalues, Params, PixelRays, Ray, Sample,
    Samples,
};
use ihos_mesh::{Affine, Dataset};
use rayon::prelude::*;

pub use layers::layers;
use mend::mend;
use newton::{Failure, refine};
use raster::{Footprint, Origins, QuadTest, RowRays, RowTests, columns, one_surface};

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

impl Stats {
    /// The counts as a report's work counts, in this order: fragments, refined, and, where
    /// the frame was `mended` ([`render`]; not [`layers`]), holes filled and brought forward.
    pub fn work_counts(&self, mended: bool) -> ihos_core::WorkCounts {
        use ihos_core::units;
        let mut w = ihos_core::WorkCounts::default();
        let mut counts = vec![
            (self.fragments, units::FRAGMENTS),
            (self.refined, units::REFINED),
        ];
        if mended {
            counts.extend([(self.filled, units::FILLED), (self.nearer, units::NEARER)]);
        }
        for (n, (one, many)) in counts {
            w.set(n, one, many);
        }
        w
    }
}

/// The side of a tile (pixels): one worker's unit, its fragments generated and grouped
/// together (16² measured within the noise of 32² on 2026-12-18).
const TILE: u32 = 32;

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
    row: RowTests,
    /// The tile's fragments, quad by quad.
    fragments: Vec<Fragment>,
    /// The same, pixel by pixel.
    grouped: Vec<Fragment>,
    /// Where each pixel's fragments begin in `grouped` (and, last, their count).
    start: Vec<usize>,
}

/// One tile's winning fragments (pixel index, fragment) and its work counts.
type TileResult = (Vec<(u32, Hit)>, Stats);

/// One pixel's best fragment so far.
#[derive(Clone, Copy)]
struct Hit {
    t: f64,
    normal: [f64; 3],
    cell: u32,
    surface: u8,
    dir: [f64; 3],
}

impl Hit {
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
    /// the sheet the ray meets ([`Phase2::same_sheet`]).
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
struct Phase2<'a> {
    ds: &'a Dataset,
    isos: &'a Isovalues,
    size: (u32, u32),
    rays: PixelRays,
    order: Vec<&'a Sample>,
    /// What the fragments of each sample's quad (in `order`) are decided by.
    quads: Vec<Quad>,
    /// For each sample (in `order`) in a curved cell, the inverse of the cell's tangent map
    /// at the sample ([`ihos_mesh::Cell::local_frame`]): its quad points' local coordinates to
    /// second order in the quad's size, where their refinement starts (inverting the map at
    /// every fragment instead cost a third of a curved cell's phase 2, measured 2026-12-24). `None` elsewhere.
    frames: Vec<Option<Affine>>,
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
    output: Output<'a>,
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

impl<'a> Phase2<'a> {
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
        let frames = order
            .par_iter()
            .map(|s| {
                let cell = &ds.cells[s.cell as usize];
                cell.curved.as_ref().and(cell.local_frame(s.position))
            })
            .collect();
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
            frames,
            footprints,
            trim: one_surface(ds.cells.len(), &order),
            order,
            n_n2: params.n_n2,
            tol: field_tolerance(params.eps2, ds.field_range),
            cos_max: params.max_angle_deg.to_radians().cos(),
            depth,
            clip: params.clip,
            output: Output::Nearest,
        }
    }

    /// The refined hit of one fragment, or the test it failed: Newton along the ray
    /// (Eq. 3) in local coordinates from the quad point (so that no large local coordinate
    /// cancels, as on the GPU), converged, in front of the eye, inside the cell, its gradient
    /// within the angle threshold of the sample's normal (else it jumped to another sheet), and
    /// on the kept side of every clip plane.
    fn refine(&self, f: &Fragment, ray: &Ray) -> Result<Hit, Failure> {
        let s = self.order[f.sample as usize];
        let frame = self.frames[f.sample as usize].as_ref();
        let hit = self.refine_from(s.cell, s.surface, f.depth(), ray, frame)?;
        if dot(hit.normal, s.normal) >= self.cos_max {
            Ok(hit)
        } else {
            Err(Failure::Turned)
        }
    }

    /// The ray–quad test of the sample at `k` in the order, trimmed to its cell where the cell
    /// is ([`Phase2::trim`]): in the cell's local coordinates, for a curved cell those of its
    /// sample's frame ([`Phase2::frames`]).
    fn quad_test(&self, k: usize) -> QuadTest {
        let s = self.order[k];
        let cell = &self.ds.cells[s.cell as usize];
        let to_local = match &cell.curved {
            None => Some(&cell.to_local),
            Some(_) => self.frames[k].as_ref(),
        };
        QuadTest::new(
            s,
            cell.shape,
            to_local.filter(|_| self.trim[s.cell as usize]),
        )
    }

    /// The hit of isovalue `surface` in cell `cell` along `ray`, refined from the depth `t0`:
    /// [`Phase2::refine`]'s tests but the normal's, which the caller makes. In a curved cell
    /// the start's local coordinates come from `frame` (the sample's, see [`Phase2::frames`])
    /// or, without one, by inverting the map.
    fn refine_from(
        &self,
        cell: u32,
        surface: u8,
        t0: f64,
        ray: &Ray,
        frame: Option<&Affine>,
    ) -> Result<Hit, Failure> {
        let c = &self.ds.cells[cell as usize];
        let iso = self.isos.values()[usize::from(surface)];
        if let Some(map) = &c.curved {
            let q = add_scaled(ray.origin, t0, ray.dir);
            let start = match frame {
                Some(f) => f.apply(q),
                None => c.local(q).ok_or(Failure::Left)?,
            };
            return self.refine_curved(c, map, cell, surface, iso, start, ray);
        }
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
        Ok(Hit {
            t,
            normal,
            cell,
            surface,
            dir: ray.dir,
        })
    }

    /// [`Phase2::refine_from`] in a curved cell from the local point `start`:
    /// [`crate::curved::refine`]; the same tests of the root.
    #[expect(
        clippy::too_many_arguments,
        reason = "refine_from's arguments, resolved"
    )]
    fn refine_curved(
        &self,
        c: &ihos_mesh::Cell,
        map: &ihos_mesh::CurvedMap,
        cell: u32,
        surface: u8,
        iso: f64,
        start: [f64; 3],
        ray: &Ray,
    ) -> Result<Hit, Failure> {
        let (t, xi) = crate::curved::refine(c, map, ray, iso, start).ok_or(Failure::Unconverged)?;
        if !t.is_finite()
            || t <= 0.0
            || !self.clip.keeps(add_scaled(ray.origin, t, ray.dir))
            || !c.shape.contains(xi, FRAGMENT_INSIDE_TOL)
        {
            return Err(Failure::Outside);
        }
        let (_, g) = c.poly.value_grad(xi);
        Ok(Hit {
            t,
            normal: normalize(c.world_gradient_at(xi, g)),
            cell,
            surface,
            dir: ray.dir,
        })
    }

    /// One tile: every quad's fragments in it first (the ray–quad test only), then, pixel by
    /// pixel, the fragments refined until the pixel is decided ([`Phase2::nearest`]) — with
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
            let Some(footprint) = &self.footprints[k as usize] else {
                continue; // not binned
            };
            let rect = footprint.rect;
            let quad = self.quad_test(k as usize);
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
        let mut pixels = Vec::with_capacity(match self.output {
            Output::Nearest => n,
            Output::Layers { .. } => 0,
        });
        for slot in 0..n {
            let group = &mut grouped[start[slot]..start[slot + 1]];
            let ray = &rays[slot];
            let index = (oy + slot as u32 / tw) * width + ox + slot as u32 % tw;
            match self.output {
                Output::Nearest => {
                    if let Some(b) = self.nearest(group, ray, &mut stats) {
                        pixels.push((index, b));
                    }
                }
                Output::Layers { opaque, merge } => {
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
    fn same_sheet(&self, f: &Fragment, hit: &Hit) -> bool {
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
    /// share ([`Failure::shared`]: the root lies outside the cell), `f` is not refined: counted on
    /// 2026-12-20 (counters not kept), on the PyFR scene at s_q 1.5, 16% of the refinements were of such fragments, and 0.03% of them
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
    /// [`Phase2::tile`]), the [`Phase2::central`] one first.
    ///
    /// With quad depth the first fragment in quad-depth order that passes every test wins.
    /// Where the central fragment converges and every fragment in front of it belongs to its
    /// hit's sheet ([`Phase2::same_sheet`]), that first one, wherever it passes, converges to the
    /// same crossing: the central hit is the pixel's, after one refinement. Else the fragments
    /// are refined in quad-depth order (the central one's result reused); where the central
    /// one failed, those like a fragment whose ray's root lay outside its cell
    /// ([`Failure::shared`], [`Phase2::fails_like`]) are skipped.
    ///
    /// With exact depth the nearest hit wins: after the central fragment, the rest in
    /// quad-depth order until one's quad lies farther behind the best hit than its
    /// half-diagonal, the fragments of the sheet of a hit already found, and those like a
    /// fragment whose root lay outside its cell, skipped.
    fn nearest(&self, group: &mut [Fragment], ray: &Ray, stats: &mut Stats) -> Option<Hit> {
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

    /// [`Phase2::nearest`] with quad depth, the central fragment refined to `first`.
    fn first_passing(
        &self,
        group: &mut [Fragment],
        ray: &Ray,
        stats: &mut Stats,
        central: Fragment,
        first: Result<Hit, Failure>,
    ) -> Option<Hit> {
        let in_front = |f: &Fragment| f.quad_order(&central).is_lt();
        let hit = match first {
            Ok(hit) => hit,
            Err(why) => {
                // The central fragment failed: the fragments in quad-depth order, but those
                // like one that failed where the ray's root lies outside the cell.
                let mut failed = Remembered::default();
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

    /// [`Phase2::nearest`] with exact depth, the central fragment refined to `first`.
    fn nearest_hit(
        &self,
        group: &mut [Fragment],
        ray: &Ray,
        stats: &mut Stats,
        central: Fragment,
        first: Result<Hit, Failure>,
    ) -> Option<Hit> {
        // The hits found and the fragments whose failure their like share (the first few of
        // each: a pixel's fragments reach only a few cells' sheets).
        let (mut found, mut failed) = (Remembered::default(), Remembered::default());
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
}

/// The first [`REMEMBERED`] hits (or failed fragments) of a pixel's refinements; the rest are
/// not remembered (a fragment of their sheet is refined again, at a cost and to the same
/// result).
struct Remembered<T> {
    items: [Option<T>; REMEMBERED],
    len: usize,
}

/// How many hits, or failed fragments, a pixel's refinements remember ([`Remembered`]): a pixel's
/// fragments reach only a few cells' sheets.
const REMEMBERED: usize = 8;

impl<T: Copy> Default for Remembered<T> {
    fn default() -> Self {
        Self {
            items: [None; REMEMBERED],
            len: 0,
        }
    }
}

impl<T: Copy> Remembered<T> {
    /// Remembers `item`, where it is one and there is room.
    fn push(&mut self, item: Option<T>) {
        if item.is_some() && self.len < REMEMBERED {
            self.items[self.len] = item;
            self.len += 1;
        }
    }

    /// Whether any remembered item satisfies `p`.
    fn any(&self, p: impl Fn(&T) -> bool) -> bool {
        self.items[..self.len].iter().flatten().any(p)
    }
}

impl Remembered<Fragment> {
    /// Remembers fragment `f`, whose refinement failed with `why`, where the fragments like
    /// it share that failure ([`Failure::shared`]).
    fn fail(&mut self, f: Fragment, why: Failure) {
        self.push(why.shared().then_some(f));
    }
}

/// Remembers the refinement of fragment `f` to `hit`: a hit in `found`, a failure that the
/// fragments like `f` share ([`Failure::shared`]) in `failed`; the hit, if any.
fn remember(
    found: &mut Remembered<Hit>,
    failed: &mut Remembered<Fragment>,
    f: Fragment,
    hit: Result<Hit, Failure>,
) -> Option<Hit> {
    if let Err(why) = hit {
        failed.fail(f, why);
    }
    found.push(hit.ok());
    hit.ok()
}

/// What a pixel keeps: its nearest hit (a frame), or every crossing through the first opaque
/// one (layers, for translucency).
#[derive(Clone, Copy)]
enum Output<'o> {
    Nearest,
    Layers { opaque: &'o [bool], merge: f64 },
}

/// Every quad's screen rectangle binned into the image's tiles (row by row of tiles): each
/// tile's list of samples whose [`Footprint`] it overlaps.
fn bins(pass: &Phase2<'_>) -> Vec<Vec<u32>> {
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
fn render_tiles(
    pass: &Phase2<'_>,
    bins: &[Vec<u32>],
    tiles: std::ops::Range<usize>,
) -> Vec<TileResult> {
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

/// Renders the samples of phase 1 (of `ds` and `isos`): the frame of their quads' fragments
/// (each tile's decided pixel by pixel, `Phase2::tile`), then mended from each pixel's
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
    let pass = Phase2::new(ds, samples, isos, camera, (width, height), params, depth);
    let (mut frame, mut stats) = draw(&pass)?;
    mend(&pass, &mut frame, &mut stats);
    Ok((frame, stats))
}

/// The frame of `pass`'s fragments, each pixel decided by its own ([`Phase2::tile`]).
///
/// # Errors
/// [`CoreError::FrameSize`] for an impossible frame size.
fn draw(pass: &Phase2<'_>) -> Result<(Frame, Stats), CoreError> {
    let (width, height) = pass.size;
    let bins = bins(pass);
    // A band of the frame is a row of tiles, run (in parallel) and written by the band's
    // worker as soon as they are done: their hits are still in the cache, and the memory they
    // took is reused by the next band's.
    let tx = width.div_ceil(TILE) as usize;
    let stats = std::sync::Mutex::new(Stats::default());
    let frame = Frame::from_bands(width, height, BACKGROUND, TILE, |k, band| {
        let tiles = render_tiles(pass, &bins, k * tx..(k + 1) * tx);
        for (pixels, _) in &tiles {
            for &(i, b) in pixels {
                band.show(
                    i as usize - band.first,
                    b.t,
                    facing(b.normal, b.dir),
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

#[cfg(test)]
mod testing {
    //! What the tests of phase 2's parts share: scenes, passes, every fragment refined.
    use super::*;
    use ihos_core::{NoProgress, PreparedDataset};

    /// Every fragment refined, in the paper's order, the accepted one of least test depth
    /// winning each pixel (the quad's, or the hit's): what refining front to back until the
    /// pixel is decided must reproduce.
    pub(super) fn refine_everything(pass: &Phase2<'_>) -> Vec<Option<(f64, Hit)>> {
        let pixels = every_fragment(pass);
        let mut best: Vec<Option<(f64, Hit)>> = vec![None; pixels.len()];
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
    pub(super) fn pixel_ray(pass: &Phase2<'_>, i: usize) -> Ray {
        let w = pass.size.0 as usize;
        pass.rays.ray((i % w) as u32, (i / w) as u32)
    }

    /// Every quad's fragments, pixel by pixel (row-major), in the samples' order.
    pub(super) fn every_fragment(pass: &Phase2<'_>) -> Vec<Vec<Fragment>> {
        let (width, height) = pass.size;
        let mut pixels = vec![Vec::new(); (width * height) as usize];
        for k in 0..pass.order.len() {
            let Some(Footprint { rect, .. }) = pass.footprints[k] else {
                continue;
            };
            let quad = pass.quad_test(k);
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
    pub(super) fn default_pass<'a>(
        data: &'a PreparedDataset,
        samples: &'a Samples,
        isos: &'a Isovalues,
        camera: &Camera,
        size: u32,
    ) -> Phase2<'a> {
        Phase2::new(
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
    pub(super) fn first_scenes() -> Vec<(PreparedDataset, Isovalues, Samples, Camera)> {
        let scenes = ihos_testkit::scenes().into_iter().take(3);
        scenes
            .map(|(ds, iso)| {
                let data = PreparedDataset::new(ds);
                let isos = Isovalues::new(vec![iso]).unwrap();
                let samples =
                    crate::phase1::project_seeds(&data, &isos, &Params::default(), &NoProgress);
                let camera = Camera::framing(data.bounds());
                (data, isos, samples, camera)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::testing::*;
    use super::*;

    #[test]
    fn refining_until_decided_equals_refining_every_fragment() {
        let size = 96;
        let params = Params::default();
        for (data, isos, samples, camera) in first_scenes() {
            let ds = data.dataset();
            for depth in [DepthMode::Quad, DepthMode::Exact] {
                let pass = Phase2::new(ds, &samples, &isos, &camera, (size, size), &params, depth);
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
        // fragment like it (`Phase2::fails_like`) fails too — the fragments phase 2 skips
        // (printed: 99.7% of 4.4 M such pairs at 96², where the quads are large against the
        // pixels).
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
        println!("{passed} of {like} fragments like a failed one passed");
        assert!(
            like > 10_000,
            "the premise: {like} fragments like a failed one"
        );
        assert!(passed * 200 <= like, "{passed} of {like} passed");
    }
}
