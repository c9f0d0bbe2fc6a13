//! [`CpuBackend`] and [`ExactBackend`]: the CPU's implementations of [`ihos_core::Backend`].

use std::sync::Arc;

use ihos_core::{
    Backend, Camera, CoreError, DatasetId, DepthMode, Frame, Isovalues, Layers, Params,
    Phase1Stats, Phase2Stats, PreparedDataset, Progress, Samples,
};

use crate::bvh::Bvh;

/// Errors of the CPU backends.
#[derive(Debug, thiserror::Error)]
pub enum CpuError {
    /// Surfaces drawn with a dataset other than the one they were made from.
    #[error("these surfaces were made from another dataset; run phase 1 on this one first")]
    WrongDataset,
    /// A frame or input the shared types refuse.
    #[error(transparent)]
    Core(#[from] CoreError),
}

/// Surfaces of `dataset` may be drawn with `data` only if it is the same dataset.
fn same_dataset(dataset: DatasetId, data: &PreparedDataset) -> Result<(), CpuError> {
    if dataset == data.id() {
        Ok(())
    } else {
        Err(CpuError::WrongDataset)
    }
}

/// The certified method's count of pixels it could not verify and drew by exact root
/// isolation (its hits' failures and its holes): its unit, singular and plural.
pub const TRACED_EXACTLY: (&str, &str) = ("traced exactly", "traced exactly");

/// A frame with its phase-2 counts: `quads` drawn, the phase-2 pass's fragments and
/// refinements where it ran one, its hit pixels.
fn drawn(frame: Frame, quads: u64, pass: Option<crate::phase2::Stats>) -> (Frame, Phase2Stats) {
    let hits = frame.hits();
    (
        frame,
        Phase2Stats {
            quads,
            hits,
            work: pass.map(|s| s.work_counts(true)).unwrap_or_default(),
        },
    )
}

/// Phase 1's samples on the CPU, tagged with their dataset: thinned to the quads phase 2
/// draws ([`crate::thinning`]).
#[derive(Clone, Debug)]
pub struct CpuSurfaces {
    dataset: DatasetId,
    isos: Isovalues,
    /// How many samples phase 1 projected onto the surfaces (before thinning).
    projected: usize,
    /// The samples phase 2 draws.
    pub samples: Samples,
}

/// The iHOS method on the CPU: [`crate::phase1::project_seeds`] and [`crate::phase2::render`] on
/// rayon's threads.
#[derive(Clone, Copy, Debug, Default)]
pub struct CpuBackend;

impl Backend for CpuBackend {
    type Data = Arc<PreparedDataset>;
    type Surfaces = CpuSurfaces;
    type Error = CpuError;

    fn describe(&self) -> String {
        format!("cpu ({} threads)", rayon::current_num_threads())
    }

    fn upload(&mut self, data: &Arc<PreparedDataset>) -> Result<Self::Data, CpuError> {
        Ok(Arc::clone(data))
    }

    fn phase1(
        &mut self,
        data: &Self::Data,
        isos: &Isovalues,
        params: &Params,
        progress: &dyn Progress,
    ) -> Result<CpuSurfaces, CpuError> {
        let (samples, projected) =
            crate::phase1::project_seeds_thinned(data, isos, params, progress);
        Ok(CpuSurfaces {
            dataset: data.id(),
            isos: isos.clone(),
            projected,
            samples,
        })
    }

    fn phase1_stats(&mut self, s: &CpuSurfaces) -> Result<Phase1Stats, CpuError> {
        Ok(Phase1Stats {
            pairs: s.samples.pairs,
            seeds: s.samples.seeds,
            samples: s.projected,
        })
    }

    fn phase2(
        &mut self,
        data: &Self::Data,
        surfaces: &CpuSurfaces,
        camera: &Camera,
        size: (u32, u32),
        params: &Params,
        depth: DepthMode,
        _: &dyn Progress,
    ) -> Result<(Frame, Phase2Stats), CpuError> {
        same_dataset(surfaces.dataset, data)?;
        let (frame, stats) = crate::phase2::render(
            data.dataset(),
            &surfaces.samples,
            &surfaces.isos,
            camera,
            size,
            params,
            depth,
        )?;
        Ok(drawn(
            frame,
            surfaces.samples.samples.len() as u64,
            Some(stats),
        ))
    }

