//! [`Backend`]: what the CPU and GPU backends (and the exact renderer) implement, and the
//! work counts and timings they report in one shape.

use std::sync::Arc;
use std::time::Duration;

use crate::{Camera, DepthMode, Frame, Isovalues, Layers, Params, PreparedDataset};

/// Progress of long work, reported by a backend from its worker threads. The caller decides
/// how to show it (the CLI draws a bar on a terminal); a library never prints.
pub trait Progress: Sync {
    /// Work of `total` units named `what` begins.
    fn start(&self, what: &'static str, total: u64);
    /// `n` more units are done.
    fn advance(&self, n: u64);
    /// The work is finished.
    fn finish(&self);
    /// Whether the caller no longer wants the result (an interactive viewer whose user has
    /// moved on). The exact renderer checks it between image rows and stops early,
    /// failing with [`crate::CoreError::Cancelled`]; never cancelled by default.
    fn cancelled(&self) -> bool {
        false
    }
}

/// Reports nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn start(&self, _: &'static str, _: u64) {}
    fn advance(&self, _: u64) {}
    fn finish(&self) {}
}

/// What phase 1 did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Phase1Stats {
    /// (cell, isovalue) pairs whose cell range contains the isovalue.
    pub pairs: usize,
    /// Seeds placed in them.
    pub seeds: usize,
    /// Samples that landed on the surface inside their cell.
    pub samples: usize,
}

/// What phase 2 did: what every backend counts, and the counts of its own work.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Phase2Stats {
    /// Quads drawn (samples, or triangles for the linearised baseline).
    pub quads: u64,
    /// Pixels showing a surface.
    pub hits: usize,
    /// The backend's own work counts, in the order it reports them (the CPU backend: its
    /// fragments, refinements, holes filled, hits brought forward; the certified method: the
    /// pixels traced exactly). Backends count different things: none is required.
    pub work: WorkCounts,
}

/// The units of the work counts backends report ([`WorkCounts`]): singular, plural. Backends
/// that count the same thing use the same unit, so that reports compare them side by side.
pub mod units {
    /// Fragments: a quad covering a pixel whose ray passes the tests before Newton's method
    /// (on the GPU counted the same way, where the caller asks).
    pub const FRAGMENTS: (&str, &str) = ("fragment", "fragments");
    /// Fragments refined along their ray (Newton's steps run), and the mending's refinements
    /// from neighbours' hits.
    pub const REFINED: (&str, &str) = ("refined", "refined");
    /// Pixels that no fragment hit, filled from a neighbour's hit.
    pub const FILLED: (&str, &str) = ("hole filled", "holes filled");
    /// Pixels whose hit was replaced by a nearer one of a neighbour's sheet.
    pub const NEARER: (&str, &str) = ("brought forward", "brought forward");
}

/// Most work counts a backend reports ([`WorkCounts`]).
pub const MAX_WORK_COUNTS: usize = 6;

/// One work count: how many, and its unit, singular and plural (`1 hole filled`, `3 holes
/// filled`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WorkCount {
    /// How many.
    pub n: u64,
    /// The unit for one.
    pub one: &'static str,
    /// The unit for any other number; what [`WorkCounts::get`] looks for.
    pub many: &'static str,
}

impl std::fmt::Display for WorkCount {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let unit = if self.n == 1 { self.one } else { self.many };
        write!(f, "{} {unit}", self.n)
    }
}

/// A backend's work counts: up to [`MAX_WORK_COUNTS`], in order. `Copy`, so that reports
/// stay plain values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WorkCounts {
    counts: [Option<WorkCount>; MAX_WORK_COUNTS],
}

impl WorkCounts {
    /// Adds `n` of `one`/`many` (its plural), replacing a count of the same unit; beyond
    /// [`MAX_WORK_COUNTS`] units the count is dropped.
    pub fn set(&mut self, n: u64, one: &'static str, many: &'static str) {
        let count = WorkCount { n, one, many };
        let slot = self
            .counts
            .iter()
            .position(|c| c.is_none_or(|c| c.many == many));
        if let Some(k) = slot {
            self.counts[k] = Some(count);
        }
    }

