//! What the main job runs: every test condition, grid size and contour level in one
//! place.

use serde::Serialize;
use std::path::PathBuf;

/// A measured hysteresis loop to fit (thesis form of Eq 64).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeasuredLoop {
    /// The file (CSV or HDF5).
    pub path: PathBuf,
    /// Input column.
    pub input_column: String,
    /// Output column.
    pub output_column: String,
    /// Time column.
    pub time_column: String,
}

/// Settings of a [`crate::Study`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Options {
    /// Frequency responses `(supply pressure bar, amplitude V)` of every valve: the 30 V
    /// curves of Fig 3.18 at 140/100/70 bar and the 3 V small-signal curve of Fig 3.19.
    pub bode_cases: Vec<(f64, f64)>,
    /// Further cases for the thesis prototypes: 22.5 V, the measured drive (chapter 4).
    pub prototype_bode_cases: Vec<(f64, f64)>,
    /// Stepped-sine frequencies from 1 Hz to 1 kHz.
    pub bode_points: usize,
    /// Step amplitude (V) and record length (s), Fig 3.20.
    pub step: (f64, f64),
    /// Loop amplitude (V) and frequency (Hz), Fig 3.21.
    pub hysteresis_loop: (f64, f64),
    /// Supply pressures of the flow-force and recovery curves, bar.
    pub flow_force_pressures_bar: Vec<f64>,
    /// Deflector displacements of those curves: from, step, count (m).
    pub flow_force_x: (f64, f64, usize),
    /// Frequencies of the linear and reduced models' responses (log-spaced, 1 Hz–1 kHz).
    pub linear_points: usize,
    /// Trade-off map: `L_r` range, `k_r` range, `nx`, `ny`, amplitude V.
    pub tradeoff: ((f64, f64), (f64, f64), usize, usize, f64),
    /// Stroke contour levels of the trade-off map, mm.
    pub stroke_levels_mm: Vec<f64>,
    /// A measured loop to fit, if any.
    pub measured: Option<MeasuredLoop>,
    /// Measurements to calibrate to, if any (`phsv report --measurements`).
    pub calibration: Option<crate::calibration::CalibrationOptions>,
    /// A tolerance study of the valve, if asked for (`phsv report --tolerance-spec`).
    pub tolerance: Option<crate::tolerance::ToleranceOptions>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            bode_cases: vec![(140.0, 30.0), (100.0, 30.0), (70.0, 30.0), (140.0, 3.0)],
            prototype_bode_cases: vec![(140.0, 22.5), (100.0, 22.5), (70.0, 22.5)],
            bode_points: 30,
            step: (30.0, 0.05),
            hysteresis_loop: (30.0, 0.5),
            flow_force_pressures_bar: vec![70.0, 140.0, 280.0],
            flow_force_x: (-80e-6, 2e-6, 81),
            linear_points: 60,
            tradeoff: ((0.5, 6.0), (1.0, 60.0), 100, 100, 30.0),
            stroke_levels_mm: vec![0.1, 0.2, 0.5, 1.0, 2.0],
            measured: None,
            calibration: None,
            tolerance: None,
        }
    }
}