    fn phase2_layers(
        &mut self,
        data: &Self::Data,
        surfaces: &CpuSurfaces,
        camera: &Camera,
        size: (u32, u32),
        params: &Params,
        opaque: &[bool],
        merge: f64,
    ) -> Result<Option<(Layers, Phase2Stats)>, CpuError> {
        same_dataset(surfaces.dataset, data)?;
        let (layers, stats) = crate::phase2::layers(
            data.dataset(),
            &surfaces.samples,
            &surfaces.isos,
            camera,
            size,
            params,
            opaque,
            merge,
        )?;
        let hits = layers.hits();
        Ok(Some((
            layers,
            Phase2Stats {
                quads: surfaces.samples.samples.len() as u64,
                hits,
                work: stats.work_counts(false),
            },
        )))
    }
}

/// The exact renderer's "phase 1": the active cells of the isovalues and a BVH over them.
#[derive(Clone, Debug)]
pub struct ExactSurfaces {
    dataset: DatasetId,
    isos: Isovalues,
    bvh: Bvh,
    pairs: usize,
}

/// The exact f64 ray caster ([`crate::exact`]) as a backend: phase 1 builds the BVH over the
/// active cells, phase 2 casts one ray per pixel (ignoring the iHOS parameters and depth mode:
/// its depth is the exact hit's).
#[derive(Clone, Copy, Debug, Default)]
pub struct ExactBackend;

impl Backend for ExactBackend {
    type Data = Arc<PreparedDataset>;
    type Surfaces = ExactSurfaces;
    type Error = CpuError;

    fn describe(&self) -> String {
        CpuBackend.describe()
    }

    fn upload(&mut self, data: &Arc<PreparedDataset>) -> Result<Self::Data, CpuError> {
        Ok(Arc::clone(data))
    }

    fn phase1(
        &mut self,
        data: &Self::Data,
        isos: &Isovalues,
        _: &Params,
        _: &dyn Progress,
    ) -> Result<ExactSurfaces, CpuError> {
        let pairs = data.pairs(isos);
        Ok(ExactSurfaces {
            dataset: data.id(),
            isos: isos.clone(),
            bvh: Bvh::over(&data.dataset().cells, PreparedDataset::cells_of(&pairs)),
            pairs: pairs.len(),
        })
    }

    fn phase1_stats(&mut self, s: &ExactSurfaces) -> Result<Phase1Stats, CpuError> {
        Ok(Phase1Stats {
            pairs: s.pairs,
            ..Phase1Stats::default()
        })
    }

    fn phase2(
        &mut self,
        data: &Self::Data,
        surfaces: &ExactSurfaces,
        camera: &Camera,
        (width, height): (u32, u32),
        params: &Params,
        _: DepthMode,
        progress: &dyn Progress,
    ) -> Result<(Frame, Phase2Stats), CpuError> {
        same_dataset(surfaces.dataset, data)?;
        let frame = crate::exact::render(
            data.dataset(),
            &surfaces.bvh,
            &surfaces.isos,
            camera,
            (width, height),
            &params.clip,
            progress,
        )?;
        Ok(drawn(frame, 0, None))
    }

    fn phase2_layers(
        &mut self,
        data: &Self::Data,
        surfaces: &ExactSurfaces,
        camera: &Camera,
        size: (u32, u32),
        params: &Params,
        opaque: &[bool],
        merge: f64,
    ) -> Result<Option<(Layers, Phase2Stats)>, CpuError> {
        same_dataset(surfaces.dataset, data)?;
        let layers = crate::exact::layers(
            data.dataset(),
            &surfaces.bvh,
            &surfaces.isos,
            camera,
            size,
            &params.clip,
            opaque,
            merge,
        )?;
        let hits = layers.hits();
        Ok(Some((
            layers,
            Phase2Stats {
                hits,
                ..Phase2Stats::default()
            },
        )))
    }
}

/// The linearised baseline's "phase 1": the triangles of the isovalues.
#[derive(Clone, Debug)]
pub struct LinearSurfaces {
    dataset: DatasetId,
    pairs: usize,
    subcells: usize,
    /// The triangles.
    pub triangles: Vec<crate::linear::Triangle>,
}

/// What today's tools show ([`crate::linear`]): each active cell cut into `subdiv³`
/// sub-cells, marching tetrahedra, the triangles ray cast. Phase 1 triangulates (per
/// isovalue set), phase 2 casts the rays (ignoring the iHOS parameters and depth mode).
#[derive(Clone, Copy, Debug)]
pub struct LinearBackend {
    /// Sub-cells a side (`K`).
    pub subdiv: u32,
}

impl Backend for LinearBackend {
    type Data = Arc<PreparedDataset>;
    type Surfaces = LinearSurfaces;
    type Error = CpuError;

