//! Render-time warnings: where the data, the isovalues or the view fall into one of the hard
//! cases (`docs/hard-cases.md`) that a method meets only to a looser, documented bound. Some
//! are found before rendering, from the prepared data and the camera ([`Setup::before`]); the
//! others after it, from the frame ([`Setup::after`]), at the cost of at most
//! [`MAX_CHECKED`] three-point f64 evaluations. Each [`Hazard`] displays as one `warning:` line
//! that says what it means for the picture and what to do.

use std::fmt;

use ihos_mesh::vec3::{add_scaled, dot, normalize};

use crate::coverage::finest_spacing;
use crate::policy::{PLACEMENT_LIMIT, Precision, rounding, surface_scale, tangent_frame};
use crate::{Camera, DepthMode, Frame, Isovalues, Params, PreparedDataset, seed_spacing};

/// The most hit pixels [`Setup::after`] evaluates the field around (evenly spread over the
/// frame's hits).
pub const MAX_CHECKED: usize = 4096;

/// The share of the pixels examined that a frame-based hazard must reach to be reported:
/// isolated pixels (the apex of a cone) are not worth a warning.
pub const WARN_SHARE: f64 = 0.01;

/// A surface is small where its radius of curvature is below this many seed spacings: then
/// every quad (`s_q` spacings) is several times the surface's size.
pub const SMALL_RADIUS: f64 = 0.25;

/// The share of the pixels checked that small surfaces must reach to be reported. Higher than
/// [`WARN_SHARE`]: oscillatory fields have tightly curved blobs here and there that seeds cover
/// well (measured on the hard cases' Chebyshev sums on 2026-12-13: 1–2% of their pixels, no
/// holes), while a
/// small surface that seeds cover poorly is most of what a view of it shows.
pub const SMALL_SHARE: f64 = 0.05;

/// Depth resolution, as a fraction of the data's diameter, beyond which the GPU's f32 depths
/// (distances from the eye) earn a warning.
pub const DEPTH_RESOLUTION_LIMIT: f64 = 1e-5;

/// What a render draws and how: the input of the checks.
#[derive(Clone, Copy)]
pub struct Setup<'a> {
    /// The data.
    pub data: &'a PreparedDataset,
    /// The isovalues.
    pub isos: &'a Isovalues,
    /// The camera.
    pub camera: &'a Camera,
    /// iHOS's parameters (unused by the exact renderer).
    pub params: &'a Params,
    /// iHOS's depth mode, `None` for the exact renderer.
    pub ihos: Option<DepthMode>,
    /// The arithmetic of the backend.
    pub precision: Precision,
}

/// A hit pixel as the frame-based checks see it, in its cell's local coordinates.
struct Checked {
    /// The hit point.
    p: [f64; 3],
    /// The cell.
    cell: u32,
    /// The isovalue.
    iso: f64,
    /// The f64 gradient at `p`.
    grad: [f64; 3],
    /// The frame's (the backend's) unit normal.
    normal: [f64; 3],
}

