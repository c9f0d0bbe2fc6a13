//! VTK XML UnstructuredGrid (`.vtu`) reader for Lagrange and linear hexahedra, tetrahedra and
//! wedges.
//!
//! Supported: ascii, inline base64 binary, raw or base64 appended data; zlib compression;
//! UInt32 and UInt64 headers; every integer and float type; little- and big-endian files;
//! several pieces; `HigherOrderDegrees` cell data for per-cell degrees (otherwise the degree
//! follows from the point count). Lagrange nodes of affine cells are matched to the
//! equispaced lattice by position, so files of VTK ≥ 9 (version ≥ 2.1) and older files, whose
//! hexahedra order two vertical edges differently, read alike. Cells whose nodes are not
//! affine are curved cells ([`crate::curved`]): their nodes are placed by VTK's point order
//! ([`order`]), so curved hexahedra need files of version ≥ 2.1. Cell types: Lagrange
//! hexahedron (72), tetrahedron (71), wedge (73); linear hexahedron (12), tetrahedron (10),
//! wedge (13) as degree 1.

mod data;
pub mod order;
mod write;

pub use write::{to_bytes, write};
pub mod xml;

use std::path::{Path, PathBuf};

use crate::error::{Location, ReadError};
use crate::nodal::{CellBuilder, CellProblem};
use crate::{Dataset, Shape};

/// How a vector field becomes the scalar ihos renders.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Component {
    /// A scalar array (or the first component of a vector one).
    #[default]
    Scalar,
    /// Component `i` of a vector array.
    Index(usize),
    /// The Euclidean norm of a vector array (not a polynomial of the nodal values' degree in
    /// general; fitted at the nodes like any field).
    Magnitude,
}

/// Options for reading.
#[derive(Clone, Debug, Default)]
pub struct ReadOptions {
    /// The point-data array to read; `None` takes the first one with one component.
    pub field: Option<String>,
    /// Which component of a vector array.
    pub component: Component,
    /// Read cells whose geometry is not affine within [`crate::nodal::AFFINE_TOLERANCE`] with
    /// the least-squares affine fit of their nodes instead of as curved cells, and report the
    /// largest deviation ([`Dataset::geometry_deviation`]).
    pub allow_non_affine: bool,
}

/// Reads a `.vtu` file, or a `.pvtu` (all its pieces) or `.pvd` (its first time step) that
/// points to `.vtu` or `.pvtu` files.
///
/// # Errors
/// A [`ReadError`] naming the file and the byte offset or cell index of the first problem.
pub fn read(path: &Path, opts: &ReadOptions) -> Result<Dataset, ReadError> {
    match path.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "pvd" => read_step(path, 0, opts),
        "pvtu" => {
            let (name, bytes) = load(path)?;
            read_pieces(&name, &pieces(path, &bytes)?, false, opts)
        }
        _ => read_bytes_of(path, opts),
    }
}

/// One time step of a `.pvd` collection.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// Its `timestep` (the step's index where the file gives none).
    pub time: f64,
    /// Its parts' files (`.vtu` or `.pvtu`), in the collection's order.
    pub files: Vec<PathBuf>,
}

/// The time steps of the `.pvd` collection `path`: its `<DataSet>` entries grouped by
/// `timestep` (the parts of one step together), in the file's order.
///
/// # Errors
/// An unreadable or malformed collection, an entry without `file=` or naming another `.pvd`,
/// a `timestep` that is not a finite number, a collection that lists nothing.
pub fn collection(path: &Path) -> Result<Vec<Step>, ReadError> {
    let (_, bytes) = load(path)?;
    collection_bytes(path, &bytes)
}

/// The files a `.pvtu` file `path` with contents `bytes` lists as its pieces (`<Piece
/// Source=…>`), relative to its folder.
///
/// # Errors
/// Malformed XML, no `<PUnstructuredGrid>`, a piece without `Source=`.
pub fn pieces(path: &Path, bytes: &[u8]) -> Result<Vec<PathBuf>, ReadError> {
    let name = path.display().to_string();
    let listed = listed(path, &name, bytes, "PUnstructuredGrid", "Piece", "Source")?;
    Ok(listed.into_iter().map(|(_, f)| f).collect())
}

