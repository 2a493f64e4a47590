//! A whole study: the nominal valve, the samples (in chunks, checkpointed, resumable),
//! and the summary: distributions, sensitivity, the measured prototypes placed in them
//! and the most probable tolerance combination that reproduces each.

use crate::evaluate::{Evaluator, Sample};
use crate::spec::{Output, Spec, Tolerance};
use crate::stats::{Indices, Percentile, Surrogate, percentile_of, percentiles, sensitivities};
use crate::{ToleranceError, checkpoint::Checkpoint};
use phsv_calibrate::Measurements;
use phsv_calibrate::evaluate::point_sigma;
use phsv_valve::SolverStats;
use serde::Serialize;
use std::collections::BTreeMap;

/// Most samples of one study (the Dask path is for the largest).
pub const MAX_SAMPLES: u64 = 1 << 21;

/// Samples per chunk: the unit of checkpoints and progress.
pub const CHUNK: u64 = 256;

/// Most infeasible samples listed one by one (all are counted).
pub const LISTED_INFEASIBLE: usize = 50;

/// How many samples and which scrambling.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Settings {
    /// Samples (the first `samples` points of the scrambled sequence).
    pub samples: u64,
    /// Seed of the scrambling (and of the surrogate's draws).
    pub seed: u64,
}

impl Settings {
    /// Checked settings.
    pub fn new(samples: u64, seed: u64) -> Result<Self, ToleranceError> {
        if !(8..=MAX_SAMPLES).contains(&samples) {
            return Err(ToleranceError::Setting {
                option: "samples".into(),
                value: samples.to_string(),
                message: format!(
                    "must be in [8, {MAX_SAMPLES}] (each sample simulates every output)"
                ),
            });
        }
        Ok(Self { samples, seed })
    }
}

/// One output's distribution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OutputDistribution {
    /// The output.
    #[serde(flatten)]
    pub output: Output,
    /// SI unit of its values.
    pub unit: String,
    /// The nominal valve's value.
    pub nominal: f64,
    /// Mean over the feasible samples.
    pub mean: f64,
    /// Standard deviation over the feasible samples.
    pub standard_deviation: f64,
    /// Smallest and largest sampled value.
    pub min: f64,
    /// Largest sampled value.
    pub max: f64,
}

/// A measured point placed in its output's distribution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Measured {
    /// `PROTOTYPE/POINT`.
    pub id: String,
    /// The prototype.
    pub prototype: String,
    /// The output whose distribution it is placed in.
    pub output: String,
    /// The measured value, SI.
    pub value: f64,
    /// Its standard uncertainty, SI.
    pub uncertainty: f64,
    /// Share of the feasible samples below it, %.
    pub percentile: f64,
    /// Binomial standard error of that share, %.
    pub percentile_standard_error: f64,
    /// The nominal valve's value, SI.
    pub nominal: f64,
}

/// One parameter of a combination.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Deviation {
    /// Dotted key.
    pub key: String,
    /// Value, SI.
    pub value: f64,
    /// Nominal value, SI.
    pub nominal: f64,
    /// `(value − centre) / scale`: the deviation from the distribution's centre (the
    /// nominal value, or a uniform's midpoint) in its standard deviations.
    pub deviation_sigma: f64,
}

/// The most probable sampled tolerance combination that reproduces a prototype.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Explanation {
    /// The prototype.
    pub prototype: String,
    /// The points it is matched on.
    pub points: Vec<String>,
    /// Whether any sample reproduces every point within its uncertainty (mean squared
    /// normalised misfit ≤ 1); otherwise the closest sample is given.
    pub reproduced: bool,
    /// How many samples do.
    pub samples_reproducing: usize,
    /// The sample's index.
    pub sample: u64,
    /// Its mean squared normalised misfit.
    pub misfit: f64,
    /// Its model values at the points, SI.
    pub model_values: Vec<f64>,
    /// Its parameters, largest deviation first.
    pub parameters: Vec<Deviation>,
}

