//! MFEM native files: a mesh (`MFEM mesh v1.0`, with or without a `nodes` section) and a
//! GridFunction on it.
//!
//! Supported now:
//! - geometry from `vertices`, or from a `nodes` section in `H1_3D_P1` (vertex dofs) or in
//!   `L2_3D_P1` / `L2_T1_3D_P1` (one set of corner nodes per element, as periodic meshes need),
//!   Ordering byNODES (0) or byVDIM (1);
//! - GridFunctions in `L2_3D_Pn` (Gauss–Legendre nodes) and `L2_T1_3D_Pn` (Gauss–Lobatto) on
//!   hexahedra, tetrahedra and prisms, each element owning a contiguous block of dofs in
//!   element order: lexicographic tensor nodes (`x` fastest) on hexahedra, MFEM's simplex and
//!   prism nodes ([`crate::fit::mfem_simplex_nodes`]) on the others;
//! - `H1_3D_Pn` (Gauss–Lobatto) and `H1@U_3D_Pn` (equispaced) on every shape, with MFEM's
//!   global numbering of edge and face dofs and their orientations reproduced ([`h1`]), and
//!   MFEM's legacy collections `Linear`, `Quadratic` and `Cubic` (equispaced nodes, numbered
//!   as H1), for geometry and fields alike;
//! - vector functions by component (`VDim`, either ordering).
//!
//! Geometry given by vertices or by `nodes` of any order (H1 or L2) is checked for affinity;
//! elements that are not affine become curved cells of the nodes' order
//! ([`crate::curved`]), or, when allowed, are replaced by their best affine fit. Pyramids,
//! other collections and non-nodal bases get clear errors.

pub mod h1;

use std::path::Path;

use crate::curved::Geometry;
use crate::error::{Location, ReadError};
use crate::fit::{gauss_legendre_01, gauss_lobatto_01, mfem_simplex_nodes, tensor_nodes};
use crate::lines::Lines;
use crate::nodal::CellBuilder;
use crate::{Dataset, Shape};

/// Reads an MFEM mesh and a GridFunction; `component` picks one component of a vector field;
/// `allow_non_affine` reads elements that are not affine as their least-squares affine fits,
/// reporting the largest deviation, instead of as curved cells.
///
/// # Errors
/// A [`ReadError`] naming the file and the line or element of the first problem.
pub fn read(
    mesh: &Path,
    grid_function: &Path,
    component: usize,
    allow_non_affine: bool,
) -> Result<Dataset, ReadError> {
    let read = |p: &Path| {
        std::fs::read_to_string(p).map_err(|e| ReadError::io(&p.display().to_string(), &e))
    };
    read_str(
        &mesh.display().to_string(),
        &read(mesh)?,
        &grid_function.display().to_string(),
        &read(grid_function)?,
        component,
        allow_non_affine,
    )
}

impl<'a> Lines<'a> {
    fn expect(&mut self, keyword: &str) -> Result<(), ReadError> {
        let l = self.next(keyword)?;
        if l != keyword {
            self.pos -= 1;
            return Err(self.err(format!("expected \"{keyword}\", found \"{l}\"")));
        }
        Ok(())
    }

    /// A count on its own line, no larger than `max` (what the file could possibly hold).
    fn count(&mut self, what: &str, max: usize) -> Result<usize, ReadError> {
        let l = self.next(what)?;
        l.parse::<usize>()
            .ok()
            .filter(|&n| n <= max)
            .ok_or_else(|| {
                self.pos -= 1;
                self.err(format!("bad {what} \"{l}\""))
            })
    }

    /// `key: value` header line.
    fn header(&mut self, key: &str) -> Result<&'a str, ReadError> {
        let l = self.next(key)?;
        l.strip_prefix(key)
            .and_then(|r| r.trim_start().strip_prefix(':'))
            .map(str::trim)
            .ok_or_else(|| {
                self.pos -= 1;
                self.err(format!("expected \"{key}: …\", found \"{l}\""))
            })
    }

    /// `n` numbers, across as many lines as they take.
    fn numbers(&mut self, n: usize, what: &str) -> Result<Vec<f64>, ReadError> {
        let mut out = Vec::with_capacity(n.min(self.lines.len() * 8));
        while out.len() < n {
            let l = self.next(what)?;
            for tok in l.split_whitespace() {
                let v: f64 = tok.parse().map_err(|_| {
                    self.pos -= 1;
                    self.err(format!("{what}: not a number: \"{tok}\""))
                })?;
                if !v.is_finite() {
                    self.pos -= 1;
                    return Err(self.err(format!("{what}: non-finite value {tok}")));
                }
                out.push(v);
            }
        }
        if out.len() != n {
            self.pos -= 1;
            return Err(self.err(format!(
                "{what}: {} values on the last line exceed the {n} expected",
                out.len() - n
            )));
        }
        Ok(out)
    }
}