    /// The count of the unit `many` (its plural), where the backend reports one.
    pub fn get(&self, many: &str) -> Option<u64> {
        self.iter().find(|c| c.many == many).map(|c| c.n)
    }

    /// The counts, in order.
    pub fn iter(&self) -> impl Iterator<Item = &WorkCount> {
        self.counts.iter().flatten()
    }
}

/// Wall-clock times of a render's steps. Phase times include waiting for the device; the
/// creation of GPU pipelines is reported apart (it happens once per pipeline in a backend's
/// life, on first use).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timings {
    /// Making the backend's copy of the dataset (the GPU upload; zero on the CPU).
    pub upload: Duration,
    /// Phase 1 (zero when the surfaces were reused).
    pub phase1: Duration,
    /// Phase 2, including reading the frame back.
    pub phase2: Duration,
    /// Creating shader modules and pipelines, excluded from the phase times.
    pub pipelines: Duration,
}

/// A renderer of prepared datasets: phase 1 per isovalue set, phase 2 per camera.
///
/// `Data` is the backend's form of a dataset (uploaded, on the GPU) and `Surfaces` phase 1's
/// result; both are tagged with the [`crate::DatasetId`] they came from, and phase 2 refuses
/// surfaces of another dataset.
pub trait Backend {
    /// The backend's form of a prepared dataset.
    type Data;
    /// Phase 1's result for one isovalue set.
    type Surfaces;
    /// What can go wrong.
    type Error: std::error::Error + Send + Sync + 'static;

    /// One line naming the backend and its device, e.g. `cpu (2 threads)`.
    fn describe(&self) -> String;

    /// The backend's copy of `data` (on the GPU: the upload).
    ///
    /// # Errors
    /// When the device cannot hold the data.
    fn upload(&mut self, data: &Arc<PreparedDataset>) -> Result<Self::Data, Self::Error>;

    /// Phase 1: the samples of `isos` (seed projection per active cell and isovalue).
    ///
    /// # Errors
    /// Device failures.
    fn phase1(
        &mut self,
        data: &Self::Data,
        isos: &Isovalues,
        params: &Params,
        progress: &dyn Progress,
    ) -> Result<Self::Surfaces, Self::Error>;

    /// What phase 1 found. On the GPU this reads phase 1's counters back (a wait for the
    /// device): ask for reports, not in a frame loop.
    ///
    /// # Errors
    /// Device failures.
    fn phase1_stats(&mut self, surfaces: &Self::Surfaces) -> Result<Phase1Stats, Self::Error>;

    /// Starts reading what phase 1 found without waiting for the device (the GPU copies its
    /// counters into buffers mapped once the device has done them), for
    /// [`Backend::phase1_stats_ready`] after the caller's own wait. Nothing by default.
    ///
    /// # Errors
    /// Device failures.
    fn request_phase1_stats(&mut self, surfaces: &Self::Surfaces) -> Result<(), Self::Error> {
        let _ = surfaces;
        Ok(())
    }

    /// What phase 1 found, where it can be had without waiting for the device (on the GPU,
    /// once [`Backend::request_phase1_stats`]'s read has arrived); `None` before. By default
    /// [`Backend::phase1_stats`].
    ///
    /// # Errors
    /// Device failures.
    fn phase1_stats_ready(
        &mut self,
        surfaces: &Self::Surfaces,
    ) -> Result<Option<Phase1Stats>, Self::Error> {
        self.phase1_stats(surfaces).map(Some)
    }

    /// Phase 2: the frame of `surfaces` seen by `camera`, `size` pixels.
    ///
    /// # Errors
    /// Surfaces of another dataset, an impossible frame size, device failures.
    #[expect(clippy::too_many_arguments, reason = "the inputs of one frame")]
    fn phase2(
        &mut self,
        data: &Self::Data,
        surfaces: &Self::Surfaces,
        camera: &Camera,
        size: (u32, u32),
        params: &Params,
        depth: DepthMode,
        progress: &dyn Progress,
    ) -> Result<(Frame, Phase2Stats), Self::Error>;

