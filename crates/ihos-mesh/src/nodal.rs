//! Turning one cell's nodal data into a [`Cell`]: geometry from the corner vertices, nodes
//! matched to the reference element's node lattice, values fitted by a cached [`Fitter`].

use std::collections::HashMap;

use ihos_poly::Poly;

use crate::affine::dist;
use crate::curved::Geometry;
use crate::fit::equispaced_nodes;
use crate::{Affine, Cell, CurvedMap, FitError, Fitter, Shape};

/// Nodes farther than this from the affine map's image, relative to the cell's diameter,
/// make the cell non-affine (loose enough for single-precision node coordinates).
pub const AFFINE_TOLERANCE: f64 = 1e-6;

/// Why a cell could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CellProblem {
    /// The nodes deviate from an affine map by this much (relative to the cell's diameter).
    #[error("geometry is not affine ({0:.1e})")]
    NotAffine(f64),
    /// Anything else, described.
    #[error("{0}")]
    Invalid(String),
}

impl From<FitError> for CellProblem {
    fn from(e: FitError) -> Self {
        CellProblem::Invalid(e.to_string())
    }
}

/// Builds cells, caching one factored [`Fitter`] per (shape, degree, node set).
#[derive(Default)]
pub struct CellBuilder {
    fitters: HashMap<(Shape, u32, &'static str), Fitter>,
    /// VTK's node order per (shape, degree), for curved cells ([`CellBuilder::vtk_lagrange`]).
    vtk_orders: HashMap<(Shape, u32), Vec<[u32; 3]>>,
    /// The largest fit residual so far.
    pub max_residual: f64,
    /// The largest accepted geometric deviation so far (relative to the cell diameter).
    pub max_deviation: f64,
}

impl CellBuilder {
    /// A cell of VTK-style equispaced Lagrange nodes: the shape's vertices first (VTK order),
    /// the other nodes in any order — each is matched by position to its point of the
    /// equispaced lattice, so VTK's old and new node orderings read alike. With
    /// `allow_non_affine`, cells whose nodes deviate from the affine map of their vertices are
    /// kept with the least-squares affine fit of all their nodes, and the largest distance of a
    /// node from that fit is recorded.
    pub fn lagrange(
        &mut self,
        shape: Shape,
        degree: u32,
        points: &[[f64; 3]],
        values: &[f64],
        allow_non_affine: bool,
    ) -> Result<Cell, CellProblem> {
        let family = shape.family();
        let nv = shape.vertices().len();
        if points.len() != family.count(degree) || values.len() != points.len() || points.len() < nv
        {
            return Err(CellProblem::Invalid(format!(
                "{} nodes and {} values for a degree-{degree} {shape:?} (needs {})",
                points.len(),
                values.len(),
                family.count(degree)
            )));
        }
        let (to_world, _) = Affine::local_to_world(shape, &points[..nv]);
        let to_local = to_world
            .inverse()
            .ok_or_else(|| CellProblem::Invalid("degenerate cell (zero volume)".into()))?;
        let diameter = crate::affine::diameter(&points[..nv]);
        let n = f64::from(degree);
        let mut ordered = vec![f64::NAN; points.len()];
        let mut lattice_local = vec![[0.0; 3]; points.len()];
        let mut deviation: f64 = 0.0;
        for (node, (&p, &v)) in points.iter().zip(values).enumerate() {
            let lattice = to_local.apply(p).map(|l| (l + 1.0) * n / 2.0);
            let ijk = lattice.map(|a| a.round());
            let snap = (0..3)
                .map(|a| (lattice[a] - ijk[a]).abs())
                .fold(0.0, f64::max);
            let exps = ijk.map(|a| a.clamp(0.0, n) as u32);
            let slot = ihos_poly::index(family, degree, exps)
                .filter(|_| snap < 0.25 && ijk.iter().all(|&a| (0.0..=n).contains(&a)))
                .ok_or_else(|| CellProblem::NotAffine(snap * 2.0 / n))?;
            if !ordered[slot].is_nan() {
                return Err(CellProblem::Invalid(format!(
                    "nodes {node} and an earlier one share lattice point {exps:?}"
                )));
            }
            ordered[slot] = v;
            lattice_local[node] = exps.map(|e| 2.0 * f64::from(e) / n - 1.0);
            deviation = deviation.max(dist(p, to_world.apply(lattice_local[node])) / diameter);
        }
        let mut to_world = to_world;
        if deviation > AFFINE_TOLERANCE {
            if !allow_non_affine {
                return Err(CellProblem::NotAffine(deviation));
            }
            // The best affine fit of all nodes, and how far the nodes are from it.
            to_world = Affine::least_squares(&lattice_local, points)
                .ok_or_else(|| CellProblem::Invalid("no affine fit of the nodes".into()))?;
            let worst = points
                .iter()
                .zip(&lattice_local)
                .map(|(&p, &l)| dist(p, to_world.apply(l)) / diameter)
                .fold(0.0, f64::max);
            self.max_deviation = self.max_deviation.max(worst);
        }
        let fitter = self.fitter(shape, degree, "equispaced", || {
            equispaced_nodes(shape, degree)
        })?;
        let fit = fitter.fit(&ordered)?;
        self.max_residual = self.max_residual.max(fit.residual);
        Cell::new(shape, to_world, fit.poly)
            .ok_or_else(|| CellProblem::Invalid("degenerate cell".into()))
    }

