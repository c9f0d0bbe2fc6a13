//! How a frame's cost grows with the data: the built-in `large` (34,912 cells) and subsets of
//! about 1k, 4k and 16k of its cells (a ball of cells around the domain's centre, so each
//! subset is one piece of the same flow), rendered on the CPU backend at 1024² with the
//! `paper-large` preset at the middle of the field's range, seen by one camera framing the
//! whole domain. Prints per subset the active cells, samples, pixels hit and the median phase
//! 1 and phase 2 times of three renders, and each time per active cell relative to the full
//! dataset's. `cargo bench -p ihos-cpu --bench growth`.

use std::sync::Arc;
use std::time::Duration;

use ihos_core::{Camera, DepthMode, Isovalues, NoProgress, Params, PreparedDataset, RenderSession};
use ihos_cpu::CpuBackend;
use ihos_mesh::{Dataset, builtin};

/// The `n` cells of `ds` nearest the centre of its bounding box.
fn ball(ds: &Dataset, n: usize) -> Dataset {
    let [lo, hi] = ds.bounds();
    let c = [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a]));
    let mut order: Vec<(f64, usize)> = ds
        .cells
        .iter()
        .enumerate()
        .map(|(k, cell)| (ihos_mesh::affine::dist(cell.to_world.b, c), k))
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    Dataset {
        source: format!("large, {n} cells"),
        cells: order[..n]
            .iter()
            .map(|&(_, k)| ds.cells[k].clone())
            .collect(),
        ..ds.clone()
    }
}

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn main() {
    let full = builtin::builtin("large").expect("a built-in");
    let camera = Camera::framing(full.bounds());
    let [f0, f1] = full.field_range;
    let isos = Isovalues::new(vec![0.5 * (f0 + f1)]).expect("a finite isovalue");
    let params = Params::preset("paper-large").expect("a preset");
    let size = (1024, 1024);
    println!(
        "| cells | active | samples | pixels hit | phase 1 | phase 2 | phase 1 per active cell | phase 2 per active cell |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut rows = Vec::new();
    for n in [1000, 4000, 16000, full.cells.len()] {
        let data = Arc::new(PreparedDataset::new(ball(&full, n)));
        let (mut p1, mut p2) = (Vec::new(), Vec::new());
        let mut last = None;
        for _ in 0..3 {
            // A fresh session each time, so that phase 1 runs in every repetition.
            let mut s = RenderSession::new(CpuBackend, Arc::clone(&data)).expect("an upload");
            let (frame, report) = s
                .render(&isos, &params, &camera, size, DepthMode::Quad, &NoProgress)
                .expect("a frame");
            p1.push(report.timings.phase1);
            p2.push(report.timings.phase2);
            last = Some((report, frame.hits()));
        }
        let (report, hits) = last.expect("three renders");
        rows.push((
            n,
            report.active_cells,
            report.phase1.samples,
            hits,
            median(p1),
            median(p2),
        ));
    }
    let &(_, active_full, _, _, p1_full, p2_full) = rows.last().expect("four rows");
    let per = |t: Duration, active: usize, full: Duration| {
        (t.as_secs_f64() / active as f64) / (full.as_secs_f64() / active_full as f64)
    };
    for (n, active, samples, hits, p1, p2) in rows {
        println!(
            "| {n} | {active} | {samples} | {hits} | {p1:.2?} | {p2:.2?} | {:.2}× | {:.2}× |",
            per(p1, active, p1_full),
            per(p2, active, p2_full)
        );
    }
}
