//! PyFR's native files, read as PyFR 3.x writes them: a mesh (`.pyfrm`) and a solution
//! (`.pyfrs`), both HDF5, through the pure-Rust `hdf5-reader` (no libhdf5).
//!
//! What is read:
//! - the mesh's `/nodes` (compound records, `location` of 3 floats), and per element type
//!   `/eles/<type>` (records whose `nodes` field indexes `/nodes`, one entry per shape point),
//!   with the shape points' reference positions in its `pts` attribute; `hex`, `tet` and `pri`
//!   elements (PyFR's reference elements are ihos's local ones, [`crate`]);
//! - the solution's `/<prefix>/p<order>-<type>` arrays of shape (elements, variables, solution
//!   points), single or double precision, the solution points' reference positions in their
//!   `pts` attribute, rows in `/eles/<type>` order (or those of a `-idxs` dataset for a solution
//!   written for a region only); the order from `config`'s `[solver] order`, the variable names
//!   and the prefix from `stats`' `[data]`;
//! - `mesh-uuid` in both files, which must agree.
//!
//! Each element's polynomial is rebuilt exactly from its values at the solution points (a
//! Vandermonde solve per element type, factored once: any point set PyFR writes, since the
//! points come with the file). Geometry: elements whose shape points lie on an affine map get
//! it, the others (PyFR's curved elements) become curved cells of the shape points' order
//! ([`crate::curved`]). Quantities derived from the stored variables (velocity, pressure) are
//! computed at the solution points and fitted there ([`variables`]).
//!
//! Refused with one line naming the file and dataset: PyFR ≤ 2 layouts (`spt_*` meshes,
//! `soln_*` solutions: re-import the mesh and restart with PyFR 3), 2D meshes, pyramids,
//! orders outside 1..=10, point counts that do not match the order, a solution of another mesh,
//! non-finite values.

pub mod h5;
pub mod ini;
pub mod variables;

use std::path::{Path, PathBuf};

use crate::error::{Location, ReadError};
use crate::nodal::CellBuilder;
use crate::vtu::ReadOptions;
use crate::{Dataset, Shape};
use h5::H5;
use ini::Ini;

/// Reads the mesh `mesh` and the solution `soln`; `opts.field` names a stored or derived
/// quantity ([`variables::names`]; default the first stored variable, `rho` for the Euler and
/// Navier–Stokes systems), `opts.component` a component of `velocity`.
///
/// # Errors
/// A [`ReadError`] naming the file, the dataset and the element of the first problem.
pub fn read(mesh: &Path, soln: &Path, opts: &ReadOptions) -> Result<Dataset, ReadError> {
    // Opened, not loaded: only the datasets asked for are read from the files.
    read_files(&H5::open(mesh)?, &H5::open(soln)?, opts)
}

/// The `.pyfrm` beside the solution `soln` whose `mesh-uuid` is the solution's.
///
/// # Errors
/// An unreadable solution, or no mesh in its folder with its `mesh-uuid` (the message says how
/// to name the mesh).
pub fn find_mesh(soln: &Path) -> Result<PathBuf, ReadError> {
    let name = soln.display().to_string();
    let uuid = H5::open(soln)?.string("mesh-uuid")?;
    let dir = soln
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let mut meshes: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| ReadError::io(&dir.display().to_string(), &e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "pyfrm"))
        .collect();
    meshes.sort();
    for m in &meshes {
        let found = H5::open(m)
            .and_then(|h| h.string("mesh-uuid"))
            .is_ok_and(|u| u == uuid);
        if found {
            return Ok(m.clone());
        }
    }
    Err(ReadError::new(
        &name,
        None,
        format!(
            "no .pyfrm beside it has its mesh-uuid {uuid} ({} looked at): name the mesh, `MESH.pyfrm --soln {}`",
            meshes.len(),
            soln.file_name()
                .map_or(name.clone(), |f| f.to_string_lossy().into_owned())
        ),
    ))
}

