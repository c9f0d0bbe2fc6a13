//! [`GpuDataset`]: a [`Dataset`] on the device, split into chunks that each fit one storage
//! binding, in normalised coordinates.

use std::sync::Arc;

use ihos_core::PreparedDataset;
use ihos_core::policy::{Precision, f32_basis, largest_surface_scale, rounding};
use ihos_mesh::{Affine, CurvedMap, Shape};
use ihos_poly::{Basis, Family};

use crate::GpuError;
use crate::device::GpuCore;
use crate::layout::{AFFINE_CELL, CellData, bind_group};
use crate::readback::buffer_with;

/// The affine change to the coordinates and field values the device works in.
///
/// World points become `(world − center) / length` (the dataset's bounding box centre and
/// diagonal), field values `(f − mid) / half` (the middle and half-width of the field's
/// range). f32 then holds data of any position, size and field scale with its full relative
/// precision, and the tolerances `ε1`, `ε2` (relative to the field's range) become O(1)
/// numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Normalization {
    /// World point mapped to the origin.
    pub center: [f64; 3],
    /// World length mapped to 1.
    pub length: f64,
    /// Field value mapped to 0.
    pub mid: f64,
    /// Field difference mapped to 1.
    pub half: f64,
    /// The field's range width (the unit of `ε1` and `ε2`, as on the CPU).
    pub range: f64,
}

impl Normalization {
    /// The normalisation of `data`.
    pub fn of(data: &PreparedDataset) -> Self {
        let [lo, hi] = data.bounds();
        let length = data.diameter();
        let [f0, f1] = data.dataset().field_range;
        let mid = 0.5 * (f0 + f1);
        let half = 0.5 * (f1 - f0).abs();
        let fallback = mid.abs().max(1.0);
        Self {
            center: [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a])),
            length: if length > 0.0 && length.is_finite() {
                length
            } else {
                1.0
            },
            mid,
            half: if half > 0.0 && half.is_finite() {
                half
            } else {
                fallback
            },
            range: (f1 - f0).abs().max(f64::MIN_POSITIVE),
        }
    }

    /// A world point in normalised coordinates.
    pub fn point(&self, w: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|a| (w[a] - self.center[a]) / self.length)
    }

    /// The world point of normalised coordinates.
    pub fn world(&self, p: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|a| self.center[a] + self.length * p[a])
    }

    /// A field value, normalised.
    pub fn value(&self, f: f64) -> f64 {
        (f - self.mid) / self.half
    }

    /// The normalised tolerance of `eps` (relative to the field's range).
    pub fn tolerance(&self, eps: f64) -> f64 {
        eps * self.range / self.half
    }

    /// `to_local` of a cell, taking normalised world points.
    fn local_map(&self, m: &Affine) -> Affine {
        let mut out = Affine {
            a: m.a.map(|r| r.map(|x| x * self.length)),
            b: m.b,
        };
        for i in 0..3 {
            out.b[i] += (0..3).map(|j| m.a[i][j] * self.center[j]).sum::<f64>();
        }
        out
    }

    /// `to_world` of a cell, giving normalised world points.
    fn world_map(&self, m: &Affine) -> Affine {
        Affine {
            a: m.a.map(|r| r.map(|x| x / self.length)),
            b: [0, 1, 2].map(|i| (m.b[i] - self.center[i]) / self.length),
        }
    }
}

/// A contiguous range of cells whose coefficients, records and geometry each fit one binding.
pub(crate) struct Chunk {
    /// The first cell's index in the dataset.
    pub first: u32,
    /// Its `coeffs`, `cells` and `geom_coeffs` (bindings 0 to 2 of group 0), which a colouring
    /// fields' group 0 binds too ([`crate::GpuColorFields`]).
    pub buffers: [wgpu::Buffer; 3],
    /// Group 0 of every pipeline: the `buffers` and an unread `color_coeffs`.
    pub bind: wgpu::BindGroup,
}

/// A dataset uploaded for rendering: every cell's coefficients (normalised, f32, in the
/// shared layout with a per-cell base, in the basis [`f32_basis`] picks for the cell: the
/// monomials, or the Chebyshev form where the monomials cancel too much for f32), its maps,
/// and its (family, degree, basis); split into chunks of at most one storage binding each. It keeps the [`PreparedDataset`] it came from (whose
/// interval tree phase 1 queries).
pub struct GpuDataset {
    pub(crate) prepared: Arc<PreparedDataset>,
    pub(crate) chunks: Vec<Chunk>,
    /// Per cell: shape, degree, the basis of its coefficients and, for a curved cell, its
    /// geometry order.
    pub(crate) kinds: Vec<(Shape, u32, Basis, Option<u32>)>,
    /// Per cell: the world point the CPU sorts cells by (`to_world.b`).
    pub(crate) centers: Vec<[f64; 3]>,
    /// Per cell: a bound on its tangent maps' Frobenius norm in normalised units —
    /// `ihos_core::policy::largest_surface_scale` of `to_world` for an affine cell,
    /// [`curved_scale`] for a curved one (the bound on its quads' size; each sample's own
    /// scale is the shader's).
    pub(crate) scales: Vec<f64>,
    /// The normalisation.
    pub norm: Normalization,
    /// Bytes uploaded.
    pub bytes: u64,
}

