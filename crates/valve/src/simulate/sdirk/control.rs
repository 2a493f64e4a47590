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
    /// The rate estimate, or with `lazy` its base: the estimate is `eta^(0.8^pending)`.
    pub eta: f64,
    /// Whether the first iterations' `eta^0.8` are deferred (see [`Convergence::new`]).
    pub lazy: bool,
    /// The powers `0.8` not yet applied to `eta` (below [`DEFERRED`]).
    pub pending: usize,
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

/// The least rate estimate diffsol's test keeps (its estimate is raised to this first).
const MIN_ETA: f64 = 1e4 * f64::EPSILON;

/// The number of deferred powers from which `eta^(0.8^k)` rounds to 1 for every `eta` the
/// test keeps ([`MIN_ETA`] to `rate / (1 - rate) < 1 / eps`, so `|ln eta| < 37`, and
/// `37 * 0.8^200 < 2e-18`, below half an ulp of 1).
const DEFERRED: usize = 200;

/// `0.8^k` for `k < DEFERRED`.
static POW08: [f64; DEFERRED] = {
    let mut t = [1.0; DEFERRED];
    let mut k = 1;
    while k < DEFERRED {
        t[k] = t[k - 1] * 0.8;
        k += 1;
    }
    t
};

/// Bounds `(lo, hi)` on `x^a` for `x > 0` and `a` in `[0, 1]` without a power: `x^a` is
/// convex in `a`, so it lies below its chord `(1 - a) + a x`, and `(1 / x)^a` below its
/// own, so `x^a >= x / (a + (1 - a) x)`. Both meet `x^a` at `a = 0` and `a = 1`, and
/// both are sums of positive terms (no cancellation).
#[inline(always)]
pub(crate) fn power_bounds(x: f64, a: f64) -> (f64, f64) {
    let b = 1.0 - a;
    (x / (a + b * x), b + a * x)
}

/// [`power_bounds`] on the square root `r`, which is nearer 1 (so the bounds are closer):
/// `x^a = r^(2a)` or `r r^(2a - 1)`.
#[inline(always)]
pub(crate) fn refined_power_bounds(x: f64, a: f64) -> (f64, f64) {
    let r = x.sqrt();
    if a <= 0.5 {
        power_bounds(r, 2.0 * a)
    } else {
        let (lo, hi) = power_bounds(r, 2.0 * a - 1.0);
        (r * lo, r * hi)
    }
}

