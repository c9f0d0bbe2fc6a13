//! Datasets from arrays already in memory (the Python package's `ihos.from_arrays`): blocks
//! of cells of one shape, each cell given by its Lagrange nodes' world points and the field's
//! values at them — the layout of a discontinuous (DG, spectral/hp, FR) solution, one set of
//! nodes per cell.
//!
//! Each cell is built as a VTU Lagrange cell is ([`CellBuilder::vtk_lagrange`]): the shape's
//! vertices first, in VTK's order; for an affine cell the other nodes in any order (each is
//! matched by position to its point of the equispaced lattice), for a curved cell in VTK's
//! Lagrange order ([`crate::vtu::order::vtk_order`]).

use crate::nodal::{CellBuilder, CellProblem};
use crate::{Dataset, Location, ReadError, Shape};

/// Cells of one shape, all of the same number of nodes.
#[derive(Clone, Copy, Debug)]
pub struct LagrangeBlock<'a> {
    /// The cells' shape.
    pub shape: Shape,
    /// Nodes per cell: the node count of one degree 1..=10 of the shape.
    pub nodes: usize,
    /// World points of the nodes, cell after cell (`cells × nodes`).
    pub points: &'a [[f64; 3]],
    /// The field's value at each point.
    pub values: &'a [f64],
}

/// The dataset of `blocks`, its cells numbered block after block; `source` and `field` name
/// it (and `source` the errors). With `allow_non_affine`, curved cells become their affine
/// fits, as in the readers.
///
/// # Errors
/// One line naming the block or cell: a node count of no degree, points and values of other
/// lengths, a non-finite point or value, or a cell that cannot be built (degenerate, nodes
/// off the lattice, a curved map that inverts).
pub fn from_lagrange(
    source: &str,
    field: &str,
    blocks: &[LagrangeBlock<'_>],
    allow_non_affine: bool,
) -> Result<Dataset, ReadError> {
    let mut builder = CellBuilder::default();
    let mut cells = Vec::new();
    let mut range = [f64::INFINITY, f64::NEG_INFINITY];
    for (b, block) in blocks.iter().enumerate() {
        let fail = |m: String| ReadError::new(source, None, format!("block {b}: {m}"));
        let shape = block.shape;
        let degree = shape.lagrange_degree(block.nodes).ok_or_else(|| {
            fail(format!(
                "{} nodes per cell fit no degree 1..={} of a Lagrange {shape:?}",
                block.nodes,
                ihos_poly::MAX_DEGREE
            ))
        })?;
        if block.points.len() != block.values.len() || block.points.len() % block.nodes != 0 {
            return Err(fail(format!(
                "{} points and {} values: expected as many of each, {} per cell",
                block.points.len(),
                block.values.len(),
                block.nodes
            )));
        }
        let chunks = block.points.chunks_exact(block.nodes);
        for (points, values) in chunks.zip(block.values.chunks_exact(block.nodes)) {
            let at = cells.len();
            let cell_fail = |m: String| ReadError::new(source, Some(Location::Cell(at)), m);
            if let Some(k) = points.iter().position(|p| p.iter().any(|x| !x.is_finite())) {
                return Err(cell_fail(format!(
                    "node {k} at {:?}: not finite",
                    points[k]
                )));
            }
            if let Some(k) = values.iter().position(|v| !v.is_finite()) {
                return Err(cell_fail(format!(
                    "value {} at node {k}: not finite",
                    values[k]
                )));
            }
            for &v in values {
                range = [range[0].min(v), range[1].max(v)];
            }
            let cell = builder
                .vtk_lagrange(shape, degree, points, values, allow_non_affine)
                .map_err(|p: CellProblem| cell_fail(p.to_string()))?;
            cells.push(cell);
        }
    }
    if cells.is_empty() {
        return Err(ReadError::new(source, None, "no cells"));
    }
    Ok(Dataset {
        source: source.to_owned(),
        field: field.to_owned(),
        cells,
        field_range: range,
        fit_residual: builder.max_residual,
        geometry_deviation: builder.max_deviation,
        about: Vec::new(),
    })
}
