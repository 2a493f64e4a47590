//! The dynamic tests of the bench: step responses and frequency responses of the spool.
//!
//! * Step: the demand steps from 0 to ±25 % and ±100 % of rated signal through the
//!   amplifier's 0.1 ms slew ([`crate::response::STEP_RISE`]); the 10 % and 90 % times
//!   are counted from the step (amplifier delay included), the rise time is their
//!   difference.
//! * Frequency: a stepped sine of 25 % and 100 % amplitude about null; amplitude ratio
//!   `20 log10(G(f)/G(1 Hz))` dB and phase lag without the amplifier delay (`+360° f τ`
//!   put back); the −3 dB and −90° crossings refined by further simulations to 0.01 Hz.

use super::{AMPLITUDES, Bench};
use crate::ValveError;
use crate::input::Input;
use crate::model::{ValveModel, idx};
use crate::response::sine::{SteppedSine, sine_point, stepped_sine};
use crate::response::{STEP_RISE, log_frequencies};
use crate::simulate::{SimOptions, SolverStats, simulate};
use rayon::prelude::*;
use serde::Serialize;

/// One step response.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepCase {
    /// Step size over rated signal, signed (±0.25, ±1).
    pub amplitude_fraction: f64,
    /// Step size, V.
    pub amplitude_v: f64,
    /// Final spool displacement, m.
    pub final_value: f64,
    /// Time from the step to 10 % of the final value, s.
    pub t10: f64,
    /// Time from the step to 90 % of the final value, s.
    pub t90: f64,
    /// 10–90 % rise time, s.
    pub rise_time: f64,
    /// Overshoot over the final value, %.
    pub overshoot_percent: f64,
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Spool displacement, m.
    pub x_s: Vec<f64>,
    /// Integrator statistics.
    pub stats: SolverStats,
}

/// One frequency response.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrequencyCase {
    /// Amplitude over rated signal.
    pub amplitude_fraction: f64,
    /// Amplitude, V.
    pub amplitude_v: f64,
    /// Frequencies, Hz.
    pub frequency_hz: Vec<f64>,
    /// Amplitude ratio normalised to the 1 Hz gain, dB.
    pub amplitude_ratio_db: Vec<f64>,
    /// Phase lag without the amplifier delay, degrees (positive: output lags).
    pub phase_lag_deg: Vec<f64>,
    /// Gain at 1 Hz, m/V.
    pub low_frequency_gain: f64,
    /// −3 dB frequency, Hz.
    pub bandwidth_3db_hz: f64,
    /// Frequency of 90° lag without the amplifier delay (the valve's own lag), Hz,
    /// refined by simulation.
    pub phase_90_without_delay_hz: f64,
    /// Frequency of 90° lag with the amplifier delay (`drive.delay`; what a bench
    /// measures from the demand voltage), Hz, refined by simulation.
    pub phase_90_with_delay_hz: f64,
}

fn crossing_time(t: &[f64], x: &[f64], level: f64) -> Option<f64> {
    let up = level >= 0.0;
    (1..x.len()).find_map(|k| {
        let hit = if up { x[k] >= level } else { x[k] <= level };
        hit.then(|| {
            let (a, b) = (x[k - 1], x[k]);
            if (b - a).abs() > 0.0 {
                t[k - 1] + (level - a) / (b - a) * (t[k] - t[k - 1])
            } else {
                t[k]
            }
        })
    })
}

fn step_case(model: &ValveModel, fraction: f64, duration: f64) -> Result<StepCase, ValveError> {
    let amplitude = fraction * model.params().second_stage.rated_voltage;
    let input = Input::Step {
        amplitude,
        rise: STEP_RISE,
    };
    let tr = simulate(model, &input, &SimOptions::uniform(duration, 100_000.0)?)?;
    // From rest (the null of Eq 83 for an aligned assembly).
    let xs = tr.component_from(idx::XS, model.null_state()[idx::XS]);
    let n = xs.len();
    let tail = (n / 20).max(1);
    let fin = xs[n - tail..].iter().sum::<f64>() / tail as f64;
    let missing = |what: &str| ValveError::Response {
        message: format!("step to {amplitude} V never reached {what} of {fin:e} m in {duration} s"),
    };
    let t10 = crossing_time(&tr.t, &xs, 0.1 * fin).ok_or_else(|| missing("10 %"))?;
    let t90 = crossing_time(&tr.t, &xs, 0.9 * fin).ok_or_else(|| missing("90 %"))?;
    let peak = xs
        .iter()
        .map(|x| x * fin.signum())
        .fold(f64::NEG_INFINITY, f64::max);
    let keep = (n / 600).max(1);
    Ok(StepCase {
        amplitude_fraction: fraction,
        amplitude_v: amplitude,
        final_value: fin,
        t10,
        t90,
        rise_time: t90 - t10,
        overshoot_percent: (100.0 * (peak - fin.abs()) / fin.abs()).max(0.0),
        t: tr.t.iter().step_by(keep).copied().collect(),
        x_s: xs.iter().step_by(keep).copied().collect(),
        stats: tr.stats,
    })
}

