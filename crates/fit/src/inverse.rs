//! The fitted model inverted, for feed-forward compensation: the demand that makes the
//! model's output follow a desired trajectory.
//!
//! Every model here is causal and, at each sample, a function of that sample's input
//! given its memory (the operators' states, the creep and output lags, the Bouc–Wen
//! state). The inverse is constructive in that form: at each sample the input is solved
//! from the desired output by bisection on the model's own step, over the input range
//! the model was fitted on, and the memory is then advanced with it. For a
//! Prandtl–Ishlinskii or Preisach model with non-negative operator weights and a
//! non-decreasing polynomial the step is monotone in the input and the root unique;
//! otherwise the bisection returns one root of the bracket. A desired output the model
//! cannot reach inside the fitted input range gets the nearer end of the range (the
//! compensator does not extrapolate the model) and is counted as saturated. The
//! discretised Preisach output moves in steps of one fine relay, so its inverse tracks
//! to within a step.
//!
//! [`check`] reports how good the compensator is on a measured loop, honestly: the demand
//! it computes from the *measured* output against the input that produced it (what a
//! compensator built from this model would have asked of the actuator), and how closely
//! the model driven by that demand tracks the desired output (the linearity of demand →
//! model output).

use crate::FitError;
use crate::data::Loop;
use crate::hysteresis::Fitted;
use crate::thesis::Thesis;
use crate::weights::{Layout, RowStepper, WeightedOperators};
use serde::Serialize;

/// Bisection steps per sample (the bracket shrinks to 2^-60 of the input range).
const BISECTIONS: usize = 60;

/// A fitted model's memory, stepped one sample at a time.
#[derive(Debug, Clone)]
enum Stepper<'a> {
    Thesis {
        model: &'a Thesis,
        n: f64,
        last: Option<f64>,
    },
    Operators {
        model: &'a WeightedOperators,
        rows: RowStepper<'a>,
    },
}

/// A fitted model with what stepping it needs (an operator model's column layout).
enum Prepared<'a> {
    Thesis(&'a Thesis),
    Operators(&'a WeightedOperators, Layout),
}

impl<'a> Prepared<'a> {
    fn of(f: &'a Fitted) -> Self {
        match f {
            Fitted::Thesis(m) => Prepared::Thesis(m),
            Fitted::Operators(m) => Prepared::Operators(m, m.layout()),
        }
    }

    /// At rest at input `v0`.
    fn stepper(&self, v0: f64) -> Stepper<'_> {
        match self {
            Prepared::Thesis(model) => Stepper::Thesis {
                model,
                n: 0.0,
                last: None,
            },
            Prepared::Operators(model, lay) => Stepper::Operators {
                model,
                rows: RowStepper::new(lay, model.tau, v0),
            },
        }
    }
}

impl Stepper<'_> {
    /// The output at time `t` with input `v`, advancing the memory.
    fn step(&mut self, t: f64, v: f64) -> f64 {
        match self {
            Stepper::Thesis { model, n, last } => {
                if let Some(v0) = *last {
                    *n = model.step(*n, v0, v);
                }
                *last = Some(v);
                model.output(v, *n)
            }
            Stepper::Operators { model, rows } => rows
                .step(t, v)
                .iter()
                .zip(&model.weights)
                .map(|(a, w)| a * w)
                .sum(),
        }
    }
}

/// The compensator's demand for a desired output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Compensation {
    /// The demand (input units), one per sample.
    pub demand: Vec<f64>,
    /// The model's output driven by that demand (output units).
    pub achieved: Vec<f64>,
    /// Samples whose desired output the model cannot reach inside the input range (the
    /// demand sits on the range's end there).
    pub saturated: usize,
}

/// The demand that makes `fitted` follow `desired` at times `t`, with the input held to
/// `range` (the fitted input range). Refused: lengths that differ, fewer than two
/// samples, times not strictly increasing, non-finite values, an empty range.
pub fn compensate(
    fitted: &Fitted,
    t: &[f64],
    desired: &[f64],
    range: (f64, f64),
) -> Result<Compensation, FitError> {
    let bad = |m: String| {
        Err(FitError::BadData {
            source_name: "desired output".into(),
            message: m,
        })
    };
    if t.len() != desired.len() {
        return bad(format!(
            "{} times for {} desired outputs: they must be the same length",
            t.len(),
            desired.len()
        ));
    }
    if t.len() < 2 {
        return bad(format!("{} samples: need at least 2", t.len()));
    }
    if let Some(k) = desired.iter().position(|y| !y.is_finite()) {
        return bad(format!(
            "sample {k}: desired output {} is not finite",
            desired[k]
        ));
    }
    if let Some(k) = t.windows(2).position(|w| {
        w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater) || !w[1].is_finite()
    }) {
        return bad(format!(
            "time {} then {} at sample {}: times must be finite and strictly increasing",
            t[k],
            t[k + 1],
            k + 1
        ));
    }
    let (lo, hi) = range;
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        return Err(FitError::Setup {
            message: format!("input range [{lo}, {hi}]: must be finite with lower < upper"),
        });
    }
    let model = Prepared::of(fitted);
    let mut demand = Vec::with_capacity(t.len());
    let mut achieved = Vec::with_capacity(t.len());
    let mut saturated = 0usize;
    // The first sample: the model starts at rest at its own first input, so each trial
    // starts afresh.
    let first = |v: f64| model.stepper(v).step(t[0], v);
    let (v0, y0, sat) = solve(first, desired[0], lo, hi);
    saturated += sat as usize;
    let mut st = model.stepper(v0);
    st.step(t[0], v0);
    demand.push(v0);
    achieved.push(y0);
    for k in 1..t.len() {
        let trial = |v: f64| st.clone().step(t[k], v);
        let (v, _, sat) = solve(trial, desired[k], lo, hi);
        saturated += sat as usize;
        let y = st.step(t[k], v);
        demand.push(v);
        achieved.push(y);
    }
    Ok(Compensation {
        demand,
        achieved,
        saturated,
    })
}

