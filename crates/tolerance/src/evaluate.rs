//! One sample of a study: its parameter values from its Sobol point, and every output
//! measured on the nonlinear model as `phsv calibrate` measures it (the step by `phsv
//! step`, the loop by `phsv loop`), except that the −3 dB frequency is found from the
//! linearisation's guess ([`bandwidth_3db_near`]) instead of a coarse sweep.
//!
//! A sample is *infeasible* when its parameters fail validation, its model cannot be
//! built, its linearisation has a pole in the right half-plane (the valve is unstable),
//! or a simulation or crossing search fails; the reason is kept with it.

use crate::ToleranceError;
use crate::sobol::Sobol;
use crate::spec::{Output, Spec};
use phsv_calibrate::Quantity;
use phsv_calibrate::evaluate::{LOOP_FREQUENCY, STEP_DURATION};
use phsv_params::ValveParams;
use phsv_valve::response::{
    SteppedSine, bandwidth_3db_near, bandwidth_stepped, hysteresis_loop, step, stepped_sine,
    sweep_frequencies,
};
use phsv_valve::{SolverStats, ValveError, ValveModel};
use rayon::prelude::*;
use serde::Serialize;
use std::path::PathBuf;

/// Tolerance of each −3 dB crossing, Hz: a tenth of the Monte-Carlo standard error of a
/// percentile at 10 000 samples (about 0.1 Hz), far below a read-off step (1 Hz).
pub const CROSSING_TOL_HZ: f64 = 0.01;

/// Frequencies of the coarse sweep of a −90° figure (the full stepped sine).
const SWEEP_POINTS: usize = 16;

/// What one sample gave.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sample {
    /// Index in the Sobol sequence.
    pub index: u64,
    /// Parameter values, SI, in the order of the specification's tolerances.
    pub values: Vec<f64>,
    /// Outputs, SI, in the order of the study's outputs (`NaN` when infeasible).
    pub outputs: Vec<f64>,
    /// Why the sample is infeasible, if it is.
    pub failure: Option<String>,
    /// Integrator statistics of its simulations.
    #[serde(skip)]
    pub stats: SolverStats,
}

/// Evaluates samples of one specification on one base parameter set.
#[derive(Debug, Clone)]
pub struct Evaluator {
    spec: Spec,
    base: ValveParams,
    base_dir: PathBuf,
    outputs: Vec<Output>,
    sobol: Sobol,
    /// The nominal valve's outputs.
    nominal: Vec<f64>,
    /// Per output, the nominal valve's nonlinear over linear −3 dB frequency: a
    /// sample's linear −3 dB times it is the guess its search starts from (the ratio
    /// changes little across samples, so the search brackets the crossing at once).
    guess_ratio: Vec<f64>,
}

impl Evaluator {
    /// The evaluator of `spec`'s tolerances on `base` (relative table paths resolved
    /// against `base_dir`), measuring `outputs`, drawing the Sobol points of `seed`. The
    /// nominal valve is evaluated here: its failure is an error (every sample would
    /// share it).
    pub fn new(
        spec: &Spec,
        base: &ValveParams,
        base_dir: PathBuf,
        outputs: Vec<Output>,
        seed: u64,
    ) -> Result<Self, ToleranceError> {
        let mut ev = Self {
            sobol: Sobol::scrambled(spec.tolerances.len(), seed),
            spec: spec.clone(),
            base: base.clone(),
            base_dir,
            guess_ratio: vec![1.0; outputs.len()],
            outputs,
            nominal: Vec::new(),
        };
        let values: Vec<f64> = spec.tolerances.iter().map(|t| t.nominal).collect();
        let p = ev
            .params(&values)
            .map_err(|m| ToleranceError::Nominal(ValveError::BadInput { message: m }))?;
        let fail = |m: String| ToleranceError::Nominal(ValveError::Response { message: m });
        ev.nominal = ev.outputs_of(&p).map_err(fail)?.0;
        for (k, o) in ev.outputs.iter().enumerate() {
            if o.quantity == Quantity::Bandwidth3Db {
                let lin = linear_bandwidth(&p, &ev.base_dir, o).map_err(fail)?;
                ev.guess_ratio[k] = ev.nominal[k] / lin;
            }
        }
        Ok(ev)
    }

