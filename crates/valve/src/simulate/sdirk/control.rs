//! diffsol's step control for SDIRK methods: the Newton convergence test, the Jacobian
//! update schedule, the step-size controller and its limits, the weighted norm and the
//! initial step size.
#![allow(clippy::float_cmp, clippy::needless_range_loop)]

use super::System;

/// What a Jacobian update is for (diffsol's `SolverState`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Cause {
    StepSuccess,
    FirstConvergenceFail,
    SecondConvergenceFail,
    ErrorTestFail,
}

/// diffsol's Newton convergence test (`diffsol_nl::Convergence`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Convergence {
    pub tol: f64,
    pub max_iter: usize,
    pub niter: usize,
    pub old_norm: Option<f64>,
    pub eta: f64,
}

pub(crate) enum Status {
    Converged,
    Diverged,
    Continue,
}

fn root_fast(x: f64, n: usize) -> f64 {
    match n {
        1 => x,
        2 => x.sqrt(),
        3 => x.cbrt(),
        4 => x.sqrt().sqrt(),
        _ => x.powf(1.0 / n as f64),
    }
}

impl Convergence {
    pub(crate) fn reset_eta(&mut self) {
        self.eta = 20f64.powf(1.25);
    }
    pub(crate) fn reset_eta_timestep_change(&mut self) {
        self.eta = 100f64.powf(1.25);
    }
    #[inline]
    pub(crate) fn check_new_iteration(&mut self, norm: f64) -> Status {
        self.niter += 1;
        let rate = self
            .old_norm
            .map(|old| root_fast(norm / old, self.niter - 1));
        match rate {
            Some(rate) if rate < 1.0 => self.eta = rate / (1.0 - rate),
            Some(_) => {}
            None => {
                let min_eta = 1e4 * f64::EPSILON;
                if self.eta < min_eta {
                    self.eta = min_eta;
                }
                self.eta = self.eta.powf(0.8);
            }
        }
        if self.niter == 1 {
            self.old_norm = Some(norm);
        }
        if rate.is_none_or(|rate| rate < 1.0) && self.eta * norm < self.tol {
            return Status::Converged;
        }
        if let Some(rate) = rate {
            if rate > 0.9 {
                return Status::Diverged;
            }
            let left = i32::try_from(self.max_iter - self.niter).unwrap_or(i32::MAX);
            if rate.powi(left) / (1.0 - rate) * norm > self.tol {
                return Status::Diverged;
            }
        }
        Status::Continue
    }
}

/// diffsol's Jacobian update schedule (`JacobianUpdate`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Schedule {
    pub steps_since_jacobian: usize,
    pub steps_since_rhs_jacobian: usize,
    pub h_at_last_update: f64,
    pub threshold: f64,
    pub threshold_rhs: f64,
    pub after_steps: usize,
    pub after_steps_rhs: usize,
}

impl Schedule {
    pub(crate) fn update_jacobian(&mut self, h: f64) {
        self.steps_since_jacobian = 0;
        self.h_at_last_update = h;
    }
    pub(crate) fn update_rhs_jacobian(&mut self, h: f64) {
        self.steps_since_rhs_jacobian = 0;
        self.update_jacobian(h);
    }
    pub(crate) fn check_jacobian(&self, h: f64, cause: Cause) -> bool {
        match cause {
            Cause::StepSuccess => {
                self.steps_since_jacobian >= self.after_steps
                    || (h / self.h_at_last_update - 1.0).abs() > self.threshold
            }
            Cause::FirstConvergenceFail | Cause::SecondConvergenceFail => {
                h != self.h_at_last_update
            }
            Cause::ErrorTestFail => true,
        }
    }
    pub(crate) fn check_rhs_jacobian(&self, h: f64, cause: Cause) -> bool {
        match cause {
            Cause::StepSuccess => self.steps_since_rhs_jacobian >= self.after_steps_rhs,
            Cause::FirstConvergenceFail => {
                (h / self.h_at_last_update - 1.0).abs() < self.threshold_rhs
            }
            Cause::SecondConvergenceFail => self.steps_since_rhs_jacobian > 0,
            Cause::ErrorTestFail => false,
        }
    }
}

/// Limits and gains of the step (diffsol's `SdirkConfig` and `OdeSolverOptions`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Limits {
    pub max_steps: usize,
    pub min_timestep: f64,
    pub max_error_test_failures: usize,
    pub max_newton_fails: usize,
    pub max_growth: f64,
    pub min_growth: f64,
    pub max_shrink: f64,
    pub min_shrink: f64,
    pub pi_integral: f64,
    pub pi_proportional: f64,
}