/// An infeasible sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Infeasible {
    /// Index.
    pub sample: u64,
    /// Why.
    pub reason: String,
    /// Its parameter values, SI, in the order of the tolerances.
    pub values: Vec<f64>,
}

/// Everything a study found (what `phsv tolerance --json` prints).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Study {
    /// The specification's name.
    pub spec: String,
    /// Its file.
    pub spec_file: String,
    /// Samples drawn.
    pub samples: u64,
    /// Seed.
    pub seed: u64,
    /// Feasible samples (the distributions are over these).
    pub feasible: u64,
    /// Infeasible samples (counted, never dropped silently).
    pub infeasible: u64,
    /// Infeasible samples by the stage that failed.
    pub infeasible_by_reason: BTreeMap<String, u64>,
    /// The first infeasible samples.
    pub infeasible_samples: Vec<Infeasible>,
    /// The tolerances.
    pub parameters: Vec<Tolerance>,
    /// Each output's distribution.
    pub outputs: Vec<OutputDistribution>,
    /// Percentiles by output id.
    pub percentiles: BTreeMap<String, Vec<Percentile>>,
    /// Sensitivity indices by output id, then parameter key.
    pub sensitivity: BTreeMap<String, BTreeMap<String, Indices>>,
    /// The fits behind the indices, by output id.
    pub surrogate: BTreeMap<String, Surrogate>,
    /// Measured points placed in the distributions.
    pub measured: Vec<Measured>,
    /// The most probable combination behind each prototype.
    pub explanations: Vec<Explanation>,
    /// Integrator statistics summed over every sample.
    pub solver: SolverStats,
}

impl Study {
    /// The distribution of output `id`.
    pub fn output(&self, id: &str) -> Option<&OutputDistribution> {
        self.outputs.iter().find(|d| d.output.id == id)
    }

    /// The `percent` percentile of output `id` (one of [`crate::stats::PERCENT_LEVELS`]).
    pub fn percentile(&self, id: &str, percent: f64) -> Option<&Percentile> {
        self.percentiles
            .get(id)?
            .iter()
            .find(|q| q.percent.to_bits() == percent.to_bits())
    }

    /// The `n` largest total Sobol indices of output `id`, largest first: `(key,
    /// index)`; none when the study had too few samples for the regression.
    pub fn largest_total(&self, id: &str, n: usize) -> Vec<(&str, f64)> {
        let mut ix: Vec<(&str, f64)> = self
            .sensitivity
            .get(id)
            .into_iter()
            .flatten()
            .map(|(k, i)| (k.as_str(), i.sobol_total))
            .collect();
        ix.sort_by(|a, b| b.1.total_cmp(&a.1));
        ix.truncate(n);
        ix
    }
}

/// The outputs of a study: the specification's, then every measured point's that is
/// not among them (named `PROTOTYPE/POINT`).
pub fn outputs_with(spec: &Spec, measured: &[Measurements]) -> Vec<Output> {
    let mut outs = spec.outputs.clone();
    for m in measured {
        for p in &m.points {
            let o = point_output(m, p);
            if !outs.iter().any(|x| x.same_as(&o)) {
                outs.push(o);
            }
        }
    }
    outs
}

fn prototype_name(m: &Measurements) -> String {
    m.prototype
        .clone()
        .unwrap_or_else(|| m.file.display().to_string())
}

fn point_output(m: &Measurements, p: &phsv_calibrate::Point) -> Output {
    use phsv_calibrate::Quantity as Q;
    let loop_figure = matches!(p.quantity, Q::Hysteresis | Q::Stroke);
    let step_figure = matches!(p.quantity, Q::StepSteadyState | Q::TimeConstant);
    Output {
        id: format!("{}/{}", prototype_name(m), p.id),
        quantity: p.quantity,
        supply_pressure_pa: p.supply_pressure_pa,
        amplitude_v: p.amplitude_v,
        frequency_hz: if loop_figure { p.frequency_hz } else { None },
        duration_s: if step_figure { p.duration_s } else { None },
    }
}