/// Steps of ±25 % and ±100 % rated signal.
pub fn step_tests(model: &ValveModel, bench: &Bench) -> Result<Vec<StepCase>, ValveError> {
    let cases: Vec<f64> = AMPLITUDES.iter().flat_map(|&a| [a, -a]).collect();
    cases
        .par_iter()
        .map(|&f| step_case(model, f, bench.step_duration_s))
        .collect()
}

/// Bisection in log-frequency on a sign change of `g` in `[a, b]`, to 0.01 Hz.
fn refine(
    g: &(dyn Fn(f64) -> Result<f64, ValveError> + Sync),
    mut a: f64,
    mut b: f64,
) -> Result<f64, ValveError> {
    let mut ga = g(a)?;
    for _ in 0..60 {
        if b - a < 0.01 {
            break;
        }
        let c = (a * b).sqrt();
        let gc = g(c)?;
        if (gc > 0.0) == (ga > 0.0) {
            a = c;
            ga = gc;
        } else {
            b = c;
        }
    }
    Ok((a * b).sqrt())
}

fn lag_deg(phase_rad: f64) -> f64 {
    let mut lag = -phase_rad.to_degrees();
    while lag < -90.0 {
        lag += 360.0;
    }
    lag
}

fn frequency_case(
    model: &ValveModel,
    fraction: f64,
    points: usize,
    tick: &(dyn Fn() + Sync),
) -> Result<FrequencyCase, ValveError> {
    let amplitude = fraction * model.params().second_stage.rated_voltage;
    let cfg = SteppedSine::new(amplitude);
    let f = log_frequencies(1.0, 1000.0, points);
    let pts = stepped_sine(model, &cfg, &f, &|| {})?;
    tick();
    let tau = model.params().drive.delay;
    let g0 = pts[0].magnitude;
    let db: Vec<f64> = pts
        .iter()
        .map(|p| 20.0 * (p.magnitude / g0).log10())
        .collect();
    // Unwrapped phase with the delay, then the delay put back.
    let lag: Vec<f64> = pts
        .iter()
        .map(|p| -(p.phase_deg + 360.0 * p.frequency_hz * tau))
        .collect();
    let bracket = |v: &[f64], level: f64, what: &str| {
        (1..v.len())
            .find(|&k| (v[k - 1] - level) * (v[k] - level) <= 0.0)
            .ok_or_else(|| ValveError::Response {
                message: format!("{what}: no crossing between 1 Hz and 1 kHz at {amplitude} V"),
            })
    };
    let km = bracket(&db, -3.0, "-3 dB")?;
    let kp = bracket(&lag, 90.0, "90 degree lag")?;
    let gm = |x: f64| sine_point(model, &cfg, x).map(|(g, _, _)| 20.0 * (g / g0).log10() + 3.0);
    let gp = |x: f64| sine_point(model, &cfg, x).map(|(_, p, _)| lag_deg(p) - 90.0);
    // The lag with the delay, as a bench measures it from the demand voltage.
    let lag_with: Vec<f64> = pts.iter().map(|p| -p.phase_deg).collect();
    let kw = bracket(&lag_with, 90.0, "90 degree lag with the delay")?;
    let gw =
        |x: f64| sine_point(model, &cfg, x).map(|(_, p, _)| lag_deg(p) + 360.0 * x * tau - 90.0);
    let (bw, (p90, p90_with)) = rayon::join(
        || refine(&gm, f[km - 1], f[km]),
        || {
            rayon::join(
                || refine(&gp, f[kp - 1], f[kp]),
                || refine(&gw, f[kw - 1], f[kw]),
            )
        },
    );
    Ok(FrequencyCase {
        amplitude_fraction: fraction,
        amplitude_v: amplitude,
        frequency_hz: f,
        amplitude_ratio_db: db,
        phase_lag_deg: lag,
        low_frequency_gain: g0,
        bandwidth_3db_hz: bw?,
        phase_90_without_delay_hz: p90?,
        phase_90_with_delay_hz: p90_with?,
    })
}

/// Frequency responses at 25 % and 100 % rated signal; `tick` after each.
pub fn frequency_tests(
    model: &ValveModel,
    bench: &Bench,
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<FrequencyCase>, ValveError> {
    AMPLITUDES
        .iter()
        .map(|&a| frequency_case(model, a, bench.frequency_points, tick))
        .collect()
}
