//! [`AnyBackend`]: every backend behind one type, chosen at run time by a [`Method`] and a
//! [`BackendChoice`] ([`AnyBackend::choose`], where the `auto` rule is written). The CLI, the
//! viewer, the sweep and the hard-case suite render through it.

use std::sync::Arc;
use std::time::Duration;

use ihos_core::{
    Backend, BackendChoice, Camera, DepthMode, Frame, Isovalues, Layers, Method, Params,
    Phase1Stats, Phase2Stats, PreparedDataset, Progress,
};
use ihos_cpu::{
    CertifiedBackend, CertifiedSurfaces, CpuBackend, CpuError, CpuSurfaces, ExactBackend,
    ExactSurfaces, LinearBackend, LinearSurfaces,
};
use ihos_gpu::{GpuContext, GpuDataset, GpuError, GpuRenderer, GpuSurfaces};

/// One of the backends: iHOS on the CPU or the GPU, the exact renderer, the certified method,
/// the linearised baseline.
pub enum AnyBackend {
    /// iHOS on the CPU.
    Cpu(CpuBackend),
    /// The exact renderer (CPU).
    Exact(ExactBackend),
    /// The certified method (CPU).
    Certified(CertifiedBackend),
    /// The linearised baseline (CPU).
    Linear(LinearBackend),
    /// iHOS on the GPU.
    Gpu(Box<GpuRenderer>),
}

/// [`AnyBackend`]'s copy of a dataset.
pub enum AnyData {
    /// The CPU backends share the prepared dataset.
    Cpu(Arc<PreparedDataset>),
    /// Uploaded to the GPU.
    Gpu(GpuDataset),
}

/// [`AnyBackend`]'s phase-1 result.
pub enum AnySurfaces {
    /// iHOS on the CPU.
    Cpu(CpuSurfaces),
    /// The exact renderer's.
    Exact(ExactSurfaces),
    /// The certified method's.
    Certified(CertifiedSurfaces),
    /// The linearised baseline's triangles.
    Linear(LinearSurfaces),
    /// iHOS on the GPU.
    Gpu(GpuSurfaces),
}

/// What an [`AnyBackend`] reports when it fails: the backend's own error, kept whole.
#[derive(Debug, thiserror::Error)]
pub enum BackendError {
    /// A CPU backend's.
    #[error(transparent)]
    Cpu(#[from] CpuError),
    /// The GPU backend's.
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// Data or surfaces made by another backend (a caller's mistake).
    #[error("data or surfaces of another backend")]
    Mismatch,
    /// The method does not run on the backend asked for.
    #[error("{} runs on the CPU only", what(*.0))]
    CpuOnly(Method),
}

/// The GPU backend's error among `error`'s causes (a scene's, a session's or a backend's
/// error, kept whole down to the device's), if there is one.
pub fn gpu_error<'e>(error: &'e (dyn std::error::Error + 'static)) -> Option<&'e GpuError> {
    let mut cause = Some(error);
    while let Some(e) = cause {
        if let Some(g) = e.downcast_ref::<GpuError>() {
            return Some(g);
        }
        // `BackendError::Gpu` is transparent: its causes skip the GPU error itself.
        if let Some(BackendError::Gpu(g)) = e.downcast_ref::<BackendError>() {
            return Some(g);
        }
        cause = e.source();
    }
    None
}

/// `method` in a message.
fn what(method: Method) -> &'static str {
    match method {
        Method::Ihos => "iHOS",
        Method::Exact => "the exact renderer",
        Method::Certified => "the certified method",
        Method::Linear => "the linearised baseline",
    }
}

/// Why [`AnyBackend::choose`] with [`BackendChoice::Auto`] took the CPU: to tell the user.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Fallback {
    /// Only a software adapter (e.g. lavapipe) was found; it runs the same shaders 8–25 times
    /// slower than the CPU backend's native code (docs/performance.md, "The GPU backend").
    SoftwareAdapter(String),
    /// No adapter could be opened.
    NoAdapter(String),
}

