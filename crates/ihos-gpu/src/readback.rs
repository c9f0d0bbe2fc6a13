//! Buffers: creation with contents, and reading results back from the device.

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
        .map(|b| {
            let view = b.slice(..).get_mapped_range().map_err(|e| err(&e))?;
            let out = view.to_vec();
            drop(view);
            b.unmap();
            Ok(out)
        })
        .collect()
}
