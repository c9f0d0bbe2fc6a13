//! Phase 1 samples lie on the isosurface within ε1 (relative to the field's range) and inside
//! their cells, for every built-in dataset and every shared file.

use ihos_core::constants::SEED_INSIDE_TOL;
use ihos_core::vec3::dot;
use ihos_core::{Isovalues, NoProgress, Params, PreparedDataset, seed_grid};
use ihos_cpu::phase1;
use ihos_mesh::{Dataset, builtin, mfem};
use ihos_testkit as common;

fn check(ds: &Dataset, iso: f64, params: &Params) -> usize {
    let data = PreparedDataset::new(ds.clone());
    let isos = Isovalues::new(vec![iso]).unwrap();
    let out = phase1::project_seeds(&data, &isos, params, &NoProgress);
    let tol = params.eps1 * (ds.field_range[1] - ds.field_range[0]);
    for s in &out.samples {
        let cell = &ds.cells[s.cell as usize];
        let local = cell.to_local.apply(s.position);
        assert!(
            cell.shape.contains(local, SEED_INSIDE_TOL),
            "{}: sample outside cell {}",
            ds.source,
            s.cell
        );
        let v = cell.value_at(s.position).unwrap();
        assert!(
            (v - iso).abs() <= tol,
            "{}: |f − iso| = {:e} > {tol:e}",
            ds.source,
            (v - iso).abs()
        );
        let n = s.normal;
        assert!(((n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt() - 1.0).abs() < 1e-12);
        for axis in s.half_axes {
            let len = dot(axis, axis).sqrt();
            assert!(len > 0.0 && len.is_finite() && dot(axis, n).abs() < 1e-9 * len);
        }
    }
    assert!(
        out.samples.len() > out.seeds / 50,
        "{}: only {} of {} seeds landed",
        ds.source,
        out.samples.len(),
        out.seeds
    );
    out.samples.len()
}

#[test]
fn samples_lie_on_the_surface_inside_their_cells() {
    let params = Params {
        n_s: 125,
        ..Params::default()
    };
    let mut sets = common::scenes();
    let mfem = mfem::read(
        &common::data("mfem-tgv-hex-p4.mesh"),
        &common::data("mfem-tgv-hex-p4-rho.gf"),
        0,
        false,
    );
    sets.push((mfem.unwrap(), 1.02));
    let large = builtin::builtin("large").unwrap();
    sets.push((large, 0.75));
    for (ds, iso) in &sets {
        let n = check(ds, *iso, &params);
        println!("{}: {n} samples at iso {iso}", ds.source);
    }
}

#[test]
fn seed_grids_hold_about_n_s_seeds_inside_every_shape() {
    for shape in ihos_mesh::Shape::ALL {
        let (seeds, h) = seed_grid(shape, 1000);
        assert!(
            (700..1400).contains(&seeds.len()),
            "{shape:?}: {}",
            seeds.len()
        );
        assert!(seeds.iter().all(|&p| shape.contains(p, 1e-12)));
        assert!(h > 0.0);
        // Vertex-centred: seeds on the element's faces (x = −1 for every shape).
        assert!(seeds.iter().any(|p| p[0] == -1.0) && seeds.iter().any(|p| p[2] == -1.0));
    }
}
