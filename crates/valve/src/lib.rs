//! # phsv-valve — the piezo-driven deflector-jet servovalve
//!
//! * [`model`]: the nonlinear model of thesis section 3.4 (Eqs 60–77) with the stiffness
//!   constants of `phsv-beam`, the flow force of `phsv-jet`, Bouc–Wen hysteresis (Eq 64)
//!   and the amplifier delay; analytic Jacobian.
//! * [`mechanisms`]: loss and tolerance mechanisms of `[losses]` (supply and return
//!   restrictions, flow recovery, spool friction and leakage, the damping reading), off
//!   by default.
//! * [`rest`]: the rest state of a misaligned assembly (deflector and second-stage
//!   offsets, the null compensation of section 4.3).
//! * [`simulate`]: integration with diffsol's ESDIRK3(4), TR-BDF2 or BDF (the SDIRK
//!   methods stepped on fixed-size arrays).
//! * [`metering`]: the second-stage 4-way spool (load flows, spool flow force with the
//!   actual metering drops); [`datasheet`]: the ISO 10770-1 virtual test bench.
//! * [`response`]: step, sine, hysteresis loop and frequency responses (stepped sine with
//!   harmonic fitting, or chirp with Welch-averaged spectra), bandwidth extraction.
#![deny(clippy::float_cmp)]
#![warn(missing_docs)]

pub mod datasheet;
pub mod derived;
pub mod design;
mod error;
pub mod input;
pub mod linear;
pub mod mechanisms;
pub mod metering;
pub mod model;
pub mod response;
pub mod rest;
pub mod simulate;
pub mod tradeoff;
pub mod warnings;

pub use error::ValveError;
pub use input::Input;
pub use metering::Ports;
pub use model::{NSTATES, ValveModel, idx};
pub use simulate::{SimOptions, SolverStats, Trajectory, simulate};