/// The time of the solution `soln` (`stats`' `[solver-time-integrator] tcurr`), reading
/// nothing else of it.
///
/// # Errors
/// An unreadable file, no `stats`, a `tcurr` that is not a finite number.
pub fn time(soln: &Path) -> Result<f64, ReadError> {
    let h = H5::open(soln)?;
    let stats = Ini::parse(&h.string("stats")?);
    let t = stats.get("solver-time-integrator", "tcurr").unwrap_or("");
    t.parse::<f64>()
        .ok()
        .filter(|t| t.is_finite())
        .ok_or_else(|| ReadError::new(&h.name, None, format!("stats: tcurr \"{t}\" is not a time")))
}

/// PyFR's element type names and the shapes ihos gives them.
fn shape_of(etype: &str) -> Result<Shape, String> {
    match etype {
        "hex" => Ok(Shape::Hexahedron),
        "tet" => Ok(Shape::Tetrahedron),
        "pri" => Ok(Shape::Wedge),
        "pyr" => {
            Err("pyramids are not supported (ihos has hexahedra, tetrahedra and prisms)".into())
        }
        "quad" | "tri" => Err("a 2D mesh: ihos renders 3D meshes".into()),
        _ => Err(format!("unknown element type \"{etype}\"")),
    }
}

/// [`read`] on the files' bytes (`mesh_name` and `soln_name` for messages).
///
/// # Errors
/// As [`read`].
pub fn read_bytes(
    mesh_name: &str,
    mesh: &[u8],
    soln_name: &str,
    soln: &[u8],
    opts: &ReadOptions,
) -> Result<Dataset, ReadError> {
    let m = H5::from_bytes(mesh_name, mesh)?;
    let s = H5::from_bytes(soln_name, soln)?;
    read_files(&m, &s, opts)
}

