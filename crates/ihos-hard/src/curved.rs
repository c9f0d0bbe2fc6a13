//! The curved cases: quarter annuli as single curved hexahedra, one bent through 90°, one
//! whose Jacobian nearly vanishes towards its axis; a bent sliver tetrahedron; a hexahedron
//! whose curved faces are tangent to the view rays. Their fields are given in world terms
//! through the cell's own polynomial map, so the isosurfaces are exact spheres and planes
//! whatever the map's distance from the circle it interpolates.

use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_4};

use ihos_core::vec3::{add_scaled, dot, normalize};
use ihos_core::{Camera, Params, Projection, Ray};
use ihos_mesh::curved::Geometry;
use ihos_mesh::fit::equispaced_nodes;
use ihos_mesh::nodal::CellBuilder;
use ihos_mesh::{Dataset, Shape};

use crate::cases::{HardCase, STRICT, ray_sphere_where};

/// The quarter annulus `ρ ∈ rho`, `θ ∈ [0, π/2]`, `z ∈ [0, 1]` as one hexahedron of geometry
/// order `order`: its map interpolates `(ρ cos θ, ρ sin θ, z)` at the equispaced nodes (`ρ`,
/// `θ`, `z` linear in `ξ₀`, `ξ₁`, `ξ₂`), so its faces `θ = 0`, `z = 0` and `z = 1` are the
/// planes `y = 0`, `z = 0`, `z = 1` (and `θ = π/2` the plane `x = 0` to rounding), and its faces
/// `ρ = const` polynomial arcs through the circles' nodes. The field is `f` of the map's world
/// point, fitted at `degree` (see [`curved_cell`]).
fn quarter_annulus(rho: [f64; 2], order: u32, f: &dyn Fn([f64; 3]) -> f64, degree: u32) -> Dataset {
    let world = |[a, b, c]: [f64; 3]| {
        let r = rho[0] + 0.5 * (a + 1.0) * (rho[1] - rho[0]);
        let theta = FRAC_PI_4 * (b + 1.0);
        [r * theta.cos(), r * theta.sin(), 0.5 * (c + 1.0)]
    };
    curved_cell(Shape::Hexahedron, order, &world, f, degree)
}

/// One curved cell of `shape` whose map of order `order` interpolates `world` at the
/// equispaced nodes (exactly where `world` is a polynomial of that order), carrying `f` of the
/// map's world point fitted at `degree` (exact where `f` of the map is a polynomial of at most
/// that degree in `ξ`).
///
/// # Panics
/// When the map or the field cannot be fitted, or the cell is refused (never for the cases
/// below).
fn curved_cell(
    shape: Shape,
    order: u32,
    world: &dyn Fn([f64; 3]) -> [f64; 3],
    f: &dyn Fn([f64; 3]) -> f64,
    degree: u32,
) -> Dataset {
    let nodes = |order| move || equispaced_nodes(shape, order);
    let mut builder = CellBuilder::default();
    let points: Vec<[f64; 3]> = nodes(order)().into_iter().map(world).collect();
    let map = builder
        .curved_map(shape, order, "equispaced", nodes(order), &points)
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
            shape,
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
        about: Vec::new(),
    }
}

/// The parabolic cells' bend: `z` grows by `BEND · (x + 1)²`.
const BEND: f64 = 0.3;

/// The parabolic map of [`curved_sliver_tet`] and [`grazed_curved_face`]: `(ξ₀, ξ₁,
/// thickness · (ξ₂ + 1)/2 + BEND · (ξ₀ + 1)²)`, quadratic, so that a map of order 2 holds it
/// exactly and its inverse is closed-form ([`parabolic_local`]).
fn parabolic(thickness: f64) -> impl Fn([f64; 3]) -> [f64; 3] {
    move |[a, b, c]| {
        [
            a,
            b,
            0.5 * thickness * (c + 1.0) + BEND * (a + 1.0) * (a + 1.0),
        ]
    }
}

/// The local point of world `p` under [`parabolic`]`(thickness)`.
fn parabolic_local(p: [f64; 3], thickness: f64) -> [f64; 3] {
    let bend = BEND * (p[0] + 1.0) * (p[0] + 1.0);
    [p[0], p[1], 2.0 * (p[2] - bend) / thickness - 1.0]
}

