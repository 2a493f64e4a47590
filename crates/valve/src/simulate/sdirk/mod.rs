//! diffsol's singly diagonally implicit Runge–Kutta stepper (`diffsol::Sdirk`, with its
//! tableaux ESDIRK3(4) and TR-BDF2) for a system whose size is known when compiling.
//!
//! diffsol's generic stepper works on dynamically sized, batch-aware vectors: on the
//! valve's 7 states most of its time went to the bookkeeping of ~90 small vector
//! operations per step, not to arithmetic (issue 18). This is the same algorithm on
//! `[f64; N]` — the tableau from `diffsol::Tableau`, the stage predictor, the Newton
//! iteration and its convergence test, the filtered error estimate, the step-size
//! controller and dead zone, the Jacobian update schedule, the stop-time handling and
//! the dense output — written operation for operation as diffsol does them, so with
//! [`Variant::Diffsol`] it takes exactly the steps diffsol takes (the unit tests compare
//! every statistic and every state bit for bit).
//!
//! The default ([`Variant::Fast`]) departs from diffsol in three places (issue 18): where
//! each stage's Newton iteration starts (about a fifth fewer Newton iterations at the same
//! accuracy against a tight-tolerance reference), error norms that multiply by the
//! weights' reciprocals instead of dividing by the weights (equal to rounding), and Newton
//! systems solved by an explicit inverse of the Newton matrix. The divisions and the
//! substitutions were the Newton iteration's critical path. It also takes two of
//! diffsol's decisions without the `pow` behind them, and takes them the same way: the
//! first Newton iteration's convergence test and the controller's dead zone.
//!
//! Exact float comparisons are diffsol's (a step size equal to the one the Newton matrix
//! was made for, structural zeros of a tableau, a controller factor of exactly one), and
//! the kernels index their fixed-size arrays by position.
#![allow(clippy::float_cmp, clippy::needless_range_loop)]

mod control;
mod output;
mod tableau;

use super::lu::{DenseLu, Inverse};
use control::{
    Cause, Convergence, DEAD_ZONES, Limits, Schedule, Status, error_scale, initial_step,
    reciprocal_weighted_norm, weighted_norm,
};
use diffsol::error::OdeSolverError;
use diffsol::{DiffsolError, OdeSolverOptions, Tableau};
use tableau::{Coefficients, MAX_STAGES};

/// `x' = f(x, t)` with its Jacobian, for the stepper.
pub(crate) trait System<const N: usize> {
    /// `f(x, t)`.
    fn rhs(&self, x: &[f64; N], t: f64, out: &mut [f64; N]);
    /// `df/dx (x, t)`, row-major (`j[row][col]`).
    fn jacobian(&self, x: &[f64; N], t: f64) -> [[f64; N]; N];
}

/// Integrator statistics (diffsol's `OdeSolverStatistics`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Statistics {
    pub steps: usize,
    pub error_test_failures: usize,
    pub nonlinear_solver_iterations: usize,
    pub nonlinear_solver_fails: usize,
    pub linear_solver_setups: usize,
}

impl From<Statistics> for super::SolverStats {
    /// The counts the stepper keeps (the evaluation counts are the system's).
    fn from(s: Statistics) -> Self {
        Self {
            steps: s.steps,
            error_test_failures: s.error_test_failures,
            newton_iterations: s.nonlinear_solver_iterations,
            jacobian_setups: s.linear_solver_setups,
            ..Self::default()
        }
    }
}

/// diffsol's algorithm step for step, or the stepper's faster variant of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Variant {
    /// diffsol's, operation for operation (kept to test against diffsol bit for bit): the
    /// first implicit stage from `h f(y_n)`, each later one from the two increments before
    /// it, `(1 + c) k_{i-1} - c k_{i-2}` with `c = (c_i - c_{i-2}) / (c_{i-1} - c_{i-2})`;
    /// norms that divide by the error weights; Newton systems solved by the LU's
    /// substitutions.
    #[cfg_attr(not(test), allow(dead_code))]
    Diffsol,
    /// The default (issue 18):
    /// * the first implicit stage from the derivative extrapolated linearly from the last
    ///   two accepted states, `h (f_n + c_1 h (f_n - f_{n-1}) / h_{n-1})`; each later one
    ///   from the polynomial in `c` through all the step's increments before it. Both
    ///   follow the solution to higher order than diffsol's, so more stages converge in
    ///   one iteration;
    /// * norms that multiply by the weights' reciprocals (equal to rounding);
    /// * Newton systems solved by the Newton matrix's inverse, made once per
    ///   factorisation ([`super::super::lu::Inverse`]): one matrix–vector product instead
    ///   of a chain of substitutions;
    /// * the same convergence tests and step-size factors as diffsol's with most of their
    ///   `pow`s left out: the rate estimate's `eta^0.8` at each first iteration deferred
    ///   and bounded ([`control::Convergence::new`]), and the dead zone decided on the
    ///   error itself ([`control::Limits::dead_zones`]).
    Fast,
}