impl std::fmt::Display for Fallback {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Fallback::SoftwareAdapter(adapter) => write!(
                f,
                "only a software adapter was found ({adapter}): using the CPU backend, which is faster on this machine (the GPU backend can be forced)"
            ),
            Fallback::NoAdapter(why) => write!(f, "{why}; using the CPU backend"),
        }
    }
}

impl AnyBackend {
    /// The backend of `method` on `choice`, with `subdiv` sub-cells a side for the linearised
    /// baseline; the GPU, when one is wanted, from `gpu` (e.g. [`GpuContext::new`], or an
    /// application's own device through [`GpuContext::from_device`]). With
    /// [`BackendChoice::Auto`], iHOS runs on the GPU when its adapter is hardware, else on the
    /// CPU, with the reason returned; the other methods run on the CPU.
    ///
    /// # Errors
    /// [`BackendChoice::Gpu`] for a CPU-only method, or when `gpu` fails.
    pub fn choose(
        method: Method,
        choice: BackendChoice,
        subdiv: u32,
        gpu: impl FnOnce() -> Result<GpuContext, GpuError>,
    ) -> Result<(Self, Option<Fallback>), BackendError> {
        let cpu = AnyBackend::cpu(method, subdiv);
        Ok(match choice {
            BackendChoice::Cpu => (cpu, None),
            BackendChoice::Gpu if !method.runs_on_gpu() => {
                return Err(BackendError::CpuOnly(method));
            }
            BackendChoice::Gpu => (AnyBackend::gpu(gpu()?), None),
            BackendChoice::Auto if !method.runs_on_gpu() => (cpu, None),
            BackendChoice::Auto => match gpu() {
                Ok(ctx) if ctx.info.device_type != wgpu::DeviceType::Cpu => {
                    (AnyBackend::gpu(ctx), None)
                }
                Ok(ctx) => (cpu, Some(Fallback::SoftwareAdapter(ctx.describe()))),
                Err(e) => (cpu, Some(Fallback::NoAdapter(e.to_string()))),
            },
        })
    }

    /// `method` on the CPU (`subdiv` sub-cells a side for the linearised baseline).
    pub fn cpu(method: Method, subdiv: u32) -> Self {
        match method {
            Method::Ihos => AnyBackend::Cpu(CpuBackend),
            Method::Exact => AnyBackend::Exact(ExactBackend),
            Method::Certified => AnyBackend::Certified(CertifiedBackend),
            Method::Linear => AnyBackend::Linear(LinearBackend { subdiv }),
        }
    }

    /// iHOS on the GPU of `ctx`.
    pub fn gpu(ctx: GpuContext) -> Self {
        AnyBackend::Gpu(Box::new(GpuRenderer::new(ctx)))
    }

    /// The method it runs.
    pub fn method(&self) -> Method {
        match self {
            AnyBackend::Cpu(_) | AnyBackend::Gpu(_) => Method::Ihos,
            AnyBackend::Exact(_) => Method::Exact,
            AnyBackend::Certified(_) => Method::Certified,
            AnyBackend::Linear(_) => Method::Linear,
        }
    }

    /// The GPU renderer, when it runs on the GPU.
    pub fn gpu_renderer(&self) -> Option<&GpuRenderer> {
        match self {
            AnyBackend::Gpu(g) => Some(g),
            _ => None,
        }
    }

    /// Whether its frames count every piece of their work: on the GPU, the fragments refined
    /// too ([`GpuRenderer::set_count_refined`], slower); the other backends always count.
    pub fn set_count_work(&mut self, on: bool) {
        if let AnyBackend::Gpu(g) = self {
            g.set_count_refined(on);
        }
    }

