//! Generated vs naive evaluation, f32 and f64, for each family at degrees 3, 6 and 10, and
//! the cost of value+gradient and value+directional derivative relative to value alone.
//!
//! `cargo bench -p ihos-bench --bench eval`; each measurement evaluates 256 points and sums
//! every output, so no part of an evaluator is optimised away.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use ihos_poly::{Evaluators, Family, Real, oracle};
use ihos_testkit::poly::{Rng, random_poly};

const POINTS: usize = 256;

fn bench_scalar<T: Real>(c: &mut Criterion, ty: &str, family: Family, n: u32, cvt: fn(f64) -> T) {
    let mut rng = Rng::new(u64::from(n) * 31 + u64::from(family.code()));
    let poly = random_poly(&mut rng, family, n);
    let coeffs: Vec<T> = poly.coeffs().iter().map(|&x| cvt(x)).collect();
    let pts: Vec<[T; 3]> = (0..POINTS).map(|_| rng.point(1.0).map(cvt)).collect();
    let dir = [0.3, -0.5, 0.8].map(cvt);
    let e = Evaluators::<T>::new(family, n).unwrap();
    let mut g = c.benchmark_group(format!("{family}{n}/{ty}"));
    g.bench_function("value", |b| {
        b.iter(|| {
            pts.iter()
                .fold(T::ZERO, |acc, &p| acc + (e.value)(black_box(&coeffs), p))
        });
    });
    g.bench_function("value_dir", |b| {
        b.iter(|| {
            pts.iter().fold(T::ZERO, |acc, &p| {
                let (v, dd) = (e.value_dir)(black_box(&coeffs), p, dir);
                acc + v + dd
            })
        });
    });
    g.bench_function("value_grad", |b| {
        b.iter(|| {
            pts.iter().fold(T::ZERO, |acc, &p| {
                let (v, [gx, gy, gz]) = (e.value_grad)(black_box(&coeffs), p);
                acc + v + gx + gy + gz
            })
        });
    });
    g.bench_function("naive_value", |b| {
        b.iter(|| {
            pts.iter().fold(T::ZERO, |acc, &p| {
                acc + oracle::value(family, n, black_box(&coeffs), p)
            })
        });
    });
    g.finish();
}

fn evaluators(c: &mut Criterion) {
    for family in Family::ALL {
        for n in [3, 6, 10] {
            bench_scalar::<f64>(c, "f64", family, n, |x| x);
            bench_scalar::<f32>(c, "f32", family, n, |x| x as f32);
        }
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(800))
        .sample_size(20);
    targets = evaluators
}
criterion_main!(benches);