/// Why [`Sdirk::step`] returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stop {
    /// An internal step.
    Step,
    /// The stop time was reached (the time is exactly it).
    Tstop,
}

/// The SDIRK stepper on `N` states.
#[derive(Clone)]
pub(crate) struct Sdirk<'s, S: System<N>, const N: usize> {
    sys: &'s S,
    k: Coefficients,
    limits: Limits,
    rtol: f64,
    atol: [f64; N],
    variant: Variant,
    /// The derivative at the previous accepted state and the step that followed it (0
    /// before the first), for the first stage's [`Variant::Fast`].
    dy_prev: [f64; N],
    h_prev: f64,
    /// The error weights' denominators `|y_i| rtol + atol_i` at the accepted state, and
    /// their reciprocals.
    scale: [f64; N],
    inv_scale: [f64; N],
    // The accepted state.
    t: f64,
    h: f64,
    y: [f64; N],
    dy: [f64; N],
    /// The stage increments `h f_i` of the last accepted step (columns).
    diff: [[f64; N]; MAX_STAGES],
    /// The start of the last accepted step.
    t_old: f64,
    y_old: [f64; N],
    /// Work space of a step attempt.
    work: [[f64; N]; MAX_STAGES],
    work_y: [f64; N],
    work_dy: [f64; N],
    /// The right-hand-side Jacobian the Newton matrix is made of.
    rhs_jac: [[f64; N]; N],
    lu: DenseLu<N>,
    /// The Newton matrix's inverse ([`Variant::Fast`]); `None` on a zero pivot.
    inverse: Option<Inverse<N>>,
    jacobian_set: bool,
    /// The step size of the Newton operator `x - h f(phi + gamma x)`.
    op_h: f64,
    conv: Convergence,
    schedule: Schedule,
    prev_error: Option<f64>,
    tstop: Option<f64>,
    stats: Statistics,
}

/// No system: the type of a stepper kept between calls ([`Sdirk::detach`]), whose
/// system is given again before it steps ([`Sdirk::attach`]). Never evaluated: its
/// right-hand side and Jacobian are NaN, which no step accepts.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Detached;

impl<const N: usize> System<N> for Detached {
    fn rhs(&self, _x: &[f64; N], _t: f64, out: &mut [f64; N]) {
        out.fill(f64::NAN);
    }
    fn jacobian(&self, _x: &[f64; N], _t: f64) -> [[f64; N]; N] {
        [[f64::NAN; N]; N]
    }
}

impl<'s, S: System<N>, const N: usize> Sdirk<'s, S, N> {
    /// The same stepper on another system (every other part of its state unchanged).
    fn rebind<'t, T: System<N>>(self, sys: &'t T) -> Sdirk<'t, T, N> {
        macro_rules! moved {
            ($($f:ident),*) => {{
                let Sdirk { sys: _, $($f),* } = self;
                Sdirk { sys, $($f),* }
            }};
        }
        moved!(
            k,
            limits,
            rtol,
            atol,
            variant,
            dy_prev,
            h_prev,
            scale,
            inv_scale,
            t,
            h,
            y,
            dy,
            diff,
            t_old,
            y_old,
            work,
            work_y,
            work_dy,
            rhs_jac,
            lu,
            inverse,
            jacobian_set,
            op_h,
            conv,
            schedule,
            prev_error,
            tstop,
            stats
        )
    }

    /// The stepper without its system, to keep between calls whose system changes (a
    /// co-simulation's demand history): [`Sdirk::attach`] continues it exactly.
    pub(crate) fn detach(self) -> Sdirk<'static, Detached, N> {
        self.rebind(&Detached)
    }
}

