//! Running the nonlinear model for every measurement: the experiments a measurements
//! file implies (one frequency sweep per supply pressure and amplitude, one step, one
//! loop, one run per curve), evaluated in parallel with rayon and cached by parameter
//! values, and the weighted residuals of a fit.
//!
//! Each quantity is measured on the model as the commands measure it: the −3 dB and −90°
//! frequencies by stepped sine with the crossings refined by further simulations
//! (`phsv bode`), step figures by `phsv step`, the loop by `phsv loop`.

use crate::CalibrateError;
use crate::keys::{self, FreeParameter};
use crate::lsq::Residuals;
use crate::measurements::{CurveKind, Measurements, Quantity};
use phsv_params::ValveParams;
use phsv_valve::response::{
    STEP_RISE, SteppedSine, bandwidth_3db_stepped, bandwidth_stepped, hysteresis_loop, step,
    stepped_sine, sweep_frequencies,
};
use phsv_valve::{Input, SimOptions, ValveError, ValveModel, idx, simulate};
use rayon::prelude::*;
use std::collections::HashMap;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// Frequencies of the coarse sweep that brackets a crossing (1 Hz to 1 kHz).
const SWEEP_POINTS: usize = 16;
/// Tolerance of a refined crossing, Hz: far below the changes a finite-difference step
/// makes, so that derivatives are not noise.
const CROSSING_TOL_HZ: f64 = 1e-4;
/// Simulated duration of a step without `duration_s`, s (20 time constants of Mark-1).
pub const STEP_DURATION: f64 = 0.1;
/// Loop frequency without `frequency_hz`, Hz (Figs 4.4 and 5.8).
pub const LOOP_FREQUENCY: f64 = 1.0;
/// Relative standard deviation of a point without `uncertainty`.
pub const DEFAULT_RELATIVE_UNCERTAINTY: f64 = 0.05;
/// Standard deviation of a curve's magnitude without `uncertainty`, dB.
pub const DEFAULT_MAGNITUDE_DB: f64 = 1.0;
/// Standard deviation of a step record without `uncertainty`, as a share of its largest
/// displacement.
pub const DEFAULT_STEP_SHARE: f64 = 0.02;

/// One model run that yields one or more measured figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Experiment {
    /// Stepped-sine sweep at a supply pressure (Pa) and amplitude (V): `[bw]` or
    /// `[bw, phase_90]`.
    Frequency {
        /// Supply pressure, Pa.
        pressure: f64,
        /// Amplitude, V.
        amplitude: f64,
        /// Whether the −90° frequency is needed too.
        phase: bool,
    },
    /// Step: `[steady state, time constant]`.
    Step {
        /// Supply pressure, Pa.
        pressure: f64,
        /// Step height, V.
        amplitude: f64,
        /// Simulated duration, s.
        duration: f64,
    },
    /// Loop: `[hysteresis %, stroke]`.
    Loop {
        /// Supply pressure, Pa.
        pressure: f64,
        /// Amplitude, V.
        amplitude: f64,
        /// Frequency, Hz.
        frequency: f64,
    },
    /// The rest state at zero demand: `[null bias]`.
    Rest {
        /// Supply pressure, Pa.
        pressure: f64,
    },
    /// A curve (index into the measurements' curves): its model values.
    Curve(usize),
}

/// Which experiment and which of its outputs gives each point.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The distinct experiments.
    pub experiments: Vec<Experiment>,
    /// For each point, `(experiment, output)`.
    pub points: Vec<(usize, usize)>,
    /// For each curve, its experiment.
    pub curves: Vec<usize>,
}

