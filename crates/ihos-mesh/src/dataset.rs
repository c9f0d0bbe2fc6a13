//! [`Cell`] and [`Dataset`]: what every reader produces.

use ihos_poly::Poly;

use crate::{Affine, Shape};

/// One cell: its shape, its affine geometry, and its polynomial in local coordinates.
#[derive(Clone, Debug)]
pub struct Cell {
    /// The shape (its reference element in local coordinates, see the crate docs).
    pub shape: Shape,
    /// Local → world.
    pub to_world: Affine,
    /// World → local (the inverse of `to_world`).
    pub to_local: Affine,
    /// The field in local coordinates, of the shape's family.
    pub poly: Poly,
}

impl Cell {
    /// A cell from its shape, geometry and polynomial; `None` when the map is singular (a
    /// degenerate cell) or the polynomial's family does not match the shape.
    pub fn new(shape: Shape, to_world: Affine, poly: Poly) -> Option<Self> {
        if poly.family() != shape.family() {
            return None;
        }
        let to_local = to_world.inverse()?;
        Some(Self {
            shape,
            to_world,
            to_local,
            poly,
        })
    }

    /// The field's value at a world point (the polynomial's, also outside the cell).
    pub fn value_at(&self, world: [f64; 3]) -> f64 {
        self.poly.value(self.to_local.apply(world))
    }

    /// Whether the world point lies in the cell, within `tol` in local coordinates.
    pub fn contains(&self, world: [f64; 3], tol: f64) -> bool {
        self.shape.contains(self.to_local.apply(world), tol)
    }

    /// The world-space gradient `Aᵀ·g` of the field, from its local gradient `g` (for
    /// `local = A·world + b`).
    #[inline]
    pub fn world_gradient(&self, g: [f64; 3]) -> [f64; 3] {
        let a = &self.to_local.a;
        [0, 1, 2].map(|j| (0..3).map(|i| a[i][j] * g[i]).sum())
    }

    /// The corner vertices in world coordinates (VTK order).
    pub fn world_vertices(&self) -> impl Iterator<Item = [f64; 3]> + '_ {
        self.shape
            .vertices()
            .iter()
            .map(|&v| self.to_world.apply(v))
    }
}

/// A field on a mesh of polynomial cells (mixed shapes and degrees allowed).
#[derive(Clone, Debug)]
pub struct Dataset {
    /// Where it came from (a path or a built-in name).
    pub source: String,
    /// The field's name.
    pub field: String,
    /// The cells.
    pub cells: Vec<Cell>,
    /// The range of the field's nodal values as the file gives them.
    pub field_range: [f64; 2],
    /// The largest interpolation residual of the nodal fits, relative to each cell's values.
    pub fit_residual: f64,
    /// The largest distance of a node from its cell's affine map, relative to the cell size
    /// (zero for exactly affine cells; non-zero only when non-affine cells were accepted).
    pub geometry_deviation: f64,
}

impl Dataset {
    /// The world-space bounding box `[min, max]` of all cells.
    pub fn bounds(&self) -> [[f64; 3]; 2] {
        let mut b = [[f64::INFINITY; 3], [f64::NEG_INFINITY; 3]];
        for v in self.cells.iter().flat_map(Cell::world_vertices) {
            for a in 0..3 {
                b[0][a] = b[0][a].min(v[a]);
                b[1][a] = b[1][a].max(v[a]);
            }
        }
        b
    }

    /// The length of the bounding box's diagonal: the scale of depth errors and tolerances.
    pub fn diameter(&self) -> f64 {
        let [lo, hi] = self.bounds();
        crate::affine::dist(lo, hi)
    }

    /// Each cell's rigorous value range over the cell itself ([`ihos_poly::element_range`]:
    /// Bernstein form on the box, the tetrahedron or the prism).
    pub fn cell_ranges(&self) -> Vec<[f64; 2]> {
        self.cells
            .iter()
            .map(|c| ihos_poly::element_range(&c.poly))
            .collect()
    }

    /// The interval tree over [`Dataset::cell_ranges`]: `tree.query(iso)` lists the cells an
    /// isosurface can cross.
    pub fn range_tree(&self) -> crate::IntervalTree {
        crate::IntervalTree::new(&self.cell_ranges())
    }

    /// The index of the first cell containing the world point (`tol` in local coordinates).
    pub fn locate(&self, world: [f64; 3], tol: f64) -> Option<usize> {
        self.cells.iter().position(|c| c.contains(world, tol))
    }
}