/// [`collection`] of a `.pvd` file's contents `bytes` (`path` names it and its folder).
///
/// # Errors
/// As [`collection`], but for reading the file.
pub fn collection_bytes(path: &Path, bytes: &[u8]) -> Result<Vec<Step>, ReadError> {
    let name = path.display().to_string();
    let mut steps: Vec<Step> = Vec::new();
    for (i, (time, file)) in listed(path, &name, bytes, "Collection", "DataSet", "file")?
        .into_iter()
        .enumerate()
    {
        if file.extension().is_some_and(|e| e == "pvd") {
            return Err(ReadError::new(
                &name,
                None,
                format!("entry {i} names another collection ({})", file.display()),
            ));
        }
        let time = match time {
            Some(t) => t
                .parse::<f64>()
                .ok()
                .filter(|t| t.is_finite())
                .ok_or_else(|| {
                    ReadError::new(
                        &name,
                        None,
                        format!("entry {i}: timestep \"{t}\" is not a number"),
                    )
                })?,
            None => steps.len() as f64,
        };
        match steps.last_mut() {
            Some(last) if last.time == time => last.files.push(file),
            _ => steps.push(Step {
                time,
                files: vec![file],
            }),
        }
    }
    if steps.is_empty() {
        return Err(ReadError::new(&name, None, "lists no <DataSet>"));
    }
    Ok(steps)
}

/// Step `index` of the `.pvd` collection `path` ([`collection`]), all its parts in one dataset.
///
/// # Errors
/// As [`collection`]; an index past the last step; the parts' own errors.
pub fn read_step(path: &Path, index: usize, opts: &ReadOptions) -> Result<Dataset, ReadError> {
    let steps = collection(path)?;
    let name = path.display().to_string();
    let step = steps.get(index).ok_or_else(|| {
        ReadError::new(
            &name,
            None,
            format!("no step {index} (it has {})", steps.len()),
        )
    })?;
    read_pieces(&name, &step.files, true, opts)
}

/// The `(timestep, file)` of each `<tag>` in `<container>` of the XML `bytes` (file `path`,
/// `name` in messages), files relative to its folder.
fn listed(
    path: &Path,
    name: &str,
    bytes: &[u8],
    container: &str,
    tag: &str,
    attr: &str,
) -> Result<Vec<(Option<String>, PathBuf)>, ReadError> {
    let doc = xml::parse(bytes)
        .map_err(|e| ReadError::new(name, Some(Location::Byte(e.offset)), e.message))?;
    let list = doc.root.child(container).ok_or_else(|| {
        ReadError::new(
            name,
            Some(Location::Byte(doc.root.offset)),
            format!("no <{container}>"),
        )
    })?;
    let dir = path.parent().unwrap_or(Path::new("."));
    list.children_named(tag)
        .map(|el| {
            let file = el.attr(attr).map(|f| dir.join(f)).ok_or_else(|| {
                ReadError::new(
                    name,
                    Some(Location::Byte(el.offset)),
                    format!("<{tag}> without {attr}="),
                )
            })?;
            Ok((el.attr("timestep").map(str::to_owned), file))
        })
        .collect()
}

/// The pieces `files` (`.vtu`, or with `pvtu` also `.pvtu`: a collection's steps) as one
/// dataset named `name`.
fn read_pieces(
    name: &str,
    files: &[PathBuf],
    pvtu: bool,
    opts: &ReadOptions,
) -> Result<Dataset, ReadError> {
    let mut merged: Option<Dataset> = None;
    for file in files {
        let part = if pvtu && file.extension().is_some_and(|e| e == "pvtu") {
            read(file, opts)?
        } else {
            read_bytes_of(file, opts)?
        };
        match &mut merged {
            None => merged = Some(part),
            Some(m) => {
                m.cells.extend(part.cells);
                m.field_range = [
                    m.field_range[0].min(part.field_range[0]),
                    m.field_range[1].max(part.field_range[1]),
                ];
                m.fit_residual = m.fit_residual.max(part.fit_residual);
                m.geometry_deviation = m.geometry_deviation.max(part.geometry_deviation);
            }
        }
    }
    let mut ds = merged.ok_or_else(|| ReadError::new(name, None, "lists no pieces"))?;
    ds.source = name.to_owned();
    Ok(ds)
}

