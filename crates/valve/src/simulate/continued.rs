//! The fixed-size stepper ([`super::sdirk`], the one `simulate` uses) continued across
//! calls whose demand is known only up to the call: a co-simulation's communication
//! steps. Between calls the stepper is kept without its system (detached) and bound
//! again to the caller's demand and port pressures, so a new call continues the very
//! step sequence, step size and Newton matrix the last one ended with.

use super::SolverStats;
use super::sdirk::{Detached, Sdirk, System, Variant};
use crate::ValveError;
use crate::metering::Ports;
use crate::model::{NSTATES, ValveModel};
use diffsol::{OdeSolverOptions, Tableau};
use phsv_params::SolverMethod;
use std::cell::{Cell, RefCell};

/// The model under a demand `v(t)`, `dv/dt` (already delayed: the value the valve sees
/// at `t`) at fixed port pressures; a fault of the model is kept for the caller.
struct Driven<'a> {
    model: &'a ValveModel,
    demand: &'a dyn Fn(f64) -> (f64, f64),
    ports: &'a Ports,
    fault: RefCell<Option<ValveError>>,
    evaluations: Cell<(usize, usize)>,
}

impl Driven<'_> {
    fn record(&self, e: ValveError) {
        let mut f = self.fault.borrow_mut();
        if f.is_none() {
            *f = Some(e);
        }
    }
}

impl System<NSTATES> for Driven<'_> {
    fn rhs(&self, x: &[f64; NSTATES], t: f64, out: &mut [f64; NSTATES]) {
        let (r, j) = self.evaluations.get();
        self.evaluations.set((r + 1, j));
        // After a fault nothing more is evaluated: the step fails on the NaN.
        if self.fault.borrow().is_some() {
            out.fill(f64::NAN);
            return;
        }
        let (v, dv) = (self.demand)(t);
        if let Err(e) = self.model.rhs_at(x, v, dv, self.ports, out) {
            self.record(e);
            out.fill(f64::NAN);
        }
    }
    fn jacobian(&self, x: &[f64; NSTATES], t: f64) -> [[f64; NSTATES]; NSTATES] {
        let (r, j) = self.evaluations.get();
        self.evaluations.set((r, j + 1));
        if self.fault.borrow().is_some() {
            return [[f64::NAN; NSTATES]; NSTATES];
        }
        let (v, dv) = (self.demand)(t);
        self.model
            .jacobian_at(x, v, dv, self.ports)
            .unwrap_or_else(|e| {
                self.record(e);
                [[f64::NAN; NSTATES]; NSTATES]
            })
    }
}

/// Most steps of one [`Continued`] over its whole life.
const MAX_STEPS: usize = 10_000_000;

/// The fixed-size SDIRK stepper (`solver.method` ESDIRK3(4) or TR-BDF2) carried from call
/// to call. Cloning it copies the whole stepper (a few kilobytes), so a caller can try a
/// call and keep the old state when it fails.
#[derive(Clone)]
pub struct Continued {
    stepper: Option<Sdirk<'static, Detached, NSTATES>>,
    /// The state while there is no stepper (before the first step, after a restart).
    t: f64,
    y: [f64; NSTATES],
    /// Statistics of the steppers dropped by restarts, and the evaluation counts.
    done: SolverStats,
    evaluations: (usize, usize),
}

impl std::fmt::Debug for Continued {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Continued")
            .field("t", &self.t())
            .field("y", &self.y())
            .field("stats", &self.stats())
            .finish()
    }
}

impl Continued {
    /// At `(t0, y0)`; the first step is sized by the method's heuristic.
    pub fn new(t0: f64, y0: [f64; NSTATES]) -> Self {
        Self {
            stepper: None,
            t: t0,
            y: y0,
            done: SolverStats::default(),
            evaluations: (0, 0),
        }
    }

    /// Start again at `(t, y)` (after a change the stepper must not step over: a port
    /// pressure that acts at once); the statistics carry on.
    pub fn restart(&mut self, t: f64, y: [f64; NSTATES]) {
        if let Some(s) = self.stepper.take() {
            self.done += s.statistics().into();
        }
        self.t = t;
        self.y = y;
    }

    /// Time of the state, s.
    pub fn t(&self) -> f64 {
        self.stepper.as_ref().map_or(self.t, |s| s.t())
    }

    /// The state.
    pub fn y(&self) -> [f64; NSTATES] {
        self.stepper.as_ref().map_or(self.y, |s| *s.y())
    }

    /// The state at `t` in the last step (its dense output, of the method's order), or
    /// `None` when `t` lies outside it.
    pub fn state_at(&self, t: f64) -> Option<[f64; NSTATES]> {
        if t.to_bits() == self.t().to_bits() {
            return Some(self.y());
        }
        let s = self.stepper.as_ref()?;
        let mut y = [0.0; NSTATES];
        s.interpolate(t, &mut y).ok().map(|()| y)
    }

    /// Integrator statistics over every call so far.
    pub fn stats(&self) -> SolverStats {
        let mut s = self.done;
        if let Some(st) = &self.stepper {
            s += st.statistics().into();
        }
        (s.rhs_evaluations, s.jacobian_evaluations) = self.evaluations;
        s
    }

