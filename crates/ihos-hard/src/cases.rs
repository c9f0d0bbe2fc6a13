//! The catalogue (`docs/hard-cases.md`): datasets built from analytic fields whose
//! isosurfaces have an independent reference — closed-form ray intersections, or the first
//! crossing of the field's Chebyshev form along each ray — each with the camera that shows the
//! difficulty and the bounds every method must meet.

use ihos_core::shade::{BACKGROUND, palette_color};
use ihos_core::vec3::{add_scaled, dot, normalize, sub};
use ihos_core::{Camera, Frame, Params, Projection, Ray, shade};
use ihos_mesh::fit::equispaced_nodes;
use ihos_mesh::{Affine, Cell, Dataset, Fitter, Shape};
use ihos_poly::Poly;

/// What a method must achieve on a case against the analytic reference (fractions of the
/// reference's covered pixels; depths relative to the dataset's diameter).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Largest fraction of holes in f64 (the CPU backends).
    pub holes: f64,
    /// Largest fraction of holes in f32 (the GPU backend).
    pub holes_f32: f64,
    /// Largest fraction of false hits.
    pub false_hits: f64,
    /// Largest median depth error of the exact renderer (root isolation in f64); the certified
    /// method must equal the exact renderer ([`CERTIFIED_DEPTH`]).
    pub depth_exact: f64,
    /// Largest median depth error of iHOS in f64 (the CPU backend).
    pub depth_f64: f64,
    /// Largest median depth error in f32 (the GPU backend).
    pub depth_f32: f64,
    /// Largest median normal error, degrees.
    pub normal_deg: f64,
    /// Least fraction of the pixels both hit where the surface (isovalue) agrees, in quad-depth
    /// mode on the CPU (exact depth and the exact renderer must agree on 99%).
    pub quad_surfaces: f64,
    /// As `quad_surfaces`, on the GPU.
    pub quad_surfaces_f32: f64,
    /// Largest fraction of the pixels both hit whose depth lies farther than
    /// `ihos_core::metrics::WRONG_SHEET_DEPTH` from the reference's (a sheet behind the right
    /// one, or a depth that far off) in f64 (the CPU methods).
    pub wrong_sheet: f64,
    /// As `wrong_sheet`, in f32 (the GPU backend).
    pub wrong_sheet_f32: f64,
}

/// How far the certified method's frame may lie from the exact renderer's on any case: no hole
/// and no false hit against it, and every depth within this fraction of the diameter (both
/// verify the same roots in f64).
pub const CERTIFIED_DEPTH: f64 = 1e-9;

/// The bounds of a well-posed case: what the friendly scenes meet. A case's own bounds lie at
/// most 10 times above what each method measures on it in error and 2 times in fractions of
/// pixels (its comment gives the figures, at the suite's size).
pub const STRICT: Bounds = Bounds {
    holes: 0.005,
    holes_f32: 0.005,
    false_hits: 0.005,
    depth_exact: 1e-8,
    depth_f64: 1e-8,
    depth_f32: 1e-6,
    normal_deg: 0.5,
    quad_surfaces: 0.99,
    quad_surfaces_f32: 0.99,
    wrong_sheet: 0.01,
    wrong_sheet_f32: 0.01,
};

/// The first hit along a ray: distance, unit normal (any sign), surface index.
pub type Hit = (f64, [f64; 3], u8);

/// A case's analytic first hit of a ray.
pub type FirstHit = Box<dyn Fn(&Ray) -> Option<Hit> + Sync>;

/// One hard case.
pub struct HardCase {
    /// Short name (the catalogue's row).
    pub name: &'static str,
    /// Why it is hard.
    pub why: &'static str,
    /// The data: the analytic field represented exactly by the cells' polynomials.
    pub dataset: Dataset,
    /// The isovalues drawn.
    pub isos: Vec<f64>,
    /// The camera.
    pub camera: Camera,
    /// The analytic first hit of a ray, the reference.
    pub hit: FirstHit,
    /// The parameters of the iHOS method (the paper's unless the case needs fewer seeds to stay
    /// within the test suite's time).
    pub params: Params,
    /// What every method must meet.
    pub bounds: Bounds,
    /// Why the bounds are looser than [`STRICT`], where they are: a known limitation, measured.
    pub known: Option<&'static str>,
    /// The methods (`Row::method` names) on which `ihos render` must warn of the case
    /// (`ihos_core::hazard`); every other method must not warn.
    pub warns_on: &'static [&'static str],
    /// Whether the case's monomial terms cancel heavily: the GPU must then stay within
    /// [`CANCELLATION_HOLES`] of the f64 CPU path's holes, with a median depth error of at most
    /// [`CANCELLATION_DEPTH`].
    pub cancellation: bool,
}

/// On a cancellation case, the most the GPU's holes may exceed the f64 CPU path's (0.5
/// percentage points).
pub const CANCELLATION_HOLES: f64 = 0.005;

/// On a cancellation case, the GPU's largest median depth error (of the diameter).
pub const CANCELLATION_DEPTH: f64 = 1e-5;

