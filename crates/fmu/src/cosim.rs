//! Co-simulation of the nonlinear valve: the fixed-size SDIRK stepper that
//! `phsv_valve::simulate` uses (ESDIRK3(4) or TR-BDF2), carried from one communication
//! step to the next ([`phsv_valve::simulate::Continued`]).
//!
//! The stepper's whole state (solution, step size, Newton matrix) is kept between
//! steps, so a new step continues where the last one ended instead of restarting with a
//! tiny step. Between communication points the integrator may run ahead of the
//! master's time — as far as the delayed demand is already known (`t_k + τ`), and at
//! most one step past the communication point — and the outputs at the communication
//! point are the method's dense output of the step that spans it. If the master then
//! changes a pressure input, which acts without delay, the state is brought back to the
//! communication point by that same dense output and the integrator starts again from
//! there with the new pressures. A step that fails leaves the state as it was.

use crate::history::History;
use phsv_valve::simulate::{Continued, SolverStats};
use phsv_valve::{NSTATES, Ports, ValveError, ValveModel};

/// The integrator carried across communication steps.
#[derive(Debug, Clone)]
pub struct CoSim {
    cont: Continued,
    ports: Ports,
    /// Latest time whose delayed demand has been used.
    used_until: f64,
    restarts: usize,
}

impl CoSim {
    /// Start at rest at `t0` ([`ValveModel::rest_at`] the given supply and return).
    pub fn new(model: &ValveModel, t0: f64, ports: Ports) -> Self {
        let y = model.rest_at(ports.supply, ports.ret);
        Self {
            cont: Continued::new(t0, y),
            ports,
            used_until: f64::NEG_INFINITY,
            restarts: 0,
        }
    }

    /// Integrator statistics over every step so far.
    pub fn stats(&self) -> SolverStats {
        self.cont.stats()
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
        self.cont.state_at(t).unwrap_or_else(|| self.cont.y())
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
        if ports != self.ports {
            // Pressures act at once: start again from the communication point.
            let y = self.state_at(t);
            if self.cont.t() > t {
                self.restarts += 1;
            }
            self.cont.restart(t, y);
            self.ports = ports;
        }
        let now = self.cont.t();
        if now >= target {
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
            .chain(history.kinks(now - delay, horizon - delay))
            .map(|j| j + delay)
            .filter(|&s| s > now + 1e-15 && s < horizon)
            .collect();
        stops.sort_by(f64::total_cmp);
        stops.push(horizon);
        let demand = |tm: f64| history.eval(tm - delay);
        self.cont
            .advance(model, &demand, &self.ports, &stops, target)?;
        self.used_until = self.used_until.max(self.cont.t() - delay);
        Ok(self.state_at(target))
    }
}
