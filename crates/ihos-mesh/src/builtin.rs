//! Built-in datasets, deterministic and built in well under a second, so `ihos render` needs no
//! file:
//!
//! - `tangle`: `x⁴ − 5x² + y⁴ − 5y² + z⁴ − 5z² + 11.8` on `[-3,3]³`, a 4×4×4 grid of `Q(4)`
//!   hexahedra, exact and continuous across cells (the paper's Figure 10);
//! - `dg-flow`: an analytic compressible-flow density (two interacting vortex cores and a shear
//!   layer) projected per cell onto degrees 3..6 on an h-adaptive mixed mesh of hexahedra,
//!   tetrahedra and wedges, with rotated, reflected and scaled local frames — discontinuous
//!   across cells like real DG output;
//! - `large`: about 35,000 cells of degree 3 (hexahedra, tetrahedra, wedges), the size of the
//!   paper's large dataset, with the same density.
//!
//! `dg-flow` and `large` carry a second field, `pressure` ([`builtin_field`]): the same mesh,
//! another analytic function (a streamwise gradient, low pressure in wider vortex cores, a
//! wave across the layer), for colouring density isosurfaces by it.
//!
//! Per-cell projection is collocation at nodes inside the cell (Gauss–Legendre points for
//! hexahedra, the equispaced lattice shrunk by 10% towards the centroid for tetrahedra and
//! wedges): the nodal DG projection, so neighbouring cells disagree on shared faces by the
//! projection error, as real DG data does.

use crate::curved::Geometry;
use crate::fit::{equispaced_nodes, gauss_legendre_01, tensor_nodes};
use crate::nodal::CellBuilder;
use crate::{Affine, Cell, Dataset, Shape};

/// The names of the built-in datasets.
pub const NAMES: [&str; 3] = ["tangle", "dg-flow", "large"];

/// Builds the built-in dataset `name`, or `None` for an unknown name.
pub fn builtin(name: &str) -> Option<Dataset> {
    Some(match name {
        "tangle" => tangle(),
        "dg-flow" => dg_flow(&flow_density, "density"),
        "large" => large(&flow_density, "density"),
        _ => return None,
    })
}

/// The fields of the built-in dataset `name` (the first is [`builtin`]'s); empty for an
/// unknown name.
pub fn fields(name: &str) -> &'static [&'static str] {
    match name {
        "tangle" => &["tangle"],
        "dg-flow" | "large" => &["density", "pressure"],
        _ => &[],
    }
}

/// The built-in dataset `name` carrying its field `field` (one of [`fields`]): the same cells
/// in the same order whatever the field. `None` for an unknown name or field.
pub fn builtin_field(name: &str, field: &str) -> Option<Dataset> {
    match (name, field) {
        ("dg-flow", "pressure") => Some(dg_flow(&flow_pressure, "pressure")),
        ("large", "pressure") => Some(large(&flow_pressure, "pressure")),
        _ if fields(name).first() == Some(&field) => builtin(name),
        _ => None,
    }
}

fn tangle_field([x, y, z]: [f64; 3]) -> f64 {
    x.powi(4) - 5.0 * x * x + y.powi(4) - 5.0 * y * y + z.powi(4) - 5.0 * z * z + 11.8
}

/// The analytic density: ambient 1, two Gaussian vortex cores (low density), and a sheared
/// tanh layer whose interface undulates.
fn flow_density([x, y, z]: [f64; 3]) -> f64 {
    let core = |cx: f64, cy: f64, s: f64| (-((x - cx).powi(2) + (y - cy).powi(2)) / (s * s)).exp();
    let layer = ((z - 0.45 - 0.12 * (3.0 * x).sin() * (2.0 * y).cos()) / 0.15).tanh();
    1.0 - 0.25 * core(0.7, 0.45, 0.22) - 0.2 * core(1.25, 0.55, 0.18) * (1.0 + 0.5 * z)
        + 0.15 * layer
}

