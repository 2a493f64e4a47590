//! Co-simulation of the nonlinear valve: the diffsol ESDIRK3(4) (or TR-BDF2) integrator
//! carried from one communication step to the next.
//!
//! The integrator's state (solution, derivative, time, step size) is kept between
//! steps, so a new step continues where the last one ended instead of restarting with a
//! tiny step. Between communication points the integrator may run ahead of the
//! master's time — as far as the delayed demand is already known (`t_k + τ`) — and the
//! outputs at the communication point are the cubic Hermite interpolant of the step
//! that spans it (third-order like the method). If the master then changes a pressure
//! input, which acts without delay, the state is brought back to the communication
//! point by that same interpolant and the integrator continues from there with the new
//! pressures. A step that fails leaves the state as it was.

use crate::history::History;
use diffsol::{
    NalgebraLU, NalgebraMat, NalgebraVec, OdeBuilder, OdeSolverConfig, OdeSolverMethod,
    OdeSolverState, OdeSolverStopReason, RkState, Tableau,
};
use phsv_params::SolverMethod;
use phsv_valve::simulate::SolverStats;
use phsv_valve::{NSTATES, Ports, ValveError, ValveModel};
use std::cell::RefCell;

type State = RkState<NalgebraVec<f64>>;

/// One accepted integrator step: both ends with their derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    t0: f64,
    y0: [f64; NSTATES],
    f0: [f64; NSTATES],
    t1: f64,
    y1: [f64; NSTATES],
    f1: [f64; NSTATES],
}

impl Segment {
    /// Cubic Hermite interpolant at `t` in `[t0, t1]`.
    fn at(&self, t: f64) -> [f64; NSTATES] {
        let d = self.t1 - self.t0;
        if d <= 0.0 {
            return self.y1;
        }
        let s = ((t - self.t0) / d).clamp(0.0, 1.0);
        let (s2, s3) = (s * s, s * s * s);
        let (h00, h10, h01, h11) = (
            2.0 * s3 - 3.0 * s2 + 1.0,
            s3 - 2.0 * s2 + s,
            -2.0 * s3 + 3.0 * s2,
            s3 - s2,
        );
        std::array::from_fn(|i| {
            h00 * self.y0[i] + h10 * d * self.f0[i] + h01 * self.y1[i] + h11 * d * self.f1[i]
        })
    }
}

/// The integrator carried across communication steps.
#[derive(Clone)]
pub struct CoSim {
    state: Option<State>,
    /// Solution at the integrator's time when no solver state exists yet.
    y: [f64; NSTATES],
    t: f64,
    last: Option<Segment>,
    ports: Ports,
    /// Latest time whose delayed demand has been used.
    used_until: f64,
    stats: SolverStats,
    restarts: usize,
}

impl std::fmt::Debug for CoSim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CoSim")
            .field("t", &self.t)
            .field("y", &self.current())
            .field("ports", &self.ports)
            .field("stats", &self.stats)
            .field("restarts", &self.restarts)
            .finish()
    }
}

fn to_array(v: &[f64]) -> [f64; NSTATES] {
    std::array::from_fn(|i| v[i])
}

impl CoSim {
    /// Start at rest at `t0` ([`ValveModel::rest_at`] the given supply and return).
    pub fn new(model: &ValveModel, t0: f64, ports: Ports) -> Self {
        let y = model.rest_at(ports.supply, ports.ret);
        Self {
            state: None,
            y,
            t: t0,
            last: None,
            ports,
            used_until: f64::NEG_INFINITY,
            stats: SolverStats::default(),
            restarts: 0,
        }
    }

    /// Integrator statistics over every step so far.
    pub fn stats(&self) -> SolverStats {
        self.stats
    }

    /// Times the state was brought back to a communication point (a pressure input
    /// changed while the integrator was ahead).
    pub fn restarts(&self) -> usize {
        self.restarts
    }

    /// Latest time whose delayed demand has been used (for [`History::set`]).
    pub fn used_until(&self) -> f64 {
        self.used_until
    }

    /// The state at `t`, which must lie in the last step (or be the current time).
    pub fn state_at(&self, t: f64) -> [f64; NSTATES] {
        match &self.last {
            Some(s) if t >= s.t0 && t <= s.t1 => s.at(t),
            _ => self.current(),
        }
    }