    fn describe(&self) -> String {
        CpuBackend.describe()
    }

    fn upload(&mut self, data: &Arc<PreparedDataset>) -> Result<Self::Data, CpuError> {
        Ok(Arc::clone(data))
    }

    fn phase1(
        &mut self,
        data: &Self::Data,
        isos: &Isovalues,
        _: &Params,
        _: &dyn Progress,
    ) -> Result<LinearSurfaces, CpuError> {
        let pairs = data.pairs(isos).len();
        Ok(LinearSurfaces {
            dataset: data.id(),
            pairs,
            subcells: pairs * (self.subdiv as usize).pow(3),
            triangles: crate::linear::triangulate(data, isos, self.subdiv)?,
        })
    }

    fn phase1_stats(&mut self, s: &LinearSurfaces) -> Result<Phase1Stats, CpuError> {
        Ok(Phase1Stats {
            pairs: s.pairs,
            seeds: s.subcells,
            samples: s.triangles.len(),
        })
    }

    fn phase2(
        &mut self,
        data: &Self::Data,
        surfaces: &LinearSurfaces,
        camera: &Camera,
        size: (u32, u32),
        params: &Params,
        _: DepthMode,
        _: &dyn Progress,
    ) -> Result<(Frame, Phase2Stats), CpuError> {
        same_dataset(surfaces.dataset, data)?;
        let frame = crate::linear::render(&surfaces.triangles, camera, size, &params.clip)?;
        Ok(drawn(frame, surfaces.triangles.len() as u64, None))
    }
}

/// The certified method's "phase 1": the iHOS samples and the exact renderer's BVH.
#[derive(Clone, Debug)]
pub struct CertifiedSurfaces {
    ihos: CpuSurfaces,
    exact: ExactSurfaces,
}

/// The certified method ([`crate::certified`]): the iHOS frame on the CPU (quad depth),
/// each hit verified and every other pixel traced exactly — the exact renderer's picture, to
/// [`crate::certified::CERTIFIED_DEPTH`]. Ignores the depth mode.
#[derive(Clone, Copy, Debug, Default)]
pub struct CertifiedBackend;

impl Backend for CertifiedBackend {
    type Data = Arc<PreparedDataset>;
    type Surfaces = CertifiedSurfaces;
    type Error = CpuError;

    fn describe(&self) -> String {
        CpuBackend.describe()
    }

    fn upload(&mut self, data: &Arc<PreparedDataset>) -> Result<Self::Data, CpuError> {
        Ok(Arc::clone(data))
    }

    fn phase1(
        &mut self,
        data: &Self::Data,
        isos: &Isovalues,
        params: &Params,
        progress: &dyn Progress,
    ) -> Result<CertifiedSurfaces, CpuError> {
        Ok(CertifiedSurfaces {
            ihos: CpuBackend.phase1(data, isos, params, progress)?,
            exact: ExactBackend.phase1(data, isos, params, progress)?,
        })
    }

    fn phase1_stats(&mut self, s: &CertifiedSurfaces) -> Result<Phase1Stats, CpuError> {
        CpuBackend.phase1_stats(&s.ihos)
    }

    fn phase2(
        &mut self,
        data: &Self::Data,
        surfaces: &CertifiedSurfaces,
        camera: &Camera,
        size: (u32, u32),
        params: &Params,
        _: DepthMode,
        progress: &dyn Progress,
    ) -> Result<(Frame, Phase2Stats), CpuError> {
        let (mut frame, stats) = CpuBackend.phase2(
            data,
            &surfaces.ihos,
            camera,
            size,
            params,
            DepthMode::Quad,
            progress,
        )?;
        let fallback = crate::certified::certify(
            data.dataset(),
            &surfaces.exact.bvh,
            &surfaces.exact.isos,
            camera,
            &params.clip,
            &mut frame,
        );
        let hits = frame.hits();
        Ok((
            frame,
            Phase2Stats {
                hits,
                work: {
                    let mut work = stats.work;
                    work.set(fallback, TRACED_EXACTLY.0, TRACED_EXACTLY.1);
                    work
                },
                ..stats
            },
        ))
    }
}