    /// A cell of VTK Lagrange nodes as VTK orders them: affine where the nodes are (matched by
    /// position, [`CellBuilder::lagrange`]), else curved, its nodes in VTK's order
    /// ([`CellBuilder::lagrange_curved`] with [`crate::vtu::order::vtk_order`]).
    ///
    /// # Errors
    /// As those two; never [`CellProblem::NotAffine`].
    pub fn vtk_lagrange(
        &mut self,
        shape: Shape,
        degree: u32,
        points: &[[f64; 3]],
        values: &[f64],
        allow_non_affine: bool,
    ) -> Result<Cell, CellProblem> {
        match self.lagrange(shape, degree, points, values, allow_non_affine) {
            Err(CellProblem::NotAffine(_)) => {
                let key = (shape, degree);
                let order = (self.vtk_orders.remove(&key))
                    .unwrap_or_else(|| crate::vtu::order::vtk_order(shape, degree));
                let built =
                    self.lagrange_curved(shape, degree, points, values, &order, allow_non_affine);
                self.vtk_orders.insert(key, order);
                built
            }
            built => built,
        }
    }

    /// A curved cell of equispaced Lagrange nodes given in a known order: node `k` sits at
    /// the lattice point `order[k]` (indices `(i, j, k)` of `p = (i, j, k)/n` in VTK's
    /// parametric coordinates, as [`crate::vtu::order::vtk_order`] lists them). The geometry
    /// is the degree-`degree` map through the node positions, the field the interpolant of
    /// the values, both fitted on the same lattice. With `allow_non_affine` the geometry is
    /// instead the least-squares affine fit of the nodes, whose largest deviation is recorded.
    ///
    /// # Errors
    /// Counts that do not match the shape and degree, a lattice point given twice, a failed
    /// fit, or an inverted or degenerate map ([`Cell::curved`]).
    pub fn lagrange_curved(
        &mut self,
        shape: Shape,
        degree: u32,
        points: &[[f64; 3]],
        values: &[f64],
        order: &[[u32; 3]],
        allow_non_affine: bool,
    ) -> Result<Cell, CellProblem> {
        let family = shape.family();
        if points.len() != family.count(degree) || order.len() != points.len() {
            return Err(CellProblem::Invalid(format!(
                "{} nodes for a degree-{degree} {shape:?} (needs {})",
                points.len(),
                family.count(degree)
            )));
        }
        let mut world = vec![[f64::NAN; 3]; points.len()];
        let mut ordered = vec![f64::NAN; points.len()];
        for ((&p, &v), &ijk) in points.iter().zip(values).zip(order) {
            let slot = ihos_poly::index(family, degree, ijk)
                .filter(|&s| ordered[s].is_nan())
                .ok_or_else(|| {
                    CellProblem::Invalid(format!("lattice point {ijk:?} given twice"))
                })?;
            (world[slot], ordered[slot]) = (p, v);
        }
        let nodes = || equispaced_nodes(shape, degree);
        let geometry = if allow_non_affine {
            let local = nodes();
            let map = Affine::least_squares(&local, &world)
                .ok_or_else(|| CellProblem::Invalid("no affine fit of the nodes".into()))?;
            let diameter = crate::affine::diameter(&world);
            let worst = local
                .iter()
                .zip(&world)
                .map(|(&l, &p)| dist(p, map.apply(l)) / diameter)
                .fold(0.0, f64::max);
            self.max_deviation = self.max_deviation.max(worst);
            Geometry::Affine(map)
        } else {
            Geometry::Curved(self.curved_map(shape, degree, "equispaced", nodes, &world)?)
        };
        self.nodal(shape, degree, geometry, "equispaced", nodes, &ordered)
    }