/// The first `t ≥ 0` where `ray` meets the parabolic cylinder `z = BEND·(x + 1)² + lift` at a
/// point `keep` accepts, and the surface's unit normal there.
fn ray_parabolic_cylinder(
    ray: &Ray,
    lift: f64,
    keep: impl Fn([f64; 3]) -> bool,
) -> Option<(f64, [f64; 3])> {
    let ([ox, _, oz], [dx, _, dz]) = (ray.origin, ray.dir);
    // z(t) − BEND·(x(t) + 1)² − lift = 0: a·t² + b·t + c = 0.
    let u = ox + 1.0;
    let (a, b, c) = (
        -BEND * dx * dx,
        dz - 2.0 * BEND * u * dx,
        oz - BEND * u * u - lift,
    );
    let roots = if a.abs() < 1e-300 {
        vec![-c / b]
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc < 0.0 {
            return None;
        }
        // The root without cancellation, then the other from their product.
        let q = -0.5 * (b + b.signum() * disc.sqrt());
        let mut r = vec![q / a, c / q];
        r.sort_by(f64::total_cmp);
        r
    };
    roots.into_iter().filter(|t| *t >= 0.0).find_map(|t| {
        let p = add_scaled(ray.origin, t, ray.dir);
        keep(p).then(|| (t, normalize([-2.0 * BEND * (p[0] + 1.0), 0.0, 1.0])))
    })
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
        // |x(ξ)|² with x of order 3: a polynomial of degree 6 in each ξ, fitted exactly (the
        // GPU compiles a degree-6 field's modules in a third of a degree-8 one's time).
        dataset: quarter_annulus([1.0, 2.0], 3, &|p| dot(p, p), 6),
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
        // x − y of the map: a polynomial of the map's order, fitted exactly; an even order,
        // whose nodes lie on θ = 45°.
        dataset: quarter_annulus([1e-3, 1.0], 4, &|p| p[0] - p[1], 4),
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
    // A sliver: 1/50 as thick as it is wide, bent by z = BEND·(x + 1)² (by 30 times its thickness
    // over its width); the sheet half-way through it.
    let thin = 0.04;
    let sliver = HardCase {
        name: "curved-sliver-tet",
        why: "a tetrahedron 1/50 as thick as it is wide, bent through 1.2 of its width by a \
              quadratic map: det J is 1/50 of the width's, the field's world gradient 50× its \
              local one; the sheet half-way through it, a parabolic cylinder",
        // ξ₂ of the map's world point, plus 1: linear in ξ, fitted exactly at degree 2.
        dataset: curved_cell(
            Shape::Tetrahedron,
            2,
            &parabolic(thin),
            &move |p| parabolic_local(p, thin)[2] + 1.0,
            2,
        ),
        isos: vec![0.5],
        camera: Camera {
            eye: [-2.2, -2.6, 2.8],
            target: [-0.4, -0.4, 0.2],
            ..Camera::framing([[-1.0, -1.0, 0.0], [1.0, 1.0, 1.3]])
        },
        hit: Box::new(move |ray| {
            // ξ₂ = −1/2: the sheet's part with ξ₀, ξ₁ ≥ −1 and ξ₀ + ξ₁ ≤ −1/2.
            let (t, n) = ray_parabolic_cylinder(ray, 0.25 * thin, |p| {
                p[0] >= -1.0 && p[1] >= -1.0 && p[0] + p[1] <= -0.5
            })?;
            Some((t, n, 0))
        }),
        params: Params::default(),
        bounds: STRICT,
        known: None,
        warns_on: &[],
        cancellation: false,
    };
    // The plane y = 0.2 in a hexahedron whose faces ξ₂ = ±1 are parabolic cylinders, seen by
    // horizontal rays: at x = −1 those faces are horizontal, tangent to the rays there.
    let slab = 0.5;
    let grazed = HardCase {
        name: "curved-face-grazed",
        why: "the plane y = 0.2 in a hexahedron whose top and bottom faces are parabolic \
              cylinders z = ±0.25 + 0.3(x + 1)², seen by horizontal rays, which are tangent to \
              those faces where the plane's part meets them at x = −1 and cut them ever more \
              steeply beyond",
        // y of the map's world point: ξ₁, fitted exactly.
        dataset: curved_cell(Shape::Hexahedron, 2, &parabolic(slab), &|p| p[1], 2),
        isos: vec![0.2],
        camera: Camera {
            eye: [-3.2, -2.4, 0.45],
            target: [0.0, 0.2, 0.45],
            up: [0.0, 0.0, 1.0],
            projection: Projection::Orthographic { height: 2.6 },
        },
        hit: Box::new(move |ray| {
            let d = ray.dir[1];
            let t = (0.2 - ray.origin[1]) / d;
            let p = add_scaled(ray.origin, t, ray.dir);
            let [x, _, z] = parabolic_local(p, slab);
            (t > 0.0 && x.abs() <= 1.0 && z.abs() <= 1.0).then_some((t, [0.0, 1.0, 0.0], 0))
        }),
        params: Params::default(),
        bounds: STRICT,
        known: None,
        warns_on: &[],
        cancellation: false,
    };
    vec![bent, near_singular, sliver, grazed]
}