impl<const N: usize> Sdirk<'static, Detached, N> {
    /// Continue a [`Sdirk::detach`]ed stepper on `sys`.
    pub(crate) fn attach<T: System<N>>(self, sys: &T) -> Sdirk<'_, T, N> {
        self.rebind(sys)
    }
}

impl<'s, S: System<N>, const N: usize> Sdirk<'s, S, N> {
    /// The stepper at `(t0, y0)` with diffsol's initial step-size heuristic from `h0`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        sys: &'s S,
        tableau: &Tableau<f64>,
        y0: [f64; N],
        t0: f64,
        h0: f64,
        rtol: f64,
        atol: [f64; N],
        options: &OdeSolverOptions<f64>,
        variant: Variant,
    ) -> Result<Self, DiffsolError> {
        let k = Coefficients::of(tableau)?;
        let mut dy = [0.0; N];
        sys.rhs(&y0, t0, &mut dy);
        let h = initial_step(sys, &y0, &dy, t0, h0, &atol, rtol, k.order);
        let scale = error_scale(&y0, &atol, rtol);
        let limits = Limits {
            max_steps: options.max_number_timesteps,
            min_timestep: options.min_timestep,
            max_error_test_failures: options.max_error_test_failures,
            max_newton_fails: options.max_nonlinear_solver_failures,
            max_growth: options.max_timestep_growth.unwrap_or(2.0),
            min_growth: options.min_timestep_growth.unwrap_or(2.0),
            max_shrink: options.max_timestep_shrink.unwrap_or(0.9),
            min_shrink: options.min_timestep_shrink.unwrap_or(0.5),
            pi_integral: options.pi_control_integral,
            pi_proportional: options.pi_control_proportional,
            dead_zone: [(0.0, 0.0); DEAD_ZONES],
        };
        let limits = match variant {
            Variant::Diffsol => limits,
            Variant::Fast => limits.dead_zones(options.max_nonlinear_solver_iterations, k.order),
        };
        let mut schedule = Schedule {
            steps_since_jacobian: 0,
            steps_since_rhs_jacobian: 0,
            h_at_last_update: 1.0,
            threshold: options.threshold_to_update_jacobian,
            threshold_rhs: options.threshold_to_update_rhs_jacobian,
            after_steps: options.update_jacobian_after_steps,
            after_steps_rhs: options.update_rhs_jacobian_after_steps,
        };
        schedule.update_jacobian(h);
        schedule.update_rhs_jacobian(h);
        Ok(Self {
            sys,
            k,
            limits,
            rtol,
            atol,
            scale,
            inv_scale: scale.map(|s| 1.0 / s),
            variant,
            dy_prev: dy,
            h_prev: 0.0,
            t: t0,
            h,
            y: y0,
            dy,
            diff: [[0.0; N]; MAX_STAGES],
            t_old: t0,
            y_old: y0,
            work: [[0.0; N]; MAX_STAGES],
            work_y: y0,
            work_dy: dy,
            rhs_jac: [[0.0; N]; N],
            lu: DenseLu::default(),
            inverse: None,
            jacobian_set: false,
            op_h: h,
            conv: Convergence::new(
                options.nonlinear_solver_tolerance,
                options.max_nonlinear_solver_iterations,
                variant == Variant::Fast,
            ),
            schedule,
            prev_error: None,
            tstop: None,
            stats: Statistics::default(),
        })
    }

    /// Time of the accepted state, s.
    pub(crate) fn t(&self) -> f64 {
        self.t
    }

    /// The accepted state.
    pub(crate) fn y(&self) -> &[f64; N] {
        &self.y
    }

    /// Statistics so far.
    pub(crate) fn statistics(&self) -> Statistics {
        self.stats
    }

    /// The weighted mean square of `x` at the accepted state: diffsol's divisions by the
    /// weights with [`Variant::Diffsol`], otherwise multiplications by their reciprocals
    /// (the divisions sat on the Newton iteration's critical path; issue 18).
    #[inline(always)]
    fn norm<const FAST: bool>(&self, x: &[f64; N]) -> f64 {
        if FAST {
            reciprocal_weighted_norm(x, &self.inv_scale)
        } else {
            weighted_norm(x, &self.scale)
        }
    }

    /// `(I - gamma h J)^-1 b` in place (the variant's way); `false` on a zero pivot.
    #[inline(always)]
    fn solve<const FAST: bool>(&self, b: &mut [f64; N]) -> bool {
        match (FAST, &self.inverse) {
            (false, _) => self.lu.solve(b),
            (true, Some(inv)) => {
                *b = inv.apply(b);
                true
            }
            (true, None) => false,
        }
    }

    /// The Newton matrix `I - gamma h J` for the operator's `h`, factored.
    fn factor_newton_matrix(&mut self) {
        let b = -(self.k.gamma * self.op_h);
        let j = &self.rhs_jac;
        let cols: [[f64; N]; N] = std::array::from_fn(|c| {
            std::array::from_fn(|r| if r == c { 1.0 } else { 0.0 } + b * j[r][c])
        });
        self.lu.factor(&cols);
        if self.variant == Variant::Fast {
            self.inverse = self.lu.inverse();
        }
        self.jacobian_set = true;
        self.stats.linear_solver_setups += 1;
    }

    fn reset_etas(&mut self) {
        self.conv.reset_eta();
    }

    /// diffsol's `jacobian_updates_at(h, cause, None)`: the right-hand-side Jacobian at the
    /// accepted state and/or the Newton matrix for `h`, as the schedule says.
    fn jacobian_updates(&mut self, h: f64, cause: Cause) {
        if self.schedule.check_rhs_jacobian(h, cause) {
            self.rhs_jac = self.sys.jacobian(&self.y, self.t);
            self.factor_newton_matrix();
            self.schedule.update_rhs_jacobian(h);
            self.reset_etas();
        } else if self.schedule.check_jacobian(h, cause) {
            self.factor_newton_matrix();
            self.schedule.update_jacobian(h);
            self.reset_etas();
        }
    }

    /// The implicit stages `1..STAGES` of an attempt with step `h` (the first is explicit);
    /// `false` at the first whose Newton iteration fails.
    #[inline(always)]
    fn stages<const FAST: bool, const STAGES: usize>(&mut self, h: f64) -> bool {
        (STAGES < 2 || self.stage::<FAST, 1>(h).is_ok())
            && (STAGES < 3 || self.stage::<FAST, 2>(h).is_ok())
            && (STAGES < 4 || self.stage::<FAST, 3>(h).is_ok())
    }

    /// The error estimate `sum_j d_j diff_j` of an attempt of `STAGES` stages.
    #[inline(always)]
    fn estimate<const STAGES: usize>(&self) -> [f64; N] {
        let mut e = [0.0; N];
        for (r, er) in e.iter_mut().enumerate() {
            let mut acc = self.work[0][r] * self.k.d[0];
            for j in 1..STAGES {
                acc += self.work[j][r] * self.k.d[j];
            }
            *er = acc;
        }
        e
    }

    /// The start of stage `I`'s Newton iteration.
    #[inline(always)]
    fn predict<const FAST: bool, const I: usize>(&self, h: f64) -> [f64; N] {
        let mut x = [0.0; N];
        match (FAST, I) {
            (true, 1) if self.h_prev > 0.0 => {
                let c1h = self.k.c[1] * h;
                for r in 0..N {
                    let slope = (self.dy[r] - self.dy_prev[r]) / self.h_prev;
                    x[r] = h * (self.dy[r] + c1h * slope);
                }
            }
            (_, 1) => x = self.work[0],
            (false, _) => {
                let (w0, w1) = self.k.predictor[I];
                for (r, xr) in x.iter_mut().enumerate() {
                    *xr = self.work[I - 1][r] * w1 + self.work[I - 2][r] * w0;
                }
            }
            (true, _) => {
                let w = &self.k.interpolation[I];
                for (r, xr) in x.iter_mut().enumerate() {
                    let mut acc = w[0] * self.work[0][r];
                    for j in 1..I {
                        acc += w[j] * self.work[j][r];
                    }
                    *xr = acc;
                }
            }
        }
        x
    }

    /// Stage `I` of an attempt with step `h`: Newton's method on
    /// `x - h f(phi + gamma x) = 0`, `x` the stage increment.
    #[inline(always)]
    fn stage<const FAST: bool, const I: usize>(&mut self, h: f64) -> Result<(), ()> {
        let i = I;
        let (gamma, a) = (self.k.gamma, &self.k.a[i]);
        let t = self.t + self.k.c[i] * h;
        // phi = y + sum_{j<i} a_ij diff_j (diffsol's `gemv_cols`, summed in its order).
        let mut phi = [0.0; N];
        for (r, p) in phi.iter_mut().enumerate() {
            let mut acc = self.work[0][r] * a[0] + self.y[r];
            for j in 1..i {
                acc += self.work[j][r] * a[j];
            }
            *p = acc;
        }
        let mut x = self.predict::<FAST, I>(h);
        if !self.jacobian_set {
            self.rhs_jac = self.sys.jacobian(&self.y, self.t);
            self.factor_newton_matrix();
        }
        // Newton iteration (diffsol's `newton_iteration` with no line search).
        self.conv.niter = 0;
        self.conv.old_norm = None;
        let neg_h = -self.op_h;
        let mut tmp = [0.0; N];
        let mut f = [0.0; N];
        let mut result = Err(());
        for _ in 0..self.conv.max_iter {
            for r in 0..N {
                tmp[r] = phi[r] + gamma * x[r];
            }
            self.sys.rhs(&tmp, t, &mut f);
            let mut delta = [0.0; N];
            for r in 0..N {
                delta[r] = x[r] + neg_h * f[r];
            }
            if !self.solve::<FAST>(&mut delta) {
                break;
            }
            for r in 0..N {
                x[r] -= delta[r];
            }
            let norm = self.norm::<FAST>(&delta).sqrt();
            match self.conv.check_new_iteration(norm) {
                Status::Continue => continue,
                Status::Converged => {
                    result = Ok(());
                    break;
                }
                Status::Diverged => break,
            }
        }
        self.stats.nonlinear_solver_iterations += self.conv.niter;
        result?;
        for r in 0..N {
            self.work_y[r] = phi[r] + gamma * x[r];
        }
        self.work_dy = x;
        self.work[i] = x;
        Ok(())
    }

    /// One accepted step (diffsol's `Sdirk::step`).
    pub(crate) fn step(&mut self) -> Result<Stop, DiffsolError> {
        match (self.variant, self.k.s) {
            (Variant::Fast, 2) => self.step_with::<true, 2>(),
            (Variant::Fast, 3) => self.step_with::<true, 3>(),
            (Variant::Fast, _) => self.step_with::<true, 4>(),
            (Variant::Diffsol, 2) => self.step_with::<false, 2>(),
            (Variant::Diffsol, 3) => self.step_with::<false, 3>(),
            (Variant::Diffsol, _) => self.step_with::<false, 4>(),
        }
    }

    /// [`Sdirk::step`] for a tableau of `STAGES` stages, [`Variant::Fast`] or not (one
    /// function each, so that only the running variant's and tableau's code is in the
    /// loop: a third of the single function's 40 KB).
    #[inline(never)]
    fn step_with<const FAST: bool, const STAGES: usize>(&mut self) -> Result<Stop, DiffsolError> {
        if self.stats.steps >= self.limits.max_steps {
            return Err(OdeSolverError::TooManyTimesteps {
                time: self.t,
                num_steps: self.stats.steps,
            }
            .into());
        }
        let mut h = self.h;
        if h.abs() < self.limits.min_timestep {
            return Err(OdeSolverError::StepSizeTooSmall { time: self.t }.into());
        }
        self.op_h = h;
        let (mut attempts, mut newton_failures) = (0, 0);
        let mut updated_jacobian = false;
        let (factor, error) = 'step: loop {
            for r in 0..N {
                self.work[0][r] = h * self.dy[r];
            }
            let solved = self.stages::<FAST, STAGES>(h);
            {
                if !solved {
                    if !updated_jacobian {
                        updated_jacobian = true;
                        self.jacobian_updates(h, Cause::FirstConvergenceFail);
                    } else {
                        h *= 0.3;
                        self.conv.reset_eta_timestep_change();
                        self.op_h = h;
                        self.jacobian_updates(h, Cause::SecondConvergenceFail);
                    }
                    self.prev_error = None;
                    newton_failures += 1;
                    self.stats.nonlinear_solver_fails += 1;
                    if newton_failures > self.limits.max_newton_fails {
                        return Err(OdeSolverError::TooManyNonlinearSolverFailures {
                            time: self.t,
                            num_failures: newton_failures,
                        }
                        .into());
                    }
                    if h.abs() < self.limits.min_timestep {
                        return Err(OdeSolverError::StepSizeTooSmall { time: self.t }.into());
                    }
                    continue 'step;
                }
            }
            // The error estimate, filtered through the Newton matrix.
            let mut e = self.estimate::<STAGES>();
            if !self.solve::<FAST>(&mut e) {
                return Err(DiffsolError::from(diffsol::LaError::from(
                    diffsol_la::error::LinearSolverError::LuSolveFailed,
                )));
            }
            let error = self.norm::<FAST>(&e);
            let factor = self.limits.factor(
                error,
                self.prev_error,
                self.conv.niter,
                self.conv.max_iter,
                self.k.order,
            );
            if error < 1.0 {
                break (factor, error);
            }
            h *= factor;
            self.conv.reset_eta_timestep_change();
            self.op_h = h;
            self.jacobian_updates(h, Cause::ErrorTestFail);
            attempts += 1;
            self.prev_error = None;
            self.stats.error_test_failures += 1;
            if attempts >= self.limits.max_error_test_failures {
                return Err(OdeSolverError::TooManyErrorTestFailures {
                    time: self.t,
                    num_failures: attempts,
                }
                .into());
            }
            if h.abs() < self.limits.min_timestep {
                return Err(OdeSolverError::StepSizeTooSmall { time: self.t }.into());
            }
        };
        let new_h = h * factor;
        if factor != 1.0 {
            self.conv.reset_eta_timestep_change();
        }
        self.op_h = new_h;
        self.prev_error = Some(error);
        // Accept: the last stage is the new state (stiffly accurate), its increment / h
        // the derivative the next step starts from.
        let inv_h = 1.0 / h;
        self.t_old = self.t;
        self.y_old = self.y;
        self.t += h;
        self.h = new_h;
        self.y = self.work_y;
        self.scale = error_scale(&self.y, &self.atol, self.rtol);
        self.inv_scale = self.scale.map(|s| 1.0 / s);
        self.dy_prev = self.dy;
        self.h_prev = h;
        for r in 0..N {
            self.dy[r] = self.work_dy[r] * inv_h;
        }
        self.diff = self.work;
        self.stats.steps += 1;
        let mut stop = Stop::Step;
        if let Some(tstop) = self.tstop
            && self.handle_tstop(tstop)?
        {
            self.tstop = None;
            stop = Stop::Tstop;
        }
        self.jacobian_updates(new_h, Cause::StepSuccess);
        self.schedule.steps_since_jacobian += 1;
        self.schedule.steps_since_rhs_jacobian += 1;
        Ok(stop)
    }

    /// Whether the state is at `tstop` (snapped onto it); otherwise shortens the next step
    /// so as not to pass it.
    fn handle_tstop(&mut self, tstop: f64) -> Result<bool, DiffsolError> {
        let troundoff = 100.0 * f64::EPSILON * (self.t.abs() + self.h.abs());
        if (self.t - tstop).abs() <= troundoff {
            self.t = tstop;
            return Ok(true);
        }
        if (self.h > 0.0 && tstop < self.t - troundoff)
            || (self.h < 0.0 && tstop > self.t + troundoff)
        {
            return Err(OdeSolverError::StopTimeBeforeCurrentTime {
                stop_time: tstop,
                state_time: self.t,
            }
            .into());
        }
        if (self.h > 0.0 && self.t + self.h > tstop + troundoff)
            || (self.h < 0.0 && self.t + self.h < tstop - troundoff)
        {
            let factor = (tstop - self.t) / self.h;
            self.h *= factor;
        }
        Ok(false)
    }

    /// Stop exactly at `tstop` (diffsol's `set_stop_time`).
    pub(crate) fn set_stop_time(&mut self, tstop: f64) -> Result<(), DiffsolError> {
        self.tstop = Some(tstop);
        if self.handle_tstop(tstop)? {
            self.tstop = None;
            return Err(OdeSolverError::StopTimeAtCurrentTime.into());
        }
        Ok(())
    }

    /// The dense output at `t` within the last step.
    pub(crate) fn interpolate(&self, t: f64, out: &mut [f64; N]) -> Result<(), DiffsolError> {
        let forward = self.h > 0.0;
        if (forward && (t > self.t || t < self.t_old))
            || (!forward && (t < self.t || t > self.t_old))
        {
            return Err(OdeSolverError::InterpolationTimeOutsideCurrentStep.into());
        }
        output::Step {
            k: &self.k,
            t0: self.t_old,
            t1: self.t,
            u0: &self.y_old,
            u1: &self.y,
            diff: &self.diff,
        }
        .at(t, out);
        Ok(())
    }
}