    /// The study's identity for checkpoints and distributed runs: the specification's
    /// text, the base parameters, the outputs and the seed (see
    /// [`crate::checkpoint::fingerprint`]).
    pub fn fingerprint(&self, spec_text: &str, seed: u64) -> String {
        let params = toml::to_string(&self.base).unwrap_or_default();
        crate::checkpoint::fingerprint(&[
            spec_text,
            &params,
            &format!("{:?}", self.outputs),
            &seed.to_string(),
        ])
    }

    /// The nominal valve's outputs.
    pub fn nominal(&self) -> &[f64] {
        &self.nominal
    }

    /// The outputs measured.
    pub fn outputs(&self) -> &[Output] {
        &self.outputs
    }

    /// The specification.
    pub fn spec(&self) -> &Spec {
        &self.spec
    }

    /// The parameter values of sample `index`.
    pub fn values(&self, index: u64) -> Vec<f64> {
        // A scrambled coordinate is 0 with probability 2^-52; keep it off the ends,
        // where a normal's quantile is infinite.
        let eps = f64::EPSILON;
        self.sobol
            .point(index)
            .iter()
            .zip(&self.spec.tolerances)
            .map(|(&u, t)| t.distribution.quantile(u.clamp(eps, 1.0 - eps)))
            .collect()
    }

    /// The parameter set of given values (validated).
    pub fn params(&self, values: &[f64]) -> Result<ValveParams, String> {
        let pairs: Vec<(&str, f64)> = self
            .spec
            .tolerances
            .iter()
            .zip(values)
            .map(|(t, &v)| (t.key.as_str(), v))
            .collect();
        phsv_calibrate::keys::set(&self.base, &pairs).map_err(|e| format!("parameters: {e}"))
    }

    /// Every output of one parameter set, with the statistics of its simulations.
    pub fn outputs_of(&self, p: &ValveParams) -> Result<(Vec<f64>, SolverStats), String> {
        let mut stats = SolverStats::default();
        let mut out = Vec::with_capacity(self.outputs.len());
        // Outputs of one experiment (a step's final value and time constant, a loop's
        // width and stroke) share its simulation.
        let mut done: Vec<(&Output, Vec<f64>)> = Vec::new();
        for (o, &ratio) in self.outputs.iter().zip(&self.guess_ratio) {
            let shared = done.iter().find(|(d, _)| same_experiment(d, o));
            let figures = match shared {
                Some((_, f)) => f.clone(),
                None => {
                    let (f, st) = experiment(p, &self.base_dir, o, ratio)?;
                    stats += st;
                    done.push((o, f.clone()));
                    f
                }
            };
            out.push(figure(o.quantity, &figures));
        }
        Ok((out, stats))
    }

    /// Sample `index`, evaluated.
    pub fn sample(&self, index: u64) -> Sample {
        let values = self.values(index);
        let nan = vec![f64::NAN; self.outputs.len()];
        match self.params(&values).and_then(|p| self.outputs_of(&p)) {
            Ok((outputs, stats)) => Sample {
                index,
                values,
                outputs,
                failure: None,
                stats,
            },
            Err(why) => Sample {
                index,
                values,
                outputs: nan,
                failure: Some(why),
                stats: SolverStats::default(),
            },
        }
    }

    /// Samples `range`, in parallel; `tick` is called once per finished sample. The
    /// result is in index order and does not depend on the thread count.
    pub fn samples(&self, range: std::ops::Range<u64>, tick: &(dyn Fn() + Sync)) -> Vec<Sample> {
        range
            .into_par_iter()
            .map(|i| {
                let s = self.sample(i);
                tick();
                s
            })
            .collect()
    }
}

fn same_experiment(a: &Output, b: &Output) -> bool {
    let kind = |q: Quantity| match q {
        Quantity::Bandwidth3Db | Quantity::Phase90 => 0,
        Quantity::StepSteadyState | Quantity::TimeConstant => 1,
        Quantity::Hysteresis | Quantity::Stroke => 2,
        Quantity::NullBias => 3,
    };
    // The −3 dB alone is cheaper than with the −90°: share only like with like.
    let same_kind =
        kind(a.quantity) == kind(b.quantity) && (kind(a.quantity) != 0 || a.quantity == b.quantity);
    same_kind
        && a.supply_pressure_pa.to_bits() == b.supply_pressure_pa.to_bits()
        && a.amplitude_v.to_bits() == b.amplitude_v.to_bits()
        && a.frequency_hz.map(f64::to_bits) == b.frequency_hz.map(f64::to_bits)
        && a.duration_s.map(f64::to_bits) == b.duration_s.map(f64::to_bits)
}

