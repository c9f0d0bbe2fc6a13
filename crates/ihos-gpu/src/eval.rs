//! The batch evaluation harness (tests only): `eval_batch` of `shaders/common/eval_batch.wgsl`
//! runs one module's three evaluators over many points, and the tests below check them against
//! the f64 oracle within the f32 Horner bound, for every family and degree.

use std::borrow::Cow;

use crate::layout::bind_group;
use crate::readback::{buffer_with, read_all, staging, zeroed};
use crate::{GpuContext, GpuError, module_source};
use bytemuck::{Pod, Zeroable};
use ihos_poly::Family;

use ihos_core::constants::EVAL_WORKGROUP;

/// Workgroup size of `eval_batch`.
const WORKGROUP: usize = EVAL_WORKGROUP as usize;

/// One query: a point and direction in local coordinates and the base index of its
/// polynomial's coefficients. Matches `EvalPoint` in WGSL.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(crate) struct EvalPoint {
    /// The point.
    pub p: [f32; 3],
    /// Base index of the coefficients in the coefficient buffer.
    pub base: u32,
    /// Direction of the directional derivative.
    pub d: [f32; 3],
    /// Padding.
    pub pad: u32,
}

/// The three evaluators' results at one point. Matches `EvalResult` in WGSL.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub(crate) struct EvalResult {
    /// `poly_value`.
    pub value: f32,
    /// The value from `poly_value_dir`.
    pub dir_value: f32,
    /// The directional derivative from `poly_value_dir`.
    pub dir_deriv: f32,
    /// The value from `poly_value_grad`.
    pub grad_value: f32,
    /// The gradient from `poly_value_grad`.
    pub grad: [f32; 3],
    /// Padding.
    pub pad: f32,
}

/// The compute pipeline running the generated evaluators of one (family, degree).
pub(crate) struct BatchEvaluator<'a> {
    ctx: &'a GpuContext,
    pipeline: wgpu::ComputePipeline,
    family: Family,
    degree: u32,
}

