//! Series of time steps: a `.pvd` collection (steps of one file, of two parts, of a `.pvtu`)
//! and PyFR solutions by pattern, each step read alone and equal to reading its file directly.

use ihos_mesh::vtu::{self, ReadOptions};
use ihos_mesh::{Dataset, pyfr};
use ihos_scene::DataSpec;
use ihos_scene::series::{Series, TimeSelection};
use ihos_testkit::data;

fn same(a: &Dataset, b: &Dataset) {
    assert_eq!(a.cells.len(), b.cells.len());
    for (x, y) in a.cells.iter().zip(&b.cells) {
        assert_eq!((x.shape, &x.to_world), (y.shape, &y.to_world));
        assert_eq!(x.poly.coeffs(), y.poly.coeffs());
    }
}

#[test]
fn a_collection_is_a_series_of_its_time_steps() {
    let spec = DataSpec::file(data("series.pvd"));
    let series = Series::open(&spec).unwrap_or_else(|e| panic!("{e}"));
    let times: Vec<f64> = series.steps.iter().map(|s| s.time).collect();
    assert_eq!(times, [0.0, 0.5, 1.0]);
    let read = |f: &str| vtu::read(&data(f), &ReadOptions::default()).unwrap();
    same(&series.load(0).unwrap(), &read("small-ascii.vtu"));
    // Two parts of one step: one dataset of both, in order.
    let both = series.load(1).unwrap();
    let (a, b) = (
        read("small-appended-raw.vtu"),
        read("small-zlib-base64.vtu"),
    );
    assert_eq!(both.cells.len(), a.cells.len() + b.cells.len());
    same(
        &both,
        &Dataset {
            cells: [a.cells, b.cells].concat(),
            ..both.clone()
        },
    );
    same(&series.load(2).unwrap(), &read("small.pvtu"));
    let cells: Vec<(f64, usize)> = series
        .datasets()
        .map(|(t, ds)| (t, ds.unwrap().cells.len()))
        .collect();
    assert_eq!(cells, [(0.0, 2), (0.5, 4), (1.0, 4)]);
    // Loading the collection's file reads its first step; a step beyond the last is named.
    same(
        &ihos_scene::data::load(&spec).unwrap(),
        &read("small-ascii.vtu"),
    );
    let err = vtu::read_step(&data("series.pvd"), 3, &ReadOptions::default()).unwrap_err();
    assert!(err.to_string().contains("no step 3 (it has 3)"), "{err}");
    assert_eq!(
        series.select(TimeSelection::Range(0.25, 2.0)),
        Ok(vec![1, 2])
    );
    assert_eq!(series.select(TimeSelection::Index(2)), Ok(vec![2]));
    assert!(
        series
            .select(TimeSelection::Range(3.0, 4.0))
            .unwrap_err()
            .contains("3 steps, t = 0 … 1")
    );
}

#[test]
fn pyfr_solutions_by_pattern_are_a_series_in_time_order() {
    let dir = data("pyfr/hexseries");
    for spec in [
        // A mesh and a pattern of solutions; a pattern alone (its mesh found beside it).
        DataSpec {
            soln: Some(dir.join("hex-*.pyfrs")),
            ..DataSpec::file(dir.join("box3.pyfrm"))
        },
        DataSpec::file(dir.join("hex-*.pyfrs")),
    ] {
        let series = Series::open(&spec).unwrap_or_else(|e| panic!("{e}"));
        let times: Vec<f64> = series.steps.iter().map(|s| s.time).collect();
        assert_eq!(times.len(), 4);
        for (t, want) in times.iter().zip([0.0, 0.1, 0.2, 0.3]) {
            assert!((t - want).abs() < 1e-12, "{times:?}");
        }
        // tcurr is 0.09999999999999999 for the 0.10 file: a range still finds it.
        assert_eq!(
            series.select(TimeSelection::Range(0.1, 0.2)),
            Ok(vec![1, 2])
        );
        let step = series.load(2).unwrap();
        let direct = pyfr::read(
            &dir.join("box3.pyfrm"),
            &dir.join("hex-0.20.pyfrs"),
            &ReadOptions::default(),
        )
        .unwrap();
        same(&step, &direct);
        assert!(step.about[0].contains("t = 0.2"), "{:?}", step.about);
    }
    let none = DataSpec::file(dir.join("nothing-*.pyfrs"));
    let err = Series::open(&none).unwrap_err().to_string();
    assert!(err.contains("nothing-*.pyfrs: no file matches"), "{err}");
}

#[test]
fn a_gmsh_view_at_three_times_is_a_series() {
    let spec = DataSpec::file(data("gmsh/hex-o3.timeseries.msh"));
    let series = Series::open(&spec).unwrap_or_else(|e| panic!("{e}"));
    let times: Vec<f64> = series.steps.iter().map(|s| s.time).collect();
    assert_eq!(times, [0.0, 0.5, 1.25]);
    let direct = ihos_mesh::gmsh::read_step(
        &data("gmsh/hex-o3.timeseries.msh"),
        2,
        &ReadOptions::default(),
    )
    .unwrap();
    same(&series.load(2).unwrap(), &direct);
}

/// `(x, y, z, value)` rows of a probes file.
fn probes(path: &std::path::Path) -> Vec<([f64; 3], f64)> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('x'))
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|s| s.parse().unwrap()).collect();
            ([f[0], f[1], f[2]], f[3])
        })
        .collect()
}

#[test]
fn an_mfem_paraview_collection_is_a_series_with_mfems_values_at_each_step() {
    // PyMFEM 4.10's ParaViewDataCollection: .pvd, a .pvtu per cycle, Lagrange cells of order 3
    // (tests/data/mfem-pv/README.md); at each step MFEM's GridFunction::GetValue at 30 points.
    for kind in ["hex", "tet"] {
        let dir = data(&format!("mfem-pv/{kind}"));
        let series = Series::open(&DataSpec::file(dir.join("run/run.pvd"))).unwrap();
        let times: Vec<f64> = series.steps.iter().map(|s| s.time).collect();
        assert_eq!(times, [0.0, 0.5, 1.0, 1.5]);
        for (k, (_, ds)) in series.datasets().enumerate() {
            let ds = ds.unwrap_or_else(|e| panic!("{e}"));
            let range = ds.field_range[1] - ds.field_range[0];
            let mut worst: f64 = 0.0;
            for (x, want) in probes(&dir.join(format!("run.step{k}.probes.csv"))) {
                let c = ds
                    .locate(x, 1e-9)
                    .unwrap_or_else(|| panic!("{kind} step {k}: {x:?}"));
                worst = worst.max((ds.cells[c].value_at(x).unwrap() - want).abs() / range);
            }
            assert!(
                worst < 1e-10,
                "{kind} step {k}: {worst:.1e} of the range from MFEM's value"
            );
        }
    }
}
