//! # phsv-valve — the piezo-driven deflector-jet servovalve
//!
//! * [`model`]: the nonlinear model of thesis section 3.4 (Eqs 60–77) with the stiffness
//!   constants of `phsv-beam`, the flow force of `phsv-jet`, Bouc–Wen hysteresis (Eq 64)
//!   and the amplifier delay; analytic Jacobian.
//! * [`simulate`]: integration with diffsol's BDF.
//! * [`response`]: step, sine, hysteresis loop and frequency responses (stepped sine with
//!   harmonic fitting, or chirp with Welch-averaged spectra), bandwidth extraction.
#![deny(clippy::float_cmp)]
#![warn(missing_docs)]

pub mod design;
pub mod input;
pub mod linear;
pub mod model;
pub mod response;
pub mod simulate;
pub mod smooth;
pub mod tradeoff;

pub use input::Input;
pub use model::{NSTATES, ValveModel, idx};
pub use simulate::{SimOptions, Trajectory, simulate};

/// Errors of the valve layer.
#[derive(Debug, thiserror::Error)]
pub enum ValveError {
    /// Invalid parameters.
    #[error(transparent)]
    Params(#[from] phsv_params::ParamError),
    /// The assembly constants cannot be formed.
    #[error(transparent)]
    Beam(#[from] phsv_beam::BeamError),
    /// The flow-force model cannot answer.
    #[error(transparent)]
    FlowForce(#[from] phsv_jet::JetError),
    /// A bad demand signal or simulation request.
    #[error("bad input: {message}")]
    BadInput {
        /// What is wrong.
        message: String,
    },
    /// The integrator failed; carries where.
    #[error(
        "solver failed at t = {time:e} s, state [x_d, v_d, x_s, v_s, P_pa, P_pb, n] = {state:?}: {message}"
    )]
    Solver {
        /// Time of failure, s.
        time: f64,
        /// State at failure.
        state: Vec<f64>,
        /// What the solver said.
        message: String,
    },
    /// A response could not be measured (e.g. no −3 dB crossing in the range).
    #[error("response: {message}")]
    Response {
        /// What is missing.
        message: String,
    },
}
