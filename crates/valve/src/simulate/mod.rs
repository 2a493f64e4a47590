//! Time-domain simulation of the nonlinear model (`solver.method`): diffsol's ESDIRK3(4)
//! (default) or TR-BDF2, stepped by a fixed-size implementation of diffsol's SDIRK
//! algorithm ([`sdirk`], step for step the same as diffsol's generic `Sdirk`), or
//! diffsol's variable-order BDF; all with the analytic Jacobian (Eqs 60–77) and a 7 × 7
//! LU on the stack ([`lu`]).
//!
//! * [`equations`]: the model as diffsol equations (and as the fixed-size system);
//! * [`stepper`]: one interface over the steppers for the output and stop-time driver.
//!
//! The amplifier delay is a true delay of the input: the model sees `V(t - tau)`. The
//! solver is stopped at the (delayed) kinks of the input instead of stepping over them.

mod continued;
mod equations;
mod lu;
mod sdirk;
mod stepper;

use crate::ValveError;
use crate::input::Input;
use crate::model::{NSTATES, ValveModel};
use diffsol::{DiffsolError, NalgebraMat, OdeBuilder, Tableau};
use equations::ValveEquations;
use phsv_params::SolverMethod;
use phsv_params::display::Num;
use sdirk::{Sdirk, Variant};
use serde::Serialize;
use stepper::{Generic, Stepper};

pub use continued::Continued;

/// Sampled trajectory: `states[k]` at `t[k]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trajectory {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Delayed demand seen by the model at each sample, V.
    pub input: Vec<f64>,
    /// States at each sample (see [`crate::model::idx`]).
    pub states: Vec<[f64; NSTATES]>,
    /// Integrator statistics.
    pub stats: SolverStats,
}

impl Trajectory {
    /// One state component over time.
    pub fn component(&self, i: usize) -> Vec<f64> {
        self.states.iter().map(|s| s[i]).collect()
    }

    /// Component `i` less `origin` (e.g. a displacement from the rest state, whose
    /// component is 0 for an aligned assembly).
    pub fn component_from(&self, i: usize, origin: f64) -> Vec<f64> {
        self.states.iter().map(|s| s[i] - origin).collect()
    }
}

/// Integrator statistics (pinned by tests so that a slowdown is noticed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
pub struct SolverStats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (error test failures).
    pub error_test_failures: usize,
    /// Newton iterations.
    pub newton_iterations: usize,
    /// Jacobian/LU setups.
    pub jacobian_setups: usize,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: usize,
    /// Evaluations of the Jacobian `df/dx`.
    pub jacobian_evaluations: usize,
}

impl std::fmt::Display for SolverStats {
    /// `8496 steps (1094 rejected), 39884 Newton iterations, 39886 right-hand sides,
    /// 171 Jacobians, 1827 LU factorisations`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} steps ({} rejected), {} Newton iterations, {} right-hand sides, {} Jacobians, {} LU factorisations",
            self.steps,
            self.error_test_failures,
            self.newton_iterations,
            self.rhs_evaluations,
            self.jacobian_evaluations,
            self.jacobian_setups
        )
    }
}

impl std::ops::AddAssign for SolverStats {
    fn add_assign(&mut self, o: Self) {
        self.steps += o.steps;
        self.error_test_failures += o.error_test_failures;
        self.newton_iterations += o.newton_iterations;
        self.jacobian_setups += o.jacobian_setups;
        self.rhs_evaluations += o.rhs_evaluations;
        self.jacobian_evaluations += o.jacobian_evaluations;
    }
}

/// Options of one simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// End time, s.
    pub t_end: f64,
    /// Output sample times (sorted, within `[0, t_end]`).
    pub t_out: Vec<f64>,
    /// Initial state; `None` starts at the null operating point.
    pub initial: Option<[f64; NSTATES]>,
    /// Largest number of steps before giving up.
    pub max_steps: usize,
}

/// Most output samples of one simulation ([`SimOptions::uniform`]): 2e6 samples are
/// about 150 MB of trajectory in memory and 300 MB of CSV.
pub const MAX_OUTPUT_SAMPLES: f64 = 2e6;