impl HardCase {
    /// The analytic reference frame at `size × size`: depth, normal facing the viewer, surface
    /// and colour shaded as the renderers shade; `cell` is not known (`u32::MAX`).
    ///
    /// # Panics
    /// For a size outside `1..=16384`.
    pub fn reference(&self, size: u32) -> Frame {
        let mut frame = Frame::new(size, size, BACKGROUND).expect("a valid size");
        for y in 0..size {
            for x in 0..size {
                let ray = self.camera.ray(x, y, size, size);
                if let Some((t, n, s)) = (self.hit)(&ray) {
                    let i = (y * size + x) as usize;
                    let n = if dot(n, ray.dir) > 0.0 {
                        n.map(|c| -c)
                    } else {
                        n
                    };
                    frame.depth[i] = t;
                    frame.normal[i] = n.map(|c| c as f32);
                    frame.surface[i] = s;
                    frame.color[i] = shade(palette_color(usize::from(s)), n, ray.dir);
                }
            }
        }
        frame
    }
}

/// Hexahedra tiling `[lo, hi]` in `k³` cells, each carrying the degree-`n` polynomial that
/// interpolates `f` at its equispaced nodes (exact when `f` is a polynomial of degree ≤ `n` in
/// each variable); every other cell's local frame is reflected, as real meshes' are. The field
/// range is that of the nodal values.
///
/// # Panics
/// When the fit fails (a degree outside 1..=10).
pub fn hex_grid(
    f: &dyn Fn([f64; 3]) -> f64,
    n: u32,
    lo: [f64; 3],
    hi: [f64; 3],
    k: u32,
) -> Dataset {
    sheared_grid(f, n, (lo, hi), k, Affine::IDENTITY.a)
}

/// [`hex_grid`] with every cell mapped further by the linear map `s` (world = `s`·grid): a
/// tiling of the parallelepiped `s·[lo, hi]`.
///
/// # Panics
/// When the fit fails (a degree outside 1..=10) or `s` is singular.
pub fn sheared_grid(
    f: &dyn Fn([f64; 3]) -> f64,
    n: u32,
    (lo, hi): ([f64; 3], [f64; 3]),
    k: u32,
    s: [[f64; 3]; 3],
) -> Dataset {
    let nodes = equispaced_nodes(Shape::Hexahedron, n);
    let fitter = Fitter::new(Shape::Hexahedron, n, &nodes).expect("a supported degree");
    let mut cells = Vec::new();
    let mut range = [f64::INFINITY, f64::NEG_INFINITY];
    let step = [0, 1, 2].map(|a| (hi[a] - lo[a]) / f64::from(k));
    for c in 0..k * k * k {
        let idx = [c % k, (c / k) % k, c / (k * k)];
        let mut a = [[0.0; 3]; 3];
        for d in 0..3 {
            a[d][d] = 0.5 * step[d];
        }
        if c % 2 == 1 {
            a[0][0] = -a[0][0];
        }
        let b = [0, 1, 2].map(|d| lo[d] + (f64::from(idx[d]) + 0.5) * step[d]);
        let times = |v: [f64; 3]| [0, 1, 2].map(|r| (0..3).map(|c| s[r][c] * v[c]).sum::<f64>());
        let columns = [0, 1, 2].map(|c| times([a[0][c], a[1][c], a[2][c]]));
        let to_world = Affine {
            a: [0, 1, 2].map(|r| [0, 1, 2].map(|c| columns[c][r])),
            b: times(b),
        };
        let values: Vec<f64> = nodes.iter().map(|&l| f(to_world.apply(l))).collect();
        for &v in &values {
            range = [range[0].min(v), range[1].max(v)];
        }
        let poly = fitter.fit(&values).expect("a fit").poly;
        cells.push(Cell::new(Shape::Hexahedron, to_world, poly).expect("a regular cell"));
    }
    Dataset {
        source: "hard case".into(),
        field: "f".into(),
        cells,
        field_range: range,
        fit_residual: 0.0,
        geometry_deviation: 0.0,
        about: Vec::new(),
    }
}

/// The first `t > 0` with `|o + t·d − c| = r` (unit `d`), solved about the ray's point
/// closest to `c`, so that an eye far away (`|o − c| ≫ r`) loses no digits to cancellation.
pub fn ray_sphere(ray: &Ray, c: [f64; 3], r: f64) -> Option<f64> {
    ray_sphere_where(ray, c, r, |_| true)
}

/// [`ray_sphere`]'s first crossing at a point that `keep` accepts.
pub fn ray_sphere_where(
    ray: &Ray,
    c: [f64; 3],
    r: f64,
    keep: impl Fn([f64; 3]) -> bool,
) -> Option<f64> {
    let tc = -dot(sub(ray.origin, c), ray.dir);
    let closest = sub(add_scaled(ray.origin, tc, ray.dir), c);
    let disc = r * r - dot(closest, closest);
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    [tc - s, tc + s]
        .into_iter()
        .find(|&t| t > 0.0 && keep(add_scaled(ray.origin, t, ray.dir)))
}

/// Whether `p` lies in the box `[lo, hi]`.
fn in_box(p: [f64; 3], lo: [f64; 3], hi: [f64; 3]) -> bool {
    (0..3).all(|a| p[a] >= lo[a] && p[a] <= hi[a])
}

