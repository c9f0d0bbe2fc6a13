//! Buffers: creation with contents, and reading results back from the device — waiting for
//! it ([`read_all`]) or not ([`PendingRead`]).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

use wgpu::util::DeviceExt;

use crate::{GpuContext, GpuError};

/// A buffer holding `bytes` (padded to at least 16 bytes: zero-sized bindings are invalid).
pub(crate) fn buffer_with(
    ctx: &GpuContext,
    label: &str,
    bytes: &[u8],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    let mut padded;
    let contents = if bytes.len() < 16 {
        padded = bytes.to_vec();
        padded.resize(16, 0);
        &padded[..]
    } else {
        bytes
    };
    ctx.device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents,
            usage,
        })
}

/// A zero-filled buffer of `size` bytes (at least 16).
pub(crate) fn zeroed(
    ctx: &GpuContext,
    label: &str,
    size: u64,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size.max(16),
        usage,
        mapped_at_creation: false,
    })
}

/// A buffer the encoder copies `size` bytes into for reading back.
pub(crate) fn staging(ctx: &GpuContext, size: u64) -> wgpu::Buffer {
    zeroed(
        ctx,
        "ihos readback",
        size,
        wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
    )
}

/// Staging buffers being mapped without a wait (the copies into them submitted): their
/// contents are there once the device has done the copies, which any later wait of the
/// caller's, or a poll, finds out. Not a read-back of [`GpuContext::read_backs`]: nothing
/// waits for it.
pub(crate) struct PendingRead {
    buffers: Vec<wgpu::Buffer>,
    mapped: Arc<AtomicUsize>,
    failed: Arc<OnceLock<String>>,
    /// The contents, once taken (the buffers then unmapped).
    taken: OnceLock<Vec<Vec<u8>>>,
}

impl PendingRead {
    /// Starts mapping `buffers`.
    pub(crate) fn start(buffers: Vec<wgpu::Buffer>) -> Self {
        let mapped = Arc::new(AtomicUsize::new(0));
        let failed = Arc::new(OnceLock::new());
        for b in &buffers {
            let (mapped, failed) = (Arc::clone(&mapped), Arc::clone(&failed));
            b.slice(..)
                .map_async(wgpu::MapMode::Read, move |r| match r {
                    Ok(()) => {
                        mapped.fetch_add(1, Ordering::Release);
                    }
                    Err(e) => {
                        let _ = failed.set(e.to_string());
                    }
                });
        }
        Self {
            buffers,
            mapped,
            failed,
            taken: OnceLock::new(),
        }
    }

    /// The buffers' contents once all are mapped (after a poll of the device that does not
    /// wait), `None` before; the buffers are unmapped and the contents kept.
    pub(crate) fn take(&self, ctx: &GpuContext) -> Option<Result<Vec<Vec<u8>>, GpuError>> {
        if let Some(bytes) = self.taken.get() {
            return Some(Ok(bytes.clone()));
        }
        let err = |e: &dyn std::fmt::Display| GpuError::Readback(e.to_string());
        if let Err(e) = ctx.device.poll(wgpu::PollType::Poll) {
            return Some(Err(err(&e)));
        }
        if let Some(e) = self.failed.get() {
            return Some(Err(err(e)));
        }
        if self.mapped.load(Ordering::Acquire) < self.buffers.len() {
            return None;
        }
        let bytes: Result<Vec<Vec<u8>>, GpuError> = self
            .buffers
            .iter()
            .map(|b| contents(b).map_err(|e| err(&e)))
            .collect();
        Some(bytes.map(|b| self.taken.get_or_init(|| b).clone()))
    }
}

/// A mapped buffer's contents, the buffer unmapped.
fn contents(b: &wgpu::Buffer) -> Result<Vec<u8>, wgpu::MapRangeError> {
    let view = b.slice(..).get_mapped_range()?;
    let out = view.to_vec();
    drop(view);
    b.unmap();
    Ok(out)
}

/// Maps every staging buffer (after the copies into them were submitted), waits, and returns
/// their contents.
pub(crate) fn read_all(
    ctx: &GpuContext,
    buffers: &[&wgpu::Buffer],
) -> Result<Vec<Vec<u8>>, GpuError> {
    let err = |e: &dyn std::fmt::Display| GpuError::Readback(e.to_string());
    ctx.count_read_back();
    let (tx, rx) = std::sync::mpsc::channel();
    for (i, b) in buffers.iter().enumerate() {
        let tx = tx.clone();
        b.slice(..).map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send((i, r));
        });
    }
    drop(tx);
    ctx.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| err(&e))?;
    ctx.alive()?;
    for (_, r) in rx.iter() {
        r.map_err(|e| err(&e))?;
    }
    buffers
        .iter()
        .map(|b| contents(b).map_err(|e| err(&e)))
        .collect()
}
