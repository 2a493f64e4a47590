//! Responses of the nonlinear model: step, sine (harmonic fit), hysteresis loop and the
//! frequency response by stepped sine or by chirp with Welch-averaged spectra.
//!
//! Conventions (THESIS-NOTES): the −3 dB bandwidth is relative to the low-frequency
//! (≈ 1 Hz) gain; the amplifier delay adds phase only, `−360° f τ`; crossings are refined
//! by further simulations (stepped sine) or by interpolation between spectral bins (chirp).
//!
//! * [`step`](mod@step): step response (Fig 3.20);
//! * [`sine`]: stepped sine with harmonic fitting (Fig 3.18);
//! * [`bode`]: one frequency response with its bandwidth figures, by either method;
//! * [`bandwidth`]: −3 dB and −90° crossings, interpolated or refined by simulation;
//! * [`chirp`](mod@chirp): chirp with Welch-averaged spectra;
//! * [`hysteresis`]: the low-frequency loop (Fig 3.21).

pub mod bandwidth;
pub mod bode;
pub mod chirp;
pub mod hysteresis;
pub mod sine;
pub mod step;

pub use bandwidth::{
    bandwidth_3db_near, bandwidth_3db_stepped, bandwidth_3db_stepped_with_stats,
    bandwidth_interpolated, bandwidth_stepped, bandwidths_3db_stepped, phase_90_without_delay,
    phase_without_delay,
};
pub use bode::{BodeCurve, Method, bode_curve, sweep_frequencies};
pub use chirp::{ChirpConfig, SpectralPoint, chirp, welch_h1};
pub use hysteresis::{HysteresisLoop, hysteresis_loop};
pub use sine::{SteppedSine, harmonic_fit, stepped_sine, stepped_sine_with_stats};
pub use step::{STEP_RISE, StepResponse, step, step_with_rise};

use serde::Serialize;
use std::f64::consts::PI;

/// One frequency-response point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BodePoint {
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Gain of the spool displacement, m/V.
    pub magnitude: f64,
    /// Phase including the amplifier delay, degrees (unwrapped).
    pub phase_deg: f64,
}

/// `n` frequencies log-spaced from `f0` to `f1` Hz.
pub fn log_frequencies(f0: f64, f1: f64, n: usize) -> Vec<f64> {
    let n = n.max(2);
    (0..n)
        .map(|k| f0 * (f1 / f0).powf(k as f64 / (n - 1) as f64))
        .collect()
}

/// Bandwidth figures of a frequency response.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bandwidth {
    /// Low-frequency gain (at the lowest frequency), m/V.
    pub low_frequency_gain: f64,
    /// −3 dB frequency relative to the low-frequency gain, Hz.
    pub bandwidth_3db_hz: f64,
    /// Frequency where the phase *with* the amplifier's pure delay (`drive.delay`)
    /// crosses −90°, Hz: what a bench measures from the demand voltage.
    pub phase_90_hz: f64,
    /// Frequency where the valve's own phase lag (the delay's `−360 f τ` removed)
    /// crosses −90°, Hz; `None` when it does not within the response's frequencies.
    /// Refined by simulation like the other crossings (stepped sine), interpolated between
    /// the points of a chirp.
    pub phase_90_without_delay_hz: Option<f64>,
}

/// The −3 dB level as a magnitude ratio, `10^(−3/20)`.
pub const MINUS_3DB: f64 = 0.707_945_784_384_137_9;

/// Unwrap phases (rad) along increasing frequency.
pub(crate) fn unwrap(ph: &mut [f64]) {
    for k in 1..ph.len() {
        while ph[k] - ph[k - 1] > PI {
            ph[k] -= 2.0 * PI;
        }
        while ph[k] - ph[k - 1] < -PI {
            ph[k] += 2.0 * PI;
        }
    }
}
