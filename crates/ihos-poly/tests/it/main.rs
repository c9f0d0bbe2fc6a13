//! The integration tests of ihos-poly, one module per area, built as one test binary (one link
//! instead of one per file).

mod bernstein;
mod chebyshev;
mod evaluators;
mod f32_accuracy;
mod ray;
