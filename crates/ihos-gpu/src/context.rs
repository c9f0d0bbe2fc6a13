//! Adapter choice and device creation.

use std::fmt;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, OnceLock};

use ihos_poly::Family;

/// Errors of the GPU backend.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter on any backend.
    #[error(
        "no GPU adapter found (backends tried: {backends}); install a Vulkan driver, e.g. Mesa's \
         lavapipe (`apt-get install mesa-vulkan-drivers`), or use the CPU backend"
    )]
    NoAdapter {
        /// The backends that were searched.
        backends: String,
    },
    /// The adapter refused to create a device.
    #[error("adapter {adapter} could not create a device: {source}")]
    RequestDevice {
        /// The adapter's name.
        adapter: String,
        /// wgpu's error.
        source: wgpu::RequestDeviceError,
    },
    /// No generated module exists for the pair.
    #[error("no generated WGSL module for {family}({degree}) (supported degrees: 1..=10)")]
    NoModule {
        /// The family.
        family: Family,
        /// The degree.
        degree: u32,
    },
    /// No generated geometry evaluators exist for a curved cell's order.
    #[error(
        "no generated WGSL geometry for curved {family} cells of order {order} (supported orders: 1..=10)"
    )]
    NoGeometry {
        /// The family.
        family: Family,
        /// The geometry order.
        order: u32,
    },
    /// wgpu reported a validation error (a shader or pipeline the device rejected).
    #[error("{what}: {message}")]
    Validation {
        /// What was being created.
        what: String,
        /// wgpu's message.
        message: String,
    },
    /// Surfaces drawn with a dataset other than the one they were made from.
    #[error("these surfaces were made from another dataset; run phase 1 on this one first")]
    WrongDataset,
    /// Waiting for the device or mapping a buffer failed.
    #[error("reading results back from the device failed: {0}")]
    Readback(String),
    /// The device could not allocate what a step needs.
    #[error("{what}: the device could not allocate {mib:.1} MiB ({message})")]
    OutOfMemory {
        /// The step.
        what: String,
        /// MiB requested.
        mib: f64,
        /// wgpu's message.
        message: String,
    },
    /// The device was lost (a driver reset, a removed GPU, a device destroyed): nothing more
    /// runs on it.
    #[error("the GPU device was lost ({0}): render again, or on the CPU backend")]
    DeviceLost(String),
    /// Something does not fit the device's limits or f32.
    #[error("{0}")]
    TooLarge(String),
    /// `IHOS_SHADER_DUMP` named a directory that cannot be written.
    #[error("IHOS_SHADER_DUMP: cannot write {path}: {message}")]
    ShaderDump {
        /// The file.
        path: String,
        /// The I/O error.
        message: String,
    },
}

impl GpuError {
    /// Whether the device could not hold the work (out of memory, or beyond its limits or
    /// f32's range): the CPU backend, in f64 and host memory, can still draw it.
    pub fn exceeds_device(&self) -> bool {
        matches!(self, Self::OutOfMemory { .. } | Self::TooLarge(_))
    }
}

/// A device and queue on the best adapter available (cheap to clone: wgpu handles are shared).
#[derive(Clone)]
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What was chosen: name, backend, device type.
    pub info: wgpu::AdapterInfo,
    /// Why the device was lost, once it is ([`GpuContext::lost`]).
    lost: Arc<OnceLock<String>>,
    /// The most bytes one step may allocate ([`GpuContext::limit_allocations`]; `u64::MAX`:
    /// what the device holds).
    allocation_limit: Arc<AtomicU64>,
    /// The read-backs made so far ([`GpuContext::read_backs`]).
    read_backs: Arc<AtomicU64>,
}

impl fmt::Debug for GpuContext {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "GpuContext({})", self.describe())
    }
}

/// Preference among device types: real GPUs first, software devices last.
fn rank(t: wgpu::DeviceType) -> u8 {
    match t {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    }
}