/// A hard case the render falls into.
#[derive(Clone, Debug, PartialEq)]
pub enum Hazard {
    /// An isovalue that no cell's polynomial reaches: it draws nothing.
    OutOfRange {
        /// The isovalue.
        iso: f64,
        /// The range of the nodal values the file holds.
        nodal: [f64; 2],
        /// The union of the cells' rigorous ranges ([`PreparedDataset::value_range`]).
        polynomials: [f64; 2],
    },
    /// Active cells too ill-conditioned for the precision ([`crate::policy::trustworthy`]).
    IllConditioned {
        /// The arithmetic.
        precision: Precision,
        /// How many active cells.
        cells: usize,
        /// Of how many active cells.
        active: usize,
        /// The first such cell.
        first: u32,
        /// Its `κ` in the basis the precision evaluates it in.
        kappa: f64,
    },
    /// An eye so far away that f32 distances from it resolve depth worse than
    /// [`DEPTH_RESOLUTION_LIMIT`] of the diameter (the GPU).
    DistantEye {
        /// The eye's distance from the data's centre, in diameters.
        diameters: f64,
        /// The depth resolution there, in diameters.
        resolution: f64,
    },
    /// Two isovalues whose sheets lie closer than the quads in some active cells (iHOS in quad
    /// depth): a quad of the sheet behind can be nearer and win.
    CloseSheets {
        /// The closest pair.
        isos: [f64; 2],
        /// How many cells hold such a pair.
        cells: usize,
        /// The cell with the closest pair.
        first: u32,
        /// Their sheets' distance there, estimated from the cell's range of values, as a
        /// fraction of the cell.
        gap: f64,
        /// The quads' half-size, as a fraction of the cell.
        quad: f64,
    },
    /// Pixels on surfaces curved more tightly than [`SMALL_RADIUS`] seed spacings: small closed
    /// surfaces about an extremum of the field, far smaller than their quads (iHOS).
    SmallSurfaces {
        /// Such pixels.
        pixels: usize,
        /// Of how many pixels checked.
        checked: usize,
        /// The first such pixel's cell.
        first: u32,
    },
    /// Pixels where the field stays within the precision's rounding of the isovalue
    /// [`PLACEMENT_LIMIT`] of the cell either side of the hit: a (nearly) vanishing gradient on
    /// the surface, which the arithmetic places only that well.
    FlatGradient {
        /// The arithmetic.
        precision: Precision,
        /// Such pixels.
        pixels: usize,
        /// Of how many pixels checked.
        checked: usize,
        /// The first such pixel's cell.
        first: u32,
    },
}

/// `n cell` or `n cells`.
fn cells(n: usize) -> String {
    if n == 1 {
        "1 cell".to_owned()
    } else {
        format!("{n} cells")
    }
}

/// `part` as a percentage of `whole`.
fn percent(part: usize, whole: usize) -> f64 {
    100.0 * part as f64 / whole.max(1) as f64
}

impl fmt::Display for Hazard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Hazard::OutOfRange {
                iso,
                nodal: [f0, f1],
                polynomials: [lo, hi],
            } => write!(
                f,
                "warning: isovalue {iso} lies outside the field's range (nodal values [{f0}, {f1}], polynomials within [{lo:.6e}, {hi:.6e}]): it draws nothing"
            ),
            Hazard::IllConditioned {
                precision,
                cells,
                active,
                first,
                kappa,
            } => {
                let (what, advice) = match precision {
                    Precision::F32 => (
                        "f32 on the GPU, even in the Chebyshev basis",
                        "the CPU backend evaluates in f64",
                    ),
                    Precision::F64 => (
                        "f64",
                        "the data's polynomials cancel beyond what any floating-point evaluation resolves",
                    ),
                };
                write!(
                    f,
                    "warning: {cells} of the {active} active cells (first: cell {first}, κ = {kappa:.2e}) are too ill-conditioned for {what}: rounding may move the surface there by more than {PLACEMENT_LIMIT:e} of the cell ({advice}; `ihos info` lists the conditioning)"
                )
            }
            Hazard::DistantEye {
                diameters,
                resolution,
            } => write!(
                f,
                "warning: the eye is {diameters:.1e} diameters from the data: the GPU measures depth in f32 from the eye, which resolves it to about {resolution:.0e} of the diameter here (surfaces closer than that may be drawn out of order; the CPU backend measures in f64)"
            ),
            Hazard::CloseSheets {
                isos: [a, b],
                cells: n,
                first,
                gap,
                quad,
            } => write!(
                f,
                "warning: isovalues {a} and {b} make sheets about {gap:.1e} of a cell apart in {} (first: cell {first}), closer than the quads' half-size ({quad:.2} of a cell): in quad depth the quad of a sheet behind can win and show the wrong surface (exact depth orders by the refined depth; a smaller s_q shrinks the quads)",
                cells(n)
            ),
            Hazard::SmallSurfaces {
                pixels,
                checked,
                first,
            } => write!(
                f,
                "warning: {:.1}% of the pixels checked (first: cell {first}) lie on surfaces of a radius under {SMALL_RADIUS} seed spacings: small closed surfaces about an extremum of the field, far smaller than their quads, which cover them with holes and place their hits only to the convergence test, about {PLACEMENT_LIMIT:e} of a cell (the exact method finds and places them exactly; more seeds, n_s, shrink the quads)",
                percent(pixels, checked)
            ),
            Hazard::FlatGradient {
                precision,
                pixels,
                checked,
                first,
            } => {
                let (name, advice) = match precision {
                    Precision::F32 => ("f32", "the CPU backend evaluates in f64"),
                    Precision::F64 => (
                        "f64",
                        "no floating-point evaluation defines the surface better there",
                    ),
                };
                write!(
                    f,
                    "warning: at {:.1}% of the pixels checked (first: cell {first}) the field stays within {name} rounding of the isovalue {PLACEMENT_LIMIT:e} of a cell either side of the hit: the gradient (nearly) vanishes on the surface (a multiple root or a critical point), and the surface is placed only that well ({advice})",
                    percent(pixels, checked)
                )
            }
        }
    }
}

