//! Reader throughput (MB/s and cells/s), fitting cost per cell by shape and degree, and the
//! interval-tree query at 35,000 cells. `cargo bench -p ihos-bench --bench readers`.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ihos_mesh::fit::{equispaced_nodes, gauss_legendre_01, tensor_nodes};
use ihos_mesh::vtu::{self, ReadOptions};
use ihos_mesh::{Fitter, Shape, builtin, gmsh, mfem, pyfr};
use ihos_testkit::poly::Rng;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data")
        .join(name)
}

fn readers(c: &mut Criterion) {
    let large = vtu::to_bytes(&builtin::builtin("large").unwrap());
    let mut files: Vec<(String, Vec<u8>)> = [
        "pyfr-tgv-hex-p4.vtu",
        "ngsolve-tet-p4.vtu",
        "ngsolve-tet-p4-ascii.vtu",
        "ngsolve-prism-p4-zlib-base64.vtu",
    ]
    .iter()
    .map(|f| (f.to_string(), std::fs::read(data(f)).unwrap()))
    .collect();
    files.push(("large (written by ihos)".into(), large));
    let mut g = c.benchmark_group("read");
    for (name, bytes) in &files {
        let cells = vtu::read_bytes(name, bytes, &ReadOptions::default())
            .unwrap()
            .cells
            .len();
        g.throughput(Throughput::Bytes(bytes.len() as u64));
        g.bench_function(
            format!("{name} ({cells} cells, {:.1} MB)", bytes.len() as f64 / 1e6),
            |b| {
                b.iter(|| {
                    vtu::read_bytes(name, black_box(bytes), &ReadOptions::default()).unwrap()
                });
            },
        );
    }
    let (mesh, gf) = (
        std::fs::read_to_string(data("mfem-tgv-hex-p4.mesh")).unwrap(),
        std::fs::read_to_string(data("mfem-tgv-hex-p4-rho.gf")).unwrap(),
    );
    g.throughput(Throughput::Bytes((mesh.len() + gf.len()) as u64));
    g.bench_function("mfem-tgv-hex-p4 (512 cells)", |b| {
        b.iter(|| mfem::read_str("m", black_box(&mesh), "g", &gf, 0, false).unwrap())
    });
    // PyFR's own files against its export of the same solution (density, native order).
    for (mesh, soln, export) in [
        (
            "pyfr/box3.pyfrm",
            "pyfr/dev-0.50.pyfrs",
            "pyfr/dev-0.50.vtu",
        ),
        (
            "pyfr/curved/annulus.pyfrm",
            "pyfr/curved/curved-0.02.pyfrs",
            "pyfr/curved/curved-0.02.vtu",
        ),
    ] {
        let (m, s) = (
            std::fs::read(data(mesh)).unwrap(),
            std::fs::read(data(soln)).unwrap(),
        );
        let vtu = std::fs::read(data(export)).unwrap();
        let opts = ReadOptions::default();
        g.throughput(Throughput::Bytes((m.len() + s.len()) as u64));
        g.bench_function(format!("{soln} + mesh (native)"), |b| {
            b.iter(|| pyfr::read_bytes("m", black_box(&m), "s", &s, &opts).unwrap())
        });
        let density = ReadOptions {
            field: Some("Density".into()),
            ..ReadOptions::default()
        };
        g.throughput(Throughput::Bytes(vtu.len() as u64));
        g.bench_function(format!("{export} (its pyfr export)"), |b| {
            b.iter(|| vtu::read_bytes("v", black_box(&vtu), &density).unwrap())
        });
    }
    // Gmsh's text against the same cells written as a .vtu by ihos.
    for file in ["gmsh/hex-o3.nodedata.msh", "gmsh/tet-o4.interp.msh"] {
        let text = std::fs::read(data(file)).unwrap();
        let opts = ReadOptions::default();
        let ds = gmsh::read_bytes("g", &text, 0, &opts).unwrap();
        g.throughput(Throughput::Bytes(text.len() as u64));
        g.bench_function(format!("{file} ({} cells)", ds.cells.len()), |b| {
            b.iter(|| gmsh::read_bytes("g", black_box(&text), 0, &opts).unwrap())
        });
        let vtu = vtu::to_bytes(&ds);
        g.throughput(Throughput::Bytes(vtu.len() as u64));
        g.bench_function(format!("{file} written as .vtu by ihos"), |b| {
            b.iter(|| vtu::read_bytes("v", black_box(&vtu), &opts).unwrap())
        });
    }
    g.finish();
}

fn fitting(c: &mut Criterion) {
    let mut g = c.benchmark_group("fit one cell");
    let mut rng = Rng::new(3);
    for shape in Shape::ALL {
        for n in [2, 4, 6, 8] {
            let nodes = match shape {
                Shape::Hexahedron => tensor_nodes(&gauss_legendre_01(n)),
                _ => equispaced_nodes(shape, n),
            };
            let fitter = Fitter::new(shape, n, &nodes).unwrap();
            let values: Vec<f64> = nodes.iter().map(|_| rng.uniform(-1.0, 1.0)).collect();
            g.bench_function(format!("{shape:?} degree {n}"), |b| {
                b.iter(|| fitter.fit(black_box(&values)).unwrap())
            });
        }
    }
    g.finish();
}

fn culling(c: &mut Criterion) {
    let ds = builtin::builtin("large").unwrap();
    let tree = ds.range_tree();
    let ranges = ds.cell_ranges();
    let mut g = c.benchmark_group("active cells, large (34,912 cells)");
    for iso in [0.75, 1.0] {
        let active = tree.query(iso).len();
        g.bench_function(format!("interval tree, iso {iso} ({active} active)"), |b| {
            b.iter(|| {
                let mut k = 0;
                tree.stab(black_box(iso), |_| k += 1);
                k
            })
        });
        g.bench_function(format!("brute force, iso {iso}"), |b| {
            b.iter(|| {
                ranges
                    .iter()
                    .filter(|r| r[0] <= black_box(iso) && iso <= r[1])
                    .count()
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(Duration::from_millis(300)).measurement_time(Duration::from_secs(1)).sample_size(10);
    targets = readers, fitting, culling
}
criterion_main!(benches);
