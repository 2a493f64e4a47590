//! A virtual test bench after ISO 10770-1 (electrohydraulic servovalves, test methods)
//! run on the nonlinear model: what a servovalve datasheet states, measured the way a
//! test rig measures it.
//!
//! * [`flow`] — no-load flow against demand over one slow triangular cycle of ±100 %
//!   rated signal, load ports joined: rated flow, normal flow gain, linearity, symmetry
//!   and hysteresis; blocked-port load pressure against demand (pressure gain) and
//!   internal leakage against demand (pilot stage plus spool).
//! * [`dynamic`] — step responses (10–90 % time) at ±25 % and ±100 % and the frequency
//!   response at 25 % and 100 % as the amplitude ratio in dB normalised to the
//!   low-frequency (1 Hz) gain and the phase lag without the amplifier delay, with the
//!   −3 dB and −90° frequencies.
//!
//! The flow and the frequency response are of the spool (no-load flow is proportional
//! to it); the signal is the demand voltage, rated signal `second_stage.rated_voltage`,
//! and the flows are measured against the demand as the valve sees it after the
//! amplifier delay (the delay is the amplifier's, not the valve's).

pub mod dynamic;
pub mod flow;

pub use dynamic::{FrequencyCase, StepCase};
pub use flow::{FlowTest, LeakageTest, PressureTest};

use crate::ValveError;
use crate::model::ValveModel;
use serde::Serialize;

/// The amplitudes of the dynamic tests, as fractions of rated signal.
pub const AMPLITUDES: [f64; 2] = [0.25, 1.0];

/// Settings of the bench.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bench {
    /// Period of the triangular flow cycle, s (slow enough that the valve's own lag is
    /// below 0.05 % of rated signal).
    pub flow_cycle_s: f64,
    /// Demand levels of the leakage and pressure curves.
    pub static_points: usize,
    /// Frequencies of each frequency response (1 Hz to 1 kHz, log-spaced).
    pub frequency_points: usize,
    /// Length of each step record, s.
    pub step_duration_s: f64,
}

impl Default for Bench {
    fn default() -> Self {
        Self {
            flow_cycle_s: 100.0,
            static_points: 161,
            frequency_points: 30,
            step_duration_s: 0.06,
        }
    }
}

impl Bench {
    /// Check the settings before any work: each out-of-range setting is refused, naming
    /// it, its value and what is allowed (nothing is silently corrected).
    pub fn check(&self) -> Result<(), ValveError> {
        let max = crate::response::bode::MAX_POINTS;
        let bad = |message: String| Err(ValveError::BadInput { message });
        if !(8..=max).contains(&self.frequency_points) {
            return bad(format!(
                "frequency points (`phsv datasheet --points`) {}: must be 8..={max} per frequency response",
                self.frequency_points
            ));
        }
        if !(2..=100_000).contains(&self.static_points) {
            return bad(format!(
                "static points {}: must be 2..=100000 demand levels",
                self.static_points
            ));
        }
        if !(self.flow_cycle_s.is_finite() && (1e-3..=1e4).contains(&self.flow_cycle_s)) {
            return bad(format!(
                "flow cycle (`phsv datasheet --cycle`) {} s: must be 1e-3..=1e4 s",
                self.flow_cycle_s
            ));
        }
        if !(self.step_duration_s.is_finite() && (1e-4..=100.0).contains(&self.step_duration_s)) {
            return bad(format!(
                "step duration {} s: must be 1e-4..=100 s",
                self.step_duration_s
            ));
        }
        Ok(())
    }
}

/// The datasheet of one valve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Datasheet {
    /// Rated signal, V.
    pub rated_voltage: f64,
    /// Supply pressure of the tests, Pa.
    pub supply_pressure: f64,
    /// Return pressure of the tests, Pa.
    pub return_pressure: f64,
    /// Metering port width in use (sized for `rated_flow` if given), m.
    pub port_width: f64,
    /// The amplifier's pure delay (`drive.delay`), s: the frequency responses' −90°
    /// is given without and with it.
    pub delay_s: f64,
    /// No-load flow test.
    pub flow: FlowTest,
    /// Blocked-port pressure test.
    pub pressure: PressureTest,
    /// Internal leakage test.
    pub leakage: LeakageTest,
    /// Step responses.
    pub steps: Vec<StepCase>,
    /// Frequency responses.
    pub frequency: Vec<FrequencyCase>,
}

/// Run every test of the bench on `model`. `tick` is called once per finished test (6
/// in all).
pub fn datasheet(
    model: &ValveModel,
    bench: &Bench,
    tick: &(dyn Fn() + Sync),
) -> Result<Datasheet, ValveError> {
    bench.check()?;
    let width = model.metering().port_width;
    if !(width.is_finite() && width > 0.0) {
        return Err(ValveError::BadInput {
            message: format!(
                "metering port width {width} m (spool.port_width, second_stage.port_width): a datasheet needs an open metering port, > 0 m"
            ),
        });
    }
    let ((flow, static_tests), (steps, frequency)) = rayon::join(
        || {
            let f = flow::flow_test(model, bench);
            tick();
            let pl = flow::pressure_test(model, bench).and_then(|p| {
                tick();
                let l = flow::leakage_test(model, bench)?;
                tick();
                Ok((p, l))
            });
            (f, pl)
        },
        || {
            let s = dynamic::step_tests(model, bench);
            tick();
            let f = dynamic::frequency_tests(model, bench, tick);
            (s, f)
        },
    );
    let (pressure, leakage) = static_tests?;
    let ports = model.ports();
    Ok(Datasheet {
        rated_voltage: model.params().second_stage.rated_voltage,
        supply_pressure: ports.supply,
        return_pressure: ports.ret,
        port_width: model.metering().port_width,
        delay_s: model.params().drive.delay,
        flow: flow?,
        pressure,
        leakage,
        steps: steps?,
        frequency: frequency?,
    })
}