/// The file's name (for errors) and contents.
fn load(path: &Path) -> Result<(String, Vec<u8>), ReadError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| ReadError::io(&name, &e))?;
    Ok((name, bytes))
}

fn read_bytes_of(path: &Path, opts: &ReadOptions) -> Result<Dataset, ReadError> {
    let (name, bytes) = load(path)?;
    read_bytes(&name, &bytes, opts)
}

/// The VTK cell type's shape, and its fixed degree for linear types.
fn cell_type(t: u8) -> Option<(Shape, Option<u32>)> {
    Some(match t {
        72 => (Shape::Hexahedron, None),
        71 => (Shape::Tetrahedron, None),
        73 => (Shape::Wedge, None),
        12 => (Shape::Hexahedron, Some(1)),
        10 => (Shape::Tetrahedron, Some(1)),
        13 => (Shape::Wedge, Some(1)),
        _ => return None,
    })
}

fn type_name(t: u8) -> &'static str {
    match t {
        14 => " (pyramid)",
        74 => " (Lagrange pyramid)",
        68..=70 => " (Lagrange curve, triangle or quadrilateral: not a volume cell)",
        24 | 25 | 26 | 29 | 32 | 33 => " (quadratic cell: write Lagrange cells instead)",
        77..=81 => " (Bézier cell)",
        _ => "",
    }
}

/// The child `<DataArray Name="n">` of `parent`.
fn find_array<'a>(parent: &'a xml::Element, n: &str) -> Option<&'a xml::Element> {
    parent
        .children_named("DataArray")
        .find(|a| a.attr("Name") == Some(n))
}