    /// On the GPU, how phase 2 chooses the fragments it refines
    /// ([`GpuRenderer::set_visibility`]); the other backends walk a pixel's fragments always.
    pub fn set_gpu_visibility(&mut self, visibility: ihos_gpu::Visibility) {
        if let AnyBackend::Gpu(g) = self {
            g.set_visibility(visibility);
        }
    }

    /// One line naming the backend and its device; on the GPU with the pipelines created so
    /// far and the time they took.
    pub fn describe_with_pipelines(&self) -> String {
        match self {
            AnyBackend::Gpu(g) => format!(
                "{} ({} pipelines created in {:.2?}; visibility {})",
                g.describe(),
                g.pipeline_count(),
                g.pipeline_time(),
                g.visibility()
            ),
            other => other.describe(),
        }
    }
}

/// Runs `$body` with `$b` bound to the inner backend, for the methods without data.
macro_rules! each {
    ($self:expr, $b:ident => $body:expr) => {
        match $self {
            AnyBackend::Cpu($b) => $body,
            AnyBackend::Exact($b) => $body,
            AnyBackend::Certified($b) => $body,
            AnyBackend::Linear($b) => $body,
            AnyBackend::Gpu($b) => $body,
        }
    };
}

/// Runs `$body` with the inner backend, its data and its surfaces bound, or fails with
/// [`BackendError::Mismatch`].
macro_rules! with_surfaces {
    ($self:expr, $data:expr, $surfaces:expr, |$b:ident, $d:ident, $s:ident| $body:expr) => {
        match ($self, $data, $surfaces) {
            (AnyBackend::Cpu($b), AnyData::Cpu($d), AnySurfaces::Cpu($s)) => Ok($body?),
            (AnyBackend::Exact($b), AnyData::Cpu($d), AnySurfaces::Exact($s)) => Ok($body?),
            (AnyBackend::Certified($b), AnyData::Cpu($d), AnySurfaces::Certified($s)) => Ok($body?),
            (AnyBackend::Linear($b), AnyData::Cpu($d), AnySurfaces::Linear($s)) => Ok($body?),
            (AnyBackend::Gpu(g), AnyData::Gpu($d), AnySurfaces::Gpu($s)) => {
                let $b: &mut GpuRenderer = g;
                Ok($body?)
            }
            _ => Err(BackendError::Mismatch),
        }
    };
}

impl Backend for AnyBackend {
    type Data = AnyData;
    type Surfaces = AnySurfaces;
    type Error = BackendError;

    fn describe(&self) -> String {
        each!(self, b => b.describe())
    }

    fn upload(&mut self, data: &Arc<PreparedDataset>) -> Result<AnyData, BackendError> {
        Ok(match self {
            AnyBackend::Gpu(g) => AnyData::Gpu(Backend::upload(g.as_mut(), data)?),
            AnyBackend::Cpu(_)
            | AnyBackend::Exact(_)
            | AnyBackend::Certified(_)
            | AnyBackend::Linear(_) => AnyData::Cpu(Arc::clone(data)),
        })
    }

    fn phase1(
        &mut self,
        data: &AnyData,
        isos: &Isovalues,
        params: &Params,
        progress: &dyn Progress,
    ) -> Result<AnySurfaces, BackendError> {
        Ok(match (self, data) {
            (AnyBackend::Cpu(b), AnyData::Cpu(d)) => {
                AnySurfaces::Cpu(Backend::phase1(b, d, isos, params, progress)?)
            }
            (AnyBackend::Exact(b), AnyData::Cpu(d)) => {
                AnySurfaces::Exact(Backend::phase1(b, d, isos, params, progress)?)
            }
            (AnyBackend::Certified(b), AnyData::Cpu(d)) => {
                AnySurfaces::Certified(Backend::phase1(b, d, isos, params, progress)?)
            }
            (AnyBackend::Linear(b), AnyData::Cpu(d)) => {
                AnySurfaces::Linear(Backend::phase1(b, d, isos, params, progress)?)
            }
            (AnyBackend::Gpu(b), AnyData::Gpu(d)) => {
                AnySurfaces::Gpu(Backend::phase1(b.as_mut(), d, isos, params, progress)?)
            }
            _ => return Err(BackendError::Mismatch),
        })
    }