/// A parsed `FiniteElementCollection` name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Collection {
    h1: bool,
    /// MFEM `BasisType`: 0 Gauss–Legendre, 1 Gauss–Lobatto, …
    basis: u32,
    order: u32,
    /// MFEM's legacy `Cubic` collection, whose hexahedra order their interior nodes
    /// otherwise than H1 ([`h1_dofs`]).
    legacy_cubic: bool,
}

/// MFEM's `BasisType::ClosedUniform`: equispaced nodes, the ends included.
const CLOSED_UNIFORM: u32 = 4;

fn collection(name: &str) -> Option<Collection> {
    // MFEM's legacy collections: `Linear` and `Quadratic` have the nodes of H1 at orders 1
    // and 2 (Gauss–Lobatto points are equispaced there), `Cubic` equispaced nodes at order 3
    // with H1's numbering of vertex, edge and face dofs.
    let h1 = |basis, order| {
        Some(Collection {
            h1: true,
            basis,
            order,
            legacy_cubic: false,
        })
    };
    match name {
        "Linear" => return h1(1, 1),
        "Quadratic" => return h1(1, 2),
        "Cubic" => {
            return Some(Collection {
                legacy_cubic: true,
                ..h1(CLOSED_UNIFORM, 3)?
            });
        }
        _ => {}
    }
    if let Some(rest) = name.strip_prefix("H1@U_") {
        return h1(CLOSED_UNIFORM, rest.strip_prefix("3D_P")?.parse().ok()?);
    }
    let (h1, rest) = if let Some(r) = name.strip_prefix("H1_") {
        (true, r)
    } else {
        (false, name.strip_prefix("L2_")?)
    };
    let (basis, rest) = match rest.strip_prefix('T') {
        Some(r) => {
            let (b, r) = r.split_once('_')?;
            (b.parse().ok()?, r)
        }
        None => (if h1 { 1 } else { 0 }, rest),
    };
    let order = rest.strip_prefix("3D_P")?.parse().ok()?;
    Some(Collection {
        h1,
        basis,
        order,
        legacy_cubic: false,
    })
}

/// The global dof of each node of each element of an H1 space ([`h1::dofs`]), with the
/// interior of `Cubic` hexahedra in MFEM's order for them: each layer of four counter-clockwise
/// (`(1,1), (2,1), (2,2), (1,2)`), where H1 is lexicographic.
fn h1_dofs(
    coll: Collection,
    elements: &[(Shape, Vec<usize>)],
    nv: usize,
) -> (Vec<Vec<usize>>, usize) {
    let (mut dofs, ndofs) = h1::dofs(elements, nv, coll.order);
    if coll.legacy_cubic {
        let at = |ijk| ihos_poly::index(ihos_poly::Family::Q, 3, ijk).expect("a Q3 node");
        for (d, _) in dofs
            .iter_mut()
            .zip(elements)
            .filter(|(_, (s, _))| *s == Shape::Hexahedron)
        {
            for k in 1..=2 {
                d.swap(at([1, 2, k]), at([2, 2, k]));
            }
        }
    }
    (dofs, ndofs)
}

/// The `FiniteElementSpace` header: collection, VDim, ordering (true = byVDIM).
fn space(lines: &mut Lines<'_>) -> Result<(String, Collection, usize, bool), ReadError> {
    lines.expect("FiniteElementSpace")?;
    let name = lines.header("FiniteElementCollection")?.to_owned();
    let coll = collection(&name).ok_or_else(|| {
        lines.err(format!(
            "unsupported FiniteElementCollection \"{name}\" (3D H1 or L2 expected)"
        ))
    })?;
    let vdim: usize = lines
        .header("VDim")?
        .parse()
        .ok()
        .filter(|v| (1..=64).contains(v))
        .ok_or_else(|| lines.err("bad VDim"))?;
    let by_vdim = match lines.header("Ordering")? {
        "0" => false,
        "1" => true,
        o => return Err(lines.err(format!("bad Ordering {o} (0 byNODES or 1 byVDIM)"))),
    };
    Ok((name, coll, vdim, by_vdim))
}