impl Plan {
    /// The experiments of a measurements file.
    pub fn of(m: &Measurements) -> Self {
        let mut experiments: Vec<Experiment> = Vec::new();
        let find = |e: Experiment, experiments: &mut Vec<Experiment>| {
            let same = |a: &Experiment| match (a, &e) {
                (
                    Experiment::Frequency {
                        pressure: p,
                        amplitude: v,
                        ..
                    },
                    Experiment::Frequency {
                        pressure: q,
                        amplitude: w,
                        ..
                    },
                ) => p.to_bits() == q.to_bits() && v.to_bits() == w.to_bits(),
                (a, b) => a == b,
            };
            match experiments.iter().position(same) {
                Some(k) => k,
                None => {
                    experiments.push(e);
                    experiments.len() - 1
                }
            }
        };
        let mut points = Vec::with_capacity(m.points.len());
        for p in &m.points {
            let (pressure, amplitude) = (p.supply_pressure_pa, p.amplitude_v);
            let (e, out) = match p.quantity {
                Quantity::Bandwidth3Db | Quantity::Phase90 => {
                    let e = Experiment::Frequency {
                        pressure,
                        amplitude,
                        phase: false,
                    };
                    (e, usize::from(p.quantity == Quantity::Phase90))
                }
                Quantity::StepSteadyState | Quantity::TimeConstant => (
                    Experiment::Step {
                        pressure,
                        amplitude,
                        duration: p.duration_s.unwrap_or(STEP_DURATION),
                    },
                    usize::from(p.quantity == Quantity::TimeConstant),
                ),
                Quantity::Hysteresis | Quantity::Stroke => (
                    Experiment::Loop {
                        pressure,
                        amplitude,
                        frequency: p.frequency_hz.unwrap_or(LOOP_FREQUENCY),
                    },
                    usize::from(p.quantity == Quantity::Stroke),
                ),
                Quantity::NullBias => (Experiment::Rest { pressure }, 0),
            };
            let k = find(e, &mut experiments);
            if let (1, Experiment::Frequency { phase, .. }) = (out, &mut experiments[k]) {
                *phase = true;
            }
            points.push((k, out));
        }
        let curves = (0..m.curves.len())
            .map(|c| find(Experiment::Curve(c), &mut experiments))
            .collect();
        Self {
            experiments,
            points,
            curves,
        }
    }
}

fn model_at(p: &ValveParams, pressure: f64) -> Result<ValveModel, ValveError> {
    let mut q = p.clone();
    q.operating.supply_pressure = pressure;
    ValveModel::from_params(&q, Path::new("."))
}

/// Run one experiment on a parameter set.
pub fn run(e: &Experiment, p: &ValveParams, m: &Measurements) -> Result<Vec<f64>, ValveError> {
    match *e {
        Experiment::Frequency {
            pressure,
            amplitude,
            phase,
        } => {
            let model = model_at(p, pressure)?;
            let cfg = SteppedSine::new(amplitude);
            if phase {
                let pts = stepped_sine(&model, &cfg, &sweep_frequencies(SWEEP_POINTS), &|| {})?;
                let bw = bandwidth_stepped(&model, &cfg, &pts, CROSSING_TOL_HZ)?;
                Ok(vec![bw.bandwidth_3db_hz, bw.phase_90_hz])
            } else {
                Ok(vec![bandwidth_3db_stepped(
                    &model,
                    &cfg,
                    SWEEP_POINTS,
                    CROSSING_TOL_HZ,
                )?])
            }
        }
        Experiment::Step {
            pressure,
            amplitude,
            duration,
        } => {
            let s = step(&model_at(p, pressure)?, amplitude, duration)?;
            Ok(vec![s.steady_state, s.time_constant])
        }
        Experiment::Rest { pressure } => Ok(vec![model_at(p, pressure)?.null_state()[idx::XS]]),
        Experiment::Loop {
            pressure,
            amplitude,
            frequency,
        } => {
            let l = hysteresis_loop(&model_at(p, pressure)?, amplitude, frequency)?;
            Ok(vec![l.hysteresis_percent, l.stroke])
        }
        Experiment::Curve(c) => {
            let c = &m.curves[c];
            let model = model_at(p, c.supply_pressure_pa)?;
            match c.kind {
                CurveKind::FrequencyResponse => {
                    let pts = stepped_sine(&model, &SteppedSine::new(c.amplitude_v), &c.x, &|| {})?;
                    let mut out: Vec<f64> = pts.iter().map(|b| b.magnitude).collect();
                    out.extend(pts.iter().map(|b| b.phase_deg));
                    Ok(out)
                }
                CurveKind::Step => {
                    let input = Input::Step {
                        amplitude: c.amplitude_v,
                        rise: STEP_RISE,
                    };
                    let opts = SimOptions {
                        t_end: c.x[c.x.len() - 1],
                        t_out: c.x.clone(),
                        initial: None,
                        max_steps: 5_000_000,
                    };
                    // From rest, as a bench records a step.
                    let tr = simulate(&model, &input, &opts)?;
                    Ok(tr.component_from(idx::XS, model.null_state()[idx::XS]))
                }
            }
        }
    }
}