/// The analytic pressure of `dg-flow` and `large`: a streamwise gradient, low pressure in the
/// vortex cores (wider than the density's), and a wave across the shear layer.
fn flow_pressure([x, y, z]: [f64; 3]) -> f64 {
    let core = |cx: f64, cy: f64, s: f64| (-((x - cx).powi(2) + (y - cy).powi(2)) / (s * s)).exp();
    1.0 + 0.12 * (x - 1.0) - 0.3 * core(0.7, 0.45, 0.3) - 0.25 * core(1.25, 0.55, 0.25)
        + 0.05 * (4.0 * y).sin() * z
}

/// Accumulates cells of an analytic field.
struct Mesher<'f> {
    field: &'f dyn Fn([f64; 3]) -> f64,
    builder: CellBuilder,
    cells: Vec<Cell>,
    range: [f64; 2],
}

impl Mesher<'_> {
    fn new(field: &dyn Fn([f64; 3]) -> f64) -> Mesher<'_> {
        Mesher {
            field,
            builder: CellBuilder::default(),
            cells: Vec::new(),
            range: [f64::INFINITY, f64::NEG_INFINITY],
        }
    }

    /// Adds the cell of `shape` through `vertices` (VTK order), the field collocated at degree
    /// `degree`.
    fn add(&mut self, shape: Shape, degree: u32, vertices: &[[f64; 3]], exact_nodes: bool) {
        let (to_world, _) = Affine::local_to_world(shape, vertices);
        let nodes: Vec<[f64; 3]> = match (shape, exact_nodes) {
            (_, true) => equispaced_nodes(shape, degree),
            (Shape::Hexahedron, false) => tensor_nodes(&gauss_legendre_01(degree)),
            (_, false) => {
                let verts = shape.vertices();
                let c = verts.iter().fold([0.0; 3], |a, v| {
                    [0, 1, 2].map(|i| a[i] + v[i] / verts.len() as f64)
                });
                equispaced_nodes(shape, degree)
                    .into_iter()
                    .map(|p| [0, 1, 2].map(|i| c[i] + 0.9 * (p[i] - c[i])))
                    .collect()
            }
        };
        let values: Vec<f64> = nodes
            .iter()
            .map(|&l| (self.field)(to_world.apply(l)))
            .collect();
        for &v in &values {
            self.range = [self.range[0].min(v), self.range[1].max(v)];
        }
        let set = match (shape, exact_nodes) {
            (_, true) => "equispaced",
            (Shape::Hexahedron, false) => "gauss-legendre",
            (_, false) => "equispaced-shrunk",
        };
        let cell = self.builder.nodal(
            shape,
            degree,
            Geometry::Affine(to_world),
            set,
            || nodes.clone(),
            &values,
        );
        self.cells.push(cell.expect("built-in cells are valid"));
    }

    fn finish(self, source: &str, field: &str) -> Dataset {
        Dataset {
            source: source.to_owned(),
            field: field.to_owned(),
            cells: self.cells,
            field_range: self.range,
            fit_residual: self.builder.max_residual,
            geometry_deviation: 0.0,
            about: Vec::new(),
        }
    }
}

/// The 8 corners (VTK order) of the axis-aligned box `[lo, lo + size]`.
fn box_corners(lo: [f64; 3], size: [f64; 3]) -> [[f64; 3]; 8] {
    let c = |i: f64, j: f64, k: f64| {
        [
            lo[0] + i * size[0],
            lo[1] + j * size[1],
            lo[2] + k * size[2],
        ]
    };
    [
        c(0., 0., 0.),
        c(1., 0., 0.),
        c(1., 1., 0.),
        c(0., 1., 0.),
        c(0., 0., 1.),
        c(1., 0., 1.),
        c(1., 1., 1.),
        c(0., 1., 1.),
    ]
}

/// The hexahedron's corners relabelled by one of the cube's symmetries (`which` mod 8:
/// rotations about z and reflections), so its local frame is rotated or reflected.
fn reframe(h: [[f64; 3]; 8], which: usize) -> [[f64; 3]; 8] {
    // Rotating the bottom and top quads by r positions; reversing them reflects.
    let r = which % 4;
    let reflect = which / 4 % 2 == 1;
    let mut out = h;
    for layer in 0..2 {
        for i in 0..4 {
            let src = if reflect {
                (4 - i + r) % 4
            } else {
                (i + r) % 4
            };
            out[4 * layer + i] = h[4 * layer + src];
        }
    }
    out
}

