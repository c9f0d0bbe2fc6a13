//! The linearised baseline against the exact renderer: exact on fields that are linear in
//! each cell (every shape), and converging as the sub-cells shrink on a curved one.

use std::sync::Arc;

use ihos_core::{
    Backend, Camera, DepthMode, Frame, Isovalues, NoProgress, Params, PreparedDataset,
    RenderSession, metrics,
};
use ihos_cpu::{ExactBackend, LinearBackend};
use ihos_mesh::{Affine, Cell, Dataset, Shape, builtin};
use ihos_poly::Poly;

const SIZE: u32 = 96;

fn render<B: Backend>(backend: B, data: &Arc<PreparedDataset>, iso: f64) -> Frame {
    let camera = Camera::framing(data.bounds());
    let isos = Isovalues::new(vec![iso]).unwrap();
    let mut s = RenderSession::new(backend, Arc::clone(data)).unwrap();
    s.render(
        &isos,
        &Params::default(),
        &camera,
        (SIZE, SIZE),
        DepthMode::Exact,
        &NoProgress,
    )
    .unwrap()
    .0
}

/// One cell of `shape` (the identity map) carrying `x + y/2 − z/4`.
fn linear_cell(shape: Shape) -> Arc<PreparedDataset> {
    let poly = Poly::from_fn(shape.family(), 1, |e| match e {
        [1, 0, 0] => 1.0,
        [0, 1, 0] => 0.5,
        [0, 0, 1] => -0.25,
        _ => 0.0,
    })
    .unwrap();
    Arc::new(PreparedDataset::new(Dataset {
        source: format!("linear {shape:?}"),
        field: "f".into(),
        cells: vec![Cell::new(shape, Affine::IDENTITY, poly).unwrap()],
        field_range: [-1.75, 1.75],
        fit_residual: 0.0,
        geometry_deviation: 0.0,
        about: Vec::new(),
    }))
}

#[test]
fn a_linear_field_is_drawn_exactly_on_every_shape() {
    for shape in Shape::ALL {
        let data = linear_cell(shape);
        // A slice through the middle of each element.
        let iso = match shape {
            Shape::Hexahedron => 0.1,
            Shape::Tetrahedron => -0.5,
            Shape::Wedge => -0.25,
        };
        let exact = render(ExactBackend, &data, iso);
        println!("{shape:?}: {} pixels hit", exact.hits());
        assert!(exact.hits() > 50, "{shape:?}: the plane is in view");
        let linear = render(LinearBackend { subdiv: 2 }, &data, iso);
        let m = metrics::compare(&linear, &exact, data.diameter()).unwrap();
        // Only pixels at the cell's edges may differ (a ray through an edge).
        assert!(m.holes <= 0.01 && m.false_hits <= 0.01, "{shape:?}: {m}");
        assert!(
            m.depth_p99 <= 1e-9 && m.normal_p99_deg <= 1e-3,
            "{shape:?}: {m}"
        );
    }
}

#[test]
fn depth_error_shrinks_as_the_sub_cells_do() {
    let data = Arc::new(PreparedDataset::new(builtin::builtin("tangle").unwrap()));
    let exact = render(ExactBackend, &data, 0.0);
    let errors: Vec<f64> = [1, 2, 4, 8]
        .into_iter()
        .map(|k| {
            let f = render(LinearBackend { subdiv: k }, &data, 0.0);
            let m = metrics::compare(&f, &exact, data.diameter()).unwrap();
            println!("K = {k}: {m}");
            m.depth_median
        })
        .collect();
    assert!(errors.windows(2).all(|w| w[1] < w[0]), "{errors:?}");
    assert!(errors[3] < errors[0] / 10.0, "{errors:?}");
}

#[test]
fn a_subdivision_out_of_range_is_an_error() {
    let data = linear_cell(Shape::Hexahedron);
    let isos = Isovalues::new(vec![0.0]).unwrap();
    for k in [0, ihos_cpu::linear::MAX_SUBDIV + 1] {
        let err = LinearBackend { subdiv: k }
            .phase1(&data, &isos, &Params::default(), &NoProgress)
            .unwrap_err();
        assert!(
            err.to_string().contains(&format!("subdiv {k}: expected")),
            "{err}"
        );
    }
}