fn shape_of(geom: u32) -> Result<Shape, String> {
    match geom {
        4 => Ok(Shape::Tetrahedron),
        5 => Ok(Shape::Hexahedron),
        6 => Ok(Shape::Wedge),
        7 => Err("pyramids are not supported (ihos reads hexahedra, tetrahedra and prisms)".into()),
        g => Err(format!("geometry type {g} is not a 3D cell")),
    }
}

/// Value `c` of dof `dof` in a vector of `ndofs` dofs.
fn at(values: &[f64], ndofs: usize, vdim: usize, by_vdim: bool, dof: usize, c: usize) -> f64 {
    if by_vdim {
        values[dof * vdim + c]
    } else {
        values[c * ndofs + dof]
    }
}

/// The 1D nodes of an MFEM nodal basis, on `[0, 1]`, and their set's name (for L2 spaces,
/// whose nodes are tensor or simplex sets of them).
fn basis_points(basis: u32, order: u32) -> Option<(Vec<f64>, &'static str)> {
    match basis {
        0 => Some((gauss_legendre_01(order), "gauss-legendre")),
        1 => Some((gauss_lobatto_01(order), "gauss-lobatto")),
        CLOSED_UNIFORM => Some((uniform_01(order), "closed-uniform")),
        _ => None,
    }
}

/// The 1D nodes of an H1 space and the name of its node set ([`h1::node_positions`]):
/// Gauss–Lobatto (the default) or equispaced.
fn h1_points(coll: Collection) -> Option<(Vec<f64>, &'static str)> {
    match coll.basis {
        1 => Some((gauss_lobatto_01(coll.order), "mfem-h1")),
        CLOSED_UNIFORM => Some((uniform_01(coll.order), "mfem-h1-uniform")),
        _ => None,
    }
}

/// `n + 1` equispaced points on `[0, 1]`.
fn uniform_01(n: u32) -> Vec<f64> {
    (0..=n).map(|i| f64::from(i) / f64::from(n)).collect()
}