impl SimOptions {
    /// Uniform output at `rate` samples per second from 0 to `t_end`; refused before
    /// anything is allocated when `t_end` or `rate` is not finite and positive or when
    /// `t_end × rate` exceeds [`MAX_OUTPUT_SAMPLES`].
    pub fn uniform(t_end: f64, rate: f64) -> Result<Self, ValveError> {
        if !(t_end.is_finite() && t_end > 0.0) {
            return Err(ValveError::BadInput {
                message: format!("duration {} s must be finite and > 0", Num(t_end)),
            });
        }
        if !(rate.is_finite() && rate > 0.0) {
            return Err(ValveError::BadInput {
                message: format!("sample rate {} Hz must be finite and > 0", Num(rate)),
            });
        }
        let samples = (t_end * rate).round().max(1.0);
        if samples > MAX_OUTPUT_SAMPLES {
            return Err(ValveError::BadInput {
                message: format!(
                    "{} s at {} Hz is {} output samples, more than the {} a simulation writes; shorten the duration or lower the rate",
                    Num(t_end),
                    Num(rate),
                    Num(samples),
                    Num(MAX_OUTPUT_SAMPLES)
                ),
            });
        }
        let n = samples as usize;
        Ok(Self {
            t_end,
            t_out: (0..=n).map(|k| t_end * k as f64 / n as f64).collect(),
            initial: None,
            max_steps: 50_000_000,
        })
    }
}

fn check_state(eqn: &ValveEquations, t: f64, y: &[f64]) -> Result<(), ValveError> {
    if let Some(f) = eqn.take_fault() {
        return Err(ValveError::Solver {
            time: t,
            state: y.to_vec(),
            message: f.to_string(),
        });
    }
    if y.iter().any(|v| !v.is_finite()) {
        return Err(ValveError::Solver {
            time: t,
            state: y.to_vec(),
            message: "state is not finite".into(),
        });
    }
    Ok(())
}

/// Integrate the model under `input` and sample it at `opts.t_out`.
pub fn simulate(
    model: &ValveModel,
    input: &Input,
    opts: &SimOptions,
) -> Result<Trajectory, ValveError> {
    simulate_with(model, input, opts, Backend::Fixed(Variant::Fast))
}

fn simulate_with(
    model: &ValveModel,
    input: &Input,
    opts: &SimOptions,
    backend: Backend,
) -> Result<Trajectory, ValveError> {
    input.validate()?;
    if !(opts.t_end.is_finite() && opts.t_end > 0.0) {
        return Err(ValveError::BadInput {
            message: format!("end time {} s must be finite and > 0", opts.t_end),
        });
    }
    if let Some(k) = (1..opts.t_out.len()).find(|&k| opts.t_out[k] < opts.t_out[k - 1]) {
        return Err(ValveError::BadInput {
            message: format!("output times not sorted at {k}"),
        });
    }
    let init = opts.initial.unwrap_or_else(|| model.null_state());
    if init.iter().any(|v| !v.is_finite()) {
        return Err(ValveError::BadInput {
            message: format!("initial state {init:?} is not finite"),
        });
    }
    let mut problem = OdeBuilder::<NalgebraMat<f64>>::new()
        .rtol(model.params().solver.rtol)
        .atol(model.atol())
        .h0(1e-6)
        .build_from_eqn(ValveEquations::new(model, input, init))
        .map_err(|e| ValveError::Solver {
            time: 0.0,
            state: init.to_vec(),
            message: format!("building the problem: {e}"),
        })?;
    problem.ode_options.max_number_timesteps = opts.max_steps;
    let problem = problem;
    let err = |e: DiffsolError| ValveError::Solver {
        time: 0.0,
        state: init.to_vec(),
        message: format!("starting the integrator: {e}"),
    };
    let driver = Driver {
        opts,
        init,
        eqn: &problem.eqn,
        solver: &model.params().solver,
    };
    let fixed = |tableau: Tableau<f64>, variant| {
        Sdirk::<_, NSTATES>::new(
            &problem.eqn,
            &tableau,
            init,
            problem.t0,
            problem.h0,
            problem.rtol,
            model.atol(),
            &problem.ode_options,
            variant,
        )
    };
    let mut out = match (model.params().solver.method, backend) {
        (SolverMethod::Esdirk34, Backend::Fixed(p)) => {
            driver.run(fixed(Tableau::esdirk34(), p).map_err(err)?)
        }
        (SolverMethod::TrBdf2, Backend::Fixed(p)) => {
            driver.run(fixed(Tableau::tr_bdf2(), p).map_err(err)?)
        }
        (SolverMethod::Esdirk34, Backend::Diffsol) => {
            driver.run(Generic::new(problem.esdirk34::<Lu>().map_err(err)?))
        }
        (SolverMethod::TrBdf2, Backend::Diffsol) => {
            driver.run(Generic::new(problem.tr_bdf2::<Lu>().map_err(err)?))
        }
        (SolverMethod::Bdf, _) => driver.run(Generic::new(problem.bdf::<Lu>().map_err(err)?)),
    }?;
    (out.stats.rhs_evaluations, out.stats.jacobian_evaluations) = problem.eqn.evaluations();
    Ok(out)
}

