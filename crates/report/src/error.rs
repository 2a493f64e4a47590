//! Errors of the report layer.

/// What can go wrong computing or rendering a study; each names the case.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// Invalid parameters.
    #[error(transparent)]
    Params(#[from] phsv_params::ParamError),
    /// The stiffness comparison failed.
    #[error(transparent)]
    Beam(#[from] phsv_beam::BeamError),
    /// A flow-force query failed.
    #[error(transparent)]
    Jet(#[from] phsv_jet::JetError),
    /// The valve model failed.
    #[error(transparent)]
    Valve(#[from] phsv_valve::ValveError),
    /// The trade-off grid failed.
    #[error(transparent)]
    Sweep(#[from] phsv_sweep::SweepError),
    /// The measured-loop fit failed.
    #[error(transparent)]
    Fit(#[from] phsv_fit::FitError),
    /// The calibration to measurements failed.
    #[error(transparent)]
    Calibrate(#[from] phsv_calibrate::CalibrateError),
    /// The tolerance study failed.
    #[error(transparent)]
    Tolerance(#[from] phsv_tolerance::ToleranceError),
    /// A file could not be written or read.
    #[error(transparent)]
    Io(#[from] phsv_io::IoError),
    /// From the CFD map.
    #[error(transparent)]
    Cfd(#[from] phsv_cfd::CfdError),
    /// One case of the study failed: which one, and why.
    #[error("{case}: {error}")]
    Case {
        /// The case (e.g. "frequency response at 70 bar, 22.5 V").
        case: String,
        /// The failure (shown in the message, so not a chained source).
        error: Box<ReportError>,
    },
    /// A figure could not be drawn.
    #[error("drawing figure: {message}")]
    Plot {
        /// The plotting backend's message.
        message: String,
    },
    /// A result the study needs is missing.
    #[error("{message}")]
    Missing {
        /// What is missing.
        message: String,
    },
    /// Serialising the summary failed.
    #[error("serialising the summary: {0}")]
    Json(#[from] serde_json::Error),
}

impl ReportError {
    /// This error, as the failure of the named case.
    pub fn case(self, case: impl Into<String>) -> Self {
        Self::Case {
            case: case.into(),
            error: Box::new(self),
        }
    }
}