/// Kuhn's split of a hexahedron into six tetrahedra around the diagonal 0–6.
const KUHN: [[usize; 4]; 6] = [
    [0, 1, 2, 6],
    [0, 2, 3, 6],
    [0, 3, 7, 6],
    [0, 7, 4, 6],
    [0, 4, 5, 6],
    [0, 5, 1, 6],
];
/// A hexahedron as two wedges, split along the diagonal 0–2 of its bottom face.
const WEDGES: [[usize; 6]; 2] = [[0, 1, 2, 4, 5, 6], [0, 2, 3, 4, 6, 7]];

/// Adds hexahedron `h` as a hex, six tets or two wedges.
fn add_split(m: &mut Mesher<'_>, h: &[[f64; 3]; 8], kind: usize, degree: u32) {
    match kind % 3 {
        0 => m.add(Shape::Hexahedron, degree, h, false),
        1 => KUHN
            .iter()
            .for_each(|t| m.add(Shape::Tetrahedron, degree, &t.map(|i| h[i]), false)),
        _ => WEDGES
            .iter()
            .for_each(|w| m.add(Shape::Wedge, degree, &w.map(|i| h[i]), false)),
    }
}

/// `tangle` (see the module docs).
pub fn tangle() -> Dataset {
    let mut m = Mesher::new(&tangle_field);
    for k in 0..4 {
        for j in 0..4 {
            for i in 0..4 {
                let lo = [i, j, k].map(|a| -3.0 + 1.5 * f64::from(a));
                m.add(Shape::Hexahedron, 4, &box_corners(lo, [1.5; 3]), true);
            }
        }
    }
    m.finish("builtin:tangle", "tangle")
}

/// `dg-flow` (see the module docs): a 4×2×2 grid over `[0,2]×[0,1]×[0,1]`, cells near the
/// vortex cores refined once into 8, every cell a hexahedron, six tetrahedra or two wedges,
/// degrees 3 to 6, local frames rotated and reflected.
fn dg_flow(field: &dyn Fn([f64; 3]) -> f64, name: &str) -> Dataset {
    let mut m = Mesher::new(field);
    let mut n = 0usize;
    for k in 0..2 {
        for j in 0..2 {
            for i in 0..4 {
                let lo = [0.5 * f64::from(i), 0.5 * f64::from(j), 0.5 * f64::from(k)];
                let near_core = (i == 1 || i == 2) && j <= 1 && k == 0;
                let children: Vec<([f64; 3], f64)> = if near_core {
                    (0..8)
                        .map(|c| {
                            (
                                [
                                    lo[0] + 0.25 * f64::from(c & 1),
                                    lo[1] + 0.25 * f64::from((c >> 1) & 1),
                                    lo[2] + 0.25 * f64::from(c >> 2),
                                ],
                                0.25,
                            )
                        })
                        .collect()
                } else {
                    vec![(lo, 0.5)]
                };
                for (clo, size) in children {
                    let h = reframe(box_corners(clo, [size; 3]), n * 5);
                    add_split(&mut m, &h, n, 3 + (n % 4) as u32);
                    n += 1;
                }
            }
        }
    }
    m.finish("builtin:dg-flow", name)
}

/// `large` (see the module docs): a 23×23×22 grid over `[0,2]×[0,1]×[0,1]` whose cells are
/// by turns a hexahedron, six tetrahedra or two wedges, all of degree 3 (34,912 cells).
fn large(field: &dyn Fn([f64; 3]) -> f64, name: &str) -> Dataset {
    let mut m = Mesher::new(field);
    let (nx, ny, nz) = (23, 23, 22);
    let size = [
        2.0 / f64::from(nx),
        1.0 / f64::from(ny),
        1.0 / f64::from(nz),
    ];
    let mut n = 0usize;
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let lo = [
                    f64::from(i) * size[0],
                    f64::from(j) * size[1],
                    f64::from(k) * size[2],
                ];
                add_split(&mut m, &box_corners(lo, size), n, 3);
                n += 1;
            }
        }
    }
    m.finish("builtin:large", name)
}
