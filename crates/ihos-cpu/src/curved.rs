//! Curved cells on the CPU: the exact renderer's first hit in a curved cell ([`first_hit`]:
//! the first point of a ray where it is inside the cell and the field takes an isovalue) and
//! iHOS's refinement of a fragment there ([`refine`]).
//!
//! A point `ξ` of the reference element lies on the ray `o + t·d` when `x(ξ) − o` has no
//! component across the ray: `g₁(ξ) = n₁·(x(ξ) − o) = 0` and `g₂(ξ) = n₂·(x(ξ) − o) = 0` for
//! two unit normals of the ray; it is then at `t(ξ) = d·(x(ξ) − o)`. A hit solves
//! `g₁ = g₂ = f − c = 0`, three polynomial equations in `ξ`. They are solved by Bernstein
//! subdivision of the reference box: each box carries the Bernstein forms of `g₁`, `g₂`, `t`
//! (combined per ray from the cell's coordinate forms, [`CurvedForms`]) and of the field; a
//! box is dropped when a range excludes zero, every isovalue, the element or the search window
//! (all rigorous, rounding included); boxes are taken nearest-first by their lower bound on
//! `t`, so the first hit found by Newton's method on the three equations (from a small box's
//! centre, converging inside it and the element) before any box that could hold a nearer one
//! is the nearest. A box down to [`LEAF`] whose ranges still hold zero (a tangency) is taken
//! as a hit at its centre.
//!
//! **Tolerance.** Newton stops at steps below `1e-14` in `ξ`; its roots satisfy the equations
//! to about `1e-13` of the cell's size (simple roots; the curved-sphere test of ihos-cpu prints
//! its worst depth error, 1.3e-13). Tangential hits are located to the
//! leaf's size, `2⁻²⁴` of the element. Cost: tens of boxes per ray and cell, each the
//! de Casteljau split of four polynomials; far more than the affine path's one restriction.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use ihos_core::constants::CURVED_REFINE_STEPS;
use ihos_core::vec3::{cross, dot, normalize};
use ihos_core::{Isovalues, Ray};
use ihos_mesh::curved::solve3;
use ihos_mesh::{Cell, CurvedMap};
use ihos_poly::BernsteinBox;

/// Half-width in `ξ` below which a box that no range excludes is a (tangential) hit.
pub const LEAF: f64 = 1.0 / (1u64 << 24) as f64;

/// Half-width in `ξ` from which Newton's method is tried from a box's centre: a root found
/// from a larger box bounds the search (boxes beyond it are dropped) but the box is still
/// split, since it may hold a nearer root.
const TRY_NEWTON: f64 = 1.0 / 8.0;

/// Half-width in `ξ` below which a box whose Newton root lies in it is not split further
/// (taken to hold no other, nearer root).
const SETTLED: f64 = 1.0 / 16.0;

/// A curved cell's forms that do not depend on the ray: the Bernstein forms of its three
/// coordinates and of its field, over the reference box `[-1,1]³`.
#[derive(Clone, Debug)]
pub struct CurvedForms {
    coords: [BernsteinBox; 3],
    field: BernsteinBox,
}

impl CurvedForms {
    /// The forms of `cell`'s map and field.
    pub fn new(map: &CurvedMap, cell: &Cell) -> Self {
        Self {
            coords: map.coords().each_ref().map(BernsteinBox::new),
            field: BernsteinBox::new(&cell.poly),
        }
    }
}

/// The first hit in a curved cell: ray parameter, surface, local point, world gradient.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvedHit {
    /// Distance along the ray.
    pub t: f64,
    /// Which isovalue.
    pub surface: u8,
    /// The local point.
    pub xi: [f64; 3],
    /// The world gradient of the field there (`J⁻ᵀ∇_ξ f`).
    pub gradient: [f64; 3],
}

/// A box of the subdivision: its extent in `ξ` and its forms.
struct Piece {
    t_lo: f64,
    lo: [f64; 3],
    hi: [f64; 3],
    g: [BernsteinBox; 3],
    field: BernsteinBox,
}

