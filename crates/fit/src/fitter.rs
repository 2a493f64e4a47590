//! Output-error least squares with argmin: particle swarm over the bounded box, then
//! Nelder–Mead; covariance, correlations and identifiable combinations.
//!
//! Free parameters are mapped to the unit box (logarithmically for strictly positive
//! ones, linearly otherwise), so the optimisers see comparable scales. The cost is the
//! mean over loops of `mean((simulated − measured)^2) / range^2`, i.e. the mean squared
//! normalised error: loops in different units weigh equally.

use crate::FitError;
use crate::data::Loop;
use crate::models::{General, Thesis};
use argmin::core::{
    CostFunction, Error as ArgminError, Executor, State, TerminationReason, TerminationStatus,
};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::ParticleSwarm;
use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use serde::Serialize;
use std::sync::atomic::{AtomicU64, Ordering};

/// Which model is fitted.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Model {
    /// The thesis form (Eq 64, quasi-static).
    Thesis,
    /// The general Bouc–Wen oscillator, `substeps` Runge–Kutta steps per sample;
    /// `periodic` loops are one period of a steady state (simulated to steady state).
    General {
        /// Sub-steps per sample.
        substeps: usize,
        /// Loops are single periods of a periodic steady state.
        periodic: bool,
    },
    /// The general oscillator through the benchmark generator's pipeline: integrated at
    /// `substeps` × the sample rate, decimated by its FIR chain; loops are single periods
    /// of a steady state reached after `warmup` periods.
    GeneralDecimated {
        /// Sub-steps per sample.
        substeps: usize,
        /// Warm-up periods.
        warmup: usize,
    },
}

impl Model {
    /// Parameter names.
    pub fn names(&self) -> Vec<&'static str> {
        match self {
            Model::Thesis => Thesis::NAMES.to_vec(),
            Model::General { .. } | Model::GeneralDecimated { .. } => General::NAMES.to_vec(),
        }
    }

    /// Simulate one loop with the full parameter vector.
    pub fn simulate(&self, p: &[f64], l: &Loop) -> Vec<f64> {
        match self {
            Model::Thesis => Thesis::from_vec(p).simulate(&l.input),
            Model::General { substeps, periodic } => {
                let g = General::from_vec(p);
                if *periodic {
                    g.simulate_periodic(&l.input, l.dt(), *substeps, 6)
                } else {
                    g.simulate(&l.input, l.dt(), *substeps)
                }
            }
            Model::GeneralDecimated { substeps, warmup } => {
                let g = General::from_vec(p);
                crate::models::decimate(
                    &g.periodic_substeps(&l.input, l.dt(), *substeps, *warmup),
                    *substeps,
                    true,
                )
            }
        }
    }
}

/// One parameter's search settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ParamSpec {
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
    /// Held at `value` instead of fitted.
    pub fixed: bool,
    /// Starting / fixed value.
    pub value: f64,
}

/// A fit problem: model, parameter specs, loops.
#[derive(Debug, Clone)]
pub struct Problem {
    /// Model.
    pub model: Model,
    /// One spec per parameter, in the model's order.
    pub params: Vec<ParamSpec>,
    /// Loops fitted together (shared parameters).
    pub loops: Vec<Loop>,
    /// Particle-swarm particles and iterations (0 iterations: no global stage).
    pub swarm: (usize, u64),
    /// Nelder–Mead iteration limit and tolerance on the cost's standard deviation over
    /// the simplex.
    pub local: (u64, f64),
    /// Seed of the swarm.
    pub seed: u64,
}

impl Problem {
    /// The thesis-form fit of `loops` with the default search box ([`thesis_specs`]),
    /// a 30-particle, 60-iteration swarm and at most `max_iters` Nelder–Mead iterations.
    pub fn thesis(loops: Vec<Loop>, max_iters: u64) -> Self {
        Self {
            model: Model::Thesis,
            params: thesis_specs(&loops),
            loops,
            swarm: (30, 60),
            local: (max_iters, 1e-14),
            seed: 11,
        }
    }

