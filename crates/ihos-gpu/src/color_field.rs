//! [`GpuColorFields`]: second fields on a [`GpuDataset`]'s cells, on the device, for colouring
//! its surfaces by them ([`crate::EmbedTarget::color_by`]).

use ihos_core::DatasetId;
use ihos_core::shade::colormap_scale;
use ihos_poly::Poly;

use crate::GpuError;
use crate::dataset::{GpuDataset, data_group};
use crate::device::GpuCore;
use crate::readback::buffer_with;

/// Colouring fields uploaded beside a dataset: per chunk, one buffer
/// (`shaders/common/color_field.wgsl`'s layout: the chunk's cell count, each field's and
/// cell's block index, then each block's degree and f32 monomial coefficients of the field's
/// colour-map position) and the chunk's group 0 with it bound. Made by
/// [`crate::GpuRenderer::upload_color_fields`].
pub struct GpuColorFields {
    pub(crate) dataset: DatasetId,
    /// Per chunk of the dataset, group 0 with the fields bound.
    pub(crate) binds: Vec<wgpu::BindGroup>,
    /// The number of fields.
    pub(crate) count: usize,
    /// Bytes uploaded.
    pub bytes: u64,
}

impl GpuColorFields {
    /// Uploads `fields` (each one polynomial per cell of `data`, in order, in the cell's local
    /// coordinates, of any degree, and the range its colour map spans) as their colour-map
    /// positions ([`ihos_core::shade::colormap_scale`]).
    ///
    /// # Errors
    /// [`GpuError::Validation`] for a field of another cell count or family than the data's
    /// cells; [`GpuError::TooLarge`] for a coefficient beyond f32 range once scaled, or a
    /// chunk's fields beyond one storage binding; [`GpuError::OutOfMemory`] when the device
    /// cannot hold them.
    pub(crate) fn new(
        core: &GpuCore,
        data: &GpuDataset,
        fields: &[(&[Poly], [f64; 2])],
    ) -> Result<Self, GpuError> {
        let cells = &data.prepared.dataset().cells;
        if let Some((f, (polys, _))) = fields
            .iter()
            .enumerate()
            .find(|(_, (p, _))| p.len() != cells.len())
        {
            return Err(mismatch(format!(
                "field {f}: {} cells on data of {}",
                polys.len(),
                cells.len()
            )));
        }
        let limit = core.binding_limit();
        let mut blocks: Vec<Vec<u32>> = Vec::with_capacity(data.chunks.len());
        for (k, chunk) in data.chunks.iter().enumerate() {
            let end = data
                .chunks
                .get(k + 1)
                .map_or(cells.len(), |c| c.first as usize);
            let span = chunk.first as usize..end;
            let n = span.len();
            let mut out: Vec<u32> = vec![0; 1 + fields.len() * n];
            out[0] = n as u32;
            for (f, &(polys, range)) in fields.iter().enumerate() {
                let (lo, scale) = colormap_scale(range);
                for (local, i) in span.clone().enumerate() {
                    let (poly, cell) = (&polys[i], &cells[i]);
                    if poly.family() != cell.poly.family() {
                        return Err(mismatch(format!(
                            "field {f}, cell {i}: family {} on a cell of family {}",
                            poly.family(),
                            cell.poly.family()
                        )));
                    }
                    out[1 + f * n + local] = out.len() as u32;
                    out.push(poly.degree());
                    for (j, &c) in poly.coeffs().iter().enumerate() {
                        let x = (if j == 0 { c - lo } else { c } * scale) as f32;
                        if !x.is_finite() {
                            return Err(GpuError::TooLarge(format!(
                                "field {f}, cell {i}: coefficient {j} ({c:e}) is beyond f32 range once scaled to the colour map's range {range:?}"
                            )));
                        }
                        out.push(x.to_bits());
                    }
                }
            }
            if 4 * out.len() as u64 > limit {
                return Err(GpuError::TooLarge(format!(
                    "the colouring fields of cells {}..{end} ({} bytes) do not fit one storage binding of {limit} bytes",
                    chunk.first,
                    4 * out.len()
                )));
            }
            blocks.push(out);
        }
        let bytes = blocks.iter().map(|b| 4 * b.len() as u64).sum();
        let ctx = core.context();
        let binds = ctx.allocating("uploading the colouring fields", bytes, || {
            data.chunks
                .iter()
                .zip(&blocks)
                .map(|(chunk, block)| {
                    let field = buffer_with(
                        ctx,
                        "ihos colour fields",
                        bytemuck::cast_slice(block),
                        wgpu::BufferUsages::STORAGE,
                    );
                    data_group(core, &chunk.buffers, &field)
                })
                .collect()
        })?;
        Ok(Self {
            dataset: data.prepared.id(),
            binds,
            count: fields.len(),
            bytes,
        })
    }

    /// Checks that the fields were uploaded on `data`.
    ///
    /// # Errors
    /// [`GpuError::Validation`] when it was not.
    pub(crate) fn check(&self, data: &GpuDataset) -> Result<(), GpuError> {
        if self.dataset == data.prepared.id() {
            Ok(())
        } else {
            Err(mismatch(
                "the fields were uploaded on another dataset: upload them on this one".into(),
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