    fn current(&self) -> [f64; NSTATES] {
        match &self.state {
            Some(s) => to_array(s.as_ref().y.batch_as_slice(0)),
            None => self.y,
        }
    }

    /// Advance from communication time `t` (the master's) to `t + h` under `ports` and
    /// the demand `history`; returns the state at `t + h`. On failure nothing changes.
    pub fn step(
        &mut self,
        model: &ValveModel,
        history: &History,
        ports: Ports,
        t: f64,
        h: f64,
    ) -> Result<[f64; NSTATES], ValveError> {
        let mut trial = self.clone();
        let y = trial.advance(model, history, ports, t, h)?;
        *self = trial;
        Ok(y)
    }

    fn advance(
        &mut self,
        model: &ValveModel,
        history: &History,
        ports: Ports,
        t: f64,
        h: f64,
    ) -> Result<[f64; NSTATES], ValveError> {
        let target = t + h;
        let delay = model.params().drive.delay;
        let changed = ports != self.ports;
        if changed {
            // Pressures act at once: continue from the communication point.
            let y = self.state_at(t);
            if self.t > t {
                self.restarts += 1;
            }
            self.y = y;
            self.t = t;
            self.last = None;
            self.ports = ports;
            if let Some(s) = &mut self.state {
                let mut f = [0.0; NSTATES];
                let (v, dv) = history.eval(t - delay);
                model.rhs_at(&y, v, dv, &ports, &mut f)?;
                let m = s.as_mut();
                m.y.batch_as_mut_slice(0).copy_from_slice(&y);
                m.dy.batch_as_mut_slice(0).copy_from_slice(&f);
                *m.t = t;
            }
        }
        if self.t >= target {
            return Ok(self.state_at(target));
        }
        // How far the delayed demand is known: the master's current time plus the delay
        // (past it the held value is used, and recorded when the next value comes).
        let horizon = target.max(t + delay);
        // Stop at the demand's jump and kinks (as `simulate` stops at an input's
        // breakpoints) rather than stepping over them.
        let mut stops: Vec<f64> = history
            .jump()
            .into_iter()
            .chain(history.kinks(self.t - delay, horizon - delay))
            .map(|j| j + delay)
            .filter(|&s| s > self.t + 1e-15 && s < horizon)
            .collect();
        stops.sort_by(f64::total_cmp);
        stops.push(horizon);
        self.integrate(model, history, &ports, target, &stops)?;
        self.used_until = self.used_until.max(self.t - delay);
        Ok(self.state_at(target))
    }