/// Reads `.vtu` contents; `name` names the source in errors.
///
/// # Errors
/// As [`read`].
pub fn read_bytes(name: &str, bytes: &[u8], opts: &ReadOptions) -> Result<Dataset, ReadError> {
    let fail = |at: usize, m: String| ReadError::new(name, Some(Location::Byte(at)), m);
    let doc = xml::parse(bytes).map_err(|e| fail(e.offset, e.message))?;
    let root = &doc.root;
    if root.name != "VTKFile" {
        return Err(fail(
            root.offset,
            format!("root element is <{}>, not <VTKFile>", root.name),
        ));
    }
    match root.attr("type") {
        Some("UnstructuredGrid") => {}
        other => {
            return Err(fail(
                root.offset,
                format!(
                    "VTKFile type \"{}\" is not UnstructuredGrid",
                    other.unwrap_or("")
                ),
            ));
        }
    }
    let enc = data::Encoding {
        bytes,
        header64: match root.attr("header_type").unwrap_or("UInt32") {
            "UInt32" => false,
            "UInt64" => true,
            other => {
                return Err(fail(
                    root.offset,
                    format!("unknown header_type \"{other}\""),
                ));
            }
        },
        zlib: match root.attr("compressor") {
            None | Some("") => false,
            Some("vtkZLibDataCompressor") => true,
            Some(other) => {
                return Err(fail(
                    root.offset,
                    format!("unsupported compressor \"{other}\" (only vtkZLibDataCompressor)"),
                ));
            }
        },
        big_endian: root.attr("byte_order") == Some("BigEndian"),
        appended: doc.appended.as_ref().map(|(e, s, t)| (e.as_str(), *s, *t)),
    };
    let grid = root
        .child("UnstructuredGrid")
        .ok_or_else(|| fail(root.offset, "no <UnstructuredGrid>".into()))?;
    let mut builder = CellBuilder::default();
    let mut cells = Vec::new();
    let mut range = [f64::INFINITY, f64::NEG_INFINITY];
    let mut field_name = None;
    let mut non_affine: Option<(usize, usize, f64)> = None; // (first cell, count, worst)
    let version = root.attr("version").unwrap_or("0.1").to_owned();
    let legacy_hex_order = {
        let mut v = version.split('.').map(|x| x.parse::<u32>().unwrap_or(0));
        (v.next().unwrap_or(0), v.next().unwrap_or(0)) < (2, 1)
    };
    for piece in grid.children_named("Piece") {
        let count = |key: &str| -> Result<usize, ReadError> {
            piece
                .attr(key)
                .and_then(|v| v.trim().parse::<usize>().ok())
                .filter(|&n| n <= bytes.len())
                .ok_or_else(|| fail(piece.offset, format!("missing or impossible {key}")))
        };
        let (npoints, ncells) = (count("NumberOfPoints")?, count("NumberOfCells")?);
        let array =
            |el: &xml::Element, n: usize| data::read(&enc, el, n).map_err(|(at, m)| fail(at, m));
        let points_el = piece
            .child("Points")
            .and_then(|p| p.child("DataArray"))
            .ok_or_else(|| fail(piece.offset, "no <Points> DataArray".into()))?;
        if data::components(points_el).map_err(|(a, m)| fail(a, m))? != 3 {
            return Err(fail(
                points_el.offset,
                "Points must have 3 components".into(),
            ));
        }
        let coords = array(points_el, 3 * npoints)?;
        if let Some(i) = coords.iter().position(|c| !c.is_finite()) {
            return Err(fail(
                points_el.offset,
                format!("point {} has a non-finite coordinate", i / 3),
            ));
        }
        let cells_el = piece
            .child("Cells")
            .ok_or_else(|| fail(piece.offset, "no <Cells>".into()))?;
        let missing = |parent: &xml::Element, n: &str| {
            fail(
                parent.offset,
                format!("no DataArray \"{n}\" in <{}>", parent.name),
            )
        };
        let offsets = array(
            find_array(cells_el, "offsets").ok_or_else(|| missing(cells_el, "offsets"))?,
            ncells,
        )?;
        let types = array(
            find_array(cells_el, "types").ok_or_else(|| missing(cells_el, "types"))?,
            ncells,
        )?;
        let conn_len = offsets.last().copied().unwrap_or(0.0);
        if !(0.0..=bytes.len() as f64).contains(&conn_len) || conn_len.fract() != 0.0 {
            return Err(fail(
                cells_el.offset,
                format!("last cell offset {conn_len} is impossible"),
            ));
        }
        let conn = array(
            find_array(cells_el, "connectivity")
                .ok_or_else(|| missing(cells_el, "connectivity"))?,
            conn_len as usize,
        )?;
        // The field.
        let pd = piece
            .child("PointData")
            .ok_or_else(|| fail(piece.offset, "no <PointData>: the file has no field".into()))?;
        let field_el = match &opts.field {
            Some(f) => find_array(pd, f).ok_or_else(|| missing(pd, f))?,
            None => pd
                .children_named("DataArray")
                .find(|a| data::components(a) == Ok(1))
                .or_else(|| pd.child("DataArray"))
                .ok_or_else(|| fail(pd.offset, "no point-data arrays".into()))?,
        };
        let ncomp = data::components(field_el).map_err(|(a, m)| fail(a, m))?;
        let raw = array(
            field_el,
            npoints
                .checked_mul(ncomp)
                .ok_or_else(|| fail(field_el.offset, "array too large".into()))?,
        )?;
        let values: Vec<f64> = match opts.component {
            Component::Scalar => raw.iter().step_by(ncomp).copied().collect(),
            Component::Index(i) if i < ncomp => {
                raw.iter().skip(i).step_by(ncomp).copied().collect()
            }
            Component::Index(i) => {
                return Err(fail(
                    field_el.offset,
                    format!("component {i} requested of a {ncomp}-component array"),
                ));
            }
            Component::Magnitude => raw
                .chunks_exact(ncomp)
                .map(|c| c.iter().map(|x| x * x).sum::<f64>().sqrt())
                .collect(),
        };
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(fail(
                field_el.offset,
                format!("value at point {i} is not finite ({})", values[i]),
            ));
        }
        field_name.get_or_insert_with(|| field_el.attr("Name").unwrap_or("").to_owned());
        // Per-cell degrees.
        let hod = match piece
            .child("CellData")
            .and_then(|cd| cd.attr("HigherOrderDegrees").map(|n| (cd, n)))
        {
            Some((cd, n)) => Some(array(
                find_array(cd, n).ok_or_else(|| missing(cd, n))?,
                3 * ncells,
            )?),
            None => None,
        };
        let base = cells.len();
        let mut start = 0usize;
        for c in 0..ncells {
            let cell_fail = |m: String| ReadError::new(name, Some(Location::Cell(base + c)), m);
            let end = offsets[c];
            if end.fract() != 0.0 || end < start as f64 || end > conn.len() as f64 {
                return Err(cell_fail(format!(
                    "offset {end} is not after {start} and within the connectivity ({})",
                    conn.len()
                )));
            }
            let end = end as usize;
            let t = types[c];
            let (shape, fixed) = (t.fract() == 0.0 && (0.0..256.0).contains(&t))
                .then(|| cell_type(t as u8))
                .flatten()
                .ok_or_else(|| cell_fail(format!("VTK cell type {t}{} is not supported; ihos reads hexahedra, tetrahedra and wedges", type_name(t as u8))))?;
            let npts = end - start;
            let degree = match (fixed, &hod) {
                (Some(d), _) => d,
                (None, Some(h)) => {
                    let d = &h[3 * c..3 * c + 3];
                    if d.iter().any(|&x| x != d[0]) {
                        return Err(cell_fail(format!(
                            "anisotropic degrees {d:?} are not supported"
                        )));
                    }
                    if d[0] < 1.0 || d[0] > f64::from(ihos_poly::MAX_DEGREE) || d[0].fract() != 0.0
                    {
                        return Err(cell_fail(format!("degree {} outside 1..=10", d[0])));
                    }
                    d[0] as u32
                }
                (None, None) => shape.lagrange_degree(npts).ok_or_else(|| {
                    cell_fail(format!(
                        "{npts} points fit no degree 1..=10 of a Lagrange {shape:?}"
                    ))
                })?,
            };
            if shape.family().count(degree) != npts {
                return Err(cell_fail(format!(
                    "{npts} points, but a degree-{degree} {shape:?} has {}",
                    shape.family().count(degree)
                )));
            }
            let mut pts = Vec::with_capacity(npts);
            let mut vals = Vec::with_capacity(npts);
            for &id in &conn[start..end] {
                if id < 0.0 || id >= npoints as f64 || id.fract() != 0.0 {
                    return Err(cell_fail(format!("point index {id} outside 0..{npoints}")));
                }
                let id = id as usize;
                pts.push([coords[3 * id], coords[3 * id + 1], coords[3 * id + 2]]);
                vals.push(values[id]);
                range = [range[0].min(values[id]), range[1].max(values[id])];
            }
            // Hexahedra of files before 2.1 order two vertical edges otherwise, which position
            // matching absorbs for affine cells but not for curved ones: no curved cells there.
            let built = if legacy_hex_order && shape == Shape::Hexahedron && degree > 1 {
                builder.lagrange(shape, degree, &pts, &vals, opts.allow_non_affine)
            } else {
                builder.vtk_lagrange(shape, degree, &pts, &vals, opts.allow_non_affine)
            };
            match built {
                Ok(cell) => cells.push(cell),
                Err(CellProblem::NotAffine(dev)) => {
                    let e = non_affine.get_or_insert((base + c, 0, 0.0));
                    e.1 += 1;
                    e.2 = e.2.max(dev);
                }
                Err(CellProblem::Invalid(m)) => return Err(cell_fail(m)),
            }
            start = end;
        }
    }
    if let Some((first, count, worst)) = non_affine {
        return Err(ReadError::new(
            name,
            Some(Location::Cell(first)),
            format!(
                "curved Lagrange hexahedra in a file of version {version} (before 2.1, whose hexahedra order their vertical edges otherwise): {count} such cell(s), nodes up to {worst:.2e} of the cell size off their affine map; write the file with VTK ≥ 9"
            ),
        ));
    }
    if cells.is_empty() {
        return Err(ReadError::new(name, None, "no cells"));
    }
    Ok(Dataset {
        source: name.to_owned(),
        field: field_name.unwrap_or_default(),
        cells,
        field_range: range,
        fit_residual: builder.max_residual,
        geometry_deviation: builder.max_deviation,
        about: Vec::new(),
    })
}