/// A sphere case: `f = scale·|p − c|² + offset`, iso at radius `r`, cells of `[c − h, c + h]`.
fn sphere_case(
    name: &'static str,
    why: &'static str,
    c: [f64; 3],
    r: f64,
    h: f64,
    (scale, offset): (f64, f64),
) -> HardCase {
    let (lo, hi) = (c.map(|x| x - h), c.map(|x| x + h));
    let f = move |p: [f64; 3]| {
        let d = sub(p, c);
        scale * dot(d, d) + offset
    };
    HardCase {
        name,
        why,
        dataset: hex_grid(&f, 4, lo, hi, 2),
        isos: vec![scale * r * r + offset],
        camera: Camera::framing([lo, hi]),
        hit: Box::new(move |ray| {
            let t = ray_sphere(ray, c, r)?;
            Some((t, normalize(sub(add_scaled(ray.origin, t, ray.dir), c)), 0))
        }),
        params: Params::default(),
        bounds: STRICT,
        known: None,
        warns_on: &[],
        cancellation: false,
    }
}

/// Every case of the catalogue.
pub fn hard_cases() -> Vec<HardCase> {
    let mut out = vec![
        sphere_case(
            "far-from-origin",
            "cells at 10⁶ from the origin, of size 1: world coordinates keep 10 digits less",
            [1e6, -2e6, 3e6],
            1.0,
            1.5,
            (1.0, 0.0),
        ),
        sphere_case(
            "tiny-cells",
            "cells of size 1e-6: every length in the pipeline is 10⁶ times smaller",
            [0.0; 3],
            1e-6,
            1.5e-6,
            (1.0, 0.0),
        ),
        sphere_case(
            "field-scale-1e30",
            "field values near 1e30: squares of values overflow f64, f32 overflows outright",
            [0.0; 3],
            1.0,
            1.5,
            (1e30, 0.0),
        ),
        sphere_case(
            "large-offset",
            "a constant 1e8 plus an O(1) variation: the isovalue differs from the field in the 9th digit",
            [0.0; 3],
            1.0,
            1.5,
            (1.0, 1e8),
        ),
        sphere_case(
            "field-scale-1e-30",
            "field values near 1e-30: gradients and tolerances underflow f32",
            [0.0; 3],
            1.0,
            1.5,
            (1e-30, 0.0),
        ),
    ];
    // The isovalue just above the field's minimum: a sphere far smaller than the seed spacing,
    // in the middle of one cell.
    let r = 0.02;
    let (lo, hi) = ([-1.0; 3], [1.0; 3]);
    let centre = [0.5; 3];
    let bowl = move |p: [f64; 3]| {
        let d = sub(p, centre);
        dot(d, d)
    };
    let close = Camera::framing([centre.map(|x| x - r), centre.map(|x| x + r)]);
    out.push(HardCase {
        name: "near-extremum",
        why: "the isovalue 4e-4 above the cell's minimum 0: a sphere of radius 0.02 in a cell of \
              size 1, a tenth of the seed spacing",
        dataset: hex_grid(&bowl, 4, lo, hi, 2),
        isos: vec![r * r],
        camera: close,
        hit: Box::new(move |ray| {
            let t = ray_sphere(ray, centre, r)?;
            Some((
                t,
                normalize(sub(add_scaled(ray.origin, t, ray.dir), centre)),
                0,
            ))
        }),
        // Every seed of the cell lands on the sphere and its quad covers the whole close-up
        // view: fewer seeds than the paper's keep the suite fast.
        params: Params {
            n_s: 216,
            ..Params::default()
        },
        // Measured with adaptive coverage at the suite's 64²: holes 0 on the CPU and 0.22% on
        // the GPU (11.5% CPU, 0.6% GPU on the fixed lattice), median depth error 2.4e-11 (CPU)
        // and 9.5e-7 (GPU) of the diameter (9e-5 and 1.3e-4 on the lattice).
        bounds: Bounds {
            depth_f32: 3e-6,
            // 3.1% (CPU) and 3.2% (GPU) of the pixels show the sphere's far side at its rim,
            // where the near side's quads left no fragment.
            wrong_sheet: 0.062,
            wrong_sheet_f32: 0.064,
            ..STRICT
        },
        cancellation: false,
        warns_on: &[],
        known: Some(
            "a sphere a tenth of the seed spacing: on the paper's fixed lattice its quads (1.5 \
             spacings) cover it with holes (11.5% on the CPU at 216 seeds) and ε2, relative to the \
             field's whole range, places hits only to 1e-4 of the diameter; adaptive coverage \
             subdivides the cell around the minimum and seeds the sphere at an eighth of the \
             spacing: no holes on the CPU (0.22% on the GPU), 2.4e-11 of the diameter. \
             --coverage fixed warns (small surfaces)",
        ),
    });
    let f = |p: [f64; 3]| dot(p, p);
    // A cone x² + y² − z² = 0: the gradient vanishes at its apex, on the surface.
    let cone = |p: [f64; 3]| p[0] * p[0] + p[1] * p[1] - p[2] * p[2];
    out.push(HardCase {
        name: "cone-apex",
        why: "a critical point on the surface: ∇f = 0 at the cone's apex, Newton steps divide by it",
        dataset: hex_grid(&cone, 4, lo, hi, 2),
        isos: vec![0.0],
        camera: Camera::framing([lo, hi]),
        hit: Box::new(move |ray| {
            let (o, d) = (ray.origin, ray.dir);
            // (o + t d)ₓ² + (o + t d)ᵧ² − (o + t d)_z² = 0: a t² + 2 b t + c = 0.
            let a = d[0] * d[0] + d[1] * d[1] - d[2] * d[2];
            let b = o[0] * d[0] + o[1] * d[1] - o[2] * d[2];
            let c = o[0] * o[0] + o[1] * o[1] - o[2] * o[2];
            let mut roots = Vec::new();
            if a.abs() < 1e-14 {
                roots.push(-c / (2.0 * b));
            } else if b * b - a * c >= 0.0 {
                let s = (b * b - a * c).sqrt();
                roots.extend([(-b - s) / a, (-b + s) / a]);
            }
            roots.sort_by(f64::total_cmp);
            let t = roots
                .into_iter()
                .find(|&t| t > 0.0 && in_box(add_scaled(o, t, d), lo, hi))?;
            let p = add_scaled(o, t, d);
            Some((t, normalize([p[0], p[1], -p[2]]), 0))
        }),
        params: Params::default(),
        bounds: STRICT,
        known: None,
        warns_on: &[],
        cancellation: false,
    });
    // The camera inside the data, looking out at a sphere around it.
    let mut inside = Camera::framing([lo, hi]);
    inside.eye = [0.0, 0.0, 0.1];
    inside.target = [1.0, 0.3, 0.2];
    inside.projection = Projection::Perspective { fov_y: 70.0 };
    out.push(HardCase {
        name: "camera-inside",
        why: "the eye inside the data: cells and quads cross the near plane, rays start in a cell",
        dataset: hex_grid(&f, 4, lo, hi, 2),
        isos: vec![0.81],
        camera: inside,
        hit: Box::new(move |ray| {
            let t = ray_sphere(ray, [0.0; 3], 0.9)?;
            Some((t, normalize(add_scaled(ray.origin, t, ray.dir)), 0))
        }),
        params: Params::default(),
        bounds: STRICT,
        known: None,
        warns_on: &[],
        cancellation: false,
    });
    // The most isovalues a render takes: concentric spheres, the outermost a ray meets wins.
    let radii: Vec<f64> = (0..ihos_core::MAX_SURFACES)
        .map(|k| 0.1 + 0.8 * k as f64 / ihos_core::MAX_SURFACES as f64)
        .collect();
    let isos: Vec<f64> = radii.iter().map(|r| r * r).collect();
    out.push(HardCase {
        name: "254-isovalues",
        why: "the most surfaces a frame can name, 0.003 apart: quads of neighbouring sheets overlap",
        dataset: hex_grid(&f, 4, lo, hi, 1),
        isos,
        camera: Camera::framing([lo, hi]),
        hit: Box::new(move |ray| {
            let (k, t) = radii
                .iter()
                .enumerate()
                .rev()
                .find_map(|(k, &r)| ray_sphere(ray, [0.0; 3], r).map(|t| (k, t)))?;
            let n = normalize(add_scaled(ray.origin, t, ray.dir));
            Some((t, n, k as u8))
        }),
        params: Params {
            n_s: 27,
            ..Params::default()
        },
        // Measured at the suite's 48² (422 pixels show a sheet): the right sheet on 98.8% of
        // the pixels in quad depth on the CPU, 82.9% on the GPU (which draws every sample's
        // quad), 100% and 99.8% in exact depth; median depth error 2.9e-9 (CPU) and 1.3e-7
        // (GPU) of the diameter; holes 0.47% (CPU, 2 silhouette pixels of the outermost
        // sheet) and 0.71% (GPU, 3: it does not mend holes from their neighbours' hits as the
        // CPU does); at 96² both 0.18%.
        bounds: Bounds {
            holes: 0.01,
            holes_f32: 0.015,
            quad_surfaces: 0.975,
            quad_surfaces_f32: 0.7,
            depth_f64: 3e-8,
            depth_f32: 1.3e-6,
            // A sheet behind on 2.6% (CPU) and 18.2% (GPU) of the pixels in quad depth, 1.4%
            // in exact depth on both.
            wrong_sheet: 0.06,
            wrong_sheet_f32: 0.37,
            ..STRICT
        },
        cancellation: false,
        warns_on: &["cpu quad", "gpu quad"],
        known: Some(
            "quad depth orders fragments by their quads, not by the surface: where sheets lie \
             closer than a quad's half-size, an inner sheet's quad can be nearer and win (with \
             27 seeds in one cell, at 48², 2.6% of the pixels show a sheet behind the right one \
             on the CPU, whose quads are trimmed and thinned, 18% on the GPU; --depth exact \
             shows the right one on 99.8-100%)",
        ),
    });
    out.extend(geometry_cases());
    out.extend(cancellation_cases());
    out.extend(crate::curved::curved_cases());
    out
}

