//! # phsv-tolerance — which manufacturing and assembly tolerance explains a prototype
//!
//! A Monte-Carlo tolerance study on the nonlinear valve model, as Simscape's Design
//! Optimization or Amesim's DOE tools run one for a hydraulic component: a specification
//! gives each varying parameter a distribution (normal, uniform or truncated normal; a
//! machining tolerance of a width, a spread of the piezo coefficient, a wire's length),
//! the study draws scrambled Sobol samples of them, measures each sample's −3 dB
//! frequencies, step and loop on the nonlinear model (Eqs 36–79 as every command solves
//! them), and reports:
//!
//! * the distribution of every output: percentiles with their Monte-Carlo standard
//!   errors ([`stats`]);
//! * global sensitivity: first-order and total Sobol indices (of a quadratic surrogate,
//!   with its R²) and standardized regression coefficients ([`stats::sensitivity`]);
//! * where each measured prototype lies in those distributions, and the most probable
//!   sampled tolerance combination that reproduces it ([`study`]);
//! * every infeasible sample (parameters out of range, an unstable linearisation, a
//!   failed simulation), counted and listed, never dropped silently.
//!
//! Samples are independent and each depends only on its index, so a study split over
//! threads, chunks, resumed runs ([`checkpoint`]) or Dask workers gives the same result
//! bit for bit.
//!
//! * [`spec`]: the tolerance file, validated against the parameters' physical ranges.
//! * [`sobol`]: the scrambled Sobol sequence.
//! * [`distribution`]: the distributions and the normal functions.
//! * [`evaluate`]: one sample's parameters and outputs ([`Evaluator`]).
//! * [`stats`]: percentiles, SRC, Sobol indices.
//! * [`study`]: a whole study ([`run`], [`summarise`], [`Study`]).
#![deny(clippy::float_cmp)]
#![warn(missing_docs)]

pub mod checkpoint;
pub mod distribution;
mod error;
pub mod evaluate;
pub mod sobol;
pub mod spec;
pub mod stats;
pub mod study;

pub use checkpoint::{Checkpoint, FileCheckpoint, NoCheckpoint};
pub use distribution::Distribution;
pub use error::ToleranceError;
pub use evaluate::{Evaluator, Sample};
pub use spec::{Output, Spec, Tolerance};
pub use study::{Settings, Study, outputs_with, run, summarise};