    fn free(&self) -> Vec<usize> {
        (0..self.params.len())
            .filter(|&k| !self.params[k].fixed)
            .collect()
    }

    fn check(&self) -> Result<(), FitError> {
        if self.params.len() != self.model.names().len() {
            return Err(FitError::Setup {
                message: format!(
                    "{} parameter specs for {} parameters",
                    self.params.len(),
                    self.model.names().len()
                ),
            });
        }
        for (s, n) in self.params.iter().zip(self.model.names()) {
            if !(s.lower.is_finite() && s.upper.is_finite() && s.value.is_finite())
                || (!s.fixed && s.lower >= s.upper)
            {
                return Err(FitError::Setup {
                    message: format!(
                        "parameter `{n}`: bounds [{}, {}] and value {} must be finite with lower < upper",
                        s.lower, s.upper, s.value
                    ),
                });
            }
        }
        if self.loops.is_empty() {
            return Err(FitError::Setup {
                message: "no loops to fit".into(),
            });
        }
        Ok(())
    }

    /// Unit-box coordinate -> parameter.
    fn unit_to_param(&self, k: usize, x: f64) -> f64 {
        let s = &self.params[k];
        if s.lower > 0.0 {
            s.lower * (s.upper / s.lower).powf(x)
        } else {
            s.lower + (s.upper - s.lower) * x
        }
    }

    fn param_to_unit(&self, k: usize, v: f64) -> f64 {
        let s = &self.params[k];
        if s.lower > 0.0 {
            (v / s.lower).ln() / (s.upper / s.lower).ln()
        } else {
            (v - s.lower) / (s.upper - s.lower)
        }
    }

    /// Full parameter vector from unit coordinates of the free parameters.
    pub fn full(&self, x: &[f64]) -> Vec<f64> {
        let mut p: Vec<f64> = self.params.iter().map(|s| s.value).collect();
        for (j, &k) in self.free().iter().enumerate() {
            p[k] = self.unit_to_param(k, x[j].clamp(0.0, 1.0));
        }
        p
    }

    /// Normalised residuals of all loops at the full parameter vector.
    pub fn residuals(&self, p: &[f64]) -> Result<Vec<f64>, FitError> {
        let mut r = Vec::new();
        for l in &self.loops {
            let y = self.model.simulate(p, l);
            let range = l.output_range().max(f64::MIN_POSITIVE);
            let w =
                1.0 / (range * (l.output.len() as f64).sqrt() * (self.loops.len() as f64).sqrt());
            for (k, (a, b)) in y.iter().zip(&l.output).enumerate() {
                if !a.is_finite() {
                    return Err(FitError::Diverged {
                        sample: k,
                        parameters: p.to_vec(),
                    });
                }
                r.push((a - b) * w);
            }
        }
        Ok(r)
    }

    /// Cost at the full parameter vector.
    pub fn cost(&self, p: &[f64]) -> Result<f64, FitError> {
        Ok(self.residuals(p)?.iter().map(|v| v * v).sum())
    }
}

struct Objective<'a> {
    problem: &'a Problem,
    evaluations: &'a AtomicU64,
}

impl CostFunction for Objective<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, ArgminError> {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        // Outside the unit box: the boundary cost plus a penalty growing with the
        // distance (Nelder–Mead is unbounded).
        let out: f64 = x.iter().map(|v| (v - v.clamp(0.0, 1.0)).abs()).sum();
        let c = self.problem.cost(&self.problem.full(x))?;
        Ok(c * (1.0 + 10.0 * out) + out)
    }
}

/// Error figures of one loop.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoopFit {
    /// Loop name.
    pub name: String,
    /// RMS error, output units.
    pub rms: f64,
    /// RMS error over the measured output's range (fraction).
    pub nrmse: f64,
    /// Relative RMS error `rms(e)/rms(y)` (the benchmark's figure), fraction.
    pub relative_rms: f64,
    /// Samples.
    pub samples: usize,
}

