//! Step response of the nonlinear model (Fig 3.20).

use crate::ValveError;
use crate::input::Input;
use crate::model::{ValveModel, idx};
use crate::simulate::{SimOptions, simulate};
use serde::Serialize;

/// Result of a step response.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepResponse {
    /// Step amplitude, V.
    pub amplitude: f64,
    /// Final spool displacement from rest, m.
    pub steady_state: f64,
    /// Time from the step reaching the valve (after the amplifier delay) to 63.2 % of
    /// the final value, s.
    pub time_constant: f64,
    /// Peak overshoot over the final value, % (0 when monotone).
    pub overshoot_percent: f64,
    /// Amplifier delay, s.
    pub delay: f64,
    /// The demand's raised-cosine ramp, s (0: a true step).
    pub rise: f64,
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Spool displacement from rest, m.
    pub x_s: Vec<f64>,
    /// Deflector displacement from rest, m.
    pub x_d: Vec<f64>,
}

/// Rise time of the demand step, s: a 0.1 ms raised-cosine ramp (the amplifier's slew;
/// it also gives the Bouc–Wen state of Eq 64 a finite rate to respond to).
pub const STEP_RISE: f64 = 1e-4;

/// Sample rate of a step record, Hz.
pub const STEP_RATE: f64 = 20_000.0;

/// Longest step record, s (2e6 samples at [`STEP_RATE`]).
pub const MAX_STEP_DURATION: f64 = 100.0;

/// Step response to `amplitude` volts over `duration` seconds. Refused: a zero or
/// non-finite amplitude, a record that ends before the demand reaches the valve (after
/// the amplifier delay) or longer than [`MAX_STEP_DURATION`], a response below the
/// solver's tolerance, and one that has not settled by the end of the record (the time
/// constant would be meaningless).
pub fn step(model: &ValveModel, amplitude: f64, duration: f64) -> Result<StepResponse, ValveError> {
    step_with_rise(model, amplitude, duration, STEP_RISE)
}

/// [`step`] with the demand's raised-cosine ramp `rise` s (0: a true step; at most
/// a tenth of the record).
pub fn step_with_rise(
    model: &ValveModel,
    amplitude: f64,
    duration: f64,
    rise: f64,
) -> Result<StepResponse, ValveError> {
    let bad = |message: String| Err(ValveError::BadInput { message });
    if !(rise.is_finite() && rise >= 0.0 && rise <= 0.1 * duration.abs()) {
        return bad(format!(
            "step rise {rise} s: must be >= 0 (0: a true step) and at most a tenth of the {duration} s record"
        ));
    }
    if !(amplitude.is_finite() && amplitude != 0.0) {
        return bad(format!(
            "step amplitude {amplitude} V: must be finite and non-zero (nothing moves at 0 V)"
        ));
    }
    crate::response::bode::check_demand(model, amplitude)?;
    let delay = model.params().drive.delay;
    if !(duration.is_finite() && duration > 0.0 && duration <= MAX_STEP_DURATION) {
        return bad(format!(
            "step duration {duration} s: must be in (0, {MAX_STEP_DURATION}] s ({STEP_RATE} samples per second are kept)"
        ));
    }
    if duration <= 2.0 * (delay + rise) {
        return bad(format!(
            "step duration {duration} s: the demand reaches the valve only after the {delay} s amplifier delay (drive.delay) and its {rise} s rise; the record must be much longer (e.g. {} s)",
            10.0 * (delay + rise) + 0.03
        ));
    }
    let input = Input::Step { amplitude, rise };
    let tr = simulate(model, &input, &SimOptions::uniform(duration, STEP_RATE)?)?;
    // Displacements from the rest state (the null of Eq 83 for an aligned assembly).
    let rest = model.null_state();
    let xs = tr.component_from(idx::XS, rest[idx::XS]);
    let xd = tr.component_from(idx::XD, rest[idx::XD]);
    let n = xs.len();
    // Final value: mean of the last 5 % of the record.
    let tail = (n / 20).max(1);
    let steady = xs[n - tail..].iter().sum::<f64>() / tail as f64;
    let floor = 1e3 * model.params().solver.atol_displacement;
    if steady.abs() < floor {
        return Err(ValveError::Response {
            message: format!(
                "the {amplitude} V step moves the spool by {steady:e} m, below 1000 times the solver's absolute tolerance ({floor:e} m, solver.atol_displacement): the response would be solver noise"
            ),
        });
    }
    // Settled: the last two twentieths of the record agree to 1 % of the final value.
    if n >= 2 * tail {
        let before = xs[n - 2 * tail..n - tail].iter().sum::<f64>() / tail as f64;
        if (before - steady).abs() > 0.01 * steady.abs() {
            return Err(ValveError::Response {
                message: format!(
                    "the step response has not settled by t = {duration} s (its mean moved from {before:e} to {steady:e} m over the last tenth): use a longer duration"
                ),
            });
        }
    }
    let target = 0.632 * steady;
    let k = xs
        .iter()
        .position(|&x| {
            if steady >= 0.0 {
                x >= target
            } else {
                x <= target
            }
        })
        .ok_or_else(|| ValveError::Response {
            message: format!("step never reached 63 % of {steady:e} m within {duration} s"),
        })?;
    let t63 = if k == 0 {
        tr.t[0]
    } else {
        let (x0, x1) = (xs[k - 1], xs[k]);
        tr.t[k - 1] + (target - x0) / (x1 - x0) * (tr.t[k] - tr.t[k - 1])
    };
    let peak = if steady >= 0.0 {
        xs.iter().cloned().fold(f64::MIN, f64::max)
    } else {
        xs.iter().cloned().fold(f64::MAX, f64::min)
    };
    if t63 <= delay {
        return Err(ValveError::Response {
            message: format!(
                "63 % of the final value ({steady:e} m) is reached at t = {t63} s, before the demand arrives at t = {delay} s: the record does not show a step response"
            ),
        });
    }
    Ok(StepResponse {
        amplitude,
        steady_state: steady,
        time_constant: t63 - delay,
        overshoot_percent: (100.0 * (peak - steady) / steady).max(0.0),
        delay,
        rise,
        t: tr.t,
        x_s: xs,
        x_d: xd,
    })
}
