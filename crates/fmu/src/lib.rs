//! # phsv-fmu — the servovalve as an FMI 2.0 Co-Simulation FMU
//!
//! The shared library (`cdylib`) exports the `fmi2…` functions of FMI 2.0 for
//! Co-Simulation ([`ffi`], typed by the standard's headers, declared in [`fmi2`]); they wrap
//! the nonlinear valve of `phsv-valve` (thesis Eqs 60–77 with the 4-way second stage)
//! integrated inside `fmi2DoStep` by the fixed-size SDIRK stepper `phsv simulate` uses
//! (ESDIRK3(4) by default), with variable communication steps and the stepper's whole
//! state carried from step to step ([`cosim`], `phsv_valve::simulate::Continued`). The
//! parameters are frozen into the FMU (`resources/parameters.toml`) and listed in
//! `modelDescription.xml` with their units ([`variables`]); [`package`] builds the
//! archive (`phsv fmu PARAMS --out valve.fmu`).
//!
//! Variables (issue 16): inputs `demand_voltage` [V], `supply_pressure`,
//! `return_pressure`, `load_pressure_a`, `load_pressure_b` [Pa]; outputs
//! `spool_position`, `deflector_position` [m], `control_pressure_a`,
//! `control_pressure_b` [Pa], `load_flow_a`, `load_flow_b` [m3/s].
#![deny(clippy::float_cmp)]
#![warn(missing_docs)]

pub mod cosim;
pub mod ffi;
pub mod fmi2;
pub mod history;
pub mod instance;
pub mod package;
pub mod variables;
mod zip;

pub use instance::Instance;
pub use package::{Package, package};

/// Errors of the FMU: each names the call, the variable or the value.
#[derive(Debug, thiserror::Error)]
pub enum FmuError {
    /// The GUID given to `fmi2Instantiate` is not this FMU's.
    #[error(
        "GUID {given} does not match this FMU's resources ({expected}): modelDescription.xml and resources/parameters.toml come from different builds"
    )]
    Guid {
        /// As given by the host.
        given: String,
        /// Of the resources.
        expected: String,
    },
    /// The resources cannot be read.
    #[error("resources: {message}")]
    Resources {
        /// What failed.
        message: String,
    },
    /// The parameter set is not valid.
    #[error(transparent)]
    Params(#[from] phsv_params::ParamError),
    /// The valve model cannot be built.
    #[error(transparent)]
    Valve(#[from] phsv_valve::ValveError),
    /// A parameter problem outside the parameter layer.
    #[error("parameters: {message}")]
    Parameters {
        /// What is wrong.
        message: String,
    },
    /// A value reference this FMU does not have.
    #[error("unknown value reference {vr} (inputs 0-4, outputs 10-15, parameters 100-{})", 99 + parameters)]
    UnknownReference {
        /// The reference.
        vr: u32,
        /// Number of parameters.
        parameters: usize,
    },
    /// A value that is not finite, or outside what the argument allows.
    #[error("`{name}` = {value}: must be {allowed}; nothing was changed")]
    BadValue {
        /// Variable or argument.
        name: String,
        /// Value.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// A fixed parameter set after initialisation.
    #[error("`{name}` is a fixed parameter: set it before fmi2ExitInitializationMode")]
    Fixed {
        /// Parameter.
        name: String,
    },
    /// An output set by the master.
    #[error("`{name}` is an output and cannot be set")]
    NotSettable {
        /// Output.
        name: String,
    },
    /// Inputs that do not make a valve operating condition.
    #[error("inputs: {message}")]
    Inputs {
        /// What is wrong.
        message: String,
    },
    /// A call in the wrong phase of the FMI state machine.
    #[error("{call} is not allowed in phase {phase}")]
    Phase {
        /// The call.
        call: String,
        /// The phase.
        phase: String,
    },
    /// An input outside its physical range.
    #[error("`{name}` = {value}: must be within {allowed}; nothing was changed")]
    OutOfRange {
        /// Variable.
        name: String,
        /// Value.
        value: f64,
        /// The allowed range, with its unit and reason.
        allowed: String,
    },
    /// A communication step too short to advance the time at the FMU's time.
    #[error(
        "fmi2DoStep of {step} s at t = {time} s cannot advance the time (t + h rounds to t in double precision); use a longer step or an earlier start time"
    )]
    NoAdvance {
        /// The FMU's time, s.
        time: f64,
        /// The communication step, s.
        step: f64,
    },
    /// `fmi2DoStep` at a time other than the FMU's.
    #[error("fmi2DoStep at t = {given} s, but the FMU is at t = {expected} s")]
    Time {
        /// As given.
        given: f64,
        /// The FMU's time.
        expected: f64,
    },
    /// A step that failed; the state is kept.
    #[error("step from t = {from} s to {to} s failed, the state at t = {from} s is kept: {cause}")]
    Step {
        /// Start time.
        from: f64,
        /// Intended end.
        to: f64,
        /// The integrator's or model's message.
        cause: String,
    },
    /// A function this FMU does not provide.
    #[error("not supported: {what}")]
    Unsupported {
        /// What.
        what: String,
    },
    /// The model was not built (internal).
    #[error("the valve model is not built")]
    NotBuilt,
    /// The archive cannot be built.
    #[error("packaging the FMU: {message}")]
    Package {
        /// What failed.
        message: String,
    },
}