/// Reads MFEM contents; the names label errors.
///
/// # Errors
/// As [`read`].
pub fn read_str(
    mesh_name: &str,
    mesh: &str,
    gf_name: &str,
    gf: &str,
    component: usize,
    allow_non_affine: bool,
) -> Result<Dataset, ReadError> {
    let mut m = Lines::new(mesh_name, mesh, Some('#'));
    let head = m.next("the header")?;
    if !matches!(head, "MFEM mesh v1.0" | "MFEM mesh v1.1") {
        m.pos -= 1;
        return Err(m.err(format!("\"{head}\" is not an MFEM mesh v1.0 header")));
    }
    m.expect("dimension")?;
    if m.next("the dimension")? != "3" {
        m.pos -= 1;
        return Err(m.err("only 3D meshes are supported"));
    }
    m.expect("elements")?;
    let max = mesh.len() / 4;
    let ne = m.count("element count", max)?;
    let mut elements = Vec::with_capacity(ne);
    for e in 0..ne {
        let line = m.next("an element")?;
        let ints: Option<Vec<usize>> = line.split_whitespace().map(|t| t.parse().ok()).collect();
        let ints = ints
            .filter(|v| v.len() >= 2)
            .ok_or_else(|| m.err(format!("element {e}: bad line \"{line}\"")))?;
        let shape = shape_of(ints[1] as u32)
            .map_err(|msg| ReadError::new(mesh_name, Some(Location::Cell(e)), msg))?;
        if ints.len() != 2 + shape.vertices().len() {
            return Err(m.err(format!(
                "element {e}: {} vertices for a {shape:?}",
                ints.len() - 2
            )));
        }
        let vs = &ints[2..];
        if vs.iter().enumerate().any(|(i, a)| vs[..i].contains(a)) {
            return Err(m.err(format!(
                "element {e}: a vertex is repeated (degenerate element)"
            )));
        }
        elements.push((shape, ints[2..].to_vec()));
    }
    if m.peek() == Some("boundary") {
        m.pos += 1;
        let nb = m.count("boundary count", max)?;
        m.pos += nb; // boundary elements are not needed
    }
    m.expect("vertices")?;
    let nv = m.count("vertex count", max)?;
    if let Some((e, v)) = elements
        .iter()
        .enumerate()
        .find_map(|(e, (_, vs))| vs.iter().find(|&&v| v >= nv).map(|v| (e, *v)))
    {
        return Err(ReadError::new(
            mesh_name,
            Some(Location::Cell(e)),
            format!("vertex {v} outside 0..{nv}"),
        ));
    }
    // Each element's geometry nodes: their local positions (named for the fitter cache) and
    // world positions. Affine elements keep their affine map; the others become curved cells
    // of the nodes' order (or, when allowed, their best affine fit).
    let mut builder = CellBuilder::default();
    let mut geometry = Vec::with_capacity(ne);
    let mut place = |e: usize,
                     shape: Shape,
                     order: u32,
                     set: &'static str,
                     local: &dyn Fn() -> Vec<[f64; 3]>,
                     world: &[[f64; 3]]| {
        let g = builder
            .geometry(shape, order, set, local, world, allow_non_affine)
            .map_err(|p| ReadError::new(mesh_name, Some(Location::Cell(e)), p.to_string()))?;
        geometry.push(g);
        Ok::<_, ReadError>(())
    };
    if m.peek() == Some("nodes") {
        m.pos += 1;
        let (name, coll, vdim, by_vdim) = space(&mut m)?;
        if vdim != 3 {
            return Err(m.err(format!("nodes in {name}: VDim must be 3")));
        }
        let k = coll.order;
        if !ihos_poly::is_supported_degree(k) {
            return Err(m.err(format!("nodes in {name}: order {k} outside 1..=10")));
        }
        if coll.h1 && k == 1 {
            let v = m.numbers(3 * nv, "node coordinates")?;
            let pos = |d: usize| [0, 1, 2].map(|c| at(&v, nv, 3, by_vdim, d, c));
            for (e, (shape, vs)) in elements.iter().enumerate() {
                let world: Vec<[f64; 3]> = vs.iter().map(|&d| pos(d)).collect();
                place(
                    e,
                    *shape,
                    1,
                    "vertices",
                    &|| shape.vertices().to_vec(),
                    &world,
                )?;
            }
        } else {
            // Each element's node positions: H1 through MFEM's global dof numbering, L2 as
            // contiguous blocks in MFEM's element node order.
            let unsupported = || {
                m.err(format!(
                    "nodes in {name}: only Gauss–Lobatto (the default) and equispaced H1 bases and Gauss–Legendre, Gauss–Lobatto and equispaced L2 bases are supported"
                ))
            };
            let (pts, set) = if coll.h1 {
                h1_points(coll).ok_or_else(unsupported)?
            } else {
                basis_points(coll.basis, k).ok_or_else(unsupported)?
            };
            let local_nodes = |shape: Shape| match (coll.h1, shape) {
                (true, _) => h1::node_positions(shape, k, &pts),
                (false, Shape::Hexahedron) => tensor_nodes(&pts),
                (false, _) => mfem_simplex_nodes(shape, &pts),
            };
            let (dofs, ndofs) = if coll.h1 {
                h1_dofs(coll, &elements, nv)
            } else {
                let mut start = 0;
                let blocks: Vec<Vec<usize>> = elements
                    .iter()
                    .map(|(s, _)| {
                        let len = s.family().count(k);
                        start += len;
                        (start - len..start).collect()
                    })
                    .collect();
                (blocks, start)
            };
            let v = m.numbers(3 * ndofs, "node coordinates")?;
            for (e, (d, (shape, _))) in dofs.iter().zip(&elements).enumerate() {
                let world: Vec<[f64; 3]> = d
                    .iter()
                    .map(|&d| [0, 1, 2].map(|c| at(&v, ndofs, 3, by_vdim, d, c)))
                    .collect();
                place(e, *shape, k, set, &|| local_nodes(*shape), &world)?;
            }
        }
    } else {
        let sdim = m.count("space dimension", 3)?;
        if sdim != 3 {
            return Err(m.err("vertices must have 3 coordinates"));
        }
        let v = m.numbers(3 * nv, "vertex coordinates")?;
        for (e, (shape, vs)) in elements.iter().enumerate() {
            let world: Vec<[f64; 3]> = vs
                .iter()
                .map(|&d| [v[3 * d], v[3 * d + 1], v[3 * d + 2]])
                .collect();
            place(
                e,
                *shape,
                1,
                "vertices",
                &|| shape.vertices().to_vec(),
                &world,
            )?;
        }
    }
    // The grid function.
    let mut g = Lines::new(gf_name, gf, Some('#'));
    let (name, coll, vdim, by_vdim) = space(&mut g)?;
    if component >= vdim {
        return Err(g.err(format!(
            "component {component} requested of a {vdim}-component function"
        )));
    }
    let n = coll.order;
    if !ihos_poly::is_supported_degree(n) {
        return Err(g.err(format!("{name}: order {n} outside 1..=10")));
    }
    let mut cells = Vec::with_capacity(ne);
    let mut range = [f64::INFINITY, f64::NEG_INFINITY];
    let cell_err = |e: usize, msg: String| ReadError::new(gf_name, Some(Location::Cell(e)), msg);
    // Builds element e of (shape, degree) from its values at `nodes` (local, named `set`).
    let mut add = |e: usize,
                   (shape, degree): (Shape, u32),
                   map: &Geometry,
                   set: &'static str,
                   nodes: &dyn Fn() -> Vec<[f64; 3]>,
                   vals: Vec<f64>| {
        vals.iter()
            .for_each(|&x| range = [range[0].min(x), range[1].max(x)]);
        let cell = builder
            .nodal(shape, degree, map.clone(), set, nodes, &vals)
            .map_err(|p| cell_err(e, p.to_string()))?;
        cells.push(cell);
        Ok::<(), ReadError>(())
    };
    if coll.h1 && n == 1 {
        let v = g.numbers(nv * vdim, "values")?;
        for (e, ((shape, vs), map)) in elements.iter().zip(&geometry).enumerate() {
            let vals = vs
                .iter()
                .map(|&d| at(&v, nv, vdim, by_vdim, d, component))
                .collect();
            add(
                e,
                (*shape, 1),
                map,
                "vertices",
                &|| shape.vertices().to_vec(),
                vals,
            )?;
        }
    } else if coll.h1 {
        let (pts, set) = h1_points(coll).ok_or_else(|| {
            g.err(format!(
                "{name}: only the Gauss–Lobatto (the default) and equispaced H1 bases are supported"
            ))
        })?;
        let (dofs, ndofs) = h1_dofs(coll, &elements, nv);
        let v = g.numbers(ndofs * vdim, "values")?;
        for (e, ((shape, _), map)) in elements.iter().zip(&geometry).enumerate() {
            let vals = dofs[e]
                .iter()
                .map(|&d| at(&v, ndofs, vdim, by_vdim, d, component))
                .collect();
            add(
                e,
                (*shape, n),
                map,
                set,
                &|| h1::node_positions(*shape, n, &pts),
                vals,
            )?;
        }
    } else {
        let (pts, set) = basis_points(coll.basis, n).ok_or_else(|| {
            g.err(format!(
                "{name}: basis type {} is not a supported nodal basis",
                coll.basis
            ))
        })?;
        // Element e owns dofs [offset_e, offset_e + count) in MFEM's element order.
        let counts: Vec<usize> = elements.iter().map(|(s, _)| s.family().count(n)).collect();
        let ndofs: usize = counts.iter().sum();
        let v = g.numbers(ndofs * vdim, "values")?;
        let mut offset = 0;
        for (e, ((shape, _), map)) in elements.iter().zip(&geometry).enumerate() {
            let vals = (0..counts[e])
                .map(|d| at(&v, ndofs, vdim, by_vdim, offset + d, component))
                .collect();
            offset += counts[e];
            let nodes = || match shape {
                Shape::Hexahedron => tensor_nodes(&pts),
                _ => mfem_simplex_nodes(*shape, &pts),
            };
            add(e, (*shape, n), map, set, &nodes, vals)?;
        }
    }
    if g.peek().is_some() {
        return Err(g.err("more values than the space has dofs"));
    }
    Ok(Dataset {
        source: format!("{mesh_name} + {gf_name}"),
        field: gf_name.rsplit('/').next().unwrap_or(gf_name).to_owned(),
        cells,
        field_range: range,
        fit_residual: builder.max_residual,
        geometry_deviation: builder.max_deviation,
        about: Vec::new(),
    })
}