    /// A cell whose nodes are known in local coordinates (`nodes`, named `set` for caching),
    /// with values in the same order, and whose geometry is `geometry`.
    pub fn nodal(
        &mut self,
        shape: Shape,
        degree: u32,
        geometry: Geometry,
        set: &'static str,
        nodes: impl FnOnce() -> Vec<[f64; 3]>,
        values: &[f64],
    ) -> Result<Cell, CellProblem> {
        let fit = self.fitter(shape, degree, set, nodes)?.fit(values)?;
        self.max_residual = self.max_residual.max(fit.residual);
        match geometry {
            Geometry::Affine(to_world) => Cell::new(shape, to_world, fit.poly)
                .ok_or_else(|| CellProblem::Invalid("degenerate cell (zero volume)".into())),
            Geometry::Curved(map) => {
                Cell::curved(shape, map, fit.poly).map_err(CellProblem::Invalid)
            }
        }
    }

    /// A cell's geometry from its geometry nodes: their local positions (`local`, named `set`
    /// for caching; `"vertices"` for the shape's own vertices in [`Shape::vertices`] order)
    /// and world positions `world`, of order `order`. Nodes within [`AFFINE_TOLERANCE`] of an
    /// affine map (the vertices' map, else the least-squares fit of every node) give that map;
    /// the others a validated curved map of the nodes' order, or, with `allow_non_affine`, the
    /// affine fit, its deviation recorded in [`CellBuilder::max_deviation`].
    ///
    /// # Errors
    /// Nodes that span no volume, a curved map that cannot be fitted, or one whose Jacobian
    /// changes sign ([`CurvedMap::validate`]).
    pub fn geometry(
        &mut self,
        shape: Shape,
        order: u32,
        set: &'static str,
        local: &dyn Fn() -> Vec<[f64; 3]>,
        world: &[[f64; 3]],
        allow_non_affine: bool,
    ) -> Result<Geometry, CellProblem> {
        let (map, dev) = if set == "vertices" {
            Affine::local_to_world(shape, world)
        } else {
            fit_affine(&local(), world)
        };
        if dev <= AFFINE_TOLERANCE {
            Ok(Geometry::Affine(map))
        } else if !dev.is_finite() {
            Err(CellProblem::Invalid(
                "degenerate element: its nodes span no volume".into(),
            ))
        } else if allow_non_affine {
            self.max_deviation = self.max_deviation.max(dev);
            Ok(Geometry::Affine(map))
        } else {
            let map = self.curved_map(shape, order, set, local, world)?;
            map.validate(shape).map_err(CellProblem::Invalid)?;
            Ok(Geometry::Curved(map))
        }
    }

    /// The curved geometry of order `order` through the world positions `world` of the
    /// nodes at local `nodes` (named `set` for caching): each coordinate fitted like a field.
    ///
    /// # Errors
    /// As the fit ([`Fitter::fit`]).
    pub fn curved_map(
        &mut self,
        shape: Shape,
        order: u32,
        set: &'static str,
        nodes: impl FnOnce() -> Vec<[f64; 3]>,
        world: &[[f64; 3]],
    ) -> Result<CurvedMap, CellProblem> {
        let fitter = self.fitter(shape, order, set, nodes)?;
        let mut coords = Vec::with_capacity(3);
        for a in 0..3 {
            let values: Vec<f64> = world.iter().map(|p| p[a]).collect();
            coords.push(fitter.fit(&values)?.poly);
        }
        let coords: [Poly; 3] = coords.try_into().expect("three coordinates");
        CurvedMap::new(coords).ok_or_else(|| CellProblem::Invalid("mixed geometry fits".into()))
    }

    fn fitter(
        &mut self,
        shape: Shape,
        degree: u32,
        set: &'static str,
        nodes: impl FnOnce() -> Vec<[f64; 3]>,
    ) -> Result<&Fitter, FitError> {
        use std::collections::hash_map::Entry;
        Ok(match self.fitters.entry((shape, degree, set)) {
            Entry::Occupied(e) => e.into_mut(),
            Entry::Vacant(e) => e.insert(Fitter::new(shape, degree, &nodes())?),
        })
    }
}

/// The least-squares affine map from `local` to `world` node positions, and the largest
/// distance of a node from it relative to the element's size (infinite when the nodes do not
/// determine a map: a degenerate element).
fn fit_affine(local: &[[f64; 3]], world: &[[f64; 3]]) -> (Affine, f64) {
    let Some(map) = Affine::least_squares(local, world) else {
        return (Affine::IDENTITY, f64::INFINITY);
    };
    let size = crate::affine::diameter(world);
    let dev = local
        .iter()
        .zip(world)
        .map(|(&l, &p)| dist(map.apply(l), p))
        .fold(0.0, f64::max)
        / size;
    (map, dev)
}