impl Limits {
    /// diffsol's step-size factor: a PI (or P) controller with safety, dead zone and limits.
    pub(crate) fn factor(
        &self,
        error: f64,
        prev_error: Option<f64>,
        safety_factor: f64,
        order: usize,
    ) -> f64 {
        let l = self;
        let safety = 0.9 * safety_factor;
        let order = (order + 1) as f64;
        let ki = l.pi_integral / order;
        let raw = if l.pi_proportional == 0.0 {
            error.powf(-ki)
        } else {
            match prev_error {
                Some(prev) => {
                    let kp = l.pi_proportional / order;
                    error.powf(-(ki + kp)) * prev.powf(kp)
                }
                None => error.powf(-ki),
            }
        };
        let mut factor = safety * raw;
        if factor.is_nan() {
            return l.min_shrink;
        }
        if factor > l.max_shrink && factor < l.min_growth {
            factor = 1.0;
        }
        if factor < l.min_shrink {
            factor = l.min_shrink;
        }
        if factor > l.max_growth {
            factor = l.max_growth;
        }
        factor
    }
}

/// The denominators of [`squared_norm`]'s weights, `|y_i| rtol + atol_i`.
#[inline]
pub(crate) fn error_scale<const N: usize>(y: &[f64; N], atol: &[f64; N], rtol: f64) -> [f64; N] {
    std::array::from_fn(|i| y[i].abs() * rtol + atol[i])
}

/// [`squared_norm`] with the weights' denominators given.
#[inline]
pub(crate) fn weighted_norm<const N: usize>(x: &[f64; N], scale: &[f64; N]) -> f64 {
    let mut norm = 0.0;
    for i in 0..N {
        let term = x[i] / scale[i];
        norm += term * term;
    }
    norm / N as f64
}

/// [`weighted_norm`] by multiplications with the weights' reciprocals `1 / scale_i` (the
/// fixed-size stepper's own arithmetic: equal to rounding, without the divisions).
#[inline]
pub(crate) fn reciprocal_weighted_norm<const N: usize>(x: &[f64; N], inv_scale: &[f64; N]) -> f64 {
    let mut norm = 0.0;
    for i in 0..N {
        let term = x[i] * inv_scale[i];
        norm += term * term;
    }
    norm * (1.0 / N as f64)
}

/// The weighted mean square `sum_i (x_i / (|y_i| rtol + atol_i))^2 / N` (diffsol's
/// `squared_norm`).
#[inline]
pub(crate) fn squared_norm<const N: usize>(
    x: &[f64; N],
    y: &[f64; N],
    atol: &[f64; N],
    rtol: f64,
) -> f64 {
    let mut norm = 0.0;
    for i in 0..N {
        let term = x[i] / (y[i].abs() * rtol + atol[i]);
        norm += term * term;
    }
    norm / N as f64
}

/// diffsol's initial step size (`set_step_size`): from the scaled sizes of the state, its
/// derivative and the derivative's change over a trial step `h0`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn initial_step<S: System<N>, const N: usize>(
    sys: &S,
    y0: &[f64; N],
    f0: &[f64; N],
    t0: f64,
    h0: f64,
    atol: &[f64; N],
    rtol: f64,
    order: usize,
) -> f64 {
    let negative = h0 < 0.0;
    let d0 = squared_norm(y0, y0, atol, rtol).sqrt();
    let d1 = squared_norm(f0, y0, atol, rtol).sqrt();
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * (d0 / d1)
    };
    let (hs, t1) = if negative {
        (-h0, t0 - h0)
    } else {
        (h0, t0 + h0)
    };
    let y1: [f64; N] = std::array::from_fn(|i| f0[i] * hs + y0[i]);
    let mut f1 = [0.0; N];
    sys.rhs(&y1, t1, &mut f1);
    let df: [f64; N] = std::array::from_fn(|i| f1[i] - f0[i]);
    let d2 = squared_norm(&df, y0, atol, rtol).sqrt() / h0.abs();
    let max_d = if d2 < d1 { d1 } else { d2 };
    let h1 = if max_d < 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / max_d).powf(1.0 / (1.0 + order as f64))
    };
    let mut h = 100.0 * h0;
    if h > h1 {
        h = h1;
    }
    if negative { -h } else { h }
}