/// Model figures by (free-parameter bits, experiment).
type Cache = HashMap<(Vec<u64>, usize), Arc<Vec<f64>>>;

/// The model's figures for the measurements at values of the free parameters, cached.
#[derive(Debug)]
pub struct Evaluator<'a> {
    /// The measurements.
    pub measurements: &'a Measurements,
    /// Parameters the free ones are set into (with a mechanism's settings applied).
    pub base: ValveParams,
    /// The free parameters.
    pub free: Vec<FreeParameter>,
    /// The experiments.
    pub plan: Plan,
    cache: Mutex<Cache>,
    runs: AtomicUsize,
}

impl<'a> Evaluator<'a> {
    /// An evaluator of `measurements` with `free` set into `base`.
    pub fn new(
        measurements: &'a Measurements,
        base: ValveParams,
        free: Vec<FreeParameter>,
    ) -> Self {
        Self {
            plan: Plan::of(measurements),
            measurements,
            base,
            free,
            cache: Mutex::new(HashMap::new()),
            runs: AtomicUsize::new(0),
        }
    }

    /// Model experiments run so far (cache misses).
    pub fn runs(&self) -> usize {
        self.runs.load(Ordering::Relaxed)
    }

    /// The free parameters' values at `theta`.
    pub fn values(&self, theta: &[f64]) -> Vec<f64> {
        self.free
            .iter()
            .zip(theta)
            .map(|(f, t)| f.from_theta(*t))
            .collect()
    }

