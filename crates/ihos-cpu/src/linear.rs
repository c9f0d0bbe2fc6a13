//! The linearised baseline: what ParaView/VTK, GLVis and Gmsh show of high-order data. Each
//! active cell is cut into `K³` sub-cells on a lattice of `K + 1` points a side, the field is
//! sampled at the lattice points, each sub-cell is split into tetrahedra and marching
//! tetrahedra gives the isosurface's triangles (linear interpolation along the edges), whose
//! corners the cell's geometry maps to world (a curved cell's map `x(ξ)`, as VTK maps its
//! sub-cells' points: the triangles are flat however curved the cell); the triangles are ray
//! cast per pixel (the nearest hit, its flat face normal), so the error
//! against the exact renderer is the linearisation's alone.
//!
//! **The lattice.** Every shape is triangulated by the Kuhn (Freudenthal) triangulation of a
//! cube lattice: a hexahedron directly; a tetrahedron (`X, Y, Z ≥ 0`, `X + Y + Z ≤ K` in lattice
//! units) in the coordinates `u = (X + Y + Z, Y + Z, Z)`, where it is `K ≥ u₁ ≥ u₂ ≥ u₃ ≥ 0`;
//! a wedge in `u = (X + Y, Y, Z)`, where it is `u₁ ≥ u₂`. The Kuhn triangulation is cut by
//! every hyperplane `uᵢ − uⱼ = integer`, so these elements are unions of its tetrahedra: `K³`
//! sub-cells' worth, no tetrahedron straddling a face. Neighbouring cells' triangles meet only
//! where the field is continuous across their shared face (not across DG jumps): the cracks
//! users see today.

use ihos_core::shade::{BACKGROUND, palette_color, shade};
use ihos_core::vec3::{add_scaled, cross, dot, normalize, sub};
use ihos_core::{Camera, ClipPlanes, CoreError, Frame, Isovalues, PreparedDataset, Ray};
use ihos_mesh::{Cell, Shape};
use rayon::prelude::*;

/// The most sub-cells a side (`--subdiv`): `64³` sub-cells a cell already outnumber any
/// screen's pixels.
pub const MAX_SUBDIV: u32 = 64;

/// One triangle of the linearised isosurface, in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    /// The corners.
    pub corners: [[f64; 3]; 3],
    /// The cell it was cut from.
    pub cell: u32,
    /// Which isovalue.
    pub surface: u8,
}

/// The lattice point `u` (lattice units, `0..=k` each) of `shape` in local coordinates, or
/// `None` outside the element.
fn local_point(shape: Shape, u: [u32; 3], k: u32) -> Option<[f64; 3]> {
    let [u1, u2, u3] = u;
    let x = match shape {
        Shape::Hexahedron => u,
        Shape::Tetrahedron if u1 >= u2 && u2 >= u3 => [u1 - u2, u2 - u3, u3],
        Shape::Wedge if u1 >= u2 => [u1 - u2, u2, u3],
        _ => return None,
    };
    Some(x.map(|a| -1.0 + 2.0 * f64::from(a) / f64::from(k)))
}

/// The Kuhn tetrahedra of the unit cube at `corner`: one per order of the three axes.
fn kuhn(corner: [u32; 3]) -> impl Iterator<Item = [[u32; 3]; 4]> {
    const ORDERS: [[usize; 3]; 6] = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    ORDERS.into_iter().map(move |order| {
        let mut v = [corner; 4];
        for (step, &axis) in order.iter().enumerate() {
            v[step + 1] = v[step];
            v[step + 1][axis] += 1;
        }
        v
    })
}

/// Whether every vertex of the Kuhn tetrahedron `t` lies in `shape` (the element is a union
/// of such tetrahedra, so none is partly inside).
fn inside(shape: Shape, t: &[[u32; 3]; 4]) -> bool {
    t.iter().all(|&[u1, u2, u3]| match shape {
        Shape::Hexahedron => true,
        Shape::Tetrahedron => u1 >= u2 && u2 >= u3,
        Shape::Wedge => u1 >= u2,
    })
}

/// Marching tetrahedra on one tetrahedron: the triangles (0, 1 or 2) of `s = 0`, where `s` are
/// the vertices' values minus the isovalue and `p` their local positions; a value of zero
/// counts as positive.
fn march(p: &[[f64; 3]; 4], s: [f64; 4], out: &mut Vec<[[f64; 3]; 3]>) {
    let cut = |a: usize, b: usize| {
        let t = s[a] / (s[a] - s[b]);
        [0, 1, 2].map(|i| p[a][i] + t * (p[b][i] - p[a][i]))
    };
    let (pos, neg): (Vec<usize>, Vec<usize>) = (0..4).partition(|&i| s[i] >= 0.0);
    match (pos.len(), neg.len()) {
        (1, 3) | (3, 1) => {
            let (lone, rest) = if pos.len() == 1 {
                (pos[0], &neg)
            } else {
                (neg[0], &pos)
            };
            out.push([cut(lone, rest[0]), cut(lone, rest[1]), cut(lone, rest[2])]);
        }
        (2, 2) => {
            let (a, b, c, d) = (pos[0], pos[1], neg[0], neg[1]);
            let quad = [cut(a, c), cut(a, d), cut(b, d), cut(b, c)];
            out.push([quad[0], quad[1], quad[2]]);
            out.push([quad[0], quad[2], quad[3]]);
        }
        _ => {}
    }
}

