//! Errors of the jet layer.

/// A flow-force model or table that cannot answer.
#[derive(Debug, thiserror::Error)]
pub enum JetError {
    /// A query outside the table under the `error` extrapolation policy.
    #[error(
        "{table}: {axis} = {value:e} is outside the table's range [{min:e}, {max:e}] (flow_force.extrapolation = \"error\")"
    )]
    OutOfRange {
        /// Table name or path.
        table: String,
        /// Axis name with unit, e.g. `x_d_m`.
        axis: String,
        /// Queried value.
        value: f64,
        /// Smallest grid value.
        min: f64,
        /// Largest grid value.
        max: f64,
    },
    /// A query with a non-finite coordinate.
    #[error("{table}: {axis} = {value} is not finite")]
    NotFinite {
        /// Table name or path.
        table: String,
        /// Axis name.
        axis: String,
        /// The value.
        value: f64,
    },
    /// A data file that cannot be read (names the file, line or dataset).
    #[error(transparent)]
    Io(#[from] phsv_io::IoError),
    /// A table whose contents are not a valid rectangular grid.
    #[error("{table}: {message}")]
    BadTable {
        /// Table name or path.
        table: String,
        /// What is wrong.
        message: String,
    },
}
