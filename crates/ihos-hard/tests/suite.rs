//! The hard-case suite (`docs/hard-cases.md`): every case of the catalogue on every method —
//! the exact renderer, iHOS on the CPU and on the GPU (lavapipe in CI), both depth modes —
//! against its independent reference, with the case's bounds; and no NaN or infinity in any
//! output. `cargo test -p ihos-hard -- --nocapture` prints the catalogue's table.
//!
//! The cases are shared out between two tests that the harness runs side by side: each takes
//! the next case nobody has taken until none is left, so together they run every case once
//! (and one alone, as under `--test-threads=1`, runs them all). Most of a case's time is the
//! GPU's rows, which lavapipe runs on one core, so two at a time halve the suite's time.

use std::sync::atomic::{AtomicUsize, Ordering};

use ihos_gpu::{GpuContext, GpuRenderer};
use ihos_hard::{TABLE_HEADER, hard_cases, run_case};

const SIZE: u32 = 96;

/// The index into the catalogue of the next case not yet taken by a worker.
static NEXT: AtomicUsize = AtomicUsize::new(0);

/// Runs cases until every one has been taken, then fails with every bound this worker's cases
/// broke. The GPU device is opened at the first case taken.
fn work() {
    let cases = hard_cases();
    let mut gpu: Option<Option<GpuRenderer>> = None;
    let mut failures = Vec::new();
    println!("{TABLE_HEADER}");
    while let Some(case) = cases.get(NEXT.fetch_add(1, Ordering::Relaxed)) {
        let gpu = gpu.get_or_insert_with(|| {
            ihos_testkit::device_or_skip(GpuContext::new, GpuContext::describe)
                .map(GpuRenderer::new)
        });
        let started = std::time::Instant::now();
        let run = run_case(case, SIZE, gpu.as_mut()).unwrap_or_else(|e| panic!("{e}"));
        for row in &run.rows {
            println!("{}", row.table_line(case.name));
        }
        println!(
            "{}: {:.1?} for every method; {}",
            case.name,
            started.elapsed(),
            case.known.unwrap_or("strict bounds")
        );
        failures.extend(run.failures);
    }
    assert!(
        failures.is_empty(),
        "outside their bounds:\n{}",
        failures.join("\n")
    );
}

#[test]
fn every_hard_case_meets_its_bounds_on_every_method_worker_1() {
    work();
}

#[test]
fn every_hard_case_meets_its_bounds_on_every_method_worker_2() {
    work();
}