/// The triangles of one cell at `k` sub-cells a side for each of `surfaces` (index, isovalue).
fn cell_triangles(cell: &Cell, id: u32, surfaces: &[(u8, f64)], k: u32) -> Vec<Triangle> {
    let w = (k + 1) as usize;
    let index = |u: [u32; 3]| u[0] as usize + w * (u[1] as usize + w * u[2] as usize);
    let mut local = vec![None; w * w * w];
    let mut values = vec![0.0; w * w * w];
    for u3 in 0..=k {
        for u2 in 0..=k {
            for u1 in 0..=k {
                let u = [u1, u2, u3];
                if let Some(p) = local_point(cell.shape, u, k) {
                    local[index(u)] = Some(p);
                    values[index(u)] = cell.poly.value(p);
                }
            }
        }
    }
    let mut out = Vec::new();
    let mut pieces = Vec::new();
    for c3 in 0..k {
        for c2 in 0..k {
            for c1 in 0..k {
                for t in kuhn([c1, c2, c3]).filter(|t| inside(cell.shape, t)) {
                    let p = t.map(|u| local[index(u)].expect("inside the element"));
                    for &(surface, iso) in surfaces {
                        pieces.clear();
                        march(&p, t.map(|u| values[index(u)] - iso), &mut pieces);
                        out.extend(pieces.iter().map(|tri| Triangle {
                            corners: tri.map(|q| cell.world(q)),
                            cell: id,
                            surface,
                        }));
                    }
                }
            }
        }
    }
    out
}

/// The linearised isosurfaces `isos` of `data` at `k` sub-cells a side (`1..=`[`MAX_SUBDIV`]):
/// every active cell's triangles, in cell order.
///
/// # Errors
/// [`CoreError::Invalid`] for `k` out of range.
pub fn triangulate(
    data: &PreparedDataset,
    isos: &Isovalues,
    k: u32,
) -> Result<Vec<Triangle>, CoreError> {
    if !(1..=MAX_SUBDIV).contains(&k) {
        return Err(CoreError::Invalid(format!(
            "subdiv {k}: expected 1..={MAX_SUBDIV} sub-cells a side"
        )));
    }
    let pairs = data.pairs(isos);
    let cells: Vec<(u32, Vec<(u8, f64)>)> = pairs
        .chunk_by(|a, b| a.0 == b.0)
        .map(|g| {
            let surfaces = g
                .iter()
                .map(|&(_, s)| (s, isos.values()[usize::from(s)]))
                .collect();
            (g[0].0, surfaces)
        })
        .collect();
    let ds = data.dataset();
    Ok(cells
        .par_iter()
        .flat_map_iter(|(c, surfaces)| cell_triangles(&ds.cells[*c as usize], *c, surfaces, k))
        .collect())
}

/// The distance along `ray` to `tri` (Möller–Trumbore; edges inclusive, so neighbouring
/// triangles leave no crack between them), if it is hit in front of the origin.
fn intersect(ray: &Ray, tri: &Triangle) -> Option<f64> {
    let [a, b, c] = tri.corners;
    let (e1, e2) = (sub(b, a), sub(c, a));
    let p = cross(ray.dir, e2);
    let det = dot(e1, p);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let s = sub(ray.origin, a);
    let u = dot(s, p) / det;
    let q = cross(s, e1);
    let v = dot(ray.dir, q) / det;
    let t = dot(e2, q) / det;
    let eps = 1e-12;
    (u >= -eps && v >= -eps && u + v <= 1.0 + eps && t > 0.0).then_some(t)
}

/// The rows `[first, last]` of a `width × height` image that `tri` can cover (all rows when a
/// corner lies behind the eye), or `None` when it is off screen.
fn rows(camera: &Camera, tri: &Triangle, width: u32, height: u32) -> Option<([u32; 2], [u32; 2])> {
    let all = ([0, width - 1], [0, height - 1]);
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for &p in &tri.corners {
        let Some(q) = camera.project(p, width, height) else {
            return Some(all);
        };
        for a in 0..2 {
            lo[a] = lo[a].min(q[a]);
            hi[a] = hi[a].max(q[a]);
        }
    }
    let size = [f64::from(width), f64::from(height)];
    if (0..2).any(|a| hi[a] < 0.0 || lo[a] > size[a]) {
        return None;
    }
    // Pixel centres at i + 0.5 inside [lo, hi], widened by a pixel for rounding.
    let range = |a: usize| {
        let first = (lo[a] - 1.0).floor().max(0.0) as u32;
        let last = ((hi[a] + 1.0).ceil().min(size[a] - 1.0)).max(0.0) as u32;
        [first, last]
    };
    Some((range(0), range(1)))
}

