//! The errors of the valve layer: each carries the numbers (time, state, values).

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
    /// A quantity the model derives from its parameters (a stiffness constant, a
    /// characteristic rate) out of its range ([`crate::derived`]): names the input key
    /// that makes it so.
    #[error(transparent)]
    Derived(Box<crate::derived::Refusal>),
    /// A response could not be measured (e.g. no −3 dB crossing in the range).
    #[error("response: {message}")]
    Response {
        /// What is missing.
        message: String,
    },
    /// A misaligned assembly (section 4.3) whose rest state the Newton iteration of
    /// [`crate::rest`] does not find.
    #[error(
        "no rest state at zero demand with losses.deflector_offset = {deflector_offset:e} m and a second-stage offset of {body_offset:e} m: {message} after {iterations} Newton iterations"
    )]
    NoRest {
        /// `delta`, m.
        deflector_offset: f64,
        /// `e` at the last iterate, m.
        body_offset: f64,
        /// Newton iterations taken.
        iterations: usize,
        /// What went wrong.
        message: String,
    },
}