impl<'a> BatchEvaluator<'a> {
    /// Compiles the module of `(family, degree)` and its `eval_batch` pipeline.
    ///
    /// # Errors
    /// [`GpuError::NoModule`] for an unsupported degree; [`GpuError::Validation`] when the
    /// device rejects the module or pipeline.
    pub(crate) fn new(ctx: &'a GpuContext, family: Family, degree: u32) -> Result<Self, GpuError> {
        let source = module_source(family, degree).ok_or(GpuError::NoModule { family, degree })?;
        let label = family.module_name(degree);
        let pipeline = ctx.checked(&format!("module {label}.wgsl"), || {
            let module = ctx
                .device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(&label),
                    source: wgpu::ShaderSource::Wgsl(Cow::Borrowed(source)),
                });
            ctx.device
                .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(&label),
                    layout: None,
                    module: &module,
                    entry_point: Some("eval_batch"),
                    compilation_options: Default::default(),
                    cache: None,
                })
        })?;
        Ok(Self {
            ctx,
            pipeline,
            family,
            degree,
        })
    }

    /// The most points one [`BatchEvaluator::run`] accepts on this device.
    pub(crate) fn max_points(&self) -> usize {
        let limits = self.ctx.device.limits();
        let by_dispatch = limits.max_compute_workgroups_per_dimension as usize * WORKGROUP;
        let by_binding = limits.max_storage_buffer_binding_size as usize
            / size_of::<EvalResult>().max(size_of::<EvalPoint>());
        by_dispatch.min(by_binding)
    }

    /// Evaluates at every point, with `coeffs` as the coefficient buffer (each point's `base`
    /// indexes it; every polynomial must have this evaluator's family and degree).
    ///
    /// # Errors
    /// [`GpuError::TooLarge`] past [`BatchEvaluator::max_points`];
    /// [`GpuError::Readback`] when the device fails while results are read back.
    ///
    /// # Panics
    /// When a point's `base` leaves fewer than the family's coefficient count in `coeffs`.
    pub(crate) fn run(
        &self,
        coeffs: &[f32],
        points: &[EvalPoint],
    ) -> Result<Vec<EvalResult>, GpuError> {
        let count = self.family.count(self.degree);
        assert!(
            points
                .iter()
                .all(|q| q.base as usize + count <= coeffs.len()),
            "a point's base index leaves fewer than {count} coefficients"
        );
        if points.len() > self.max_points() {
            return Err(GpuError::TooLarge(format!(
                "batch of {} points exceeds the device limit of {} points per dispatch",
                points.len(),
                self.max_points()
            )));
        }
        if points.is_empty() {
            return Ok(Vec::new());
        }
        let ctx = self.ctx;
        let coeff_buf = buffer_with(
            ctx,
            "coeffs",
            bytemuck::cast_slice(coeffs),
            wgpu::BufferUsages::STORAGE,
        );
        let point_buf = buffer_with(
            ctx,
            "eval_points",
            bytemuck::cast_slice(points),
            wgpu::BufferUsages::STORAGE,
        );
        let params = [points.len() as u32, 0, 0, 0];
        let param_buf = buffer_with(
            ctx,
            "eval_params",
            bytemuck::cast_slice(&params),
            wgpu::BufferUsages::UNIFORM,
        );
        let out_size = (points.len() * size_of::<EvalResult>()) as u64;
        let out_buf = zeroed(
            ctx,
            "eval_results",
            out_size,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        );
        let read_buf = staging(ctx, out_size);
        let dev = &ctx.device;
        let data = bind_group(
            dev,
            "eval coeffs",
            &self.pipeline.get_bind_group_layout(0),
            &[(0, &coeff_buf)],
        );
        let io = bind_group(
            dev,
            "eval_batch",
            &self.pipeline.get_bind_group_layout(1),
            &[(10, &point_buf), (11, &out_buf), (12, &param_buf)],
        );
        let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("eval_batch"),
        });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("eval_batch"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &data, &[]);
            pass.set_bind_group(1, &io, &[]);
            pass.dispatch_workgroups(points.len().div_ceil(WORKGROUP) as u32, 1, 1);
        }
        enc.copy_buffer_to_buffer(&out_buf, 0, &read_buf, 0, out_size);
        ctx.queue.submit([enc.finish()]);
        let bytes = read_all(ctx, &[&read_buf])?.remove(0);
        Ok(bytemuck::pod_collect_to_vec(&bytes[..out_size as usize]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ihos_testkit::poly::{F32Eval, check_f32_eval, round_point, round_to_f32, test_polys};
    use ihos_testkit::{Rng, device_or_skip};

    /// A device for these unit tests (the crate's own `GpuContext`, not the test kit's copy).
    fn context() -> Option<GpuContext> {
        device_or_skip(GpuContext::new, GpuContext::describe)
    }

    /// Every degree of `family`: random, wide-magnitude, alternating and Chebyshev polynomials
    /// side by side in one coefficient buffer, 48 points each (corners included).
    fn check_family(family: Family, seed: u64) {
        let Some(ctx) = context() else {
            return;
        };
        let mut rng = Rng::new(seed);
        let mut worst: f64 = 0.0;
        for n in ihos_poly::MIN_DEGREE..=ihos_poly::MAX_DEGREE {
            let eval = BatchEvaluator::new(&ctx, family, n).unwrap();
            let polys = test_polys(&mut rng, family, n);
            let mut coeffs = Vec::new();
            let mut queries = Vec::new();
            for (which, poly) in polys.iter().enumerate() {
                let base = coeffs.len() as u32;
                coeffs.extend(poly.coeffs_f32());
                for q in 0..48 {
                    let (p, d) = if q < 3 {
                        ([[1.0; 3], [-1.0; 3], [1.0, -1.0, 0.0]][q], [1.0; 3])
                    } else {
                        (round_point(rng.point(1.0)), round_point(rng.point(1.0)))
                    };
                    queries.push((
                        which,
                        p,
                        d,
                        EvalPoint {
                            p: p.map(|x| x as f32),
                            base,
                            d: d.map(|x| x as f32),
                            pad: 0,
                        },
                    ));
                }
            }
            let points: Vec<EvalPoint> = queries.iter().map(|q| q.3).collect();
            let results = eval.run(&coeffs, &points).unwrap();
            assert_eq!(results.len(), points.len());
            for ((which, p, d, _), r) in queries.iter().zip(&results) {
                let got = F32Eval {
                    value: r.value,
                    dir_value: r.dir_value,
                    dir_deriv: r.dir_deriv,
                    grad_value: r.grad_value,
                    grad: r.grad,
                };
                let poly64 = round_to_f32(&polys[*which]);
                let ratio = check_f32_eval(&poly64, *p, *d, &got)
                    .unwrap_or_else(|e| panic!("on {}: {e}", ctx.describe()));
                worst = worst.max(ratio);
            }
        }
        println!("{family}: worst device f32 error / Horner bound: {worst:.3}");
    }

    #[test]
    fn wgsl_p_evaluators_match_oracle_on_the_device() {
        check_family(Family::P, 0x6_9A);
    }

    #[test]
    fn wgsl_q_evaluators_match_oracle_on_the_device() {
        check_family(Family::Q, 0x6_9B);
    }

    #[test]
    fn wgsl_w_evaluators_match_oracle_on_the_device() {
        check_family(Family::W, 0x6_9C);
    }

    #[test]
    fn unsupported_degree_is_an_error() {
        let Some(ctx) = context() else {
            return;
        };
        let err = BatchEvaluator::new(&ctx, Family::P, 11).err().unwrap();
        assert_eq!(
            err.to_string(),
            "no generated WGSL module for P(11) (supported degrees: 1..=10)"
        );
    }
}