/// The first `t > 0` where `ray` meets the plane `n·p = c` inside the box `[lo, hi]`.
fn ray_plane(ray: &Ray, n: [f64; 3], c: f64, (lo, hi): ([f64; 3], [f64; 3])) -> Option<Hit> {
    let nd = dot(n, ray.dir);
    if nd == 0.0 {
        return None;
    }
    let t = (c - dot(n, ray.origin)) / nd;
    (t > 0.0 && in_box(add_scaled(ray.origin, t, ray.dir), lo, hi)).then(|| (t, normalize(n), 0))
}

/// A plane case: the field `f = n·p` (or `g(n·p)`, see `field`) on `k³` hexahedra of degree
/// `degree` over `[lo, hi]`, drawn at `iso`, whose surface is the plane `n·p = c`.
struct PlaneCase {
    name: &'static str,
    why: &'static str,
    field: Box<dyn Fn([f64; 3]) -> f64>,
    degree: u32,
    k: u32,
    bounds_box: ([f64; 3], [f64; 3]),
    iso: f64,
    plane: ([f64; 3], f64),
    camera: Option<Camera>,
}

impl PlaneCase {
    fn build(self) -> HardCase {
        let (lo, hi) = self.bounds_box;
        let (n, c) = self.plane;
        HardCase {
            name: self.name,
            why: self.why,
            dataset: hex_grid(&*self.field, self.degree, lo, hi, self.k),
            isos: vec![self.iso],
            camera: self.camera.unwrap_or_else(|| Camera::framing([lo, hi])),
            hit: Box::new(move |ray| ray_plane(ray, n, c, (lo, hi))),
            params: Params::default(),
            bounds: STRICT,
            known: None,
            warns_on: &[],
            cancellation: false,
        }
    }
}

