//! [`GpuColorField`]: a second field on a [`GpuDataset`]'s cells, on the device, for colouring
//! its surfaces by that field ([`crate::EmbedTarget::color_by`]).

use ihos_core::DatasetId;
use ihos_core::shade::colormap_scale;
use ihos_poly::Poly;

use crate::GpuError;
use crate::dataset::GpuDataset;
use crate::device::GpuCore;
use crate::layout::bind_group;
use crate::readback::buffer_with;

/// A colouring field uploaded beside a dataset: per chunk, one buffer
/// (`shaders/common/color_field.wgsl`'s layout: each cell's block index, then each block's
/// degree and f32 monomial coefficients of the field's colour-map position) and the chunk's
/// group 0 with it bound. Made by [`crate::GpuRenderer::upload_color_field`].
pub struct GpuColorField {
    pub(crate) dataset: DatasetId,
    /// Per chunk of the dataset, group 0 with the field bound.
    pub(crate) binds: Vec<wgpu::BindGroup>,
    /// Bytes uploaded.
    pub bytes: u64,
}

impl GpuColorField {
    /// Uploads `polys` (one per cell of `data`, in order, in the cell's local coordinates, of
    /// any degree) as their colour-map positions over `range`
    /// ([`ihos_core::shade::colormap_scale`]).
    ///
    /// # Errors
    /// [`GpuError::Validation`] for a field of another cell count or family than the data's
    /// cells; [`GpuError::TooLarge`] for a coefficient beyond f32 range once scaled, or a
    /// chunk's field beyond one storage binding; [`GpuError::OutOfMemory`] when the device
    /// cannot hold it.
    pub(crate) fn new(
        core: &GpuCore,
        data: &GpuDataset,
        polys: &[Poly],
        range: [f64; 2],
    ) -> Result<Self, GpuError> {
        let cells = &data.prepared.dataset().cells;
        if polys.len() != cells.len() {
            return Err(mismatch(format!(
                "a field of {} cells on data of {}",
                polys.len(),
                cells.len()
            )));
        }
        let (lo, scale) = colormap_scale(range);
        let limit = core.binding_limit();
        let mut blocks: Vec<Vec<u32>> = Vec::with_capacity(data.chunks.len());
        for (k, chunk) in data.chunks.iter().enumerate() {
            let end = data
                .chunks
                .get(k + 1)
                .map_or(cells.len(), |c| c.first as usize);
            let span = chunk.first as usize..end;
            let mut out: Vec<u32> = vec![0; span.len()];
            for (local, i) in span.enumerate() {
                let (poly, cell) = (&polys[i], &cells[i]);
                if poly.family() != cell.poly.family() {
                    return Err(mismatch(format!(
                        "cell {i}: a field of family {} on a cell of family {}",
                        poly.family(),
                        cell.poly.family()
                    )));
                }
                out[local] = out.len() as u32;
                out.push(poly.degree());
                for (j, &c) in poly.coeffs().iter().enumerate() {
                    let x = (if j == 0 { c - lo } else { c } * scale) as f32;
                    if !x.is_finite() {
                        return Err(GpuError::TooLarge(format!(
                            "cell {i}: colouring field coefficient {j} ({c:e}) is beyond f32 range once scaled to the colour map's range {range:?}"
                        )));
                    }
                    out.push(x.to_bits());
                }
            }
            if 4 * out.len() as u64 > limit {
                return Err(GpuError::TooLarge(format!(
                    "the colouring field of cells {}..{end} ({} bytes) does not fit one storage binding of {limit} bytes",
                    chunk.first,
                    4 * out.len()
                )));
            }
            blocks.push(out);
        }
        let bytes = blocks.iter().map(|b| 4 * b.len() as u64).sum();
        let ctx = core.context();
        let binds = ctx.allocating("uploading the colouring field", bytes, || {
            data.chunks
                .iter()
                .zip(&blocks)
                .map(|(chunk, block)| {
                    let field = buffer_with(
                        ctx,
                        "ihos colour field",
                        bytemuck::cast_slice(block),
                        wgpu::BufferUsages::STORAGE,
                    );
                    let [coeffs, records, geometry] = &chunk.buffers;
                    bind_group(
                        &ctx.device,
                        "ihos data (coloured)",
                        &core.layouts().data,
                        &[(0, coeffs), (1, records), (2, geometry), (3, &field)],
                    )
                })
                .collect()
        })?;
        Ok(Self {
            dataset: data.prepared.id(),
            binds,
            bytes,
        })
    }

    /// Checks that the field was uploaded on `data`.
    ///
    /// # Errors
    /// [`GpuError::Validation`] when it was not.
    pub(crate) fn check(&self, data: &GpuDataset) -> Result<(), GpuError> {
        if self.dataset == data.prepared.id() {
            Ok(())
        } else {
            Err(mismatch(
                "the field was uploaded on another dataset: upload it on this one".into(),
            ))
        }
    }
}

/// A colouring field that does not belong to the data it is drawn with.
fn mismatch(message: String) -> GpuError {
    GpuError::Validation {
        what: "colour by a field".into(),
        message,
    }
}
