//! [`Cell`] and [`Dataset`]: what every reader produces.

use ihos_poly::Poly;

use crate::curved::CurvedMap;
use crate::{Affine, Shape};

/// One cell: its shape, its geometry (affine, or a [`CurvedMap`]), and its polynomial in local
/// coordinates.
#[derive(Clone, Debug)]
pub struct Cell {
    /// The shape (its reference element in local coordinates, see the crate docs).
    pub shape: Shape,
    /// Local → world: the geometry of an affine cell; of a curved cell, the affine map of its
    /// corner vertices (a first guess for inverting the curved map, not its geometry).
    pub to_world: Affine,
    /// World → local (the inverse of `to_world`).
    pub to_local: Affine,
    /// The field in local coordinates, of the shape's family.
    pub poly: Poly,
    /// The curved geometry `x(ξ)`, for cells whose nodes are not affine.
    pub curved: Option<Box<CurvedMap>>,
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
            curved: None,
        })
    }

    /// A curved cell from its shape, geometry map and polynomial.
    ///
    /// # Errors
    /// A message when the map's or the polynomial's family is not the shape's, or when `det J`
    /// vanishes or changes sign in the cell ([`CurvedMap::jacobian_sign`]: an inverted or
    /// degenerate cell), naming the local point.
    pub fn curved(shape: Shape, map: CurvedMap, poly: Poly) -> Result<Self, String> {
        if poly.family() != shape.family() || map.family() != shape.family() {
            return Err(format!(
                "a {shape:?} needs {:?}-family geometry and field",
                shape.family()
            ));
        }
        map.validate(shape)?;
        let corners: Vec<[f64; 3]> = shape.vertices().iter().map(|&v| map.apply(v)).collect();
        let (to_world, _) = Affine::local_to_world(shape, &corners);
        let to_local = to_world
            .inverse()
            .ok_or("degenerate curved cell: its corners span no volume")?;
        Ok(Self {
            shape,
            to_world,
            to_local,
            poly,
            curved: Some(Box::new(map)),
        })
    }

    /// The geometry order: 1 for an affine cell, the map's degree for a curved one.
    pub fn geometry_order(&self) -> u32 {
        self.curved.as_ref().map_or(1, |m| m.order())
    }

    /// The world point of local `xi`.
    pub fn world(&self, xi: [f64; 3]) -> [f64; 3] {
        match &self.curved {
            Some(m) => m.apply(xi),
            None => self.to_world.apply(xi),
        }
    }

    /// The local coordinates of a world point: the affine inverse, or for a curved cell the
    /// Newton inverse of its map ([`CurvedMap::invert`]), `None` when that does not converge
    /// (a point far outside the cell).
    pub fn local(&self, world: [f64; 3]) -> Option<[f64; 3]> {
        let guess = self.to_local.apply(world);
        let Some(m) = &self.curved else {
            return Some(guess);
        };
        let [lo, hi] = m.bounds();
        let slack = 0.5 * crate::affine::dist(lo, hi);
        if (0..3).any(|a| world[a] < lo[a] - slack || world[a] > hi[a] + slack) {
            return None;
        }
        m.invert(world, guess).or_else(|| {
            let c = self.shape.vertices();
            let centroid = [0, 1, 2].map(|a| c.iter().map(|v| v[a]).sum::<f64>() / c.len() as f64);
            m.invert(world, centroid)
        })
    }

    /// The field's value at a world point (the polynomial's, also outside the cell); `None`
    /// only for a curved cell whose map cannot be inverted there ([`Cell::local`]).
    pub fn value_at(&self, world: [f64; 3]) -> Option<f64> {
        self.local(world).map(|l| self.poly.value(l))
    }

    /// Whether the world point lies in the cell, within `tol` in local coordinates.
    pub fn contains(&self, world: [f64; 3], tol: f64) -> bool {
        if let Some(m) = &self.curved {
            let [lo, hi] = m.bounds();
            let pad = tol.max(0.0) * crate::affine::dist(lo, hi);
            if (0..3).any(|a| world[a] < lo[a] - pad || world[a] > hi[a] + pad) {
                return false;
            }
        }
        self.local(world)
            .is_some_and(|l| self.shape.contains(l, tol))
    }

    /// The world-space gradient `Aᵀ·g` of the field, from its local gradient `g` (for
    /// `local = A·world + b`): an affine cell's ([`Cell::world_gradient_at`] for any cell).
    #[inline]
    pub fn world_gradient(&self, g: [f64; 3]) -> [f64; 3] {
        let a = &self.to_local.a;
        [0, 1, 2].map(|j| (0..3).map(|i| a[i][j] * g[i]).sum())
    }

    /// The world gradient of the field at local `xi` from its local gradient `g` there:
    /// [`Cell::world_gradient`] for an affine cell, `J(ξ)⁻ᵀ·g` for a curved one (zero where
    /// `J` is singular).
    pub fn world_gradient_at(&self, xi: [f64; 3], g: [f64; 3]) -> [f64; 3] {
        let Some(m) = &self.curved else {
            return self.world_gradient(g);
        };
        let (_, j) = m.jacobian(xi);
        let jt = [0, 1, 2].map(|a| [0, 1, 2].map(|b| j[b][a]));
        crate::curved::solve3(&jt, g).unwrap_or([0.0; 3])
    }

    /// The affine map closest to the geometry at local `xi`: the cell's own for an affine
    /// cell, the tangent map `ξ' ↦ x(ξ) + J(ξ)(ξ' − ξ)` for a curved one (what sizes a quad
    /// there).
    pub fn tangent_map(&self, xi: [f64; 3]) -> Affine {
        let Some(m) = &self.curved else {
            return self.to_world;
        };
        let (x, a) = m.jacobian(xi);
        let b = [0, 1, 2].map(|r| x[r] - (0..3).map(|c| a[r][c] * xi[c]).sum::<f64>());
        Affine { a, b }
    }

    /// The world → local affine map closest to the cell at the world point `p`: `to_local` of
    /// an affine cell; of a curved one, the inverse of its tangent map at `p`'s local point
    /// (`None` where the map cannot be inverted there). What quads and voxels are measured
    /// in.
    pub fn local_frame(&self, p: [f64; 3]) -> Option<Affine> {
        match &self.curved {
            None => Some(self.to_local),
            Some(_) => self.tangent_map(self.local(p)?).inverse(),
        }
    }

    /// The corner vertices in world coordinates (VTK order).
    pub fn world_vertices(&self) -> impl Iterator<Item = [f64; 3]> + '_ {
        self.shape.vertices().iter().map(|&v| self.world(v))
    }

    /// The world bounding box `[min, max]`: of the corners for an affine cell, of the
    /// geometry's Bernstein control points (a rigorous hull) for a curved one.
    pub fn world_bounds(&self) -> [[f64; 3]; 2] {
        if let Some(m) = &self.curved {
            return m.bounds();
        }
        let mut b = [[f64::INFINITY; 3], [f64::NEG_INFINITY; 3]];
        for v in self.world_vertices() {
            for a in 0..3 {
                b[0][a] = b[0][a].min(v[a]);
                b[1][a] = b[1][a].max(v[a]);
            }
        }
        b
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
    /// What the files say about themselves beyond the cells, one line each (a PyFR run's
    /// solver, order, point sets and time), as `ihos info` shows it.
    pub about: Vec<String>,
}