/// Two cells whose fields jump across their shared face x = 0, the jump straddling the
/// isovalue: the left cell's surface is the plane x = −0.5, the right cell's x = 0.5, and
/// nothing lies on the face, where a renderer that treats the field as continuous would draw
/// a wall.
fn dg_jump() -> HardCase {
    let left = hex_grid(&|p| p[0] + 0.6, 2, [-1.0; 3], [0.0, 1.0, 1.0], 1);
    let right = hex_grid(&|p| p[0] - 0.4, 2, [0.0, -1.0, -1.0], [1.0; 3], 1);
    let (lo, hi) = ([-1.0; 3], [1.0; 3]);
    let mut dataset = left.clone();
    dataset.cells.extend(right.cells);
    dataset.field_range = [left.field_range[0].min(right.field_range[0]), 0.6];
    HardCase {
        name: "dg-jump",
        why: "the field jumps from 0.6 to -0.4 across a shared face and the isovalue 0.1 lies in \
              the jump: each cell has its own plane, the face none",
        dataset,
        isos: vec![0.1],
        camera: Camera::framing([lo, hi]),
        hit: Box::new(move |ray| {
            let a = ray_plane(ray, [1.0, 0.0, 0.0], -0.5, (lo, [0.0, 1.0, 1.0]));
            let b = ray_plane(ray, [1.0, 0.0, 0.0], 0.5, ([0.0, -1.0, -1.0], hi));
            match (a, b) {
                (Some(a), Some(b)) => Some(if a.0 < b.0 { a } else { b }),
                (a, b) => a.or(b),
            }
        }),
        params: Params::default(),
        bounds: STRICT,
        known: None,
        warns_on: &[],
        cancellation: false,
    }
}