/// A pixel's nearest triangle: pixel index, distance, triangle index, ray direction.
type PixelHit = (usize, f64, u32, [f64; 3]);

/// Ray casts `triangles` into a `width × height` frame seen by `camera`: per pixel the nearest
/// triangle hit on the kept side of the `clip` planes, shaded with its face normal turned to
/// the viewer.
///
/// # Errors
/// [`CoreError::FrameSize`] for an impossible frame size.
pub fn render(
    triangles: &[Triangle],
    camera: &Camera,
    (width, height): (u32, u32),
    clip: &ClipPlanes,
) -> Result<Frame, CoreError> {
    let mut frame = Frame::new(width, height, BACKGROUND)?;
    // Bucket the triangles by the rows they can cover.
    let mut buckets: Vec<Vec<(u32, [u32; 2])>> = vec![Vec::new(); height as usize];
    for (i, tri) in triangles.iter().enumerate() {
        if let Some((xs, [y0, y1])) = rows(camera, tri, width, height) {
            for y in y0..=y1 {
                buckets[y as usize].push((i as u32, xs));
            }
        }
    }
    let rows: Vec<Vec<PixelHit>> = buckets
        .par_iter()
        .enumerate()
        .map(|(y, bucket)| {
            let mut best: Vec<Option<(f64, u32)>> = vec![None; width as usize];
            for &(i, [x0, x1]) in bucket {
                for x in x0..=x1 {
                    let ray = camera.ray(x, y as u32, width, height);
                    if let Some(t) = intersect(&ray, &triangles[i as usize])
                        .filter(|&t| clip.keeps(add_scaled(ray.origin, t, ray.dir)))
                    {
                        let slot = &mut best[x as usize];
                        if slot.is_none_or(|(b, _)| t < b) {
                            *slot = Some((t, i));
                        }
                    }
                }
            }
            best.iter()
                .enumerate()
                .filter_map(|(x, b)| {
                    b.map(|(t, i)| {
                        let dir = camera.ray(x as u32, y as u32, width, height).dir;
                        (y * width as usize + x, t, i, dir)
                    })
                })
                .collect()
        })
        .collect();
    for (px, t, i, dir) in rows.into_iter().flatten() {
        let tri = &triangles[i as usize];
        let [a, b, c] = tri.corners;
        let mut n = normalize(cross(sub(b, a), sub(c, a)));
        if n.iter().any(|v| !v.is_finite()) {
            n = dir.map(|v| -v);
        }
        if dot(n, dir) > 0.0 {
            n = n.map(|v| -v);
        }
        frame.depth[px] = t;
        frame.normal[px] = n.map(|v| v as f32);
        frame.cell[px] = tri.cell;
        frame.surface[px] = tri.surface;
        frame.color[px] = shade(palette_color(usize::from(tri.surface)), n, dir);
    }
    Ok(frame)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Kuhn tetrahedra inside each element fill it: each has volume 1/6 (lattice units),
    /// the hexahedron holds K³, the wedge K³/2 and the tetrahedron K³/6 of volume; and every
    /// vertex of them is a point of the element.
    #[test]
    fn kuhn_tetrahedra_fill_each_element() {
        for k in [1, 2, 5] {
            for (shape, per_cube) in [
                (Shape::Hexahedron, 6),
                (Shape::Wedge, 3),
                (Shape::Tetrahedron, 1),
            ] {
                let mut count = 0;
                for c in 0..k * k * k {
                    let corner = [c % k, (c / k) % k, c / (k * k)];
                    for t in kuhn(corner).filter(|t| inside(shape, t)) {
                        count += 1;
                        for u in t {
                            let p = local_point(shape, u, k).expect("a lattice point");
                            assert!(shape.contains(p, 1e-12), "{shape:?} {p:?}");
                        }
                    }
                }
                assert_eq!(count, per_cube * k * k * k, "{shape:?} at K = {k}");
            }
        }
    }

    #[test]
    fn marching_cuts_each_sign_pattern_on_the_zero_set() {
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        // s = x + y + z − c is linear: every corner of every triangle lies on its zero set.
        for c in [0.2, 0.5, 0.9] {
            let s = p.map(|q| q[0] + q[1] + q[2] - c);
            let mut out = Vec::new();
            march(&p, s, &mut out);
            assert!(!out.is_empty());
            for tri in &out {
                for q in tri {
                    assert!((q[0] + q[1] + q[2] - c).abs() < 1e-15);
                }
            }
        }
        // Two and two: a quad, two triangles.
        let mut out = Vec::new();
        march(&p, [1.0, 1.0, -1.0, -1.0], &mut out);
        assert_eq!(out.len(), 2);
        let mut none = Vec::new();
        march(&p, [1.0; 4], &mut none);
        assert!(none.is_empty());
    }
}