impl Dataset {
    /// The world-space bounding box `[min, max]` of all cells.
    pub fn bounds(&self) -> [[f64; 3]; 2] {
        let mut b = [[f64::INFINITY; 3], [f64::NEG_INFINITY; 3]];
        for [lo, hi] in self.cells.iter().map(Cell::world_bounds) {
            for a in 0..3 {
                b[0][a] = b[0][a].min(lo[a]);
                b[1][a] = b[1][a].max(hi[a]);
            }
        }
        b
    }

    /// Whether any cell is curved.
    pub fn has_curved_cells(&self) -> bool {
        self.cells.iter().any(|c| c.curved.is_some())
    }

    /// How many cells are curved, and their geometry orders with the count of each.
    pub fn curved_cells(&self) -> (usize, std::collections::BTreeMap<u32, usize>) {
        let mut orders = std::collections::BTreeMap::new();
        for c in self.cells.iter().filter(|c| c.curved.is_some()) {
            *orders.entry(c.geometry_order()).or_insert(0) += 1;
        }
        (orders.values().sum(), orders)
    }

    /// The same data with straight cells: each curved cell replaced by the least-squares
    /// affine map of its geometry at the equispaced nodes of its order (as `allow_non_affine`
    /// reads a file's curved cells, to the lattice's difference), its field's polynomial in
    /// local coordinates kept. What a curved dataset's cost is measured against
    /// (`ihos::sweep::curved_cost`); a cell whose fit is degenerate stays curved.
    pub fn affine_fits(&self) -> Dataset {
        let cells = self
            .cells
            .iter()
            .map(|c| {
                let Some(map) = &c.curved else {
                    return c.clone();
                };
                let local = crate::fit::equispaced_nodes(c.shape, map.order());
                let world: Vec<[f64; 3]> = local.iter().map(|&l| map.apply(l)).collect();
                Affine::least_squares(&local, &world)
                    .and_then(|a| Cell::new(c.shape, a, c.poly.clone()))
                    .unwrap_or_else(|| c.clone())
            })
            .collect();
        Dataset {
            source: format!("{} (affine fits)", self.source),
            field: self.field.clone(),
            cells,
            field_range: self.field_range,
            fit_residual: self.fit_residual,
            geometry_deviation: self.geometry_deviation,
            about: self.about.clone(),
        }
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