/// The input in `[lo, hi]` whose output is closest to `target` (bisection on the
/// bracket's sign change); `true` when the target lies outside the outputs at the ends.
fn solve(mut f: impl FnMut(f64) -> f64, target: f64, lo: f64, hi: f64) -> (f64, f64, bool) {
    let (ylo, yhi) = (f(lo), f(hi));
    let rising = yhi >= ylo;
    let (ymin, ymax) = if rising { (ylo, yhi) } else { (yhi, ylo) };
    if target <= ymin || target >= ymax {
        let at_lo = (target <= ymin) == rising;
        // Beyond the reach by more than rounding.
        let tol = 1e-12 * (ymax - ymin).max(target.abs());
        let outside = target < ymin - tol || target > ymax + tol;
        return if at_lo {
            (lo, ylo, outside)
        } else {
            (hi, yhi, outside)
        };
    }
    let (mut a, mut b) = (lo, hi);
    let (mut ya, mut yb) = (ylo, yhi);
    for _ in 0..BISECTIONS {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        let ym = f(m);
        if (ym < target) == rising {
            a = m;
            ya = ym;
        } else {
            b = m;
            yb = ym;
        }
    }
    if (ya - target).abs() <= (yb - target).abs() {
        (a, ya, false)
    } else {
        (b, yb, false)
    }
}

/// The compensator's quality on one measured loop.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// Loop name.
    pub name: String,
    /// RMS of (demand computed from the measured output − measured input), input units.
    pub demand_rms: f64,
    /// That RMS over the measured input's range (fraction).
    pub demand_nrmse: f64,
    /// RMS of (model output driven by the demand − desired output) over the desired
    /// output's range (fraction): the linearity of demand → model output.
    pub tracking_nrmse: f64,
    /// Largest |model output − desired| over the desired output's range (fraction).
    pub tracking_max_fraction: f64,
    /// Samples the model cannot reach inside the fitted input range.
    pub saturated: usize,
    /// Samples.
    pub samples: usize,
}

