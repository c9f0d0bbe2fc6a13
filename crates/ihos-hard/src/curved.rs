//! The curved cases: quarter annuli as single curved hexahedra, one bent through 90°, one
//! whose Jacobian nearly vanishes towards its axis. Their fields are given in world terms
//! through the cell's own polynomial map, so the isosurfaces are exact spheres and planes
//! whatever the map's distance from the circle it interpolates. The GPU backend does not draw
//! curved cells yet: the runner leaves its rows out on these cases.

use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_4};

use ihos_core::vec3::{add_scaled, dot, normalize};
use ihos_core::{Camera, Params};
use ihos_mesh::curved::Geometry;
use ihos_mesh::fit::equispaced_nodes;
use ihos_mesh::nodal::CellBuilder;
use ihos_mesh::{Dataset, Shape};

use crate::cases::{HardCase, STRICT, ray_sphere_where};

/// The geometry order of the annuli's maps.
const GEOMETRY_ORDER: u32 = 4;

/// The quarter annulus `ρ ∈ rho`, `θ ∈ [0, π/2]`, `z ∈ [0, 1]` as one hexahedron of geometry
/// order [`GEOMETRY_ORDER`]: its map interpolates `(ρ cos θ, ρ sin θ, z)` at the equispaced
/// nodes (`ρ`, `θ`, `z` linear in `ξ₀`, `ξ₁`, `ξ₂`), so its faces `θ = 0`, `z = 0` and `z = 1`
/// are the planes `y = 0`, `z = 0`, `z = 1` (and `θ = π/2` the plane `x = 0` to rounding), and
/// its faces `ρ = const` polynomial arcs through the circles' nodes. The field is `f` of the
/// map's world point, fitted at `degree` (exact where `f` of the map is a polynomial of at
/// most that degree in each `ξ`).
///
/// # Panics
/// When the map or the field cannot be fitted, or the cell is refused (never for the cases
/// below).
fn quarter_annulus(rho: [f64; 2], f: &dyn Fn([f64; 3]) -> f64, degree: u32) -> Dataset {
    let world = |[a, b, c]: [f64; 3]| {
        let r = rho[0] + 0.5 * (a + 1.0) * (rho[1] - rho[0]);
        let theta = FRAC_PI_4 * (b + 1.0);
        [r * theta.cos(), r * theta.sin(), 0.5 * (c + 1.0)]
    };
    let hex = Shape::Hexahedron;
    let nodes = |order| move || equispaced_nodes(hex, order);
    let mut builder = CellBuilder::default();
    let points: Vec<[f64; 3]> = nodes(GEOMETRY_ORDER)().into_iter().map(world).collect();
    let map = builder
        .curved_map(
            hex,
            GEOMETRY_ORDER,
            "equispaced",
            nodes(GEOMETRY_ORDER),
            &points,
        )
        .expect("a supported order");
    let values: Vec<f64> = nodes(degree)()
        .into_iter()
        .map(|n| f(map.apply(n)))
        .collect();
    let range = values
        .iter()
        .fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], &v| {
            [lo.min(v), hi.max(v)]
        });
    let cell = builder
        .nodal(
            hex,
            degree,
            Geometry::Curved(map),
            "equispaced",
            nodes(degree),
            &values,
        )
        .expect("a valid curved cell");
    Dataset {
        source: "hard case".into(),
        field: "f".into(),
        cells: vec![cell],
        field_range: range,
        fit_residual: 0.0,
        geometry_deviation: 0.0,
    }
}

/// Whether `p` lies in the annuli's wedge `x ≥ 0`, `y ≥ 0`, `0 ≤ z ≤ 1`.
fn in_wedge(p: [f64; 3]) -> bool {
    p[0] >= 0.0 && p[1] >= 0.0 && (0.0..=1.0).contains(&p[2])
}

/// The curved cases of the catalogue.
pub fn curved_cases() -> Vec<HardCase> {
    let r = 1.5;
    let bent = HardCase {
        name: "curved-quarter-annulus",
        why: "one cell bent through 90° (ρ from 1 to 2): rays are curves in ξ and the map's \
              Jacobian turns by 90° across the cell; the sphere |x| = 1.5 inside it",
        // |x(ξ)|² with x of order 4: a polynomial of degree 8 in each ξ, fitted exactly.
        dataset: quarter_annulus([1.0, 2.0], &|p| dot(p, p), 2 * GEOMETRY_ORDER),
        isos: vec![r * r],
        camera: Camera {
            eye: [4.2, 3.6, 2.0],
            target: [0.9, 0.9, 0.5],
            ..Camera::framing([[0.0; 3], [2.0, 2.0, 1.0]])
        },
        hit: Box::new(move |ray| {
            let t = ray_sphere_where(ray, [0.0; 3], r, in_wedge)?;
            Some((t, normalize(add_scaled(ray.origin, t, ray.dir)), 0))
        }),
        params: Params::default(),
        bounds: STRICT,
        known: None,
        warns_on: &[],
        cancellation: false,
    };
    let normal = [FRAC_1_SQRT_2, -FRAC_1_SQRT_2, 0.0];
    let near_singular = HardCase {
        name: "near-singular-jacobian",
        why: "a quarter annulus from ρ = 0.001 to 1: det J ∝ ρ falls to 1e-3 of its largest \
              towards the axis, which the plane x = y runs into",
        // x − y of the map: a polynomial of the map's order, fitted exactly.
        dataset: quarter_annulus([1e-3, 1.0], &|p| p[0] - p[1], GEOMETRY_ORDER),
        isos: vec![0.0],
        camera: Camera {
            eye: [2.2, -0.6, 1.4],
            target: [0.35, 0.35, 0.5],
            ..Camera::framing([[0.0; 3], [1.0, 1.0, 1.0]])
        },
        hit: Box::new(move |ray| {
            let along = dot(ray.dir, normal);
            let t = -dot(ray.origin, normal) / along;
            let p = add_scaled(ray.origin, t, ray.dir);
            // The plane's part in the cell: θ = 45°, where the arcs' nodes lie on the circles.
            let rho = p[0].hypot(p[1]);
            (t > 0.0 && in_wedge(p) && (1e-3..=1.0).contains(&rho)).then_some((t, normal, 0))
        }),
        params: Params::default(),
        bounds: STRICT,
        known: None,
        warns_on: &[],
        cancellation: false,
    };
    vec![bent, near_singular]
}
