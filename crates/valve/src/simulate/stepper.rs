//! One interface over the steppers the simulation drives: the fixed-size SDIRK stepper
//! and diffsol's generic methods (BDF; the generic SDIRK as the reference).

use super::SolverStats;
use super::equations::ValveEquations;
use super::sdirk::{Sdirk, Stop};
use crate::model::NSTATES;
use diffsol::{DiffsolError, NalgebraVec, OdeEquations, OdeSolverMethod, OdeSolverStopReason};
use std::marker::PhantomData;

/// A stepper stopped at given times, with dense output.
pub(crate) trait Stepper {
    /// One step; `true` when it ends at the stop time.
    fn step(&mut self) -> Result<bool, DiffsolError>;
    /// Stop exactly at `t`.
    fn set_stop_time(&mut self, t: f64) -> Result<(), DiffsolError>;
    /// Time of the state, s.
    fn t(&self) -> f64;
    /// The state.
    fn y(&self) -> [f64; NSTATES];
    /// The state at `t` within the last step.
    fn interpolate(&self, t: f64) -> Result<[f64; NSTATES], DiffsolError>;
    /// Statistics (without the evaluation counts, which the equations keep).
    fn stats(&self) -> SolverStats;
}

impl Stepper for Sdirk<'_, ValveEquations<'_>, NSTATES> {
    fn step(&mut self) -> Result<bool, DiffsolError> {
        Sdirk::step(self).map(|s| s == Stop::Tstop)
    }
    fn set_stop_time(&mut self, t: f64) -> Result<(), DiffsolError> {
        Sdirk::set_stop_time(self, t)
    }
    fn t(&self) -> f64 {
        Sdirk::t(self)
    }
    fn y(&self) -> [f64; NSTATES] {
        *Sdirk::y(self)
    }
    fn interpolate(&self, t: f64) -> Result<[f64; NSTATES], DiffsolError> {
        let mut y = [0.0; NSTATES];
        Sdirk::interpolate(self, t, &mut y)?;
        Ok(y)
    }
    fn stats(&self) -> SolverStats {
        self.statistics().into()
    }
}

/// A diffsol solver method over equations `E`.
pub(crate) struct Generic<'a, E, S>(S, PhantomData<&'a E>);

impl<'a, E, S> Generic<'a, E, S>
where
    E: OdeEquations<T = f64, V = NalgebraVec<f64>> + 'a,
    S: OdeSolverMethod<'a, E>,
{
    pub(crate) fn new(solver: S) -> Self {
        Self(solver, PhantomData)
    }
}

fn array(v: &NalgebraVec<f64>) -> [f64; NSTATES] {
    let mut y = [0.0; NSTATES];
    y.copy_from_slice(v.batch_as_slice(0));
    y
}

impl<'a, E, S> Stepper for Generic<'a, E, S>
where
    E: OdeEquations<T = f64, V = NalgebraVec<f64>> + 'a,
    S: OdeSolverMethod<'a, E>,
{
    fn step(&mut self) -> Result<bool, DiffsolError> {
        self.0
            .step()
            .map(|r| matches!(r, OdeSolverStopReason::TstopReached))
    }
    fn set_stop_time(&mut self, t: f64) -> Result<(), DiffsolError> {
        self.0.set_stop_time(t)
    }
    fn t(&self) -> f64 {
        self.0.state().t
    }
    fn y(&self) -> [f64; NSTATES] {
        array(self.0.state().y)
    }
    fn interpolate(&self, t: f64) -> Result<[f64; NSTATES], DiffsolError> {
        self.0.interpolate(t).map(|v| array(&v))
    }
    fn stats(&self) -> SolverStats {
        let st = self.0.get_statistics();
        SolverStats {
            steps: st.number_of_steps,
            error_test_failures: st.number_of_error_test_failures,
            newton_iterations: st.number_of_nonlinear_solver_iterations,
            jacobian_setups: st.number_of_linear_solver_setups,
            ..SolverStats::default()
        }
    }
}