    /// Integrate `model` under `demand` (the delayed demand and its rate at each time)
    /// at `ports`, stopping exactly at each of `stops` in turn (increasing; those not
    /// after the current time are passed over), and returning after the first step that
    /// reaches `until` (the state at `until` is then [`Continued::state_at`]). A failure names the time and state; the
    /// stepper is then left where it failed (clone before a call to keep the old state).
    pub fn advance(
        &mut self,
        model: &ValveModel,
        demand: &dyn Fn(f64) -> (f64, f64),
        ports: &Ports,
        stops: &[f64],
        until: f64,
    ) -> Result<(), ValveError> {
        let sys = Driven {
            model,
            demand,
            ports,
            fault: RefCell::new(None),
            evaluations: Cell::new((0, 0)),
        };
        let result = self.run(model, &sys, stops, until);
        let (r, j) = sys.evaluations.get();
        self.evaluations = (self.evaluations.0 + r, self.evaluations.1 + j);
        result
    }

    fn run(
        &mut self,
        model: &ValveModel,
        sys: &Driven,
        stops: &[f64],
        until: f64,
    ) -> Result<(), ValveError> {
        let solver_error = |t: f64, y: &[f64], message: String| ValveError::Solver {
            time: t,
            state: y.to_vec(),
            message,
        };
        let mut stepper = match self.stepper.take() {
            Some(s) => s.attach(sys),
            None => {
                let tableau = match model.params().solver.method {
                    SolverMethod::Esdirk34 => Tableau::<f64>::esdirk34(),
                    SolverMethod::TrBdf2 => Tableau::<f64>::tr_bdf2(),
                    SolverMethod::Bdf => {
                        return Err(ValveError::BadInput {
                            message: "solver.method = \"bdf\": a continued integration needs a one-step method; use \"esdirk34\" (default) or \"tr-bdf2\"".into(),
                        });
                    }
                };
                let options = OdeSolverOptions {
                    max_number_timesteps: MAX_STEPS,
                    ..OdeSolverOptions::default()
                };
                Sdirk::new(
                    sys,
                    &tableau,
                    self.y,
                    self.t,
                    1e-6,
                    model.params().solver.rtol,
                    model.atol(),
                    &options,
                    Variant::Fast,
                )
                .map_err(|e| {
                    solver_error(self.t, &self.y, format!("starting the integrator: {e}"))
                })?
            }
        };
        let check = |s: &Sdirk<'_, Driven, NSTATES>| -> Result<(), ValveError> {
            if let Some(e) = sys.fault.borrow_mut().take() {
                return Err(solver_error(s.t(), s.y(), e.to_string()));
            }
            if s.y().iter().any(|v| !v.is_finite()) {
                return Err(solver_error(s.t(), s.y(), "state is not finite".into()));
            }
            Ok(())
        };
        let mut walk = || -> Result<(), ValveError> {
            for &stop in stops {
                if stepper.t() >= until {
                    break;
                }
                if stop <= stepper.t() {
                    continue;
                }
                stepper.set_stop_time(stop).map_err(|e| {
                    solver_error(stepper.t(), stepper.y(), format!("stop time {stop}: {e}"))
                })?;
                loop {
                    let reached = match stepper.step() {
                        Ok(r) => r == super::sdirk::Stop::Tstop,
                        Err(e) => {
                            check(&stepper)?;
                            return Err(solver_error(stepper.t(), stepper.y(), e.to_string()));
                        }
                    };
                    check(&stepper)?;
                    if reached || stepper.t() >= until {
                        break;
                    }
                }
            }
            Ok(())
        };
        let result = walk();
        // Kept whatever happened: a failed step leaves the last accepted state.
        self.stepper = Some(stepper.detach());
        result
    }
}

#[cfg(test)]
mod tests {
    use super::Continued;
    use crate::ValveModel;
    use std::f64::consts::PI;

    fn demand(t: f64) -> (f64, f64) {
        let s = t - 2e-3;
        if s <= 0.0 {
            (0.0, 0.0)
        } else {
            let w = 2.0 * PI * 50.0;
            (30.0 * (w * s).sin(), 30.0 * w * (w * s).cos())
        }
    }

    /// Detached between calls, the stepper continues exactly: ten calls of 10 ms give
    /// the state and statistics of one call stopping at the same times, bit for bit.
    #[test]
    fn calls_continue_the_one_step_sequence_exactly() {
        let m = ValveModel::new(&phsv_params::ValveParams::default()).unwrap();
        let ports = *m.ports();
        let y0 = m.null_state();
        let stops: Vec<f64> = (1..=10).map(|k| k as f64 * 1e-2).collect();
        let mut one = Continued::new(0.0, y0);
        one.advance(&m, &demand, &ports, &stops, 0.1).unwrap();
        let mut many = Continued::new(0.0, y0);
        for &s in &stops {
            many.advance(&m, &demand, &ports, &[s], s).unwrap();
        }
        assert_eq!(one.t().to_bits(), many.t().to_bits());
        assert_eq!(one.y().map(f64::to_bits), many.y().map(f64::to_bits));
        assert_eq!(one.stats(), many.stats());
        assert!(one.stats().steps > 10);
        // Against the native simulation of the same demand: the same stepper, stopped at
        // other times, within the tolerance's reach (1e-3 of the 0.2 mm stroke).
        let native = crate::simulate(
            &m,
            &crate::Input::Sine {
                amplitude: 30.0,
                frequency: 50.0,
            },
            &crate::SimOptions::uniform(0.1, 1000.0).unwrap(),
        )
        .unwrap();
        let xs = native.states.last().unwrap()[crate::idx::XS];
        assert!(
            (one.y()[crate::idx::XS] - xs).abs() < 2e-7,
            "{} vs {xs}",
            one.y()[crate::idx::XS]
        );
    }
}