/// The dataset of the open mesh `m` and solution `s`.
fn read_files(m: &H5, s: &H5, opts: &ReadOptions) -> Result<Dataset, ReadError> {
    let (mesh_name, soln_name) = (m.name.as_str(), s.name.as_str());
    let (mesh_groups, mesh_sets) = m.members("")?;
    if !mesh_groups.iter().any(|g| g == "eles") {
        let old = mesh_sets.iter().any(|d| d.starts_with("spt_"));
        return Err(ReadError::new(
            mesh_name,
            None,
            if old {
                "a PyFR ≤ 2 mesh (spt_* arrays): import it again with PyFR 3 (`pyfr import`)"
            } else {
                "no /eles group: not a PyFR 3 mesh"
            },
        ));
    }
    let (_, soln_sets) = s.members("")?;
    if soln_sets.iter().any(|d| d.starts_with("soln_")) {
        return Err(ReadError::new(
            soln_name,
            None,
            "a PyFR ≤ 2 solution (soln_* arrays): restart the run with PyFR 3, or export it to VTU",
        ));
    }
    let (mesh_uuid, soln_uuid) = (m.string("mesh-uuid")?, s.string("mesh-uuid")?);
    if mesh_uuid != soln_uuid {
        return Err(ReadError::new(
            soln_name,
            None,
            format!(
                "mesh-uuid {soln_uuid} is not {mesh_name}'s ({mesh_uuid}): a solution of another mesh"
            ),
        ));
    }
    let config = Ini::parse(&s.string("config")?);
    let stats = Ini::parse(&s.string("stats")?);
    let order_text = config.get("solver", "order").unwrap_or("");
    let order: u32 = order_text
        .parse()
        .ok()
        .filter(|&k| ihos_poly::is_supported_degree(k))
        .ok_or_else(|| {
            ReadError::new(
                soln_name,
                None,
                format!("config: [solver] order \"{order_text}\" outside 1..=10"),
            )
        })?;
    let prefix = stats.get("data", "prefix").unwrap_or("soln");
    let fields: Vec<String> = stats
        .get("data", "fields")
        .unwrap_or("")
        .split(',')
        .map(|f| f.trim().to_owned())
        .filter(|f| !f.is_empty())
        .collect();
    if fields.is_empty() {
        return Err(ReadError::new(soln_name, None, "stats: no [data] fields"));
    }
    let (quantity, field) = variables::choose(
        &fields,
        opts.field.as_deref(),
        opts.component,
        config.get("constants", "gamma"),
    )
    .map_err(|e| ReadError::new(soln_name, None, e))?;

    let nodes = node_locations(m)?;
    let (_, etypes) = m.members("eles")?;
    let mut builder = CellBuilder::default();
    let mut cells = Vec::new();
    let mut range = [f64::INFINITY, f64::NEG_INFINITY];
    let mut about = Vec::new();
    for etype in &etypes {
        let eles = format!("eles/{etype}");
        let shape =
            shape_of(etype).map_err(|e| ReadError::new(mesh_name, None, format!("{eles}: {e}")))?;
        let key = format!("{prefix}/p{order}-{etype}");
        if !s.has_dataset(&key) {
            about.push(format!(
                "{eles}: no solution in {key} (not written for this region)"
            ));
            continue;
        }
        let family = shape.family();
        let Elements {
            shape_points: spts,
            nodes: conn,
        } = element_nodes(m, &eles, shape, nodes.len())?;
        let geometry_order = shape
            .lagrange_degree(spts.len())
            .ok_or_else(|| {
                ReadError::new(
                    mesh_name,
                    None,
                    format!("{eles}: {} shape points fit no complete {shape:?} of order 1..=10 (serendipity shapes are not read)", spts.len()),
                )
            })?;
        let (values, dims) = s.floats(&key)?;
        let upts = points(s, &key)?;
        let nupts = family.count(order);
        let nvars = fields.len();
        if dims.len() != 3 || dims[1] != nvars || dims[2] != nupts || upts.len() != nupts {
            return Err(ReadError::new(
                soln_name,
                None,
                format!(
                    "{key}: shape {dims:?} with {} points in pts; order {order} with {nvars} variables needs (elements, {nvars}, {nupts})",
                    upts.len()
                ),
            ));
        }
        let rows = dims[0];
        let idxs_key = format!("{key}-idxs");
        let subset = s.has_dataset(&idxs_key);
        let idxs: Vec<usize> = if subset {
            s.indices(&idxs_key)?
        } else {
            (0..rows).collect()
        };
        let problem = if idxs.len() != rows {
            Some(format!(
                "{key}: {rows} rows for {} indices in {idxs_key}",
                idxs.len()
            ))
        } else if let Some(e) = idxs.iter().find(|&&e| e >= conn.len()) {
            Some(format!("{idxs_key}: element {e} outside 0..{}", conn.len()))
        } else if !subset && rows != conn.len() {
            Some(format!(
                "{key}: {rows} rows for the {} elements of {eles}",
                conn.len()
            ))
        } else {
            None
        };
        if let Some(problem) = problem {
            return Err(ReadError::new(soln_name, None, problem));
        }
        let point_set = config
            .get(&format!("solver-elements-{etype}"), "soln-pts")
            .unwrap_or("(not named)");
        about.push(format!(
            "{eles}: {rows} of {} elements, order {order}, solution points {point_set}, geometry order {geometry_order}",
            conn.len()
        ));
        let mut q = vec![0.0; nvars];
        let mut at_points = vec![0.0; nupts];
        for (row, &e) in idxs.iter().enumerate() {
            let at = |msg: String| {
                ReadError::new(
                    soln_name,
                    Some(Location::Cell(cells.len())),
                    format!("{key}, element {e}: {msg}"),
                )
            };
            let block = &values[row * nvars * nupts..(row + 1) * nvars * nupts];
            for (j, v) in at_points.iter_mut().enumerate() {
                for (i, qi) in q.iter_mut().enumerate() {
                    *qi = block[i * nupts + j];
                }
                *v = quantity.at(&q);
                if !v.is_finite() {
                    return Err(at(format!(
                        "{field} at solution point {j} is {v} (from {q:?})"
                    )));
                }
                range = [range[0].min(*v), range[1].max(*v)];
            }
            let world: Vec<[f64; 3]> = conn[e].iter().map(|&n| nodes[n]).collect();
            let geometry = builder
                .geometry(
                    shape,
                    geometry_order,
                    "pyfr-shape",
                    &|| spts.clone(),
                    &world,
                    opts.allow_non_affine,
                )
                .map_err(|p| {
                    ReadError::new(
                        mesh_name,
                        Some(Location::Cell(cells.len())),
                        format!("{eles}, element {e}: {p}"),
                    )
                })?;
            let cell = builder
                .nodal(
                    shape,
                    order,
                    geometry,
                    "pyfr-soln",
                    || upts.clone(),
                    &at_points,
                )
                .map_err(|p| at(p.to_string()))?;
            cells.push(cell);
        }
    }
    if cells.is_empty() {
        return Err(ReadError::new(
            soln_name,
            None,
            format!(
                "no {prefix}/p{order}-<type> arrays for the mesh's element types ({})",
                etypes.join(", ")
            ),
        ));
    }
    about.insert(
        0,
        format!(
            "PyFR: {}, system {}, order {order}, t = {}, fields {}",
            s.string("creator")
                .unwrap_or_else(|_| "unknown creator".into()),
            config.get("solver", "system").unwrap_or("?"),
            stats.get("solver-time-integrator", "tcurr").unwrap_or("?"),
            variables::names(&fields).join(", ")
        ),
    );
    Ok(Dataset {
        source: format!("{mesh_name} + {soln_name}"),
        field,
        cells,
        field_range: range,
        fit_residual: builder.max_residual,
        geometry_deviation: builder.max_deviation,
        about,
    })
}