    /// `key = value, ...` at `theta`.
    pub fn describe(&self, theta: &[f64]) -> String {
        if self.free.is_empty() {
            return "the given parameters".into();
        }
        self.free
            .iter()
            .zip(self.values(theta))
            .map(|(f, v)| format!("{} = {v:e}", f.key))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The parameter set at `theta`.
    pub fn params_at(&self, theta: &[f64]) -> Result<ValveParams, CalibrateError> {
        let vals = self.values(theta);
        let pairs: Vec<(&str, f64)> = self.free.iter().map(|f| f.key.as_str()).zip(vals).collect();
        keys::set(&self.base, &pairs)
    }

    /// Outputs of the experiments `which` at `theta`, in parallel.
    pub fn outputs(
        &self,
        theta: &[f64],
        which: &[usize],
    ) -> Result<Vec<Arc<Vec<f64>>>, CalibrateError> {
        let bits: Vec<u64> = theta.iter().map(|t| t.to_bits()).collect();
        let p = self.params_at(theta)?;
        which
            .par_iter()
            .map(|&e| {
                let key = (bits.clone(), e);
                if let Some(v) = self.cache.lock().ok().and_then(|c| c.get(&key).cloned()) {
                    return Ok(v);
                }
                let exp = &self.plan.experiments[e];
                let v =
                    run(exp, &p, self.measurements).map_err(|source| CalibrateError::Model {
                        id: self.experiment_id(e),
                        parameters: self.describe(theta),
                        source: Box::new(source),
                    })?;
                self.runs.fetch_add(1, Ordering::Relaxed);
                let v = Arc::new(v);
                if let Ok(mut c) = self.cache.lock() {
                    c.insert(key, v.clone());
                }
                Ok(v)
            })
            .collect()
    }

    fn experiment_id(&self, e: usize) -> String {
        let m = self.measurements;
        let ids: Vec<&str> = self
            .plan
            .points
            .iter()
            .enumerate()
            .filter(|(_, (x, _))| *x == e)
            .map(|(k, _)| m.points[k].id.as_str())
            .chain(
                self.plan
                    .curves
                    .iter()
                    .enumerate()
                    .filter(|(_, x)| **x == e)
                    .map(|(k, _)| m.curves[k].id.as_str()),
            )
            .collect();
        ids.join(", ")
    }

    /// Model values of points (indices into the measurements' points) at `theta`.
    pub fn point_values(
        &self,
        theta: &[f64],
        points: &[usize],
    ) -> Result<Vec<f64>, CalibrateError> {
        let mut exps: Vec<usize> = points.iter().map(|&k| self.plan.points[k].0).collect();
        exps.sort_unstable();
        exps.dedup();
        let outs = self.outputs(theta, &exps)?;
        Ok(points
            .iter()
            .map(|&k| {
                let (e, o) = self.plan.points[k];
                let at = exps.iter().position(|&x| x == e).unwrap_or(0);
                outs[at][o]
            })
            .collect())
    }

    /// Model values of a curve at `theta` (magnitudes then phases, or displacements).
    pub fn curve_values(&self, theta: &[f64], curve: usize) -> Result<Vec<f64>, CalibrateError> {
        Ok(self.outputs(theta, &[self.plan.curves[curve]])?[0].to_vec())
    }
}

/// Standard deviation of a point's value.
pub fn point_sigma(m: &Measurements, k: usize) -> f64 {
    let p = &m.points[k];
    p.uncertainty
        .unwrap_or(DEFAULT_RELATIVE_UNCERTAINTY * p.value.abs())
}

/// Weighted residuals of a curve from its model values.
pub fn curve_residuals(m: &Measurements, c: usize, model: &[f64]) -> Vec<f64> {
    let c = &m.curves[c];
    let n = c.x.len();
    match c.kind {
        CurveKind::FrequencyResponse => {
            let sd = c.uncertainty.unwrap_or(DEFAULT_MAGNITUDE_DB);
            let (m0, y0) = if c.normalised {
                (model[0], c.y[0])
            } else {
                (1.0, 1.0)
            };
            let mut r: Vec<f64> = (0..n)
                .map(|k| 20.0 * ((model[k] / m0) / (c.y[k] / y0)).log10() / sd)
                .collect();
            if let Some(ph) = &c.phase_deg {
                r.extend((0..n).map(|k| (model[n + k] - ph[k]) / c.phase_uncertainty_deg));
            }
            r
        }
        CurveKind::Step => {
            let big = c.y.iter().fold(0.0f64, |a, y| a.max(y.abs()));
            let sd = c
                .uncertainty
                .unwrap_or(DEFAULT_STEP_SHARE * big)
                .max(1e-300);
            (0..n).map(|k| (model[k] - c.y[k]) / sd).collect()
        }
    }
}

/// The residuals a fit minimises: the chosen points and curves.
pub struct FitProblem<'e, 'a> {
    /// The evaluator.
    pub evaluator: &'e Evaluator<'a>,
    /// Points fitted (indices).
    pub points: Vec<usize>,
    /// Curves fitted (indices).
    pub curves: Vec<usize>,
}

impl FitProblem<'_, '_> {
    /// Per-point residuals `(model − measured) / sigma` from model values.
    pub fn point_residuals(&self, values: &[f64]) -> Vec<f64> {
        let m = self.evaluator.measurements;
        self.points
            .iter()
            .zip(values)
            .map(|(&k, v)| (v - m.points[k].value) / point_sigma(m, k))
            .collect()
    }
}

impl Residuals for FitProblem<'_, '_> {
    fn len(&self) -> usize {
        let m = self.evaluator.measurements;
        self.points.len()
            + self
                .curves
                .iter()
                .map(|&c| {
                    let c = &m.curves[c];
                    c.x.len() * if c.phase_deg.is_some() { 2 } else { 1 }
                })
                .sum::<usize>()
    }

    fn residuals(&self, theta: &[f64]) -> Result<Vec<f64>, CalibrateError> {
        let ev = self.evaluator;
        // Every experiment at once, so they run in parallel.
        let mut exps: Vec<usize> = self
            .points
            .iter()
            .map(|&k| ev.plan.points[k].0)
            .chain(self.curves.iter().map(|&c| ev.plan.curves[c]))
            .collect();
        exps.sort_unstable();
        exps.dedup();
        ev.outputs(theta, &exps)?;
        let values = ev.point_values(theta, &self.points)?;
        let mut r = self.point_residuals(&values);
        for &c in &self.curves {
            r.extend(curve_residuals(
                ev.measurements,
                c,
                &ev.curve_values(theta, c)?,
            ));
        }
        Ok(r)
    }
}
