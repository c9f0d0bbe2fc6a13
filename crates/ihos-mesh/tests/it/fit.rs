//! Fitting nodal values reproduces random polynomials of every family and degree, through
//! random affine cell maps (reflections included).

use ihos_mesh::fit::equispaced_nodes;
use ihos_mesh::{Affine, FitError, Fitter, Shape};
use ihos_testkit::poly::{Rng, random_poly};

/// A random affine map with a random orthogonal-ish part, scale, shear, reflection and offset.
fn random_map(rng: &mut Rng, reflect: bool) -> Affine {
    let (a, b, c) = (
        rng.uniform(0.0, 6.3),
        rng.uniform(0.0, 6.3),
        rng.uniform(-0.5, 0.5),
    );
    let rz = [
        [a.cos(), -a.sin(), 0.0],
        [a.sin(), a.cos(), 0.0],
        [0.0, 0.0, 1.0],
    ];
    let rx = [
        [1.0, 0.0, 0.0],
        [0.0, b.cos(), -b.sin()],
        [0.0, b.sin(), b.cos()],
    ];
    let shear = [[1.0, c, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let s = if reflect { -1.0 } else { 1.0 };
    let scale = [
        [s * rng.uniform(0.01, 5.0), 0.0, 0.0],
        [0.0, rng.uniform(0.01, 5.0), 0.0],
        [0.0, 0.0, rng.uniform(0.01, 5.0)],
    ];
    let m = |a: [[f64; 3]; 3]| Affine { a, b: [0.0; 3] };
    let lin = m(rz).compose(&m(rx)).compose(&m(shear)).compose(&m(scale));
    Affine {
        a: lin.a,
        b: rng.point(100.0),
    }
}

#[test]
fn fitting_reproduces_random_polynomials_through_affine_maps() {
    let mut rng = Rng::new(0xF17);
    for shape in Shape::ALL {
        for degree in 1..=10 {
            let nodes = equispaced_nodes(shape, degree);
            let fitter = Fitter::new(shape, degree, &nodes).unwrap();
            for reflect in [false, true] {
                let truth = random_poly(&mut rng, shape.family(), degree);
                // The cell in world space, as a reader sees it: vertices and nodal values.
                let map = random_map(&mut rng, reflect);
                let world_vertices: Vec<_> =
                    shape.vertices().iter().map(|&v| map.apply(v)).collect();
                let world_nodes: Vec<_> = nodes.iter().map(|&p| map.apply(p)).collect();
                let values: Vec<f64> = nodes.iter().map(|&p| truth.value(p)).collect();
                // Recover the geometry, take the nodes back to local coordinates, fit.
                let (to_world, dev) = Affine::local_to_world(shape, &world_vertices);
                assert!(dev <= 1e-12, "{shape:?}: deviation {dev}");
                let to_local = to_world.inverse().unwrap();
                let local: Vec<_> = world_nodes.iter().map(|&w| to_local.apply(w)).collect();
                for (l, n) in local.iter().zip(&nodes) {
                    assert!(
                        (0..3).all(|a| (l[a] - n[a]).abs() < 1e-9),
                        "{shape:?}: node {n:?} came back as {l:?}"
                    );
                }
                let local_fitter = Fitter::new(shape, degree, &local).unwrap();
                let fit = local_fitter.fit(&values).unwrap();
                assert!(
                    fit.residual < 1e-11,
                    "{shape:?} {degree}: residual {:e}",
                    fit.residual
                );
                // Same polynomial: values agree at random points of the element.
                let mut worst = 0.0f64;
                for _ in 0..50 {
                    let p = rng.point(1.0);
                    if !shape.contains(p, 0.0) {
                        continue;
                    }
                    let diff = (fit.poly.value(p) - truth.value(p)).abs();
                    assert!(diff < 1e-8, "{shape:?} degree {degree}: {diff:e} at {p:?}");
                    worst = worst.max(diff);
                }
                // And the factored fitter of the exact nodes gives the same coefficients.
                let exact = fitter.fit(&values).unwrap();
                let cdiff = exact
                    .poly
                    .coeffs()
                    .iter()
                    .zip(truth.coeffs())
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                // Monomial coefficients from equispaced values are determined only to the
                // conditioning of the problem (see fit.rs; the worst measured, 1.5e-6 at
                // degree 10, lies 27× below this bound).
                let tol = 4e-15 * 10f64.powi(degree as i32);
                println!(
                    "{shape:?} degree {degree}: coefficient error {cdiff:.1e}, values {worst:.1e}, residual {:.1e}",
                    fit.residual
                );
                assert!(
                    cdiff < tol,
                    "{shape:?} degree {degree}: coefficient error {cdiff:e} > {tol:e}"
                );
            }
        }
    }
}

#[test]
fn bad_node_sets_are_errors() {
    let nodes = equispaced_nodes(Shape::Tetrahedron, 2);
    let err = Fitter::new(Shape::Tetrahedron, 3, &nodes).unwrap_err();
    assert_eq!(
        err.to_string(),
        "Tetrahedron of degree 3 needs 20 nodes, got 10"
    );
    let mut dup = nodes.clone();
    dup[1] = dup[0];
    assert!(matches!(
        Fitter::new(Shape::Tetrahedron, 2, &dup),
        Err(FitError::Singular { .. })
    ));
    let fitter = Fitter::new(Shape::Tetrahedron, 2, &nodes).unwrap();
    let mut values = vec![1.0; 10];
    values[4] = f64::INFINITY;
    assert!(matches!(fitter.fit(&values), Err(FitError::Poly(_))));
    assert!(matches!(
        fitter.fit(&values[..9]),
        Err(FitError::NodeCount { .. })
    ));
}