impl Setup<'_> {
    /// The hazards known before rendering: isovalues out of range, ill-conditioned active
    /// cells, a distant eye (f32), close sheets (iHOS in quad depth).
    pub fn before(&self) -> Vec<Hazard> {
        let mut out: Vec<Hazard> = self
            .data
            .unreachable(self.isos)
            .into_iter()
            .map(|iso| Hazard::OutOfRange {
                iso,
                nodal: self.data.dataset().field_range,
                polynomials: self.data.value_range(),
            })
            .collect();
        out.extend(self.ill_conditioned());
        if self.precision == Precision::F32 {
            out.extend(self.distant_eye());
        }
        if self.ihos == Some(DepthMode::Quad) {
            out.extend(self.close_sheets());
        }
        out
    }

    /// The hazards the frame shows: small surfaces (iHOS) and flat gradients.
    pub fn after(&self, frame: &Frame) -> Vec<Hazard> {
        let checked: Vec<Checked> = self.checked_hits(frame).collect();
        let mut out = Vec::new();
        if self.ihos.is_some() {
            out.extend(self.small_surfaces(&checked));
        }
        out.extend(self.flat_gradient(&checked));
        out
    }

    /// Of `checked`, how many `bad` picks and the cell of the first, when they are at least
    /// `share` of them.
    fn share(
        checked: &[Checked],
        share: f64,
        bad: impl Fn(&Checked) -> bool,
    ) -> Option<(usize, u32)> {
        let mut picked = checked.iter().filter(|c| bad(c));
        let first = picked.next()?.cell;
        let pixels = 1 + picked.count();
        (pixels as f64 >= share * checked.len() as f64).then_some((pixels, first))
    }

    fn ill_conditioned(&self) -> Option<Hazard> {
        let active = self.data.active_any(self.isos);
        let bad = self.data.untrusted(&active, self.precision);
        let first = *bad.first()?;
        Some(Hazard::IllConditioned {
            precision: self.precision,
            cells: bad.len(),
            active: active.len(),
            first,
            kappa: self
                .precision
                .kappa(self.data.conditioning()[first as usize]),
        })
    }

    fn distant_eye(&self) -> Option<Hazard> {
        let [lo, hi] = self.data.bounds();
        let center = [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a]));
        let diameter = self.data.diameter();
        if diameter.is_nan() || diameter <= 0.0 {
            return None;
        }
        let diameters = ihos_mesh::affine::dist(self.camera.eye, center) / diameter + 0.5;
        let resolution = diameters * Precision::F32.unit_roundoff();
        (resolution > DEPTH_RESOLUTION_LIMIT).then_some(Hazard::DistantEye {
            diameters,
            resolution,
        })
    }

    /// Per active cell, consecutive distinct isovalues inside its sampled range: their sheets'
    /// distance estimated as if the field were linear across the cell (the isovalues' difference
    /// over the cell's range), against the quads' half-size.
    fn close_sheets(&self) -> Option<Hazard> {
        let cells_ = &self.data.dataset().cells;
        let values = self.isos.values();
        let pairs = self.data.pairs(self.isos);
        let mut flagged = 0;
        let mut worst: Option<(f64, [f64; 2], u32, f64)> = None;
        for group in pairs.chunk_by(|a, b| a.0 == b.0) {
            let c = group[0].0;
            let [lo, hi] = self.data.sampled_ranges()[c as usize];
            let mut inside: Vec<f64> = group
                .iter()
                .map(|&(_, s)| values[usize::from(s)])
                .filter(|&v| lo <= v && v <= hi)
                .collect();
            inside.sort_by(f64::total_cmp);
            inside.dedup();
            let spacing = seed_spacing(cells_[c as usize].shape, self.params.n_s);
            let quad = self.params.s_q * spacing / 2.0;
            let closest = inside
                .windows(2)
                .map(|w| ((w[1] - w[0]) / (hi - lo), [w[0], w[1]]))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((gap, isos)) = closest.filter(|&(gap, _)| gap < quad) {
                flagged += 1;
                if worst.is_none_or(|w| gap < w.0) {
                    worst = Some((gap, isos, c, quad));
                }
            }
        }
        let (gap, isos, first, quad) = worst?;
        Some(Hazard::CloseSheets {
            isos,
            cells: flagged,
            first,
            gap,
            quad,
        })
    }

    /// The hit pixels: index, cell, isovalue.
    fn hits<'f>(&'f self, frame: &'f Frame) -> impl Iterator<Item = (usize, u32, f64)> + 'f {
        let values = self.isos.values();
        let n = self.data.dataset().cells.len();
        (0..frame.depth.len()).filter_map(move |i| {
            let c = frame.cell[i];
            let iso = values.get(usize::from(frame.surface[i]))?;
            (frame.hit(i) && (c as usize) < n).then_some((i, c, *iso))
        })
    }

    /// At up to [`MAX_CHECKED`] hit pixels: the surface's radius of curvature, `|∇f|` over the
    /// largest tangential second derivative (central differences of the gradient
    /// [`PLACEMENT_LIMIT`] cell scales either side along the tangent frame), in world units,
    /// against [`SMALL_RADIUS`] seed spacings (the finest local spacing the cell's seeds can
    /// have, [`finest_spacing`], times the sample's [`surface_scale`], as quads are sized).
    fn small_surfaces(&self, checked: &[Checked]) -> Option<Hazard> {
        let small = |h: &Checked| {
            let cell = &self.data.dataset().cells[h.cell as usize];
            // In world units: a sheared cell's local coordinates bend every surface (a curved
            // cell's, by its tangent map at the hit).
            let scale = surface_scale(&cell.tangent_map(h.p), h.grad);
            let spacing = finest_spacing(self.data, h.cell, self.params) * scale;
            let g = cell.world_gradient_at(h.p, h.grad);
            let len = dot(g, g).sqrt();
            if len == 0.0 {
                return false;
            }
            let pw = cell.world(h.p);
            let eps = PLACEMENT_LIMIT * scale;
            let (t1, t2) = tangent_frame(g.map(|x| x / len));
            let bend = |t: [f64; 3]| {
                let at = |s: f64| {
                    let p = cell.local(add_scaled(pw, s, t)).unwrap_or(h.p);
                    let (_, g) = cell.poly.value_grad(p);
                    dot(cell.world_gradient_at(p, g), t)
                };
                (at(eps) - at(-eps)).abs() / (2.0 * eps)
            };
            len < SMALL_RADIUS * spacing * bend(t1).max(bend(t2))
        };
        let (pixels, first) = Self::share(checked, SMALL_SHARE, small)?;
        Some(Hazard::SmallSurfaces {
            pixels,
            checked: checked.len(),
            first,
        })
    }

    /// Up to [`MAX_CHECKED`] hit pixels, evenly spread.
    fn checked_hits<'f>(&'f self, frame: &'f Frame) -> impl Iterator<Item = Checked> + 'f {
        let cells_ = &self.data.dataset().cells;
        let stride = self.hits(frame).count().div_ceil(MAX_CHECKED).max(1);
        self.hits(frame)
            .step_by(stride)
            .filter_map(move |(i, cell, iso)| {
                let c = &cells_[cell as usize];
                let (x, y) = (i as u32 % frame.width, i as u32 / frame.width);
                let ray = self.camera.ray(x, y, frame.width, frame.height);
                // The hit in local coordinates (a curved cell's map inverted there).
                let p = c.local(add_scaled(ray.origin, frame.depth[i], ray.dir))?;
                let (_, grad) = c.poly.value_grad(p);
                // A world normal n is the local direction Aᵀn (A the local → world map, or a
                // curved map's Jacobian at the hit).
                let n = frame.normal[i].map(f64::from);
                let a = c.tangent_map(p).a;
                let normal = normalize([0, 1, 2].map(|j| (0..3).map(|k| a[k][j] * n[k]).sum()));
                Some(Checked {
                    p,
                    cell,
                    iso,
                    grad,
                    normal,
                })
            })
    }

    /// At up to [`MAX_CHECKED`] hit pixels: the field [`PLACEMENT_LIMIT`] (local units) either
    /// side of the hit along the gradient, against the precision's rounding of the cell
    /// (`κ·u·m` times half its sampled range, `m = 3n` the nested Horner sweeps): flat when both
    /// sides are within it (a hit merely displaced from a steep surface has one side far off).
    fn flat_gradient(&self, checked: &[Checked]) -> Option<Hazard> {
        let flat = |h: &Checked| {
            let cell = &self.data.dataset().cells[h.cell as usize];
            // Along the gradient; where it vanishes outright, along the frame's normal.
            let n = if dot(h.grad, h.grad) > 0.0 {
                normalize(h.grad)
            } else {
                h.normal
            };
            let rounding = rounding(
                self.precision,
                self.data.conditioning()[h.cell as usize],
                cell.poly.degree(),
                self.data.sampled_ranges()[h.cell as usize],
            );
            let off = |s: f64| (cell.poly.value(add_scaled(h.p, s, n)) - h.iso).abs();
            off(PLACEMENT_LIMIT).max(off(-PLACEMENT_LIMIT)) <= rounding
        };
        let (pixels, first) = Self::share(checked, WARN_SHARE, flat)?;
        Some(Hazard::FlatGradient {
            precision: self.precision,
            pixels,
            checked: checked.len(),
            first,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shade::BACKGROUND;
    use ihos_mesh::{Affine, Cell, Dataset, Shape};
    use ihos_poly::{Family, Poly};

    /// One cell `[-1, 1]³` (the identity map) carrying `f`, of degree `n`.
    fn one_cell(n: u32, f: impl Fn([u32; 3]) -> f64) -> PreparedDataset {
        let poly = Poly::from_fn(Family::Q, n, f).unwrap();
        let cell = Cell::new(Shape::Hexahedron, Affine::IDENTITY, poly).unwrap();
        PreparedDataset::new(Dataset {
            source: "test".into(),
            field: "f".into(),
            cells: vec![cell],
            field_range: [-1.0, 1.0],
            fit_residual: 0.0,
            geometry_deviation: 0.0,
            about: Vec::new(),
        })
    }

    fn setup<'a>(
        data: &'a PreparedDataset,
        isos: &'a Isovalues,
        camera: &'a Camera,
        params: &'a Params,
        precision: Precision,
    ) -> Setup<'a> {
        Setup {
            data,
            isos,
            camera,
            params,
            ihos: Some(DepthMode::Quad),
            precision,
        }
    }

    #[test]
    fn sheets_closer_than_the_quads_are_reported_in_quad_depth_only() {
        // f = z: sheets (b − a)/2 of the cell apart; quads of 1.5 spacings of a 10³ grid,
        // 0.15 of the cell.
        let data = one_cell(1, |e| if e == [0, 0, 1] { 1.0 } else { 0.0 });
        let camera = Camera::framing(data.bounds());
        let params = Params::default();
        let close = Isovalues::new(vec![0.0, 0.1]).unwrap();
        let s = setup(&data, &close, &camera, &params, Precision::F64);
        let h = s.before();
        assert!(
            matches!(h[..], [Hazard::CloseSheets { cells: 1, gap, .. }] if (gap - 0.05).abs() < 1e-12),
            "{h:?}"
        );
        assert!(h[0].to_string().starts_with("warning: isovalues 0 and 0.1"));
        let exact = Setup {
            ihos: Some(DepthMode::Exact),
            ..s
        };
        assert!(exact.before().is_empty());
        let far = Isovalues::new(vec![0.0, 0.5]).unwrap();
        assert!(
            setup(&data, &far, &camera, &params, Precision::F64)
                .before()
                .is_empty()
        );
    }

    /// A camera 4 above the point (0.1, 0.2, 0), looking down at it.
    fn from_above() -> Camera {
        Camera {
            eye: [0.1, 0.2, 4.0],
            target: [0.1, 0.2, 0.0],
            up: [0.0, 1.0, 0.0],
            projection: crate::Projection::Perspective { fov_y: 30.0 },
        }
    }

    /// A frame with one hit, at the pixel in the middle, on the plane `z = z0` seen from above.
    fn one_hit(camera: &Camera, z0: f64) -> Frame {
        let mut frame = Frame::new(9, 9, BACKGROUND).unwrap();
        let ray = camera.ray(4, 4, 9, 9);
        let i = 4 * 9 + 4;
        frame.depth[i] = (z0 - ray.origin[2]) / ray.dir[2];
        frame.normal[i] = [0.0, 0.0, 1.0];
        frame.cell[i] = 0;
        frame.surface[i] = 0;
        frame
    }

    #[test]
    fn a_triple_root_is_flat_in_f32_only_and_a_simple_root_in_neither() {
        let camera = from_above();
        let frame = one_hit(&camera, 0.0);
        let params = Params::default();
        let iso = Isovalues::new(vec![0.0]).unwrap();
        let cube = one_cell(3, |e| if e == [0, 0, 3] { 1.0 } else { 0.0 });
        let f32_ = setup(&cube, &iso, &camera, &params, Precision::F32).after(&frame);
        assert!(
            matches!(
                f32_[..],
                [Hazard::FlatGradient {
                    pixels: 1,
                    checked: 1,
                    ..
                }]
            ),
            "{f32_:?}"
        );
        assert!(
            setup(&cube, &iso, &camera, &params, Precision::F64)
                .after(&frame)
                .is_empty()
        );
        let plane = one_cell(1, |e| if e == [0, 0, 1] { 1.0 } else { 0.0 });
        assert!(
            setup(&plane, &iso, &camera, &params, Precision::F32)
                .after(&frame)
                .is_empty()
        );
    }

    #[test]
    fn a_sphere_smaller_than_the_seed_spacing_is_small_and_a_large_one_is_not() {
        let camera = from_above();
        let params = Params {
            coverage: crate::Coverage::Fixed,
            ..Params::default()
        };
        // (x − 0.1)² + (y − 0.2)² + z²: spheres about (0.1, 0.2, 0); the seed spacing is 0.2.
        let bowl = one_cell(2, |e| match e {
            [2, 0, 0] | [0, 2, 0] | [0, 0, 2] => 1.0,
            [1, 0, 0] => -0.2,
            [0, 1, 0] => -0.4,
            [0, 0, 0] => 0.05,
            _ => 0.0,
        });
        let small = Isovalues::new(vec![1e-4]).unwrap();
        let frame = one_hit(&camera, 0.01);
        let h = setup(&bowl, &small, &camera, &params, Precision::F64).after(&frame);
        assert!(
            matches!(
                h[..],
                [Hazard::SmallSurfaces {
                    pixels: 1,
                    checked: 1,
                    first: 0
                }]
            ),
            "{h:?}"
        );
        let exact = Setup {
            ihos: None,
            ..setup(&bowl, &small, &camera, &params, Precision::F64)
        };
        assert!(exact.after(&frame).is_empty());
        // Adaptive coverage subdivides this cell (no axis is monotone) down to an eighth of
        // the spacing, 0.028: the sphere of radius 0.01 is not small for it, one of 0.001 is.
        let adaptive = Params::default();
        assert!(
            setup(&bowl, &small, &camera, &adaptive, Precision::F64)
                .after(&frame)
                .is_empty()
        );
        let tiny = Isovalues::new(vec![1e-6]).unwrap();
        let frame_tiny = one_hit(&camera, 0.001);
        let h = setup(&bowl, &tiny, &camera, &adaptive, Precision::F64).after(&frame_tiny);
        assert!(matches!(h[..], [Hazard::SmallSurfaces { .. }]), "{h:?}");
        let large = Isovalues::new(vec![0.25]).unwrap();
        let frame = one_hit(&camera, 0.5);
        assert!(
            setup(&bowl, &large, &camera, &params, Precision::F64)
                .after(&frame)
                .is_empty()
        );
    }
}