    fn integrate(
        &mut self,
        model: &ValveModel,
        history: &History,
        ports: &Ports,
        target: f64,
        stops: &[f64],
    ) -> Result<(), ValveError> {
        let delay = model.params().drive.delay;
        let fault: RefCell<Option<ValveError>> = RefCell::new(None);
        let record = |e: ValveError| {
            let mut f = fault.borrow_mut();
            if f.is_none() {
                *f = Some(e);
            }
        };
        let rhs = |x: &[f64], _p: &[f64], t: f64, y: &mut [f64]| {
            let (v, dv) = history.eval(t - delay);
            if let Err(e) = model.rhs_at(x, v, dv, ports, y) {
                record(e);
                y.fill(f64::NAN);
            }
        };
        let cache: RefCell<(f64, [f64; NSTATES], [[f64; NSTATES]; NSTATES])> =
            RefCell::new((f64::NAN, [f64::NAN; NSTATES], [[0.0; NSTATES]; NSTATES]));
        let jac = |x: &[f64], _p: &[f64], t: f64, v: &[f64], y: &mut [f64]| {
            let mut c = cache.borrow_mut();
            if c.0.to_bits() != t.to_bits()
                || c.1.iter().zip(x).any(|(a, b)| a.to_bits() != b.to_bits())
            {
                let (u, du) = history.eval(t - delay);
                c.2 = model.jacobian_at(x, u, du, ports).unwrap_or_else(|e| {
                    record(e);
                    [[f64::NAN; NSTATES]; NSTATES]
                });
                c.0 = t;
                c.1.copy_from_slice(x);
            }
            for (r, row) in c.2.iter().enumerate() {
                y[r] = row.iter().zip(v).map(|(a, b)| a * b).sum();
            }
        };
        let y0 = self.current();
        let t0 = self.t;
        let solver_error = |t: f64, y: &[f64], message: String| ValveError::Solver {
            time: t,
            state: y.to_vec(),
            message,
        };
        let problem = OdeBuilder::<NalgebraMat<f64>>::new()
            .rtol(model.params().solver.rtol)
            .atol(model.atol())
            .t0(t0)
            .h0(1e-6)
            .rhs_implicit(rhs, jac)
            .init(move |_p, _t, y: &mut [f64]| y.copy_from_slice(&y0), NSTATES)
            .build()
            .map_err(|e| solver_error(t0, &y0, format!("building the problem: {e}")))?;
        let tableau = match model.params().solver.method {
            SolverMethod::Esdirk34 => Tableau::<f64>::esdirk34(),
            SolverMethod::TrBdf2 => Tableau::<f64>::tr_bdf2(),
            SolverMethod::Bdf => {
                return Err(ValveError::BadInput {
                    message: "solver.method = \"bdf\": the FMU integrates with a one-step method that continues across communication points; use \"esdirk34\" (default) or \"tr-bdf2\"".into(),
                });
            }
        };
        let state = match self.state.take() {
            Some(s) => s,
            None => problem
                .rk_state(&tableau)
                .map_err(|e| solver_error(t0, &y0, format!("initial state: {e}")))?,
        };
        let mut solver = problem
            .sdirk_solver::<NalgebraLU<f64>, NalgebraMat<f64>>(state, tableau)
            .map_err(|e| solver_error(t0, &y0, format!("starting the integrator: {e}")))?;
        *solver.config_mut().as_base_mut().maximum_number_timesteps = 10_000_000;
        macro_rules! here {
            () => {
                (
                    solver.state().t,
                    to_array(solver.state().y.batch_as_slice(0)),
                )
            };
        }
        let mut f_prev = to_array(solver.state().dy.batch_as_slice(0));
        let (mut t_prev, mut y_prev) = (t0, y0);
        let before = solver.get_statistics().clone();
        let result = (|| -> Result<(), ValveError> {
            for &stop in stops {
                if stop <= solver.state().t {
                    continue;
                }
                solver.set_stop_time(stop).map_err(|e| {
                    let (t, y) = here!();
                    solver_error(t, &y, format!("stop time {stop}: {e}"))
                })?;
                loop {
                    let reason = solver.step();
                    let (t, y) = here!();
                    if let Some(e) = fault.borrow_mut().take() {
                        return Err(solver_error(t, &y, e.to_string()));
                    }
                    let reason = reason.map_err(|e| solver_error(t, &y, e.to_string()))?;
                    if y.iter().any(|v| !v.is_finite()) {
                        return Err(solver_error(t, &y, "state is not finite".into()));
                    }
                    // The method's own derivative at the step's end (its last stage).
                    let f = to_array(solver.state().dy.batch_as_slice(0));
                    self.last = Some(Segment {
                        t0: t_prev,
                        y0: y_prev,
                        f0: f_prev,
                        t1: t,
                        y1: y,
                        f1: f,
                    });
                    (t_prev, y_prev, f_prev) = (t, y, f);
                    if t >= target || matches!(reason, OdeSolverStopReason::TstopReached) {
                        break;
                    }
                }
                if solver.state().t >= target {
                    break;
                }
            }
            Ok(())
        })();
        let st = solver.get_statistics().clone();
        result?;
        self.stats.steps += st.number_of_steps - before.number_of_steps;
        self.stats.error_test_failures +=
            st.number_of_error_test_failures - before.number_of_error_test_failures;
        self.stats.newton_iterations +=
            st.number_of_nonlinear_solver_iterations - before.number_of_nonlinear_solver_iterations;
        self.stats.jacobian_setups +=
            st.number_of_linear_solver_setups - before.number_of_linear_solver_setups;
        self.t = solver.state().t;
        self.y = to_array(solver.state().y.batch_as_slice(0));
        self.state = Some(solver.into_state());
        Ok(())
    }
}