/// The plane `x − 5y + z/2 = 0.3`, nearly parallel to the slab the cells tile, in cells sheared until they look degenerate: world
/// `x = x' + 5y'`, so the edges meet at 11° (and 169°), every cell still a valid parallelepiped.
fn sheared_cells() -> HardCase {
    let shear = [[1.0, 5.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let n = [1.0, -5.0, 0.5];
    let (lo, hi) = ([-1.0; 3], [1.0; 3]);
    let dataset = sheared_grid(&|p| dot(n, p), 2, (lo, hi), 4, shear);
    HardCase {
        name: "sheared-cells",
        why: "parallelepipeds sheared 5:1, edges meeting at 11°: valid cells that look degenerate, \
              local coordinates skewed against world ones",
        isos: vec![0.3],
        // Facing the slab |x − 5y| ≤ 1 the cells tile, 30 away.
        camera: Camera {
            eye: normalize([1.0, -5.0, 1.5]).map(|c| 30.0 * c),
            target: [0.0; 3],
            up: [0.0, 0.0, 1.0],
            projection: Projection::Perspective { fov_y: 22.0 },
        },
        hit: Box::new(move |ray| {
            let (t, normal, s) = ray_plane(ray, n, 0.3, ([-6.0, -1.0, -1.0], [6.0, 1.0, 1.0]))?;
            // Inside the parallelepiped: the unsheared coordinate x' = x − 5y within [−1, 1].
            let p = add_scaled(ray.origin, t, ray.dir);
            ((p[0] - 5.0 * p[1]).abs() <= 1.0).then_some((t, normal, s))
        }),
        dataset,
        params: Params::default(),
        bounds: STRICT,
        known: None,
        warns_on: &[],
        cancellation: false,
    }
}

/// A sphere with two more isovalues beyond the field's range, below and above: they must draw
/// nothing, leave the first surface's pixels and ids alone, and be warned about.
fn outside_range() -> HardCase {
    let mut case = sphere_case(
        "outside-range",
        "isovalues −1 and 10 beyond the field's range [0, 6.75] beside the sphere's: nothing of \
         theirs is drawn and the sphere keeps its surface id",
        [0.0; 3],
        1.0,
        1.5,
        (1.0, 0.0),
    );
    case.isos.extend([-1.0, 10.0]);
    case.warns_on = &[
        "exact",
        "certified",
        "cpu quad",
        "cpu exact",
        "gpu quad",
        "gpu exact",
    ];
    case
}

/// Cases of geometry and view: surfaces on shared faces and through a shared vertex, slivers,
/// a triple root (a vanishing gradient all over the surface), grazing rays, a DG jump across a
/// face that straddles the isovalue, a field of view near zero.
fn geometry_cases() -> Vec<HardCase> {
    let unit = ([-1.0; 3], [1.0; 3]);
    let mut out = vec![
        PlaneCase {
            name: "on-shared-faces",
            why: "the surface x = 0 lies exactly on the faces four cells share: both sides claim it",
            field: Box::new(|p| p[0]),
            degree: 2,
            k: 2,
            bounds_box: unit,
            iso: 0.0,
            plane: ([1.0, 0.0, 0.0], 0.0),
            camera: None,
        }
        .build(),
        PlaneCase {
            name: "through-vertex",
            why: "the plane x + y + z = 0 passes through the vertex all eight cells share and cuts \
                  their edges",
            field: Box::new(|p| p[0] + p[1] + p[2]),
            degree: 2,
            k: 2,
            bounds_box: unit,
            iso: 0.0,
            plane: ([1.0, 1.0, 1.0], 0.0),
            camera: None,
        }
        .build(),
        PlaneCase {
            name: "slivers",
            why: "cells of 1 × 1 × 1e-4 (aspect 10⁴): local coordinates stretch one axis 10⁴ times",
            field: Box::new(|p| p[2]),
            degree: 2,
            k: 2,
            bounds_box: ([-1.0, -1.0, -1e-4], [1.0, 1.0, 1e-4]),
            iso: 5e-5,
            plane: ([0.0, 0.0, 1.0], 5e-5),
            camera: None,
        }
        .build(),
        PlaneCase {
            name: "flat-gradient",
            why: "f = (z − 0.3)³ at 0: a triple root, ∇f = 0 everywhere on the surface",
            field: Box::new(|p| (p[2] - 0.3).powi(3)),
            degree: 3,
            k: 2,
            bounds_box: unit,
            iso: 0.0,
            plane: ([0.0, 0.0, 1.0], 0.3),
            camera: None,
        }
        .build(),
    ];
    // Measured at the suite's 64²: the exact renderer (and the certified method) 6.0e-6 (f64's
    // cube root of its rounding); iHOS on the CPU 6.9e-12 (its multiple-root steps); on the
    // GPU 2.3e-3 of the diameter, with 0.54% false hits and no holes (64% holes before
    // phase 2 bracketed a point within the cell's f32 rounding of the isovalue by twice its
    // step: adaptive coverage seeds inside that zone).
    if let Some(flat) = out.last_mut() {
        flat.bounds = Bounds {
            false_hits: 0.01,
            holes_f32: 0.01,
            depth_exact: 6e-5,
            depth_f64: 6e-11,
            depth_f32: 3e-3,
            // The GPU's depths, 2.3e-3 off, are all beyond the wrong-sheet distance (1e-4).
            wrong_sheet_f32: 1.0,
            ..STRICT
        };
        flat.warns_on = &["gpu quad", "gpu exact"];
        flat.known = Some(
            "a triple root: plain Newton converges linearly there (each step a third of the \
             distance), so phase 2 lengthens its steps by the multiplicity their ratio shows and \
             proves the crossing by a sign change (the next step is rounding where ∇f = 0): the \
             CPU places it to 7e-12. In f32 the field is within rounding of the isovalue 2e-3 of \
             the diameter away, where the GPU's steps stop: a surface defined only to u^(1/3). \
             Adaptive coverage (no box around the plane is ever proven monotone) seeds within \
             that zone, where f32's steps have no signal: phase 2 takes a point within the \
             cell's f32 rounding of the isovalue where a sign change across twice its step \
             proves the crossing (64% holes before, none now). \
             ihos render warns (flat gradient) and names --backend cpu",
        );
    }
    // Rays that meet the plane z = 0.3 at under a degree, from an eye just above it.
    let grazing = Camera {
        eye: [-4.0, 0.1, 0.35],
        target: [0.0, 0.0, 0.3],
        up: [0.0, 0.0, 1.0],
        projection: Projection::Perspective { fov_y: 2.0 },
    };
    out.push(
        PlaneCase {
            name: "grazing-rays",
            why: "the eye 0.05 above the plane z = 0.3, 3 to 5 from it: rays meet it at 0.6°–1°",
            field: Box::new(|p| p[2]),
            degree: 2,
            k: 2,
            bounds_box: unit,
            iso: 0.3,
            plane: ([0.0, 0.0, 1.0], 0.3),
            camera: Some(grazing),
        }
        .build(),
    );
    out.push(dg_jump());
    out.push(sheared_cells());
    out.push(outside_range());
    // A sphere seen through a field of view of 0.01°, from 6·10³ diameters of the data away.
    let mut narrow = sphere_case(
        "fov-near-zero",
        "a field of view of 0.01°: the eye 6·10³ diameters away, rays almost parallel",
        [0.0; 3],
        1.0,
        1.5,
        (1.0, 0.0),
    );
    let fov_y: f64 = 0.01;
    let distance = 1.05 * 1.5 * 3f64.sqrt() / (0.5 * fov_y.to_radians()).sin();
    let dir = normalize([1.0, -1.3, 0.9]);
    narrow.camera = Camera {
        eye: dir.map(|d| d * distance),
        target: [0.0; 3],
        up: [0.0, 0.0, 1.0],
        projection: Projection::Perspective { fov_y },
    };
    // The same sphere through an orthographic camera: parallel rays, origins spread over the
    // view plane.
    let mut ortho = sphere_case(
        "orthographic",
        "an orthographic camera: parallel rays from origins spread over the view plane",
        [0.0; 3],
        1.0,
        1.5,
        (1.0, 0.0),
    );
    ortho.camera.projection = Projection::Orthographic { height: 3.2 };
    out.push(ortho);
    // Measured: the GPU 1.7–2.0e-4 of the diameter (the CPU 1e-11 or better), beyond the
    // wrong-sheet distance (1e-4) on 79% of the pixels.
    narrow.bounds.depth_f32 = 5e-4;
    narrow.bounds.wrong_sheet_f32 = 1.0;
    narrow.warns_on = &["gpu quad", "gpu exact"];
    narrow.known = Some(
        "the GPU measures depth in f32 from the eye: 6·10³ diameters away its resolution is \
         about 4e-4 of the diameter, so depths are right to 2e-4 (normals and coverage are \
         unaffected)",
    );
    out.push(narrow);
    out
}

/// `Tₘ(u)` for `m ≤ n` by the three-term recurrence (stable on `[-1,1]`).
fn chebyshev_values(n: u32, u: f64) -> Vec<f64> {
    let mut t = vec![1.0, u];
    for m in 2..=n as usize {
        t.push(2.0 * u * t[m - 1] - t[m - 2]);
    }
    t.truncate(n as usize + 1);
    t
}

/// A Chebyshev series `Σ w·Tₐ(x)T_b(y)T_c(z)`: its terms and degree.
#[derive(Clone)]
struct Series {
    degree: u32,
    terms: Vec<([u32; 3], f64)>,
}

impl Series {
    /// The value at `p`, summed in the Chebyshev form: the reference's evaluation, which never
    /// sees the monomial coefficients.
    fn value(&self, p: [f64; 3]) -> f64 {
        let t = p.map(|u| chebyshev_values(self.degree, u));
        self.terms
            .iter()
            .map(|&([a, b, c], w)| w * t[0][a as usize] * t[1][b as usize] * t[2][c as usize])
            .sum()
    }

    /// The series as a polynomial of `family` in monomials, expanded exactly term by term.
    fn monomials(&self, family: ihos_poly::Family) -> Poly {
        let t: Vec<Vec<f64>> = (0..=self.degree)
            .map(ihos_poly::chebyshev::monomials_of)
            .collect();
        let get = |m: u32, e: u32| t[m as usize].get(e as usize).copied().unwrap_or(0.0);
        Poly::from_fn(family, self.degree, |[i, j, k]| {
            self.terms
                .iter()
                .map(|&([a, b, c], w)| w * get(a, i) * get(b, j) * get(c, k))
                .sum()
        })
        .expect("a supported degree")
    }
}

/// The first crossing of `f = iso` along `ray` inside the reference element of `shape` (the
/// world frame: the cell's map is the identity), by sampling `samples` points and bisecting
/// the first sign change; the normal by central differences.
fn first_crossing(
    ray: &Ray,
    shape: Shape,
    f: &dyn Fn([f64; 3]) -> f64,
    iso: f64,
    samples: u32,
) -> Option<Hit> {
    let [t0, t1] = shape.clip_line(ray.origin, ray.dir)?;
    let t0 = t0.max(0.0);
    if t1 <= t0 {
        return None;
    }
    let g = |t: f64| f(add_scaled(ray.origin, t, ray.dir)) - iso;
    let step = (t1 - t0) / f64::from(samples);
    let (mut a, mut ga) = (t0, g(t0));
    for k in 1..=samples {
        let b = t0 + step * f64::from(k);
        let gb = g(b);
        if ga == 0.0 || ga * gb < 0.0 {
            let (mut lo, mut hi, mut glo) = (a, b, ga);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                let gm = g(mid);
                if (gm < 0.0) == (glo < 0.0) && gm != 0.0 {
                    (lo, glo) = (mid, gm);
                } else {
                    hi = mid;
                }
            }
            let t = 0.5 * (lo + hi);
            let p = add_scaled(ray.origin, t, ray.dir);
            let h = 1e-6;
            let grad = [0, 1, 2].map(|ax| {
                let (mut q, mut r) = (p, p);
                q[ax] += h;
                r[ax] -= h;
                (f(q) - f(r)) / (2.0 * h)
            });
            return Some((t, normalize(grad), 0));
        }
        (a, ga) = (b, gb);
    }
    None
}

/// A cancellation case: one cell of `shape`, the identity map, the Chebyshev `series` in
/// monomials (whose terms cancel), drawn at `iso` against the crossing found in the Chebyshev
/// form.
fn cancellation_case(
    name: &'static str,
    why: &'static str,
    shape: Shape,
    series: Series,
    iso: f64,
    seeds: u32,
) -> HardCase {
    let poly = series.monomials(shape.family());
    // The field's range as a reader reports it: the values at nodes (a 41³ lattice here).
    let mut range = [f64::INFINITY, f64::NEG_INFINITY];
    for k in 0..41u32.pow(3) {
        let p = [k % 41, (k / 41) % 41, k / 1681].map(|i| f64::from(i) / 20.0 - 1.0);
        if shape.contains(p, 0.0) {
            let v = series.value(p);
            range = [range[0].min(v), range[1].max(v)];
        }
    }
    let cell = Cell::new(shape, Affine::IDENTITY, poly).expect("the identity is regular");
    let lo = [-1.0; 3];
    let hi = [1.0; 3];
    HardCase {
        name,
        why,
        dataset: Dataset {
            source: "hard case".into(),
            field: "f".into(),
            cells: vec![cell],
            field_range: range,
            fit_residual: 0.0,
            geometry_deviation: 0.0,
            about: Vec::new(),
        },
        isos: vec![iso],
        camera: Camera::framing([lo, hi]),
        hit: Box::new(move |ray| first_crossing(ray, shape, &|p| series.value(p), iso, 600)),
        params: Params {
            n_s: seeds,
            ..Params::default()
        },
        bounds: STRICT,
        known: None,
        warns_on: &[],
        cancellation: true,
    }
}

/// `Tₙ(x) + Tₙ(y) + Tₙ(z)`.
fn chebyshev_sum(n: u32) -> Series {
    Series {
        degree: n,
        terms: vec![([n, 0, 0], 1.0), ([0, n, 0], 1.0), ([0, 0, n], 1.0)],
    }
}

/// The heavy-cancellation cases: Chebyshev sums and products, a random Chebyshev series and
/// thin sheets, degrees 6–10, every family, whose monomial terms reach 10³–10⁸ times the
/// field's range.
fn cancellation_cases() -> Vec<HardCase> {
    // Magnitudes 10^(−8·frac(kφ)) and signs from frac(k√2): a fixed low-discrepancy sequence.
    let frac = |x: f64| x - x.floor();
    let golden = 0.5 * (1.0 + 5f64.sqrt());
    let random = Series {
        degree: 7,
        terms: ihos_poly::exponents(ihos_poly::Family::Q, 7)
            .enumerate()
            .map(|(k, e)| {
                let k = k as f64 + 1.0;
                let sign = if frac(k * 2f64.sqrt()) < 0.5 {
                    -1.0
                } else {
                    1.0
                };
                (e, sign * 10f64.powf(-8.0 * frac(k * golden)))
            })
            .collect(),
    };
    let mut cases = vec![
        cancellation_case(
            "cancel-sum-q8",
            "T₈(x)+T₈(y)+T₈(z) on a Q(8) hexahedron: monomial terms up to 1.7e3 times the range",
            Shape::Hexahedron,
            chebyshev_sum(8),
            0.5,
            1000,
        ),
        cancellation_case(
            "cancel-sum-p10",
            "T₁₀(x)+T₁₀(y)+T₁₀(z) on a P(10) tetrahedron",
            Shape::Tetrahedron,
            chebyshev_sum(10),
            0.5,
            1000,
        ),
        cancellation_case(
            "cancel-sum-w8",
            "T₈(x)+T₈(y)+T₈(z) on a W(8) wedge",
            Shape::Wedge,
            chebyshev_sum(8),
            0.5,
            1000,
        ),
        cancellation_case(
            "cancel-product-q6",
            "T₆(x)·T₆(y)·T₆(z) on a Q(6) hexahedron: monomial terms up to 10⁶ times the range",
            Shape::Hexahedron,
            Series {
                degree: 6,
                terms: vec![([6, 6, 6], 1.0)],
            },
            0.3,
            1000,
        ),
        cancellation_case(
            "cancel-product-q8",
            "T₈(x)·T₈(y)·T₈(z) on a Q(8) hexahedron: monomial terms up to 10⁸ times the range",
            Shape::Hexahedron,
            Series {
                degree: 8,
                terms: vec![([8, 8, 8], 1.0)],
            },
            0.3,
            8000,
        ),
        cancellation_case(
            "cancel-random-q7",
            "512 Chebyshev terms of scattered sign and magnitudes 1e-8..1 on a Q(7) \
             hexahedron: monomial coefficients spanning 1e-8..1e6",
            Shape::Hexahedron,
            random,
            0.0,
            1000,
        ),
        cancellation_case(
            "thin-sheets",
            "T₈(x) + y²/10 = 0 on a Q(8) hexahedron: eight bent sheets as little as 0.15 apart, \
             closer than the paper's seed spacing (0.22)",
            Shape::Hexahedron,
            Series {
                degree: 8,
                // y²/10 = (T₂(y) + 1)/20.
                terms: vec![([8, 0, 0], 1.0), ([0, 2, 0], 0.05), ([0, 0, 0], 0.05)],
            },
            0.0,
            1000,
        ),
    ];
    // Measured at 64²: the products' quads of a sheet behind win on 2.2% (Q(6)) and 1.1%
    // (Q(8)) of the pixels on the CPU in quad depth, 3.6% and 1.4% on the GPU (0.2–0.4% in
    // exact depth); every other cancellation case below 0.5%.
    for case in &mut cases {
        let (cpu, gpu) = match case.name {
            "cancel-product-q6" => (0.045, 0.075),
            "cancel-product-q8" => (0.022, 0.03),
            _ => continue,
        };
        case.bounds.wrong_sheet = cpu;
        case.bounds.wrong_sheet_f32 = gpu;
    }
    cases
}