/// The mesh's node positions (`/nodes`, field `location`).
fn node_locations(m: &H5) -> Result<Vec<[f64; 3]>, ReadError> {
    let records = m.records("nodes", &["location"])?;
    let (dim, flat) = records.float_arrays(0).ok_or_else(|| {
        ReadError::new(&m.name, None, "nodes: location is not an array of floats")
    })?;
    if dim != 3 {
        return Err(ReadError::new(
            &m.name,
            None,
            format!("nodes: {dim}D locations: ihos renders 3D meshes"),
        ));
    }
    if let Some(i) = flat.iter().position(|v| !v.is_finite()) {
        return Err(ReadError::new(
            &m.name,
            None,
            format!("nodes: node {} has a non-finite coordinate", i / 3),
        ));
    }
    Ok(flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
}

/// The reference positions of dataset `path`'s points (its `pts` attribute, n × 3).
fn points(h: &H5, path: &str) -> Result<Vec<[f64; 3]>, ReadError> {
    let flat = h.float_attribute(path, "pts")?;
    if flat.len() % 3 != 0 || flat.iter().any(|v| !v.is_finite()) {
        return Err(ReadError::new(
            &h.name,
            None,
            format!("{path}: pts is not a list of finite 3D points"),
        ));
    }
    Ok(flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
}

/// The elements of one type in the mesh.
struct Elements {
    /// The shape points' reference positions.
    shape_points: Vec<[f64; 3]>,
    /// Each element's node indices, one per shape point.
    nodes: Vec<Vec<usize>>,
}

/// Element type `eles`'s shape points and nodes.
fn element_nodes(
    m: &H5,
    eles: &str,
    shape: Shape,
    node_count: usize,
) -> Result<Elements, ReadError> {
    let spts = points(m, eles)?;
    if let Some(p) = spts.iter().find(|&&p| !shape.contains(p, 1e-9)) {
        return Err(ReadError::new(
            &m.name,
            None,
            format!("{eles}: shape point {p:?} lies outside the reference {shape:?}"),
        ));
    }
    let records = m.records(eles, &["nodes"])?;
    let (n, flat) = records.index_arrays(0).ok_or_else(|| {
        ReadError::new(
            &m.name,
            None,
            format!("{eles}: nodes is not an array of node indices"),
        )
    })?;
    if n != spts.len() {
        return Err(ReadError::new(
            &m.name,
            None,
            format!(
                "{eles}: {n} nodes per element, {} shape points in pts",
                spts.len()
            ),
        ));
    }
    if let Some(i) = flat.iter().position(|&v| v >= node_count) {
        return Err(ReadError::new(
            &m.name,
            Some(Location::Cell(i / n)),
            format!("{eles}: node {} outside 0..{node_count}", flat[i]),
        ));
    }
    Ok(Elements {
        shape_points: spts,
        nodes: flat.chunks_exact(n.max(1)).map(<[usize]>::to_vec).collect(),
    })
}