/// Run a study (the nominal valve is the evaluator's): the samples in chunks of [`CHUNK`], each saved to `checkpoint`
/// before the next starts; chunks the checkpoint already holds are not recomputed.
/// `tick(done, total)` reports progress. Returns the summary and the samples.
pub fn run(
    ev: &Evaluator,
    settings: Settings,
    measured: &[Measurements],
    checkpoint: &mut dyn Checkpoint,
    tick: &(dyn Fn(u64, u64) + Sync),
) -> Result<(Study, Vec<Sample>), ToleranceError> {
    let mut samples = checkpoint.load()?;
    samples.retain(|s| s.index < settings.samples);
    samples.sort_by_key(|s| s.index);
    samples.dedup_by_key(|s| s.index);
    let done = std::sync::atomic::AtomicU64::new(samples.len() as u64);
    tick(samples.len() as u64, settings.samples);
    let mut start = 0;
    while start < settings.samples {
        let end = (start + CHUNK).min(settings.samples);
        let have = samples
            .iter()
            .filter(|s| (start..end).contains(&s.index))
            .count() as u64;
        if have < end - start {
            samples.retain(|s| !(start..end).contains(&s.index));
            let fresh = ev.samples(start..end, &|| {
                let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                tick(d, settings.samples);
            });
            samples.extend(fresh);
            samples.sort_by_key(|s| s.index);
            checkpoint.save(&samples)?;
        }
        start = end;
    }
    let study = summarise(ev, settings, &samples, measured);
    Ok((study, samples))
}

/// The stage a failure message names (its text before the first " at " or ":").
fn reason_class(why: &str) -> String {
    let cut = why
        .find(" at ")
        .into_iter()
        .chain(why.find(':'))
        .min()
        .unwrap_or(why.len());
    why[..cut].trim().to_string()
}

