//! One measured frequency response with its bandwidth figures, by either method.

use super::bandwidth::{bandwidth_interpolated, bandwidth_stepped};
use super::chirp::{ChirpConfig, chirp};
use super::sine::{SteppedSine, stepped_sine};
use super::{Bandwidth, BodePoint, log_frequencies};
use crate::ValveError;
use crate::model::ValveModel;
use phsv_params::display::Num;
use serde::Serialize;

/// Frequency-response method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Stepped sine with harmonic fitting; crossings refined by further simulations.
    Stepped,
    /// Chirp with Welch-averaged cross/auto spectra.
    Chirp,
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "stepped" => Ok(Self::Stepped),
            "chirp" => Ok(Self::Chirp),
            _ => Err(format!("unknown method `{s}` (allowed: stepped, chirp)")),
        }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Stepped => "stepped",
            Self::Chirp => "chirp",
        })
    }
}

/// Fewest frequencies of a stepped sweep.
pub const MIN_POINTS: usize = 8;
/// Most frequencies of a stepped sweep (each is a simulation of at least 40 ms).
pub const MAX_POINTS: usize = 1000;

/// Largest demand magnitude, in multiples of the rated signal
/// (`second_stage.rated_voltage`): far beyond it a piezo bimorph depolarises and the
/// model's linear piezo law (Eq 1) and orifice laws mean nothing (1e6 V gave a spool
/// travel of 1e288 m). The FMU's demand input has the same range.
pub const MAX_DEMAND_OVER_RATED: f64 = 10.0;

/// A demand magnitude the model can stand behind: finite and at most
/// [`MAX_DEMAND_OVER_RATED`] times the rated signal.
pub fn check_demand(model: &ValveModel, amplitude: f64) -> Result<(), ValveError> {
    check_demand_of(model, "demand amplitude", amplitude)
}

/// [`check_demand`] with the message naming the demand as `what`.
pub fn check_demand_of(model: &ValveModel, what: &str, amplitude: f64) -> Result<(), ValveError> {
    let rated = model.params().second_stage.rated_voltage;
    let max = MAX_DEMAND_OVER_RATED * rated;
    if !(amplitude.is_finite() && amplitude.abs() <= max) {
        return Err(ValveError::BadInput {
            message: format!(
                "{what} {} V: must be within ±{} V, ten times the rated signal (second_stage.rated_voltage = {} V)",
                Num(amplitude),
                Num(max),
                Num(rated)
            ),
        });
    }
    Ok(())
}

/// A demand amplitude the solver can resolve: finite, non-zero, within
/// [`check_demand`]'s range, and moving the spool (by the steady-state gain `k4/k6`,
/// Eq 138) by at least 1000 times the solver's absolute tolerance, below which a
/// frequency response is solver noise.
pub fn check_amplitude(model: &ValveModel, amplitude: f64) -> Result<(), ValveError> {
    check_demand(model, amplitude)?;
    if !(amplitude.is_finite() && amplitude != 0.0) {
        return Err(ValveError::BadInput {
            message: format!(
                "demand amplitude {} V: must be finite and non-zero",
                Num(amplitude)
            ),
        });
    }
    let st = model.stiffness();
    let motion = (amplitude * st.k4 / st.k6).abs();
    let floor = 1e3 * model.params().solver.atol_displacement;
    if motion < floor {
        return Err(ValveError::BadInput {
            message: format!(
                "demand amplitude {} V moves the spool by about {motion:.3e} m, below 1000 times the solver's absolute tolerance ({} m, solver.atol_displacement): use at least {:.3e} V",
                Num(amplitude),
                Num(floor),
                amplitude.abs() * floor / motion
            ),
        });
    }
    Ok(())
}

/// Frequencies of a stepped sweep: `points` log-spaced from 1 Hz to 1 kHz (at least 8).
pub fn sweep_frequencies(points: usize) -> Vec<f64> {
    log_frequencies(1.0, 1000.0, points.max(8))
}

/// One supply pressure's frequency response with its bandwidth figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BodeCurve {
    /// Supply pressure, Pa.
    pub supply_pressure: f64,
    /// Points.
    pub points: Vec<BodePoint>,
    /// Bandwidth figures.
    pub bandwidth: Bandwidth,
}

/// Measure the frequency response of `model` at `amplitude` volts: a stepped sine over
/// [`sweep_frequencies`]`(points)` with the crossings refined to 0.01 Hz, or a chirp.
/// `tick` is called once per finished frequency (once for a chirp).
pub fn bode_curve(
    model: &ValveModel,
    amplitude: f64,
    method: Method,
    points: usize,
    tick: &(dyn Fn() + Sync),
) -> Result<BodeCurve, ValveError> {
    check_amplitude(model, amplitude)?;
    if !(MIN_POINTS..=MAX_POINTS).contains(&points) && method == Method::Stepped {
        return Err(ValveError::BadInput {
            message: format!(
                "{points} frequencies: a stepped sweep takes {MIN_POINTS} to {MAX_POINTS}"
            ),
        });
    }
    let (pts, bw) = match method {
        Method::Stepped => {
            let cfg = SteppedSine::new(amplitude);
            let pts = stepped_sine(model, &cfg, &sweep_frequencies(points), tick)?;
            let bw = bandwidth_stepped(model, &cfg, &pts, 0.01)?;
            (pts, bw)
        }
        Method::Chirp => {
            let pts = chirp(model, &ChirpConfig::new(amplitude))?;
            tick();
            let bw = bandwidth_interpolated(&pts, model.params().drive.delay)?;
            (pts, bw)
        }
    };
    Ok(BodeCurve {
        supply_pressure: model.supply_pressure(),
        points: pts,
        bandwidth: bw,
    })
}