/// The figure of `q` among its experiment's figures.
fn figure(q: Quantity, f: &[f64]) -> f64 {
    match q {
        Quantity::Bandwidth3Db
        | Quantity::StepSteadyState
        | Quantity::Hysteresis
        | Quantity::Phase90
        | Quantity::NullBias => f[0],
        Quantity::TimeConstant | Quantity::Stroke => f[1],
    }
}

/// The model of `p` at the supply pressure of `o`.
fn model_of(p: &ValveParams, base_dir: &std::path::Path, o: &Output) -> Result<ValveModel, String> {
    let mut q = p.clone();
    q.operating.supply_pressure = o.supply_pressure_pa;
    ValveModel::from_params(&q, base_dir).map_err(|e| format!("model at {}: {e}", o.id))
}

/// The linearisation's −3 dB frequency at the condition of `o`.
fn linear_bandwidth(
    p: &ValveParams,
    base_dir: &std::path::Path,
    o: &Output,
) -> Result<f64, String> {
    phsv_valve::linear::analytic(&model_of(p, base_dir, o)?)
        .and_then(|ss| ss.bandwidth_3db_hz())
        .map_err(|e| format!("linearisation at {}: {e}", o.id))
}

/// Runs the experiment of `o` on `p`: `[bw]`, `[phase_90]`, `[steady, tau]` or
/// `[hysteresis, stroke]`; a −3 dB search starts from the linear −3 dB times
/// `guess_ratio`.
fn experiment(
    p: &ValveParams,
    base_dir: &std::path::Path,
    o: &Output,
    guess_ratio: f64,
) -> Result<(Vec<f64>, SolverStats), String> {
    let why = |stage: &str, e: ValveError| format!("{stage} at {}: {e}", o.id);
    let model = model_of(p, base_dir, o)?;
    let lin = phsv_valve::linear::analytic(&model).map_err(|e| why("linearisation", e))?;
    let poles = lin.poles().map_err(|e| why("linearisation", e))?;
    if let Some(pole) = poles.iter().find(|p| p.re > 0.0) {
        return Err(format!(
            "unstable at {}: a pole of the linearisation at {:.4e} {:+.4e}i 1/s",
            o.id, pole.re, pole.im
        ));
    }
    let cfg = SteppedSine::new(o.amplitude_v);
    match o.quantity {
        Quantity::Bandwidth3Db => {
            let guess = guess_ratio
                * lin
                    .bandwidth_3db_hz()
                    .map_err(|e| why("linearisation", e))?;
            let (bw, st) = bandwidth_3db_near(&model, &cfg, guess, CROSSING_TOL_HZ)
                .map_err(|e| why("-3 dB search", e))?;
            Ok((vec![bw], st))
        }
        Quantity::Phase90 => {
            let pts = stepped_sine(&model, &cfg, &sweep_frequencies(SWEEP_POINTS), &|| {})
                .map_err(|e| why("stepped sine", e))?;
            let bw = bandwidth_stepped(&model, &cfg, &pts, CROSSING_TOL_HZ)
                .map_err(|e| why("-90 degree search", e))?;
            Ok((vec![bw.phase_90_hz], SolverStats::default()))
        }
        Quantity::StepSteadyState | Quantity::TimeConstant => {
            let s = step(&model, o.amplitude_v, o.duration_s.unwrap_or(STEP_DURATION))
                .map_err(|e| why("step", e))?;
            Ok((
                vec![s.steady_state, s.time_constant],
                SolverStats::default(),
            ))
        }
        Quantity::Hysteresis | Quantity::Stroke => {
            let l = hysteresis_loop(
                &model,
                o.amplitude_v,
                o.frequency_hz.unwrap_or(LOOP_FREQUENCY),
            )
            .map_err(|e| why("loop", e))?;
            Ok((vec![l.hysteresis_percent, l.stroke], SolverStats::default()))
        }
        Quantity::NullBias => Ok((
            vec![model.null_state()[phsv_valve::idx::XS]],
            SolverStats::default(),
        )),
    }
}