    /// Phase 2 for translucency: every surface crossing along each pixel's ray, front to
    /// back, through the first of a surface whose `opaque[surface]` is true; crossings of one
    /// surface within `merge` (a distance) are one. `None` where the backend does not draw
    /// layers (the default).
    ///
    /// # Errors
    /// As [`Backend::phase2`].
    #[expect(
        clippy::too_many_arguments,
        reason = "phase 2's inputs and the layers' rule"
    )]
    fn phase2_layers(
        &mut self,
        _data: &Self::Data,
        _surfaces: &Self::Surfaces,
        _camera: &Camera,
        _size: (u32, u32),
        _params: &Params,
        _opaque: &[bool],
        _merge: f64,
    ) -> Result<Option<(Layers, Phase2Stats)>, Self::Error> {
        Ok(None)
    }

    /// Time spent creating pipelines so far (GPU; zero elsewhere).
    fn pipeline_time(&self) -> Duration {
        Duration::ZERO
    }
}

/// A borrowed backend is a backend: a caller keeps its renderer (and its pipeline cache)
/// across sessions.
impl<B: Backend> Backend for &mut B {
    type Data = B::Data;
    type Surfaces = B::Surfaces;
    type Error = B::Error;

    fn describe(&self) -> String {
        (**self).describe()
    }

    fn upload(&mut self, data: &Arc<PreparedDataset>) -> Result<Self::Data, Self::Error> {
        (**self).upload(data)
    }

    fn phase1(
        &mut self,
        data: &Self::Data,
        isos: &Isovalues,
        params: &Params,
        progress: &dyn Progress,
    ) -> Result<Self::Surfaces, Self::Error> {
        (**self).phase1(data, isos, params, progress)
    }

    fn phase1_stats(&mut self, surfaces: &Self::Surfaces) -> Result<Phase1Stats, Self::Error> {
        (**self).phase1_stats(surfaces)
    }

    fn request_phase1_stats(&mut self, surfaces: &Self::Surfaces) -> Result<(), Self::Error> {
        (**self).request_phase1_stats(surfaces)
    }

    fn phase1_stats_ready(
        &mut self,
        surfaces: &Self::Surfaces,
    ) -> Result<Option<Phase1Stats>, Self::Error> {
        (**self).phase1_stats_ready(surfaces)
    }

    fn phase2(
        &mut self,
        data: &Self::Data,
        surfaces: &Self::Surfaces,
        camera: &Camera,
        size: (u32, u32),
        params: &Params,
        depth: DepthMode,
        progress: &dyn Progress,
    ) -> Result<(Frame, Phase2Stats), Self::Error> {
        (**self).phase2(data, surfaces, camera, size, params, depth, progress)
    }

    fn phase2_layers(
        &mut self,
        data: &Self::Data,
        surfaces: &Self::Surfaces,
        camera: &Camera,
        size: (u32, u32),
        params: &Params,
        opaque: &[bool],
        merge: f64,
    ) -> Result<Option<(Layers, Phase2Stats)>, Self::Error> {
        (**self).phase2_layers(data, surfaces, camera, size, params, opaque, merge)
    }

    fn pipeline_time(&self) -> Duration {
        (**self).pipeline_time()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn work_counts_keep_their_order_replace_by_unit_and_say_one_or_many() {
        let mut w = WorkCounts::default();
        w.set(7, "fragment", "fragments");
        w.set(1, "hole filled", "holes filled");
        w.set(9, "fragment", "fragments");
        assert_eq!(
            (w.get("fragments"), w.get("holes filled")),
            (Some(9), Some(1))
        );
        assert_eq!(w.get("refined"), None);
        let text: Vec<String> = w.iter().map(ToString::to_string).collect();
        assert_eq!(text, ["9 fragments", "1 hole filled"]);
        for k in 0..2 * MAX_WORK_COUNTS as u64 {
            let unit: &'static str =
                ["a", "b", "c", "d", "e", "f", "g", "h", "i", "j", "k", "l"][k as usize];
            w.set(k, unit, unit);
        }
        assert_eq!(w.iter().count(), MAX_WORK_COUNTS, "the rest dropped");
        assert_eq!(w.get("fragments"), Some(9), "the first kept");
    }
}
