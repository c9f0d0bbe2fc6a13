//! The hard-case catalogue of ihos (`docs/hard-cases.md`) and its runner.
//!
//! [`hard_cases`] lists inputs that are hard for the iHOS method or for `f32` — extreme
//! coordinates, cell sizes and field scales, isovalues at extrema, critical points, surfaces on
//! shared faces and through shared vertices, slivers, grazing rays, a field of view near zero,
//! the camera inside the data, the most isovalues a frame takes, heavy cancellation at degrees
//! 6–10 on every family, curved cells bent through 90° or nearly singular — each with an
//! independent reference and the bounds every method must meet. [`run::run_case`] renders a
//! case on every method against its reference. The test suite (`tests/suite.rs`) runs every
//! case at 64² (two at other sizes); `ihos hard-cases` runs them at any size, prints the table
//! and writes the frames.
#![deny(missing_docs)]

pub mod cases;
pub mod curved;
pub mod run;

pub use cases::{Bounds, HardCase, STRICT, hard_cases};
pub use run::{CaseRun, Row, TABLE_HEADER, run_case};
