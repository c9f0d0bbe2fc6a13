//! The hard-case suite (`docs/hard-cases.md`): every case of the catalogue on every method —
//! the exact renderer, iHOS on the CPU and on the GPU (lavapipe in CI), both depth modes —
//! against its independent reference, with the case's bounds; and no NaN or infinity in any
//! output. `cargo test -p ihos-hard -- --nocapture --test-threads=1` prints the catalogue's table
//! (with more threads the groups' lines interleave).
//!
//! The catalogue runs as [`GROUPS`] tests, every `GROUPS`-th case each, with a GPU renderer
//! each: the test harness runs them side by side and hands the next group to the thread that
//! is free, so that lavapipe, which draws a small frame in one thread, keeps both cores of CI
//! busy (docs/performance.md "CI time").

use ihos_gpu::{GpuContext, GpuRenderer};
use ihos_hard::{TABLE_HEADER, hard_cases, run_case};

/// The size the cases are drawn at: the GPU rows (lavapipe in CI) cost in proportion to the
/// pixels, and at 64² the reference of every case but those of [`OTHER_SIZES`] covers the
/// 300 pixels a case needs (`ihos_hard::run::MIN_REFERENCE_PIXELS`).
const SIZE: u32 = 64;

/// Cases drawn at another size: `through-vertex`'s sphere covers 292 pixels at 64²;
/// `254-isovalues` crosses up to 254 sheets per ray, which makes its GPU frames on lavapipe 60
/// times dearer per pixel than any other case's (over a third of the suite's time at 48²,
/// docs/performance.md "CI time"), and at 48² it still covers 422 pixels.
const OTHER_SIZES: [(&str, u32); 2] = [("through-vertex", 96), ("254-isovalues", 48)];

/// The tests the catalogue is dealt into.
const GROUPS: usize = 4;

/// Runs the cases whose index in the catalogue leaves `group` divided by [`GROUPS`], and
/// fails with every case outside its bounds.
fn cases_meet_their_bounds(group: usize) {
    let mut gpu =
        ihos_testkit::device_or_skip(GpuContext::new, GpuContext::describe).map(GpuRenderer::new);
    let mut failures = Vec::new();
    println!("{TABLE_HEADER}");
    for case in hard_cases().into_iter().skip(group).step_by(GROUPS) {
        let started = std::time::Instant::now();
        let size = OTHER_SIZES
            .iter()
            .find(|(name, _)| *name == case.name)
            .map_or(SIZE, |&(_, size)| size);
        let run = run_case(&case, size, gpu.as_mut()).unwrap_or_else(|e| panic!("{e}"));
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
fn cases_0_4_8_and_so_on_meet_their_bounds_on_every_method() {
    cases_meet_their_bounds(0);
}

#[test]
fn cases_1_5_9_and_so_on_meet_their_bounds_on_every_method() {
    cases_meet_their_bounds(1);
}

#[test]
fn cases_2_6_10_and_so_on_meet_their_bounds_on_every_method() {
    cases_meet_their_bounds(2);
}

#[test]
fn cases_3_7_11_and_so_on_meet_their_bounds_on_every_method() {
    cases_meet_their_bounds(3);
}