/// Errors of a parameter set on loops.
pub fn evaluate(model: &Model, p: &[f64], loops: &[Loop]) -> Vec<LoopFit> {
    loops
        .iter()
        .map(|l| {
            let y = model.simulate(p, l);
            let n = l.output.len() as f64;
            let mse = y
                .iter()
                .zip(&l.output)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                / n;
            let ms = l.output.iter().map(|b| b * b).sum::<f64>() / n;
            LoopFit {
                name: l.name.clone(),
                rms: mse.sqrt(),
                nrmse: mse.sqrt() / l.output_range(),
                relative_rms: (mse / ms).sqrt(),
                samples: l.output.len(),
            }
        })
        .collect()
}

/// A determined (or poorly determined) combination of parameters: `prod p_i^e_i`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Combination {
    /// Exponents by parameter name (largest first).
    pub exponents: Vec<(String, f64)>,
    /// Relative standard error of the combination.
    pub relative_std: f64,
}

/// The result of a fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitResult {
    /// Model.
    pub model: Model,
    /// Parameter names.
    pub names: Vec<String>,
    /// Fitted values (fixed ones as given).
    pub values: Vec<f64>,
    /// Standard errors (0 for fixed parameters).
    pub std: Vec<f64>,
    /// Correlation matrix of the free parameters (`names` order, fixed rows zero).
    pub correlation: Vec<Vec<f64>>,
    /// Well and poorly determined combinations (eigen-directions of the scaled Fisher
    /// matrix in log-parameters), best determined first.
    pub combinations: Vec<Combination>,
    /// Per-loop errors.
    pub loops: Vec<LoopFit>,
    /// Final cost (mean squared normalised error).
    pub cost: f64,
    /// Nelder–Mead iterations.
    pub iterations: u64,
    /// Cost evaluations.
    pub evaluations: u64,
}

fn err(e: ArgminError) -> FitError {
    match e.downcast::<FitError>() {
        Ok(f) => f,
        Err(e) => FitError::Optimiser {
            message: e.to_string(),
        },
    }
}

/// Fit: particle swarm (if configured) then Nelder–Mead, then the covariance.
pub fn fit(problem: &Problem) -> Result<FitResult, FitError> {
    problem.check()?;
    let free = problem.free();
    let d = free.len();
    if d == 0 {
        return Err(FitError::Setup {
            message: "every parameter is fixed".into(),
        });
    }
    let counter = AtomicU64::new(0);
    let mut start: Vec<f64> = free
        .iter()
        .map(|&k| {
            problem
                .param_to_unit(k, problem.params[k].value)
                .clamp(0.0, 1.0)
        })
        .collect();
    if problem.swarm.1 > 0 {
        let obj = Objective {
            problem,
            evaluations: &counter,
        };
        let pso = ParticleSwarm::new((vec![0.0; d], vec![1.0; d]), problem.swarm.0.max(4))
            .with_rng_generator(rand_xoshiro::Xoroshiro128Plus::seed_from_u64(problem.seed));
        let res = Executor::new(obj, pso)
            .configure(|s| s.max_iters(problem.swarm.1))
            .run()
            .map_err(err)?;
        if let Some(b) = res.state().best_individual.as_ref()
            && problem.cost(&problem.full(&b.position))? < problem.cost(&problem.full(&start))?
        {
            start = b.position.clone();
        }
    }
    let mut simplex = vec![start.clone()];
    for j in 0..d {
        let mut v = start.clone();
        v[j] = if v[j] + 0.05 <= 1.0 {
            v[j] + 0.05
        } else {
            v[j] - 0.05
        };
        simplex.push(v);
    }
    let obj = Objective {
        problem,
        evaluations: &counter,
    };
    let nm = NelderMead::new(simplex)
        .with_sd_tolerance(problem.local.1)
        .map_err(err)?;
    let res = Executor::new(obj, nm)
        .configure(|s| s.max_iters(problem.local.0))
        .run()
        .map_err(err)?;
    let state = res.state();
    let iterations = state.get_iter();
    let x = state.get_best_param().cloned().unwrap_or(start);
    let values = problem.full(&x);
    let cost = problem.cost(&values)?;
    let evaluations = counter.load(Ordering::Relaxed);
    if matches!(
        state.get_termination_status(),
        TerminationStatus::Terminated(TerminationReason::MaxItersReached)
    ) {
        return Err(FitError::NotConverged {
            final_cost: cost,
            iterations,
            evaluations,
            parameters: values,
        });
    }
    let (std, correlation, combinations) = covariance(problem, &values)?;
    Ok(FitResult {
        model: problem.model,
        names: problem
            .model
            .names()
            .iter()
            .map(|s| s.to_string())
            .collect(),
        loops: evaluate(&problem.model, &values, &problem.loops),
        values,
        std,
        correlation,
        combinations,
        cost,
        iterations,
        evaluations,
    })
}