/// The summary of evaluated samples (in index order, `0..settings.samples`): the same
/// samples give the same summary, bit for bit, wherever they were computed.
pub fn summarise(
    ev: &Evaluator,
    settings: Settings,
    samples: &[Sample],
    measured: &[Measurements],
) -> Study {
    let nominal = ev.nominal();
    let spec = ev.spec();
    let outs = ev.outputs();
    let feasible: Vec<&Sample> = samples.iter().filter(|s| s.failure.is_none()).collect();
    let mut by_reason: BTreeMap<String, u64> = BTreeMap::new();
    let mut listed = Vec::new();
    let mut stats = SolverStats::default();
    for s in samples {
        stats += s.stats;
        if let Some(why) = &s.failure {
            *by_reason.entry(reason_class(why)).or_default() += 1;
            if listed.len() < LISTED_INFEASIBLE {
                listed.push(Infeasible {
                    sample: s.index,
                    reason: why.clone(),
                    values: s.values.clone(),
                });
            }
        }
    }
    let column = |k: usize| -> Vec<f64> { feasible.iter().map(|s| s.outputs[k]).collect() };
    let x: Vec<Vec<f64>> = feasible.iter().map(|s| s.values.clone()).collect();
    let dists: Vec<crate::distribution::Distribution> =
        spec.tolerances.iter().map(|t| t.distribution).collect();
    let ys: Vec<Vec<f64>> = (0..outs.len()).map(column).collect();
    let mut fits = sensitivities(&x, &ys, &dists, settings.seed).into_iter();
    let mut distributions = Vec::new();
    let mut pcts = BTreeMap::new();
    let mut sens = BTreeMap::new();
    let mut surr = BTreeMap::new();
    for (k, o) in outs.iter().enumerate() {
        let y = column(k);
        let n = y.len() as f64;
        let mean = y.iter().sum::<f64>() / n;
        let sd = (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        distributions.push(OutputDistribution {
            output: o.clone(),
            unit: o.quantity.si_unit().into(),
            nominal: nominal[k],
            mean,
            standard_deviation: sd,
            min: y.iter().copied().fold(f64::INFINITY, f64::min),
            max: y.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        });
        pcts.insert(o.id.clone(), percentiles(&y));
        if let Some((ix, fit)) = fits.next().flatten() {
            sens.insert(
                o.id.clone(),
                spec.tolerances
                    .iter()
                    .zip(ix)
                    .map(|(t, i)| (t.key.clone(), i))
                    .collect(),
            );
            surr.insert(o.id.clone(), fit);
        }
    }
    let mut placed = Vec::new();
    let mut explanations = Vec::new();
    for m in measured {
        let name = prototype_name(m);
        let mut cols = Vec::new();
        for (k, p) in m.points.iter().enumerate() {
            let o = point_output(m, p);
            let Some(j) = outs.iter().position(|x| x.same_as(&o)) else {
                continue;
            };
            let y = column(j);
            let (pc, se) = percentile_of(&y, p.value);
            placed.push(Measured {
                id: format!("{name}/{}", p.id),
                prototype: name.clone(),
                output: outs[j].id.clone(),
                value: p.value,
                uncertainty: point_sigma(m, k),
                percentile: pc,
                percentile_standard_error: se,
                nominal: nominal[j],
            });
            cols.push((p.id.clone(), j, p.value, point_sigma(m, k)));
        }
        if let Some(e) = explain(&name, &cols, &feasible, spec) {
            explanations.push(e);
        }
    }
    Study {
        spec: spec.name.clone(),
        spec_file: spec.file.clone(),
        samples: settings.samples,
        seed: settings.seed,
        feasible: feasible.len() as u64,
        infeasible: samples.len() as u64 - feasible.len() as u64,
        infeasible_by_reason: by_reason,
        infeasible_samples: listed,
        parameters: spec.tolerances.clone(),
        outputs: distributions,
        percentiles: pcts,
        sensitivity: sens,
        surrogate: surr,
        measured: placed,
        explanations,
        solver: stats,
    }
}

/// The most probable feasible sample among those that reproduce the points (mean
/// squared normalised misfit ≤ 1), or the closest one.
fn explain(
    name: &str,
    cols: &[(String, usize, f64, f64)],
    feasible: &[&Sample],
    spec: &Spec,
) -> Option<Explanation> {
    if cols.is_empty() || feasible.is_empty() {
        return None;
    }
    let misfit = |s: &Sample| {
        cols.iter()
            .map(|(_, j, v, sig)| ((s.outputs[*j] - v) / sig).powi(2))
            .sum::<f64>()
            / cols.len() as f64
    };
    let log_density = |s: &Sample| {
        spec.tolerances
            .iter()
            .zip(&s.values)
            .map(|(t, &x)| t.distribution.log_density(x))
            .sum::<f64>()
    };
    let scored: Vec<(f64, f64, &Sample)> = feasible
        .iter()
        .map(|s| (misfit(s), log_density(s), *s))
        .collect();
    let reproducing: Vec<&(f64, f64, &Sample)> =
        scored.iter().filter(|(m, _, _)| *m <= 1.0).collect();
    let best = if reproducing.is_empty() {
        scored.iter().min_by(|a, b| a.0.total_cmp(&b.0))?
    } else {
        *reproducing.iter().max_by(|a, b| a.1.total_cmp(&b.1))?
    };
    let s = best.2;
    let mut parameters: Vec<Deviation> = spec
        .tolerances
        .iter()
        .zip(&s.values)
        .map(|(t, &x)| Deviation {
            key: t.key.clone(),
            value: x,
            nominal: t.nominal,
            deviation_sigma: (x - t.distribution.centre()) / t.distribution.scale(),
        })
        .collect();
    parameters.sort_by(|a, b| b.deviation_sigma.abs().total_cmp(&a.deviation_sigma.abs()));
    Some(Explanation {
        prototype: name.into(),
        points: cols.iter().map(|c| c.0.clone()).collect(),
        reproduced: !reproducing.is_empty(),
        samples_reproducing: reproducing.len(),
        sample: s.index,
        misfit: best.0,
        model_values: cols.iter().map(|c| s.outputs[c.1]).collect(),
        parameters,
    })
}