impl GpuContext {
    /// Opens the best adapter: a discrete, integrated or virtual GPU if any exists, otherwise a
    /// software device (lavapipe, reported as device type `Cpu`). The device gets the adapter's
    /// own limits, so large storage buffers are available where the hardware has them.
    ///
    /// # Errors
    /// [`GpuError::NoAdapter`] when no backend offers an adapter, [`GpuError::RequestDevice`]
    /// when the chosen one cannot open a device.
    pub fn new() -> Result<Self, GpuError> {
        let backends = wgpu::Backends::PRIMARY;
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = backends;
        let instance = wgpu::Instance::new(desc);
        let mut adapters = pollster::block_on(instance.enumerate_adapters(backends));
        adapters.sort_by_key(|a| rank(a.get_info().device_type));
        let adapter = adapters
            .into_iter()
            .next()
            .ok_or_else(|| GpuError::NoAdapter {
                backends: format!("{backends:?}"),
            })?;
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("ihos"),
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|source| GpuError::RequestDevice {
            adapter: info.name.clone(),
            source,
        })?;
        Ok(Self::watching(device, queue, info))
    }

    /// A context on an application's own device and queue (for embedding ihos in a wgpu
    /// application); `info` names the adapter in reports. The device's callbacks stay the
    /// application's: ihos does not watch it for a loss ([`GpuContext::watching`] does).
    pub fn from_device(device: wgpu::Device, queue: wgpu::Queue, info: wgpu::AdapterInfo) -> Self {
        Self {
            device,
            queue,
            info,
            lost: Arc::new(OnceLock::new()),
            allocation_limit: Arc::new(AtomicU64::new(u64::MAX)),
            read_backs: Arc::new(AtomicU64::new(0)),
        }
    }

    /// [`GpuContext::from_device`] watching the device for a loss (what [`GpuContext::new`]
    /// and the viewer's window do): it sets the device's lost callback, so that after a loss
    /// ihos's calls fail with [`GpuError::DeviceLost`] instead of touching the device, and its
    /// uncaptured-error handler, which drops the errors of a lost device and panics on others
    /// as wgpu's default handler does.
    pub fn watching(device: wgpu::Device, queue: wgpu::Queue, info: wgpu::AdapterInfo) -> Self {
        let lost = Arc::new(OnceLock::new());
        let on_loss = Arc::clone(&lost);
        device.set_device_lost_callback(move |reason, message| {
            let _ = on_loss.set(if message.is_empty() {
                format!("{reason:?}")
            } else {
                format!("{reason:?}: {message}")
            });
        });
        let seen = Arc::clone(&lost);
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            if seen.get().is_none() {
                panic!("wgpu error: {e}");
            }
        }));
        Self {
            device,
            queue,
            info,
            lost,
            allocation_limit: Arc::new(AtomicU64::new(u64::MAX)),
            read_backs: Arc::new(AtomicU64::new(0)),
        }
    }

    /// Makes every step of ihos on this context (and its clones) that allocates more than
    /// `bytes` fail with [`GpuError::OutOfMemory`], as a device holding only that much would:
    /// for testing what callers do when the device is full (the viewer's script command
    /// `limit-gpu-memory`). `u64::MAX` lifts the limit.
    pub fn limit_allocations(&self, bytes: u64) {
        self.allocation_limit.store(bytes, Ordering::Relaxed);
    }

    /// How many times ihos has waited for the device to read its memory back into host memory
    /// on this context (and its clones) so far: each headless frame, peel layer, phase-1
    /// sample read, evaluator batch. The embedded path ([`crate::GpuRenderer::render_into`])
    /// reads nothing back; the phase-1 counts of a session's report around it
    /// (`ihos_core::RenderSession::render_with`) come from a copy of the counters, a few bytes
    /// a batch, mapped while the caller's frame runs and never waited for, which is not counted.
    pub fn read_backs(&self) -> u64 {
        self.read_backs.load(Ordering::Relaxed)
    }

    /// Counts one read-back ([`GpuContext::read_backs`]).
    pub(crate) fn count_read_back(&self) {
        self.read_backs.fetch_add(1, Ordering::Relaxed);
    }

    /// Why the device was lost, if it was (after a poll that does not wait: wgpu reports a loss
    /// when the device is maintained).
    pub fn lost(&self) -> Option<&str> {
        if self.lost.get().is_none() {
            let _ = self.device.poll(wgpu::PollType::Poll);
        }
        self.lost.get().map(String::as_str)
    }

    /// [`GpuError::DeviceLost`] once the device is lost.
    pub(crate) fn alive(&self) -> Result<(), GpuError> {
        self.lost()
            .map_or(Ok(()), |why| Err(GpuError::DeviceLost(why.to_owned())))
    }

    /// One line naming the adapter, e.g. `llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan, Cpu)`.
    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}, {:?})",
            self.info.name, self.info.backend, self.info.device_type
        )
    }

    /// Runs `f`, which allocates about `bytes` for `what`, turning an allocation failure into
    /// [`GpuError::OutOfMemory`] stating the size and a validation error (e.g. a buffer past
    /// `max_buffer_size`) into [`GpuError::Validation`] (for an embedding application's own
    /// resources too).
    ///
    /// # Errors
    /// Those two, and [`GpuError::OutOfMemory`] without running `f` when `bytes` exceeds
    /// [`GpuContext::limit_allocations`]'s limit.
    pub fn allocating<T>(
        &self,
        what: &str,
        bytes: u64,
        f: impl FnOnce() -> T,
    ) -> Result<T, GpuError> {
        let limit = self.allocation_limit.load(Ordering::Relaxed);
        if bytes > limit {
            return Err(GpuError::OutOfMemory {
                what: what.to_owned(),
                mib: bytes as f64 / (1024.0 * 1024.0),
                message: format!("limited to {:.1} MiB", limit as f64 / (1024.0 * 1024.0)),
            });
        }
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let out = self.checked(what, f);
        match pollster::block_on(oom.pop()) {
            None => out,
            Some(e) => Err(GpuError::OutOfMemory {
                what: what.to_owned(),
                mib: bytes as f64 / (1024.0 * 1024.0),
                message: e.to_string(),
            }),
        }
    }

    /// Runs `f`, turning any wgpu validation error it raises into [`GpuError::Validation`].
    pub(crate) fn checked<T>(&self, what: &str, f: impl FnOnce() -> T) -> Result<T, GpuError> {
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let out = f();
        match pollster::block_on(scope.pop()) {
            None => Ok(out),
            Some(e) => Err(GpuError::Validation {
                what: what.to_owned(),
                message: e.to_string(),
            }),
        }
    }
}
