//! Writing any [`Dataset`] as a VTK XML UnstructuredGrid of Lagrange cells, which ParaView and
//! VTK ≥ 9 open: file version 2.2, raw appended Float64 data with UInt64 headers, points in
//! VTK's order ([`super::order`]), one set of points per cell (discontinuous, like DG output),
//! `HigherOrderDegrees` cell data for per-cell degrees.

use std::path::Path;

use super::order::vtk_order;
use crate::error::ReadError;
use crate::{Dataset, Shape};

fn vtk_type(shape: Shape) -> u8 {
    match shape {
        Shape::Hexahedron => 72,
        Shape::Tetrahedron => 71,
        Shape::Wedge => 73,
    }
}

/// The `.vtu` bytes of `ds`.
pub fn to_bytes(ds: &Dataset) -> Vec<u8> {
    let mut points = Vec::new();
    let mut values = Vec::new();
    let mut offsets = Vec::with_capacity(ds.cells.len());
    let mut types = Vec::with_capacity(ds.cells.len());
    let mut degrees = Vec::with_capacity(3 * ds.cells.len());
    for c in &ds.cells {
        // A curved cell is written at its geometry's order where that is higher.
        let n = c.poly.degree().max(c.geometry_order());
        for ijk in vtk_order(c.shape, n) {
            let local = ijk.map(|e| 2.0 * f64::from(e) / f64::from(n) - 1.0);
            points.extend(c.world(local));
            values.push(c.poly.value(local));
        }
        offsets.push((values.len()) as i64);
        types.push(vtk_type(c.shape));
        degrees.extend([f64::from(n); 3]);
    }
    let npoints = values.len();
    let connectivity: Vec<i64> = (0..npoints as i64).collect();
    let mut blob = Vec::new();
    let mut arrays = Vec::new();
    let mut append = |name: &str, ty: &str, comps: usize, bytes: Vec<u8>| {
        arrays.push((name.to_owned(), ty.to_owned(), comps, blob.len()));
        blob.extend((bytes.len() as u64).to_le_bytes());
        blob.extend(bytes);
    };
    let f64s = |v: &[f64]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
    let i64s = |v: &[i64]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
    append(&ds.field, "Float64", 1, f64s(&values));
    append("Points", "Float64", 3, f64s(&points));
    append("connectivity", "Int64", 1, i64s(&connectivity));
    append("offsets", "Int64", 1, i64s(&offsets));
    append("types", "UInt8", 1, types);
    append("HigherOrderDegrees", "Float64", 3, f64s(&degrees));
    let tag = |i: usize| {
        let (name, ty, comps, off) = &arrays[i];
        let name = xml_escape(name);
        format!(
            "<DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"appended\" offset=\"{off}\"/>"
        )
    };
    let header = format!(
        "<?xml version=\"1.0\"?>\n\
         <!-- written by ihos from {} -->\n\
         <VTKFile type=\"UnstructuredGrid\" version=\"2.2\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n\
         <UnstructuredGrid>\n\
         <Piece NumberOfPoints=\"{npoints}\" NumberOfCells=\"{}\">\n\
         <PointData Scalars=\"{}\">\n{}\n</PointData>\n\
         <CellData HigherOrderDegrees=\"HigherOrderDegrees\">\n{}\n</CellData>\n\
         <Points>\n{}\n</Points>\n\
         <Cells>\n{}\n{}\n{}\n</Cells>\n\
         </Piece>\n\
         </UnstructuredGrid>\n\
         <AppendedData encoding=\"raw\">\n_",
        xml_escape(&ds.source).replace("--", "- -"),
        ds.cells.len(),
        xml_escape(&ds.field),
        tag(0),
        tag(5),
        tag(1),
        tag(2),
        tag(3),
        tag(4),
    );
    let mut out = header.into_bytes();
    out.extend(blob);
    out.extend(b"\n</AppendedData>\n</VTKFile>\n");
    out
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Writes `ds` to `path` as `.vtu`.
///
/// # Errors
/// When the file cannot be written.
pub fn write(path: &Path, ds: &Dataset) -> Result<(), ReadError> {
    std::fs::write(path, to_bytes(ds)).map_err(|e| {
        ReadError::new(
            &path.display().to_string(),
            None,
            format!("cannot write: {e}"),
        )
    })
}