type Covariance = (Vec<f64>, Vec<Vec<f64>>, Vec<Combination>);

/// Gauss–Newton covariance `s^2 (J^T J)^-1` from a central-difference Jacobian of the
/// normalised residuals, correlations, and the eigen-directions of the log-scaled
/// Fisher matrix.
fn covariance(problem: &Problem, p: &[f64]) -> Result<Covariance, FitError> {
    let free = problem.free();
    let names = problem.model.names();
    let r0 = problem.residuals(p)?;
    let (n, d) = (r0.len(), free.len());
    let mut j = DMatrix::<f64>::zeros(n, d);
    for (c, &k) in free.iter().enumerate() {
        let h = 1e-5 * p[k].abs().max(1e-12);
        let (mut pp, mut pm) = (p.to_vec(), p.to_vec());
        pp[k] += h;
        pm[k] -= h;
        let (rp, rm) = (problem.residuals(&pp)?, problem.residuals(&pm)?);
        for i in 0..n {
            j[(i, c)] = (rp[i] - rm[i]) / (2.0 * h);
        }
    }
    let s2 = r0.iter().map(|v| v * v).sum::<f64>() / (n.saturating_sub(d).max(1)) as f64;
    let jtj = j.transpose() * &j;
    // Invert in relative (log-parameter) coordinates through the eigen-decomposition:
    // a nearly unidentifiable direction gets a (correctly) huge variance instead of
    // being truncated away, as a pseudo-inverse would.
    let dm = DMatrix::from_diagonal(&DVector::from_iterator(d, free.iter().map(|&k| p[k])));
    let fs = &dm * &jtj * &dm;
    let e = fs.clone().symmetric_eigen();
    let lmax = e.eigenvalues.iter().cloned().fold(0.0f64, f64::max);
    let floor = lmax * 1e-14;
    let mut inv = DMatrix::<f64>::zeros(d, d);
    for (k, &lam) in e.eigenvalues.iter().enumerate() {
        let v = e.eigenvectors.column(k);
        inv += v * v.transpose() / lam.max(floor).max(f64::MIN_POSITIVE);
    }
    let cov = &dm * inv * &dm * s2;
    let mut std = vec![0.0; p.len()];
    let mut corr = vec![vec![0.0; p.len()]; p.len()];
    for (a, &ka) in free.iter().enumerate() {
        std[ka] = cov[(a, a)].max(0.0).sqrt();
        for (b, &kb) in free.iter().enumerate() {
            corr[ka][kb] = cov[(a, b)] / (cov[(a, a)] * cov[(b, b)]).sqrt();
        }
    }
    // Fisher matrix in log-parameters: F = D J^T J D / s^2, D = diag(p).
    let f = fs / s2.max(f64::MIN_POSITIVE);
    let eig = f.symmetric_eigen();
    let mut order: Vec<usize> = (0..d).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let combos = order
        .iter()
        .map(|&e| {
            let v = eig.eigenvectors.column(e);
            // Normalise the largest exponent to 1.
            let big = v
                .iter()
                .fold(0.0f64, |m, x| if x.abs() > m.abs() { *x } else { m });
            let mut ex: Vec<(String, f64)> = free
                .iter()
                .enumerate()
                .map(|(i, &k)| (names[k].to_string(), v[i] / big))
                .filter(|(_, x)| x.abs() > 0.05)
                .collect();
            ex.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
            // std of sum(v_i log p_i) with unit v is 1/sqrt(lambda); rescaled by 1/big.
            let lam = eig.eigenvalues[e].max(f64::MIN_POSITIVE);
            Combination {
                exponents: ex,
                relative_std: 1.0 / (lam.sqrt() * big.abs()),
            }
        })
        .collect();
    Ok((std, corr, combos))
}

