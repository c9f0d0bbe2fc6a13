//! The batch evaluation harness (tests only): `eval_batch` of `shaders/common/eval_batch.wgsl`
//! runs one module's three evaluators over many points, and the tests below check them against
//! the f64 oracles, for every family and degree: the monomial modules within the f32 Horner
//! bound, the Chebyshev modules within a Clenshaw bound and, on the polynomials whose monomial
//! terms cancel, far more accurately than the monomial ones.

use std::borrow::Cow;

use crate::layout::bind_group;
use crate::readback::{buffer_with, read_all, staging, zeroed};
use crate::{GpuContext, GpuError, module_source};
use bytemuck::{Pod, Zeroable};
use ihos_poly::{Basis, Family};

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
    /// The polynomial's cell in the colouring-field buffer (its index).
    pub cell: u32,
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
    /// `color_value` of the same polynomial (`color_field.wgsl`).
    pub color: f32,
}

/// The compute pipeline running the generated evaluators of one (family, degree, basis).
pub(crate) struct BatchEvaluator<'a> {
    ctx: &'a GpuContext,
    pipeline: wgpu::ComputePipeline,
    family: Family,
    degree: u32,
}

impl<'a> BatchEvaluator<'a> {
    /// Compiles the module of `(family, degree, basis)` and its `eval_batch` pipeline.
    ///
    /// # Errors
    /// [`GpuError::NoModule`] for an unsupported degree; [`GpuError::Validation`] when the
    /// device rejects the module or pipeline.
    pub(crate) fn new(
        ctx: &'a GpuContext,
        family: Family,
        degree: u32,
        basis: Basis,
    ) -> Result<Self, GpuError> {
        let source = module_source(family, degree, basis, None)
            .ok_or(GpuError::NoModule { family, degree })?;
        let label = basis.module_name(family, degree);
        let pipeline = ctx.checked(&format!("module {label}.wgsl"), || {
            let module = ctx
                .device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(&label),
                    source: wgpu::ShaderSource::Wgsl(Cow::Borrowed(&source)),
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
    /// indexes it; every polynomial must have this evaluator's family and degree) and
    /// `color` as the colouring-field buffer (`color_field.wgsl`'s layout, each point's
    /// `cell` indexing it).
    ///
    /// # Errors
    /// [`GpuError::TooLarge`] past [`BatchEvaluator::max_points`];
    /// [`GpuError::Readback`] when the device fails while results are read back.
    ///
    /// # Panics
    /// When a point's `base` leaves fewer than the family's coefficient count in `coeffs`.
    pub(crate) fn evaluate(
        &self,
        coeffs: &[f32],
        color: &[u32],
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
        let color_buf = buffer_with(
            ctx,
            "color_coeffs",
            bytemuck::cast_slice(color),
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
            &[(0, &coeff_buf), (3, &color_buf)],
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
    use ihos_testkit::poly::{
        F32Eval, check_f32_eval, f32_bounds, round_point, round_to_f32, test_polys,
    };
    use ihos_testkit::{Rng, device_or_skip};

    /// A device for these unit tests (the crate's own `GpuContext`, not the test kit's copy).
    fn context() -> Option<GpuContext> {
        device_or_skip(GpuContext::new, GpuContext::describe)
    }

    /// The points of one polynomial's queries: three corners and 45 random points.
    fn points(rng: &mut Rng) -> Vec<([f64; 3], [f64; 3])> {
        (0..48)
            .map(|q| {
                if q < 3 {
                    ([[1.0; 3], [-1.0; 3], [1.0, -1.0, 0.0]][q], [1.0; 3])
                } else {
                    (round_point(rng.point(1.0)), round_point(rng.point(1.0)))
                }
            })
            .collect()
    }

    /// Runs `coeffs[k]` (one polynomial each, already in the module's basis and rounded to
    /// f32) at `points` on the device, one result per (polynomial, point).
    fn run_all(
        eval: &BatchEvaluator<'_>,
        coeffs: &[Vec<f64>],
        points: &[([f64; 3], [f64; 3])],
    ) -> Vec<Vec<(F32Eval, f32)>> {
        let mut buffer: Vec<f32> = Vec::new();
        // The same coefficients as a colouring field (color_field.wgsl): one block each, the
        // polynomials its cells.
        let mut color: Vec<u32> = vec![0; 1 + coeffs.len()];
        color[0] = coeffs.len() as u32;
        let mut queries = Vec::new();
        for (k, c) in coeffs.iter().enumerate() {
            let base = buffer.len() as u32;
            buffer.extend(c.iter().map(|&x| x as f32));
            color[1 + k] = color.len() as u32;
            color.push(eval.degree);
            color.extend(c.iter().map(|&x| (x as f32).to_bits()));
            for (p, d) in points {
                queries.push(EvalPoint {
                    p: p.map(|x| x as f32),
                    base,
                    d: d.map(|x| x as f32),
                    cell: k as u32,
                });
            }
        }
        let results = eval.evaluate(&buffer, &color, &queries).unwrap();
        assert_eq!(results.len(), queries.len());
        results
            .chunks(points.len())
            .map(|rs| {
                rs.iter()
                    .map(|r| {
                        let e = F32Eval {
                            value: r.value,
                            dir_value: r.dir_value,
                            dir_deriv: r.dir_deriv,
                            grad_value: r.grad_value,
                            grad: r.grad,
                        };
                        (e, r.color)
                    })
                    .collect()
            })
            .collect()
    }

    /// Every degree of `family` in the monomial basis: random, wide-magnitude, alternating and
    /// Chebyshev polynomials side by side in one coefficient buffer, 48 points each (corners
    /// included), within the f32 Horner bound; and the colouring field's evaluator
    /// (`color_value`, rows by Horner, rows and slabs by ascending powers) within that bound
    /// widened to its roundings per term, `6n + 6` for `2m`.
    fn check_family(family: Family, seed: u64) {
        let Some(ctx) = context() else {
            return;
        };
        let mut rng = Rng::new(seed);
        let (mut worst, mut worst_color): (f64, f64) = (0.0, 0.0);
        for n in ihos_poly::MIN_DEGREE..=ihos_poly::MAX_DEGREE {
            let eval = BatchEvaluator::new(&ctx, family, n, Basis::Monomial).unwrap();
            let polys: Vec<_> = test_polys(&mut rng, family, n)
                .iter()
                .map(round_to_f32)
                .collect();
            let pts = points(&mut rng);
            let coeffs: Vec<Vec<f64>> = polys.iter().map(|p| p.coeffs().to_vec()).collect();
            let widen = f64::from(6 * n + 6) / f64::from(2 * family.max_total_degree(n));
            for (poly, got) in polys.iter().zip(run_all(&eval, &coeffs, &pts)) {
                for ((p, d), (got, color)) in pts.iter().zip(&got) {
                    let ratio = check_f32_eval(poly, *p, *d, got)
                        .unwrap_or_else(|e| panic!("on {}: {e}", ctx.describe()));
                    worst = worst.max(ratio);
                    let want = poly.value(*p);
                    let bound = widen.max(1.0) * f32_bounds(poly, *p, *d).value;
                    let err = (f64::from(*color) - want).abs();
                    assert!(
                        color.is_finite() && err <= bound,
                        "{family}({n}) color_value at {p:?} on {}: {color} vs {want} (bound {bound:e})",
                        ctx.describe()
                    );
                    worst_color = worst_color.max(err / bound);
                }
            }
        }
        println!(
            "{family}: worst device f32 error / Horner bound: {worst:.3}; color_value's / its bound {worst_color:.3}"
        );
    }

    /// Every degree of `family` in the Chebyshev basis, on the same kinds of polynomials
    /// converted: values and gradients within `γ(8m)·(n+1)·Σ|d|` (and `n²` times that for
    /// derivatives, `|Tₙ′| ≤ n²`), where `Σ|d|` is the sum of the Chebyshev coefficients'
    /// magnitudes; and on the Chebyshev products (`|f| ≤ 1`, monomial terms up to 10¹⁰),
    /// values within 1e-5, where the monomial modules' Horner bound is up to 10⁴.
    fn check_chebyshev_family(family: Family, seed: u64) {
        let Some(ctx) = context() else {
            return;
        };
        let mut rng = Rng::new(seed);
        let u = f64::from(f32::EPSILON) / 2.0;
        let (mut worst, mut worst_product): (f64, f64) = (0.0, 0.0);
        for n in ihos_poly::MIN_DEGREE..=ihos_poly::MAX_DEGREE {
            let eval = BatchEvaluator::new(&ctx, family, n, Basis::Chebyshev).unwrap();
            let polys = test_polys(&mut rng, family, n);
            let coeffs: Vec<Vec<f64>> = polys
                .iter()
                .map(|p| {
                    ihos_poly::chebyshev::from_monomial(family, n, p.coeffs())
                        .iter()
                        .map(|&x| f64::from(x as f32))
                        .collect()
                })
                .collect();
            let pts = points(&mut rng);
            let m = f64::from(family.max_total_degree(n));
            let gamma = 8.0 * m * u / (1.0 - 8.0 * m * u) * f64::from(n + 1);
            let products = ihos_testkit::poly::chebyshev_cases(family, n).len();
            for (which, (d, got)) in coeffs.iter().zip(run_all(&eval, &coeffs, &pts)).enumerate() {
                let sum: f64 = d.iter().map(|x| x.abs()).sum();
                let (bound, dbound) = (gamma * sum + 1e-30, gamma * sum * f64::from(n * n) + 1e-30);
                let is_product = which >= polys.len() - products;
                for ((p, dir), (got, _)) in pts.iter().zip(&got) {
                    let (f, g) = ihos_poly::chebyshev::value_grad(family, n, d, *p);
                    let fd: f64 = (0..3).map(|a| g[a] * dir[a]).sum();
                    let dsum: f64 = dir.iter().map(|x| x.abs()).sum();
                    let checks = [
                        ("value", got.value, f, bound),
                        ("value_dir value", got.dir_value, f, bound),
                        ("value_grad value", got.grad_value, f, bound),
                        ("directional derivative", got.dir_deriv, fd, dbound * dsum),
                        ("∂f/∂x", got.grad[0], g[0], dbound),
                        ("∂f/∂y", got.grad[1], g[1], dbound),
                        ("∂f/∂z", got.grad[2], g[2], dbound),
                    ];
                    for (what, got, want, bound) in checks {
                        let err = (f64::from(got) - want).abs();
                        assert!(
                            got.is_finite() && err <= bound,
                            "{family}({n}) Chebyshev {what} at {p:?} on {}: {got} vs {want} (bound {bound:e})",
                            ctx.describe()
                        );
                        worst = worst.max(err / bound);
                    }
                    if is_product {
                        let err = (f64::from(got.value) - f).abs();
                        assert!(
                            err <= 1e-5,
                            "{family}({n}) Chebyshev product at {p:?}: error {err:e}"
                        );
                        worst_product = worst_product.max(err);
                    }
                }
            }
        }
        println!(
            "{family}: worst device f32 Chebyshev error / bound {worst:.3}, on Chebyshev products {worst_product:.1e}"
        );
    }

    #[test]
    fn wgsl_p_evaluators_match_oracle_on_the_device() {
        check_family(Family::P, 0x6_9A);
        check_chebyshev_family(Family::P, 0x6_AA);
    }

    #[test]
    fn wgsl_q_evaluators_match_oracle_on_the_device() {
        check_family(Family::Q, 0x6_9B);
        check_chebyshev_family(Family::Q, 0x6_AB);
    }

    #[test]
    fn wgsl_w_evaluators_match_oracle_on_the_device() {
        check_family(Family::W, 0x6_9C);
        check_chebyshev_family(Family::W, 0x6_AC);
    }

    #[test]
    fn unsupported_degree_is_an_error() {
        let Some(ctx) = context() else {
            return;
        };
        let err = BatchEvaluator::new(&ctx, Family::P, 11, Basis::Monomial)
            .err()
            .unwrap();
        assert_eq!(
            err.to_string(),
            "no generated WGSL module for P(11) (supported degrees: 1..=10)"
        );
    }
}