impl Convergence {
    /// diffsol's test (`lazy` false) or the same test with the rate estimate's `eta^0.8` at
    /// each first iteration deferred (issue 18: these `pow`s were a tenth of the run).
    /// After `k` first iterations the estimate is `eta^(0.8^k)`, and the test
    /// `eta^(0.8^k) norm < tol` is decided by [`power_bounds`] on it, then on its square
    /// root's; only when `norm` falls between the second bounds is the power taken (once
    /// for all `k`: 9 % of the first iterations of the 1 s benchmark run). The decisions
    /// are diffsol's but for a norm within rounding of the threshold; the estimate
    /// differs from diffsol's chain of powers by rounding.
    pub(crate) fn new(tol: f64, max_iter: usize, lazy: bool) -> Self {
        Self {
            tol,
            max_iter,
            niter: 0,
            old_norm: None,
            eta: 20f64.powf(1.25),
            lazy,
            pending: 0,
        }
    }
    pub(crate) fn reset_eta(&mut self) {
        self.eta = 20f64.powf(1.25);
        self.pending = 0;
    }
    pub(crate) fn reset_eta_timestep_change(&mut self) {
        self.eta = 100f64.powf(1.25);
        self.pending = 0;
    }
    /// The rate estimate with its deferred powers applied.
    #[cold]
    #[inline(never)]
    fn settle(&mut self) -> f64 {
        if self.pending > 0 {
            self.eta = self.eta.powf(POW08[self.pending]);
            self.pending = 0;
        }
        self.eta
    }
    /// The first iteration's test `eta^0.8 norm < tol` with the power deferred.
    #[inline(always)]
    fn first_converged(&mut self, norm: f64) -> bool {
        if self.pending == 0 && self.eta < MIN_ETA {
            self.eta = MIN_ETA;
        }
        self.pending += 1;
        if self.pending >= DEFERRED {
            (self.eta, self.pending) = (1.0, 0);
            return norm < self.tol;
        }
        let (x, a) = (self.eta, POW08[self.pending]);
        let decided = |(lo, hi): (f64, f64)| {
            if hi * norm < self.tol {
                Some(true)
            } else if lo * norm < self.tol {
                None
            } else {
                Some(false)
            }
        };
        if let Some(converged) = decided(power_bounds(x, a)) {
            return converged;
        }
        if let Some(converged) = decided(refined_power_bounds(x, a)) {
            return converged;
        }
        self.settle() * norm < self.tol
    }
    #[inline(always)]
    pub(crate) fn check_new_iteration(&mut self, norm: f64) -> Status {
        self.niter += 1;
        if self.lazy && self.old_norm.is_none() {
            self.old_norm = Some(norm);
            return if self.first_converged(norm) {
                Status::Converged
            } else {
                Status::Continue
            };
        }
        let rate = self
            .old_norm
            .map(|old| root_fast(norm / old, self.niter - 1));
        match rate {
            Some(rate) if rate < 1.0 => {
                self.eta = rate / (1.0 - rate);
                self.pending = 0;
            }
            Some(_) => {}
            None => {
                if self.eta < MIN_ETA {
                    self.eta = MIN_ETA;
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
    /// For each last stage's Newton iteration count, the open interval of errors whose
    /// factor falls in the dead zone (empty where not known); see [`Limits::dead_zones`].
    pub dead_zone: [(f64, f64); DEAD_ZONES],
}

/// The Newton iteration counts whose dead zone [`Limits::dead_zones`] keeps.
pub(crate) const DEAD_ZONES: usize = 16;

/// The Newton iteration's safety factor on the step (diffsol's), for `niter` iterations of
/// the last stage out of at most `max_iter`.
#[inline]
pub(crate) fn newton_safety(max_iter: usize, niter: usize) -> f64 {
    let max_iter = max_iter as f64;
    (2.0 * max_iter + 1.0) / (2.0 * max_iter + niter as f64)
}

impl Limits {
    /// The errors for which the integral controller's factor `s error^-ki` (`s` the
    /// safety for `niter` iterations) lies inside the dead zone `(max_shrink, min_growth)`
    /// and is replaced by 1: `((min_growth / s)^(-1/ki), (max_shrink / s)^(-1/ki))`, for
    /// `niter` below [`DEAD_ZONES`]. Most accepted steps fall there, so [`Limits::factor`]
    /// decides them by two comparisons instead of a `pow` (issue 18; the decision is the
    /// same but for errors within rounding of the bounds). Empty intervals for a PI
    /// controller, whose factor also depends on the previous error.
    pub(crate) fn dead_zones(mut self, max_iter: usize, order: usize) -> Self {
        let ki = self.pi_integral / (order + 1) as f64;
        self.dead_zone = std::array::from_fn(|niter| {
            if self.pi_proportional != 0.0 || ki.is_nan() || ki <= 0.0 || niter > max_iter {
                return (0.0, 0.0);
            }
            let safety = 0.9 * newton_safety(max_iter, niter);
            (
                (self.min_growth / safety).powf(-1.0 / ki),
                (self.max_shrink / safety).powf(-1.0 / ki),
            )
        });
        self
    }

    /// diffsol's step-size factor: a PI (or P) controller with safety, dead zone and
    /// limits, for the last stage's `niter` Newton iterations.
    pub(crate) fn factor(
        &self,
        error: f64,
        prev_error: Option<f64>,
        niter: usize,
        max_iter: usize,
        order: usize,
    ) -> f64 {
        let l = self;
        if let Some(&(lo, hi)) = l.dead_zone.get(niter)
            && lo < error
            && error < hi
        {
            return l.limit(1.0);
        }
        let safety = 0.9 * newton_safety(max_iter, niter);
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
        l.limit(factor)
    }

    /// `factor` held to `[min_shrink, max_growth]`.
    fn limit(&self, mut factor: f64) -> f64 {
        if factor < self.min_shrink {
            factor = self.min_shrink;
        }
        if factor > self.max_growth {
            factor = self.max_growth;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic uniform sample in [0, 1) (a 64-bit LCG's high bits).
    fn uniform(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn power_bounds_contain_the_power() {
        // Over the estimates the test keeps (1e4 eps to 1e16) and every deferred exponent,
        // both pairs of bounds hold within rounding (4 ulp), the refined pair inside the
        // first (to rounding), and they pinch the power at both ends.
        let slack = 4.0 * f64::EPSILON;
        let (mut pairs, mut narrower) = (0, 0);
        for i in 0..=300 {
            let x = (1e4 * f64::EPSILON) * 10f64.powf(i as f64 * 0.1);
            for &a in POW08.iter().skip(1).chain(&[0.5, 0.999]) {
                let p = x.powf(a);
                let (lo, hi) = power_bounds(x, a);
                let (rlo, rhi) = refined_power_bounds(x, a);
                for (l, h) in [(lo, hi), (rlo, rhi)] {
                    assert!(
                        l <= p * (1.0 + slack) && p <= h * (1.0 + slack),
                        "{x}^{a} = {p} not in [{l}, {h}]"
                    );
                }
                assert!(rlo >= lo * (1.0 - slack) && rhi <= hi * (1.0 + slack));
                pairs += 1;
                narrower += usize::from(rhi / rlo - 1.0 < 0.5 * (hi / lo - 1.0));
            }
            let (lo, hi) = power_bounds(x, 1.0);
            assert!((lo - x).abs() <= slack * x && (hi - x).abs() <= slack * x);
            assert_eq!(power_bounds(x, 0.0), (1.0, 1.0));
        }
        // The square root's bounds are at least twice as tight for most pairs.
        assert!(narrower > pairs / 2, "{narrower} of {pairs}");
    }

    #[test]
    fn deferred_powers_make_diffsols_decisions() {
        // Stages as the stepper runs them: a first iteration at a norm log-uniform over six
        // decades around the tolerance, sometimes a second at a rate below or above 1, and
        // now and then a reset. The deferred test must answer as diffsol's every time (a
        // norm within rounding of the threshold is improbable at these draws), and take
        // the power on a minority of first iterations.
        let mut state = 7;
        let tol = 0.2;
        let mut diffsol = Convergence::new(tol, 10, false);
        let mut lazy = Convergence::new(tol, 10, true);
        let (mut firsts, mut powers) = (0, 0);
        for _ in 0..200_000 {
            match uniform(&mut state) {
                u if u < 0.01 => {
                    diffsol.reset_eta();
                    lazy.reset_eta();
                }
                u if u < 0.02 => {
                    diffsol.reset_eta_timestep_change();
                    lazy.reset_eta_timestep_change();
                }
                _ => {}
            }
            for c in [&mut diffsol, &mut lazy] {
                c.niter = 0;
                c.old_norm = None;
            }
            let norm = tol * 10f64.powf(6.0 * uniform(&mut state) - 3.0);
            let pending = lazy.pending;
            let (a, b) = (
                diffsol.check_new_iteration(norm),
                lazy.check_new_iteration(norm),
            );
            firsts += 1;
            powers += usize::from(lazy.pending == 0 && pending + 1 < DEFERRED);
            assert_eq!(
                std::mem::discriminant(&a),
                std::mem::discriminant(&b),
                "first iteration at {norm}"
            );
            if matches!(a, Status::Continue) {
                let rate = 1.2 * uniform(&mut state);
                let (a, b) = (
                    diffsol.check_new_iteration(norm * rate),
                    lazy.check_new_iteration(norm * rate),
                );
                assert_eq!(
                    std::mem::discriminant(&a),
                    std::mem::discriminant(&b),
                    "rate {rate}"
                );
            }
        }
        assert!(
            powers < firsts / 2,
            "{powers} powers for {firsts} first iterations"
        );
    }

    #[test]
    fn dead_zone_decides_as_the_power() {
        // diffsol's defaults: growth limited to 2, shrink to 0.5, dead zone (0.9, 2), kI 0.5.
        let limits = Limits {
            max_steps: 1,
            min_timestep: 0.0,
            max_error_test_failures: 1,
            max_newton_fails: 1,
            max_growth: 2.0,
            min_growth: 2.0,
            max_shrink: 0.9,
            min_shrink: 0.5,
            pi_integral: 0.5,
            pi_proportional: 0.0,
            dead_zone: [(0.0, 0.0); DEAD_ZONES],
        };
        let zoned = limits.dead_zones(10, 3);
        let mut inside = 0;
        for niter in 0..=12 {
            for i in 0..=2000 {
                let error = 1e-8 * 10f64.powf(i as f64 * 0.005);
                let (a, b) = (
                    limits.factor(error, None, niter, 10, 3),
                    zoned.factor(error, None, niter, 10, 3),
                );
                assert_eq!(a, b, "error {error}, {niter} iterations");
                let (lo, hi) = zoned.dead_zone.get(niter).copied().unwrap_or((0.0, 0.0));
                inside += usize::from(lo < error && error < hi);
            }
        }
        // The zone spans a factor (2 / 0.9)^8 = 590 in error for each count up to 10.
        assert!(
            inside > 11 * 2 * 250,
            "{inside} errors inside the dead zones"
        );
    }
}