/// The compensator built from `fitted` (inputs held to `range`) run on a measured loop's
/// output as the desired trajectory (module docs).
pub fn check(
    fitted: &Fitted,
    l: &Loop,
    range: (f64, f64),
) -> Result<(Check, Compensation), FitError> {
    let c = compensate(fitted, &l.t, &l.output, range)?;
    let n = l.t.len() as f64;
    let demand_rms = (c
        .demand
        .iter()
        .zip(&l.input)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    let ry = l.output_range().max(f64::MIN_POSITIVE);
    let err: Vec<f64> = c
        .achieved
        .iter()
        .zip(&l.output)
        .map(|(a, b)| (a - b).abs() / ry)
        .collect();
    let tracking_nrmse = (err.iter().map(|e| e * e).sum::<f64>() / n).sqrt();
    let tracking_max_fraction = err.iter().fold(0.0f64, |m, &e| m.max(e));
    Ok((
        Check {
            name: l.name.clone(),
            demand_rms,
            demand_nrmse: demand_rms / {
                let (lo, hi) = l.input_range();
                (hi - lo).max(f64::MIN_POSITIVE)
            },
            tracking_nrmse,
            tracking_max_fraction,
            saturated: c.saturated,
            samples: l.t.len(),
        },
        c,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::operators::Basis;

    /// Nested rising triangles 0 → a → 0, 200 samples a period.
    fn triangles() -> Loop {
        let mut input = vec![];
        for lvl in 1..=5 {
            for k in 0..200 {
                let ph = k as f64 / 200.0;
                let tri = if ph < 0.5 { 2.0 * ph } else { 2.0 - 2.0 * ph };
                input.push(lvl as f64 / 5.0 * tri);
            }
        }
        let t = (0..input.len()).map(|k| k as f64 * 1e-3).collect();
        Loop {
            name: "triangles".into(),
            t,
            output: vec![0.0; input.len()],
            input,
        }
    }

    fn operators(basis: Basis, tau: Option<f64>, creep: Vec<f64>) -> Fitted {
        let m = basis.columns() + creep.len();
        // Positive operator weights, a positive gain on the play of threshold 0 / the
        // linear term: a strictly increasing step.
        let weights = (0..m).map(|k| 0.2 + 0.05 * (k % 3) as f64).collect();
        Fitted::Operators(WeightedOperators {
            basis,
            creep,
            tau,
            weights,
        })
    }

    /// The compensator inverts a model exactly where its step is strictly monotone and
    /// continuous (Prandtl–Ishlinskii, with creep and an output lag, and the thesis's
    /// Bouc–Wen): the demand computed from the model's own output is the input that
    /// made it, to 1e-9 of the input range, and nothing saturates.
    #[test]
    fn inverts_its_own_output() {
        let mut l = triangles();
        let models = [
            operators(Basis::prandtl_ishlinskii(0.0, 1.0, 8, 0), None, vec![]),
            operators(
                Basis::prandtl_ishlinskii(0.0, 1.0, 8, 0),
                Some(2e-3),
                vec![],
            ),
            operators(
                Basis::prandtl_ishlinskii(0.0, 1.0, 8, 0),
                None,
                vec![0.01, 0.1],
            ),
            operators(Basis::generalised(0.0, 1.0, 8, 0, 0.3), None, vec![]),
            Fitted::Thesis(Thesis {
                d_v: 2.0,
                alpha: 0.3,
                beta: 1.5,
                gamma: 0.4,
                offset: 0.1,
            }),
        ];
        for f in &models {
            l.output = f.predict(&l);
            let (c, comp) = check(f, &l, (0.0, 1.0)).unwrap();
            assert_eq!(c.saturated, 0, "{f:?}");
            assert!(c.demand_nrmse < 1e-9, "{f:?}: {}", c.demand_nrmse);
            assert!(
                c.tracking_max_fraction < 1e-9,
                "{}",
                c.tracking_max_fraction
            );
            let worst = comp
                .demand
                .iter()
                .zip(&l.input)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(worst < 1e-8, "{worst}");
        }
    }

    /// A discretised Preisach output moves in steps of one fine relay: its inverse
    /// tracks to within the largest such step and asks for an input within one fine
    /// relay spacing (plus the linear term's share) of the true one.
    #[test]
    fn preisach_inverse_within_a_relay_step() {
        let mut l = triangles();
        let f = operators(Basis::preisach(0.0, 1.0, 5), None, vec![]);
        l.output = f.predict(&l);
        let (c, comp) = check(&f, &l, (0.0, 1.0)).unwrap();
        let fine = 1.0 / 40.0;
        let worst = comp
            .demand
            .iter()
            .zip(&l.input)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(worst <= fine + 1e-9, "{worst} vs {fine}");
        // The largest output jump of one relay, over the output range.
        let ry = l.output_range().max(f64::MIN_POSITIVE);
        assert!(
            c.tracking_max_fraction < 0.05,
            "{}",
            c.tracking_max_fraction
        );
        assert!(c.tracking_nrmse * ry < 0.05 * ry);
    }

    /// A desired output beyond the model's reach inside the input range saturates at
    /// the range's end and is counted; bad input is refused naming what is wrong.
    #[test]
    fn saturation_and_refusals() {
        let f = operators(Basis::prandtl_ishlinskii(0.0, 1.0, 4, 0), None, vec![]);
        let t = [0.0, 1.0, 2.0];
        let mid = f.predict(&Loop {
            name: String::new(),
            t: vec![0.0],
            input: vec![0.5],
            output: vec![0.0],
        })[0];
        let c = compensate(&f, &t, &[mid, 1e6, -1e6], (0.0, 1.0)).unwrap();
        assert!((c.demand[0] - 0.5).abs() < 1e-12, "{}", c.demand[0]);
        assert_eq!(c.saturated, 2);
        assert_eq!(c.demand[1..], [1.0, 0.0]);
        let e = compensate(&f, &t, &[0.0, 1.0], (0.0, 1.0)).unwrap_err();
        assert!(e.to_string().contains("same length"), "{e}");
        let e = compensate(&f, &[0.0, 1.0, 1.0], &[0.0; 3], (0.0, 1.0)).unwrap_err();
        assert!(e.to_string().contains("strictly increasing"), "{e}");
        let e = compensate(&f, &t, &[0.0, f64::NAN, 0.0], (0.0, 1.0)).unwrap_err();
        assert!(e.to_string().contains("not finite"), "{e}");
        let e = compensate(&f, &t, &[0.0; 3], (1.0, 1.0)).unwrap_err();
        assert!(e.to_string().contains("input range"), "{e}");
    }
}