/// Bytes of one cell record.
const CELL_BYTES: u64 = size_of::<CellData>() as u64;

impl GpuDataset {
    /// Uploads `prepared` to `core`'s device (see [`crate::GpuRenderer::upload`]).
    pub(crate) fn new(core: &GpuCore, prepared: &Arc<PreparedDataset>) -> Result<Self, GpuError> {
        let ds = prepared.dataset();
        let ctx = core.context();
        let limit = core.binding_limit();
        let norm = Normalization::of(prepared);
        let mut coeffs: Vec<f32> = Vec::new();
        let mut geometry: Vec<f32> = Vec::new();
        let mut records: Vec<CellData> = Vec::with_capacity(ds.cells.len());
        let mut kinds = Vec::with_capacity(ds.cells.len());
        let mut spans: Vec<Span> = Vec::new();
        let (mut chunk_cell, mut chunk_coeff, mut chunk_geom) = (0usize, 0usize, 0usize);
        for (i, c) in ds.cells.iter().enumerate() {
            let n = c.poly.coeffs().len();
            let g = c
                .curved
                .as_ref()
                .map_or(0, |m| 3 * m.coords()[0].coeffs().len());
            let need = (n.max(g) as u64 * 4).max(CELL_BYTES);
            if need > limit {
                return Err(GpuError::TooLarge(format!(
                    "cell {i} ({} coefficients) does not fit one storage binding of {limit} bytes",
                    n.max(g)
                )));
            }
            let coeff_bytes = (coeffs.len() - chunk_coeff + n) as u64 * 4;
            let geom_bytes = (geometry.len() - chunk_geom + g) as u64 * 4;
            let record_bytes = (i - chunk_cell + 1) as u64 * CELL_BYTES;
            if i > chunk_cell && (coeff_bytes > limit || geom_bytes > limit || record_bytes > limit)
            {
                spans.push(Span {
                    first: chunk_cell as u32,
                    coeffs: chunk_coeff..coeffs.len(),
                    geometry: chunk_geom..geometry.len(),
                    records: chunk_cell..i,
                });
                (chunk_cell, chunk_coeff, chunk_geom) = (i, coeffs.len(), geometry.len());
            }
            let base = (coeffs.len() - chunk_coeff) as u32;
            let geometry_base = match &c.curved {
                None => AFFINE_CELL,
                Some(map) => {
                    let at = (geometry.len() - chunk_geom) as u32;
                    push_geometry(&mut geometry, &norm, map, i)?;
                    at
                }
            };
            let (family, degree) = (c.poly.family(), c.poly.degree());
            let basis = f32_basis(prepared.conditioning()[i]);
            let chebyshev;
            let cell_coeffs = match basis {
                Basis::Monomial => c.poly.coeffs(),
                Basis::Chebyshev => {
                    chebyshev =
                        ihos_poly::chebyshev::from_monomial(family, degree, c.poly.coeffs());
                    &chebyshev
                }
            };
            kinds.push((c.shape, degree, basis, c.curved.as_ref().map(|m| m.order())));
            // The constant term is first in both bases (x⁰ = T₀ = 1).
            for (k, &x) in cell_coeffs.iter().enumerate() {
                let v = if k == 0 { x - norm.mid } else { x } / norm.half;
                let v32 = v as f32;
                if !v32.is_finite() {
                    return Err(GpuError::TooLarge(format!(
                        "cell {i}: coefficient {k} ({x:e}) is beyond f32 range once normalised by the field range"
                    )));
                }
                coeffs.push(v32);
            }
            let noise = rounding(
                Precision::F32,
                prepared.conditioning()[i],
                degree,
                prepared.sampled_ranges()[i],
            );
            let mut record = cell_record(&norm, c, base, i as u32, noise);
            record.geometry = geometry_base;
            records.push(record);
        }
        spans.push(Span {
            first: chunk_cell as u32,
            coeffs: chunk_coeff..coeffs.len(),
            geometry: chunk_geom..geometry.len(),
            records: chunk_cell..ds.cells.len(),
        });
        let bytes =
            ((coeffs.len() + geometry.len()) * 4 + records.len() * size_of::<CellData>()) as u64;
        let chunks = ctx.allocating(
            &format!("uploading {} cells", ds.cells.len()),
            bytes,
            || {
                spans
                    .iter()
                    .map(|span| {
                        upload_chunk(
                            core,
                            span.first,
                            &coeffs[span.coeffs.clone()],
                            &geometry[span.geometry.clone()],
                            &records[span.records.clone()],
                        )
                    })
                    .collect()
            },
        )?;
        Ok(Self {
            prepared: Arc::clone(prepared),
            chunks,
            kinds,
            centers: ds.cells.iter().map(|c| c.to_world.b).collect(),
            scales: ds
                .cells
                .iter()
                .map(|c| match &c.curved {
                    None => largest_surface_scale(&norm.world_map(&c.to_world)),
                    Some(map) => curved_scale(map) / norm.length,
                })
                .collect(),
            norm,
            bytes,
        })
    }