    fn phase1_stats(&mut self, surfaces: &AnySurfaces) -> Result<Phase1Stats, BackendError> {
        Ok(match (self, surfaces) {
            (AnyBackend::Cpu(b), AnySurfaces::Cpu(s)) => b.phase1_stats(s)?,
            (AnyBackend::Exact(b), AnySurfaces::Exact(s)) => b.phase1_stats(s)?,
            (AnyBackend::Certified(b), AnySurfaces::Certified(s)) => b.phase1_stats(s)?,
            (AnyBackend::Linear(b), AnySurfaces::Linear(s)) => b.phase1_stats(s)?,
            (AnyBackend::Gpu(b), AnySurfaces::Gpu(s)) => Backend::phase1_stats(b.as_mut(), s)?,
            _ => return Err(BackendError::Mismatch),
        })
    }

    fn request_phase1_stats(&mut self, surfaces: &AnySurfaces) -> Result<(), BackendError> {
        match (self, surfaces) {
            (AnyBackend::Gpu(b), AnySurfaces::Gpu(s)) => {
                Ok(Backend::request_phase1_stats(b.as_mut(), s)?)
            }
            _ => Ok(()),
        }
    }

    fn phase1_stats_ready(
        &mut self,
        surfaces: &AnySurfaces,
    ) -> Result<Option<Phase1Stats>, BackendError> {
        match (self, surfaces) {
            (AnyBackend::Gpu(b), AnySurfaces::Gpu(s)) => {
                Ok(Backend::phase1_stats_ready(b.as_mut(), s)?)
            }
            (b, s) => b.phase1_stats(s).map(Some),
        }
    }

    fn phase2(
        &mut self,
        data: &AnyData,
        surfaces: &AnySurfaces,
        camera: &Camera,
        size: (u32, u32),
        params: &Params,
        depth: DepthMode,
        progress: &dyn Progress,
    ) -> Result<(Frame, Phase2Stats), BackendError> {
        with_surfaces!(self, data, surfaces, |b, d, s| Backend::phase2(
            b, d, s, camera, size, params, depth, progress
        ))
    }

    fn phase2_layers(
        &mut self,
        data: &AnyData,
        surfaces: &AnySurfaces,
        camera: &Camera,
        size: (u32, u32),
        params: &Params,
        opaque: &[bool],
        merge: f64,
    ) -> Result<Option<(Layers, Phase2Stats)>, BackendError> {
        with_surfaces!(self, data, surfaces, |b, d, s| Backend::phase2_layers(
            b, d, s, camera, size, params, opaque, merge
        ))
    }

    fn pipeline_time(&self) -> Duration {
        each!(self, b => b.pipeline_time())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gpu_error_is_found_under_the_scene_and_session_errors() {
        let full = || GpuError::OutOfMemory {
            what: "phase 1".into(),
            mib: 1.0,
            message: "full".into(),
        };
        let session = |source: Box<dyn std::error::Error + Send + Sync>| {
            ihos_scene::SceneError::Core(ihos_core::CoreError::Backend {
                backend: "gpu".into(),
                source,
            })
        };
        // The GPU backend's own error, and the one an `AnyBackend` wraps.
        for scene in [
            session(Box::new(full())),
            session(Box::new(BackendError::Gpu(full()))),
        ] {
            let found = gpu_error(&scene).expect("the GPU's error");
            assert!(found.exceeds_device(), "{found}");
        }
        let lost = session(Box::new(GpuError::DeviceLost("reset".into())));
        assert!(!gpu_error(&lost).unwrap().exceeds_device());
        let cpu = session(Box::new(BackendError::Mismatch));
        assert!(gpu_error(&cpu).is_none());
    }
}
