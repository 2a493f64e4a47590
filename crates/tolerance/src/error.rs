//! Errors of a tolerance study: a bad specification names the file, the line and the
//! key with the value and what is allowed; a study that cannot run says why.

/// A tolerance study that cannot be set up or run.
#[derive(Debug, thiserror::Error)]
pub enum ToleranceError {
    /// A specification that breaks the schema or the parameters' physical ranges.
    #[error("{file}:{line}: `{key}`: {message}")]
    Spec {
        /// The specification file.
        file: String,
        /// 1-based line of the offending key or table.
        line: usize,
        /// The key, e.g. `tolerance[3].sigma`.
        key: String,
        /// What is wrong and what is allowed.
        message: String,
    },
    /// The specification is not TOML.
    #[error("cannot parse tolerance specification {file}: {message}")]
    Syntax {
        /// The file.
        file: String,
        /// Parser message (with line and column).
        message: String,
    },
    /// A study setting outside its bounds (sample count, seed, chunk).
    #[error("{option} = {value}: {message}")]
    Setting {
        /// The setting, e.g. `samples`.
        option: String,
        /// The value given.
        value: String,
        /// What is allowed.
        message: String,
    },
    /// A measurements file.
    #[error(transparent)]
    Measurements(#[from] phsv_calibrate::CalibrateError),
    /// The base parameter set.
    #[error(transparent)]
    Params(#[from] phsv_params::ParamError),
    /// The nominal valve cannot be evaluated (every sample would fail the same way).
    #[error("the nominal valve: {0}")]
    Nominal(phsv_valve::ValveError),
    /// A checkpoint that belongs to another study or is damaged.
    #[error("checkpoint {file}: {message}")]
    Checkpoint {
        /// The checkpoint file.
        file: String,
        /// What is wrong.
        message: String,
    },
}
