//! The hysteresis loop: spool displacement against demand at low frequency (Fig 3.21).

use crate::ValveError;
use crate::input::Input;
use crate::model::{ValveModel, idx};
use crate::simulate::{SimOptions, simulate};
use serde::Serialize;

/// A hysteresis loop: spool displacement against demand voltage at low frequency.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HysteresisLoop {
    /// Demand amplitude, V.
    pub amplitude: f64,
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Demand voltage (undelayed), V.
    pub voltage: Vec<f64>,
    /// Spool displacement, m.
    pub x_s: Vec<f64>,
    /// Peak-to-peak spool stroke, m.
    pub stroke: f64,
    /// Half the widest vertical opening of the loop over the peak-to-peak stroke, % (the
    /// thesis's "± %" measure).
    pub hysteresis_percent: f64,
}

/// Lowest loop frequency, Hz.
pub const MIN_LOOP_FREQUENCY: f64 = 0.01;
/// Highest loop frequency, Hz (far above the valve's bandwidth, the loop is an ellipse of
/// the dynamics, no longer hysteresis).
pub const MAX_LOOP_FREQUENCY: f64 = 1000.0;

/// Hysteresis loop at `frequency_hz` (thesis: 0.5 Hz, Fig 3.21) after one settling cycle.
pub fn hysteresis_loop(
    model: &ValveModel,
    amplitude: f64,
    frequency_hz: f64,
) -> Result<HysteresisLoop, ValveError> {
    // The same floor as a frequency response: below it the loop's width is solver noise
    // (a "±25 %" hysteresis on a 1e-34 m stroke).
    crate::response::bode::check_amplitude(model, amplitude)?;
    if !(frequency_hz.is_finite()
        && (MIN_LOOP_FREQUENCY..=MAX_LOOP_FREQUENCY).contains(&frequency_hz))
    {
        return Err(ValveError::BadInput {
            message: format!(
                "loop frequency {frequency_hz} Hz: must be in [{MIN_LOOP_FREQUENCY}, {MAX_LOOP_FREQUENCY}] Hz (two periods are simulated: at most 200 s; below 0.01 Hz the solver's steps span a large part of the period and the loop width is no longer resolved)"
            ),
        });
    }
    let period = 1.0 / frequency_hz;
    let n = 400usize;
    let start = period + model.params().drive.delay;
    let t_out: Vec<f64> = (0..=n)
        .map(|k| start + period * k as f64 / n as f64)
        .collect();
    let opts = SimOptions {
        t_end: start + period,
        t_out,
        initial: None,
        max_steps: 5_000_000,
    };
    let input = Input::Sine {
        amplitude,
        frequency: frequency_hz,
    };
    let tr = simulate(model, &input, &opts)?;
    let v: Vec<f64> = tr.t.iter().map(|&t| input.eval(t).0).collect();
    let xs = tr.component(idx::XS);
    let (lo, hi) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let stroke = hi - lo;
    // Opening: at each level of V on the rising branch, the distance to the falling
    // branch at the same V (linear interpolation on the falling branch).
    let mut width: f64 = 0.0;
    let levels = 50;
    for j in 1..levels {
        let level = -amplitude + 2.0 * amplitude * j as f64 / levels as f64;
        let mut up = None;
        let mut down = None;
        for k in 1..v.len() {
            let (a, b) = (v[k - 1], v[k]);
            if (a - level) * (b - level) <= 0.0 && (b - a).abs() > 0.0 {
                let s = (level - a) / (b - a);
                let x = xs[k - 1] + s * (xs[k] - xs[k - 1]);
                if b > a {
                    up.get_or_insert(x);
                } else {
                    down.get_or_insert(x);
                }
            }
        }
        if let (Some(u), Some(d)) = (up, down) {
            width = width.max((u - d).abs());
        }
    }
    Ok(HysteresisLoop {
        amplitude,
        frequency_hz,
        voltage: v,
        x_s: xs,
        stroke,
        hysteresis_percent: if stroke > 0.0 {
            100.0 * 0.5 * width / stroke
        } else {
            0.0
        },
    })
}