    /// The number of chunks the data was split into.
    pub fn chunk_count(&self) -> usize {
        self.chunks.len()
    }

    /// The (family, degree, basis) triples the data contains, sorted.
    pub fn kinds(&self) -> Vec<(Family, u32, Basis)> {
        let mut k: Vec<(Family, u32, Basis)> = self
            .kinds
            .iter()
            .map(|&(s, d, b, _)| (s.family(), d, b))
            .collect();
        k.sort_unstable();
        k.dedup();
        k
    }

    /// The chunk of a cell and the cell's index within it.
    pub(crate) fn locate(&self, cell: u32) -> (usize, u32) {
        let k = self.chunks.partition_point(|c| c.first <= cell) - 1;
        (k, cell - self.chunks[k].first)
    }
}

/// One chunk's cells and their ranges of the coefficients, geometry and records.
struct Span {
    first: u32,
    coeffs: std::ops::Range<usize>,
    geometry: std::ops::Range<usize>,
    records: std::ops::Range<usize>,
}

/// Appends cell `i`'s curved map to `out`: the monomial coefficients of x, then y, then z, in
/// normalised coordinates (`geometry_curved.wgsl`'s layout).
fn push_geometry(
    out: &mut Vec<f32>,
    norm: &Normalization,
    map: &CurvedMap,
    i: usize,
) -> Result<(), GpuError> {
    for (a, coord) in map.coords().iter().enumerate() {
        for (k, &x) in coord.coeffs().iter().enumerate() {
            let v = if k == 0 { x - norm.center[a] } else { x } / norm.length;
            let v32 = v as f32;
            if !v32.is_finite() {
                return Err(GpuError::TooLarge(format!(
                    "cell {i}: geometry coefficient {k} of coordinate {a} ({x:e}) is beyond f32 range once normalised by the dataset's size"
                )));
            }
            out.push(v32);
        }
    }
    Ok(())
}

/// A bound on the Frobenius norm of a curved map's Jacobian over the box `[-1,1]³` (which
/// holds every reference element), world units: `|∂/∂ξ_b Σ c_k ξ^k| ≤ Σ |c_k| k_b` there.
pub(crate) fn curved_scale(map: &CurvedMap) -> f64 {
    let exps: Vec<[u32; 3]> = ihos_family::exponents(map.family(), map.order()).collect();
    map.coords()
        .iter()
        .flat_map(|coord| {
            let c = coord.coeffs();
            let exps = &exps;
            (0..3).map(move |b| {
                c.iter()
                    .zip(exps)
                    .map(|(x, e)| x.abs() * f64::from(e[b]))
                    .sum::<f64>()
            })
        })
        .map(|d| d * d)
        .sum::<f64>()
        .sqrt()
}

fn rows(m: &Affine) -> [[f32; 4]; 3] {
    [0, 1, 2].map(|i| {
        let r = m.a[i];
        [r[0] as f32, r[1] as f32, r[2] as f32, m.b[i] as f32]
    })
}

fn cell_record(
    norm: &Normalization,
    c: &ihos_mesh::Cell,
    base: u32,
    id: u32,
    noise: f64,
) -> CellData {
    CellData {
        to_local: rows(&norm.local_map(&c.to_local)),
        to_world: rows(&norm.world_map(&c.to_world)),
        base,
        id,
        noise: (noise / norm.half) as f32,
        geometry: AFFINE_CELL,
    }
}

fn upload_chunk(
    core: &GpuCore,
    first: u32,
    coeffs: &[f32],
    geometry: &[f32],
    records: &[CellData],
) -> Chunk {
    let ctx = core.context();
    let storage = wgpu::BufferUsages::STORAGE;
    let coeff_buf = buffer_with(ctx, "ihos coeffs", bytemuck::cast_slice(coeffs), storage);
    let cell_buf = buffer_with(ctx, "ihos cells", bytemuck::cast_slice(records), storage);
    // A chunk without curved cells binds one unread value (affine modules do not declare it).
    let geometry = if geometry.is_empty() {
        &[0.0][..]
    } else {
        geometry
    };
    let geom_buf = buffer_with(
        ctx,
        "ihos geometry",
        bytemuck::cast_slice(geometry),
        storage,
    );
    let buffers = [coeff_buf, cell_buf, geom_buf];
    // No colouring field: one unread value (the pipelines that read it bind their field's).
    let no_field = buffer_with(ctx, "ihos no colour field", &[0; 4], storage);
    let bind = data_group(core, &buffers, &no_field);
    Chunk {
        first,
        buffers,
        bind,
    }
}

/// Group 0 of a chunk: its `buffers` (coefficients, cells, geometry) and `color_coeffs`.
pub(crate) fn data_group(
    core: &GpuCore,
    [coeffs, cells, geometry]: &[wgpu::Buffer; 3],
    color: &wgpu::Buffer,
) -> wgpu::BindGroup {
    bind_group(
        &core.context().device,
        "ihos data",
        &core.layouts().data,
        &[(0, coeffs), (1, cells), (2, geometry), (3, color)],
    )
}