impl PartialEq for Piece {
    fn eq(&self, other: &Self) -> bool {
        self.t_lo == other.t_lo
    }
}
impl Eq for Piece {}
impl PartialOrd for Piece {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Piece {
    /// Reversed: the heap pops the smallest `t_lo` first.
    fn cmp(&self, other: &Self) -> Ordering {
        other.t_lo.total_cmp(&self.t_lo)
    }
}

/// Two unit vectors that with the unit `d` form an orthonormal frame.
fn normals(d: [f64; 3]) -> [[f64; 3]; 2] {
    let a = if d[0].abs() < 0.6 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let n1 = normalize(cross(d, a));
    [n1, cross(d, n1)]
}

/// The nearest hit of `ray` with `isos` in the curved cell (`map`, `forms`) within
/// `(from, limit)`, or `None`.
pub fn first_hit(
    cell: &Cell,
    map: &CurvedMap,
    forms: &CurvedForms,
    isos: &Isovalues,
    ray: &Ray,
    (from, limit): (f64, f64),
) -> Option<CurvedHit> {
    let [n1, n2] = normals(ray.dir);
    let o = ray.origin;
    let c = &forms.coords;
    let coords = [&c[0], &c[1], &c[2]];
    let along = |n: [f64; 3]| BernsteinBox::combine(&coords, &n, -dot(n, o));
    let mut heap = BinaryHeap::new();
    let root = Piece {
        t_lo: 0.0,
        lo: [-1.0; 3],
        hi: [1.0; 3],
        g: [along(n1), along(n2), along(ray.dir)],
        field: forms.field.clone(),
    };
    let mut best: Option<CurvedHit> = None;
    let whole = ([-1.0; 3], [1.0; 3]);
    if let Some(t_lo) = geometry_admits(
        cell,
        [&root.g[0], &root.g[1], &root.g[2]],
        whole,
        (from, limit),
    )
    .filter(|_| isos.values().iter().any(|&iso| root.field.may_take(iso)))
    {
        heap.push(Piece { t_lo, ..root });
    }
    while let Some(p) = heap.pop() {
        let limit = best.map_or(limit, |b| b.t);
        if p.t_lo > limit {
            break;
        }
        let half = (0..3)
            .map(|a| 0.5 * (p.hi[a] - p.lo[a]))
            .fold(0.0, f64::max);
        let centre = [0, 1, 2].map(|a| 0.5 * (p.lo[a] + p.hi[a]));
        if half <= TRY_NEWTON {
            let mut found = false;
            for (s, iso) in isos.surfaces() {
                if !p.field.may_take(iso) {
                    continue;
                }
                if let Some(h) = newton(cell, map, ray, [n1, n2], iso, centre, half) {
                    // A root before the window leaves the box to be searched further.
                    found |= h.t >= from;
                    if h.t >= from && h.t <= limit && best.is_none_or(|b| h.t < b.t) {
                        best = Some(CurvedHit { surface: s, ..h });
                    }
                }
            }
            if found && half <= SETTLED {
                continue;
            }
            if half <= LEAF {
                let t = dot(ray.dir, ihos_mesh::vec3::sub(map.apply(centre), o));
                if t >= from && t <= limit && best.is_none_or(|b| t < b.t) {
                    let surface = isos
                        .surfaces()
                        .find(|&(_, iso)| p.field.may_take(iso))
                        .map_or(0, |(s, _)| s);
                    let gradient = cell.world_gradient_at(centre, cell.poly.value_grad(centre).1);
                    best = Some(CurvedHit {
                        t,
                        surface,
                        xi: centre,
                        gradient,
                    });
                }
                continue;
            }
        }
        // Split along the widest axis: the geometry's forms first, the field's only for
        // halves the geometry keeps.
        let axis = (0..3)
            .max_by(|&a, &b| (p.hi[a] - p.lo[a]).total_cmp(&(p.hi[b] - p.lo[b])))
            .unwrap_or(0);
        let mid = 0.5 * (p.lo[axis] + p.hi[axis]);
        let g = p.g.each_ref().map(|b| b.split(axis));
        let limit = best.map_or(limit, |b| b.t);
        let halves: Vec<(usize, [f64; 3], [f64; 3], f64)> = (0..2)
            .filter_map(|k| {
                let (mut lo, mut hi) = (p.lo, p.hi);
                if k == 0 {
                    hi[axis] = mid;
                } else {
                    lo[axis] = mid;
                }
                let gk = [&g[0][k], &g[1][k], &g[2][k]];
                geometry_admits(cell, gk, (lo, hi), (from, limit)).map(|t| (k, lo, hi, t))
            })
            .collect();
        if halves.is_empty() {
            continue;
        }
        let field = p.field.split(axis);
        for (k, lo, hi, t_lo) in halves {
            if !isos.values().iter().any(|&iso| field[k].may_take(iso)) {
                continue;
            }
            heap.push(Piece {
                t_lo,
                lo,
                hi,
                g: [g[0][k].clone(), g[1][k].clone(), g[2][k].clone()],
                field: field[k].clone(),
            });
        }
    }
    best
}

/// The lower bound on `t` of the box `[lo, hi]` (with the forms `g` of the ray's two normal
/// components and of `t`) when its geometry admits a hit: both normal components may vanish,
/// `t` may lie in `(from, limit)`, and the box meets the element.
fn geometry_admits(
    cell: &Cell,
    g: [&BernsteinBox; 3],
    (lo, hi): ([f64; 3], [f64; 3]),
    (from, limit): (f64, f64),
) -> Option<f64> {
    if !g[0].may_take(0.0) || !g[1].may_take(0.0) {
        return None;
    }
    let [t_lo, t_hi] = g[2].range();
    if t_hi < from || t_lo > limit {
        return None;
    }
    // Outside the element: every corner beyond one of its faces.
    let outside = cell.shape.half_spaces().iter().any(|h| {
        (0..8).all(|k| {
            let corner = [0, 1, 2].map(|a| if k >> a & 1 == 0 { lo[a] } else { hi[a] });
            dot(h.normal, corner) > h.offset
        })
    });
    (!outside).then_some(t_lo.max(from))
}

/// Newton's method on `g₁ = g₂ = f − iso = 0` from `start`; the root when it converges
/// within `1.5·half` of `start` (the box, enlarged), inside the element (`1e-9`).
fn newton(
    cell: &Cell,
    map: &CurvedMap,
    ray: &Ray,
    normals: [[f64; 3]; 2],
    iso: f64,
    start: [f64; 3],
    half: f64,
) -> Option<CurvedHit> {
    let xi = solve_on_ray(cell, map, ray, normals, iso, start, 24, Some(1.5 * half))?;
    if !cell.shape.contains(xi, 1e-9) {
        return None;
    }
    Some(CurvedHit {
        t: dot(ray.dir, ihos_mesh::vec3::sub(map.apply(xi), ray.origin)),
        surface: 0,
        xi,
        gradient: cell.world_gradient_at(xi, cell.poly.value_grad(xi).1),
    })
}

/// The point `ξ` where the ray meets `f = iso` in the curved cell by Newton's method on
/// `g₁ = g₂ = f − iso = 0` from `start` (the normals of the ray as [`normals`] gives them):
/// converged once a step is below `1e-14` within `steps` steps, and, with `window`, no
/// iterate farther than that from `start` on any axis. Not checked against the element.
#[expect(
    clippy::too_many_arguments,
    reason = "the system and the iteration's limits"
)]
fn solve_on_ray(
    cell: &Cell,
    map: &CurvedMap,
    ray: &Ray,
    [n1, n2]: [[f64; 3]; 2],
    iso: f64,
    start: [f64; 3],
    steps: u32,
    window: Option<f64>,
) -> Option<[f64; 3]> {
    let mut xi = start;
    for _ in 0..steps {
        let (x, j) = map.jacobian(xi);
        let (f, gf) = cell.poly.value_grad(xi);
        let r = ihos_mesh::vec3::sub(x, ray.origin);
        let row = |n: [f64; 3]| [0, 1, 2].map(|b| (0..3).map(|a| n[a] * j[a][b]).sum::<f64>());
        let jac = [row(n1), row(n2), gf];
        let step = solve3(&jac, [dot(n1, r), dot(n2, r), f - iso])?;
        xi = [0, 1, 2].map(|a| xi[a] - step[a]);
        if window.is_some_and(|w| (0..3).any(|a| (xi[a] - start[a]).abs() > w))
            || xi.iter().any(|v| !v.is_finite() || v.abs() > 3.0)
        {
            return None;
        }
        if step.iter().all(|s| s.abs() <= 1e-14) {
            return Some(xi);
        }
    }
    None
}

/// iHOS's refinement of a fragment in a curved cell: from the local point `start` of its
/// quad point, Newton's method on the ray's two normal components and `f − iso` (up to
/// [`CURVED_REFINE_STEPS`] steps, quadratic from a start near the surface); the ray parameter and the
/// local point of the root, which the caller tests against the cell.
pub fn refine(
    cell: &Cell,
    map: &CurvedMap,
    ray: &Ray,
    iso: f64,
    start: [f64; 3],
) -> Option<(f64, [f64; 3])> {
    let xi = solve_on_ray(
        cell,
        map,
        ray,
        normals(ray.dir),
        iso,
        start,
        CURVED_REFINE_STEPS,
        None,
    )?;
    let t = dot(ray.dir, ihos_mesh::vec3::sub(map.apply(xi), ray.origin));
    Some((t, xi))
}