/// Relative standard error of the product `p_a^ea * p_b^eb` from a fit's covariance.
pub fn product_relative_std(r: &FitResult, a: &str, ea: f64, b: &str, eb: f64) -> Option<f64> {
    let ia = r.names.iter().position(|n| n == a)?;
    let ib = r.names.iter().position(|n| n == b)?;
    let (sa, sb) = (
        r.std[ia] / r.values[ia].abs(),
        r.std[ib] / r.values[ib].abs(),
    );
    let var =
        ea * ea * sa * sa + eb * eb * sb * sb + 2.0 * ea * eb * r.correlation[ia][ib] * sa * sb;
    Some(var.max(0.0).sqrt())
}

/// Default search box of the thesis form for a set of loops, scaled from the data:
/// `d_v` within [0.05, 20] × range(y)/range(V) (log), `alpha` in [1e-3, 2] (log),
/// `beta` in [1e-3, 100] / range(V) (log), `gamma` in ±50 / range(V) and the offset
/// within one output range of the mean (linear); the start in the middle.
pub fn thesis_specs(loops: &[Loop]) -> Vec<ParamSpec> {
    let rng = |v: &[f64]| {
        v.iter().fold(f64::NEG_INFINITY, |a, &x| a.max(x))
            - v.iter().fold(f64::INFINITY, |a, &x| a.min(x))
    };
    let rv = loops
        .iter()
        .map(|l| rng(&l.input))
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let ry = loops
        .iter()
        .map(|l| rng(&l.output))
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let n: usize = loops.iter().map(|l| l.output.len()).sum();
    let mean = loops.iter().flat_map(|l| l.output.iter()).sum::<f64>() / n.max(1) as f64;
    let dv = ry / rv;
    let geo = |a: f64, b: f64| (a * b).sqrt();
    vec![
        ParamSpec {
            lower: 0.05 * dv,
            upper: 20.0 * dv,
            fixed: false,
            value: dv,
        },
        ParamSpec {
            lower: 1e-3,
            upper: 2.0,
            fixed: false,
            value: geo(1e-3, 2.0),
        },
        ParamSpec {
            lower: 1e-3 / rv,
            upper: 100.0 / rv,
            fixed: false,
            value: geo(1e-3, 100.0) / rv,
        },
        ParamSpec {
            lower: -50.0 / rv,
            upper: 50.0 / rv,
            fixed: false,
            value: 0.0,
        },
        ParamSpec {
            lower: mean - ry,
            upper: mean + ry,
            fixed: false,
            value: mean,
        },
    ]
}

/// Default search box of the general form around a starting guess: each of `m, c, k,
/// alpha, beta, gamma` within a factor `spread` of the guess (log), `delta` within
/// ±spread·|guess| (linear), `nu` fixed at the guess.
pub fn general_specs(guess: &General, spread: f64) -> Vec<ParamSpec> {
    let g = guess.to_vec();
    (0..8)
        .map(|k| match k {
            6 => ParamSpec {
                lower: -spread * g[6].abs(),
                upper: spread * g[6].abs(),
                fixed: false,
                value: g[6],
            },
            7 => ParamSpec {
                lower: g[7],
                upper: g[7],
                fixed: true,
                value: g[7],
            },
            _ => ParamSpec {
                lower: g[k] / spread,
                upper: g[k] * spread,
                fixed: false,
                value: g[k],
            },
        })
        .collect()
}