/// Which implementation integrates the SDIRK methods.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Backend {
    /// The fixed-size stepper ([`sdirk`]), diffsol's algorithm or its faster variant.
    Fixed(Variant),
    /// diffsol's generic `Sdirk` (the reference the fixed-size stepper is tested against).
    #[cfg_attr(not(test), allow(dead_code))]
    Diffsol,
}

/// The Newton systems of diffsol's generic methods are the model's size: solved by a
/// fixed-size LU.
type Lu = lu::SmallLu<NSTATES>;

struct Driver<'m> {
    eqn: &'m ValveEquations<'m>,
    opts: &'m SimOptions,
    init: [f64; NSTATES],
    solver: &'m phsv_params::Solver,
}

impl Driver<'_> {
    fn run(&self, mut solver: impl Stepper) -> Result<Trajectory, ValveError> {
        let (eqn, opts, init) = (self.eqn, self.opts, self.init);
        let (input, delay) = (eqn.input(), eqn.delay());
        let drive = |t: f64| eqn.drive(t);
        // Kinks of the delayed input inside (0, t_end), then the end.
        let mut stops: Vec<f64> = input
            .breakpoints()
            .into_iter()
            .map(|b| b + delay)
            .filter(|&b| b > 1e-12 && b < opts.t_end)
            .collect();
        stops.push(opts.t_end);
        stops.sort_by(f64::total_cmp);
        stops.dedup_by(|a, b| (*a - *b).abs() < 1e-12);

        let mut out = Trajectory {
            t: Vec::with_capacity(opts.t_out.len()),
            input: Vec::with_capacity(opts.t_out.len()),
            states: Vec::with_capacity(opts.t_out.len()),
            stats: SolverStats::default(),
        };
        let mut next = 0;
        let push = |t: f64, y: [f64; NSTATES], out: &mut Trajectory| {
            out.t.push(t);
            out.input.push(drive(t).0);
            out.states.push(y);
        };
        while next < opts.t_out.len() && opts.t_out[next] <= 0.0 {
            push(opts.t_out[next], init, &mut out);
            next += 1;
        }
        let fail = |solver: &dyn Stepper, message: String| ValveError::Solver {
            time: solver.t(),
            state: solver.y().to_vec(),
            message,
        };
        let solver_params = self.solver;
        let started = std::time::Instant::now();
        let mut steps = 0usize;
        for &stop in &stops {
            solver
                .set_stop_time(stop)
                .map_err(|e| fail(&solver, format!("stop time {stop}: {e}")))?;
            loop {
                let reason = solver.step();
                let t_now = solver.t();
                let reached = match reason {
                    Ok(r) => r,
                    Err(e) => {
                        // A fault raised in the right-hand side explains the failure better.
                        check_state(eqn, t_now, &solver.y())?;
                        return Err(fail(&solver, e.to_string()));
                    }
                };
                check_state(eqn, t_now, &solver.y())?;
                steps += 1;
                let budget = solver_params.step_budget(t_now);
                if steps as f64 > budget {
                    return Err(fail(
                        &solver,
                        format!(
                            "stiffness/work limit exceeded: {steps} steps by t = {} s, above the budget of {} + solver.max_steps_per_second = {} per simulated second",
                            Num(t_now),
                            Num(phsv_params::Solver::STEP_ALLOWANCE),
                            Num(solver_params.max_steps_per_second)
                        ),
                    ));
                }
                if steps.is_multiple_of(1024) {
                    let wall = started.elapsed().as_secs_f64();
                    if wall > solver_params.max_wall_time {
                        return Err(fail(
                            &solver,
                            format!(
                                "work limit exceeded: {} s of wall-clock time (solver.max_wall_time = {} s) after {steps} steps",
                                Num(wall),
                                Num(solver_params.max_wall_time)
                            ),
                        ));
                    }
                }
                while next < opts.t_out.len() && opts.t_out[next] <= t_now {
                    let tq = opts.t_out[next];
                    let y = if (tq - t_now).abs() <= 1e-15 * t_now.abs().max(1.0) {
                        solver.y()
                    } else {
                        solver
                            .interpolate(tq)
                            .map_err(|e| fail(&solver, format!("interpolating at {tq}: {e}")))?
                    };
                    push(tq, y, &mut out);
                    next += 1;
                }
                if reached {
                    break;
                }
            }
        }
        out.stats = solver.stats();
        Ok(out)
    }
}

#[cfg(test)]
mod tests;
