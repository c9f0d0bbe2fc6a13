//! The software rasteriser: where each quad appears in the frame ([`Footprint`]: its
//! projected outline, a row's span of pixels) and the ray–quad tests of a row of pixels at
//! once ([`QuadTest`]), trimmed to the cell where one isovalue crosses it.

use ihos_core::constants::GRAZING_COS;
use ihos_core::vec3::{dot, sub};
use ihos_core::{PixelRays, Sample};
use ihos_mesh::{Affine, Shape};

use super::TILE;
use super::newton::EXIT_MARGIN;

/// How far outside its projected quad (in pixels) a pixel's centre may lie and still be
/// tested against the quad ([`Footprint::span`]): the projection and the ray–quad test round
/// differently, by some 10⁻¹² of a pixel.
const SPAN_MARGIN: f64 = 1e-3;

/// Where a quad appears in the frame: the edges of its projection (in continuous pixel
/// coordinates) and the rectangle `[x0, y0, x1, y1)` of the pixels its corners span.
#[derive(Clone, Copy)]
pub(super) struct Footprint {
    /// Each edge that is not horizontal: `[y0, y1, x0, dx/dy]`, from its end of the least `y`
    /// (`y0 < y1`). A horizontal edge's ends are ends of the edges beside it.
    pub(super) edges: [[f64; 4]; 4],
    pub(super) rect: [u32; 4],
}

impl Footprint {
    /// The footprint of the quad of `s` in a `width × height` frame of `rays`, or `None` when
    /// a corner is behind the camera or the quad is off screen.
    pub(super) fn of(s: &Sample, rays: &PixelRays, width: u32, height: u32) -> Option<Self> {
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
    /// at s_q 1.5 (counted 2026-12-20) the quads' rectangles hold 2.4 times as many pixels as their fragments, the
    /// spans 1.3 times (6.2 M ray–quad tests at 1024², 3.4 M with the spans: 3% fewer
    /// instructions in phase 2, the same fragments).
    pub(super) fn span(&self, y: u32) -> std::ops::Range<u32> {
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
pub(super) fn one_surface(cells: usize, samples: &[&Sample]) -> Vec<bool> {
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

/// The ray–quad tests of a row of pixels of a tile ([`QuadTest::row`]), each in an array of
/// its own, of the tile's width: a row of a quad's rectangle in a tile is at most that wide.
#[derive(Default)]
pub(super) struct RowTests {
    /// Where each ray meets the quad's plane.
    pub(super) t: [f64; TILE as usize],
    /// The [`Fragment::offset`] of that point.
    pub(super) offset: [f64; TILE as usize],
    /// Whether it lies on the quad, in front of the eye, and the ray does not graze it.
    pub(super) on: [bool; TILE as usize],
    /// Whether the quad's normal points along the ray ([`Fragment::along`]).
    pub(super) along: [bool; TILE as usize],
}

/// A row of rays, each component of their directions (and, where they do not share one, of
/// their origins) in an array of its own: what [`QuadTest::row`] runs over.
#[derive(Clone, Copy)]
pub(super) struct RowRays<'r> {
    pub(super) dir: [&'r [f64]; 3],
    pub(super) origin: Origins<'r>,
}

/// Where a row's rays start.
#[derive(Clone, Copy)]
pub(super) enum Origins<'r> {
    /// All at one point ([`PixelRays::shared_origin`]).
    Shared([f64; 3]),
    /// Each at its own, by component.
    PerRay([&'r [f64]; 3]),
}

/// The `span` of each of three arrays.
pub(super) fn columns<'c>(
    arrays: &'c [Vec<f64>; 3],
    span: &std::ops::Range<usize>,
) -> [&'c [f64]; 3] {
    arrays.each_ref().map(|c| &c[span.clone()])
}

/// The ray–quad test of one sample's quad, set up once for the rays of a tile.
pub(super) struct QuadTest {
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
    /// The test of the quad of `s`, in a cell of `shape`; with `to_local` (the cell's world →
    /// local map near the sample: [`ihos_mesh::Cell::local_frame`], for a curved cell its
    /// tangent map's inverse, first order in the quad's size), of the part of the quad within
    /// [`EXIT_MARGIN`] of the cell. A quad point is its refinement's first Newton iterate, and
    /// a refinement ends where an iterate lies that far out: such a fragment would start
    /// beyond the margin, and on PyFR's scene (counted 2026-12-18) 0.07% of those passed (they made 34% of the
    /// refinements, almost every one failing at its first step). A quad that lies within the
    /// margin whole (most quads) is tested as untrimmed.
    pub(super) fn new(s: &Sample, shape: Shape, to_local: Option<&Affine>) -> Self {
        let mut test = Self {
            position: s.position,
            normal: s.normal,
            s: s.half_axes.map(|t| t.map(|x| x / dot(t, t))),
            local: [[0.0; 3]; 3],
            trim: None,
        };
        if let Some(to_local) = to_local {
            let [t1, t2] = s.half_axes;
            let local @ [l0, la, lb] = [
                to_local.apply(s.position),
                to_local.linear(t1),
                to_local.linear(t2),
            ];
            // The quad's farthest point along each face's normal `n`: `n·l0 + |n·la| + |n·lb|`.
            let overhangs = shape.half_spaces().iter().any(|h| {
                let n = h.normal;
                dot(n, l0) + dot(n, la).abs() + dot(n, lb).abs() > h.offset + EXIT_MARGIN
            });
            test.local = local;
            test.trim = overhangs.then_some(shape);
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
    /// fragment on PyFR, 2026-12-18), one loop for each way of trimming.
    #[inline]
    pub(super) fn row(&self, rays: RowRays<'_>, out: &mut RowTests) {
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
        out: &mut RowTests,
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
    pub(super) fn hit(&self, ray: &ihos_core::Ray) -> Option<(f64, f32, bool)> {
        let mut out = RowTests::default();
        let ([x, y, z], [ox, oy, oz]) = (ray.dir, ray.origin);
        let rays = RowRays {
            dir: [&[x], &[y], &[z]],
            origin: Origins::PerRay([&[ox], &[oy], &[oz]]),
        };
        self.row(rays, &mut out);
        out.on[0].then_some((out.t[0], out.offset[0] as f32, out.along[0]))
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::*;
    use super::super::*;
    use super::*;
    use ihos_core::Projection;
    use ihos_poly::{Family, Poly};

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
                    let quad = QuadTest::new(s, pass.ds.cells[s.cell as usize].shape, None);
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
        let cube = ihos_mesh::Cell::new(Shape::Hexahedron, Affine::IDENTITY, poly);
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
            QuadTest::new(&edge, cube.shape, Some(&cube.to_local)),
            QuadTest::new(&edge, cube.shape, None),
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
        assert!(
            QuadTest::new(&sample([0.0; 3]), cube.shape, Some(&cube.to_local))
                .trim
                .is_none()
        );
        // A tetrahedron's slanted face x + y + z ≤ −1 trims too: the quad over x ∈ [−1, 0] in
        // the plane z = −0.9, at y = 0.1 inside the cell up to x = −0.2.
        let poly = Poly::from_fn(Family::P, 1, |_| 0.0).unwrap();
        let tet = ihos_mesh::Cell::new(Shape::Tetrahedron, Affine::IDENTITY, poly);
        let tet = tet.unwrap();
        let tet = QuadTest::new(&sample([-0.5, 0.0, -0.9]), tet.shape, Some(&tet.to_local));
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
}
