//! Numerical settings: the finite-element cross-check (section 3.3) and the time
//! integrator of the nonlinear model.

use serde::{Deserialize, Serialize};

/// Finite-element cross-check settings (section 3.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fem {
    /// Model the deflector guide as a rigid link (the idealisation of Eqs 25-28).
    pub rigid_guide: bool,
    /// Flexural stiffness of the deflector guide over `E_f I_f`, used when
    /// `rigid_guide = false` ("significantly stiffer", section 3.2.2).
    pub guide_stiffness_ratio: f64,
    /// Elements per segment of the starting mesh.
    pub elements_per_segment: f64,
    /// Relative change between two refinements that ends the convergence study.
    pub tolerance: f64,
}

impl Default for Fem {
    fn default() -> Self {
        Self {
            rigid_guide: true,
            guide_stiffness_ratio: 1e4,
            elements_per_segment: 4.0,
            tolerance: 1e-8,
        }
    }
}

/// Which implicit integrator of diffsol runs the nonlinear model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SolverMethod {
    /// ESDIRK3(4), L-stable: the default. The valve has a lightly damped spool/pressure
    /// mode (about 5 kHz, damping ratio 0.06) whose eigenvalues lie outside the stability
    /// wedge of BDF orders 3-5, which then crawls (THESIS-NOTES: "explicit or low-order
    /// integrators crawl there").
    #[default]
    Esdirk34,
    /// TR-BDF2, L-stable, second order.
    TrBdf2,
    /// Variable-order BDF (NDF), orders 1-5.
    Bdf,
}

/// Time-integration settings of the nonlinear valve model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Solver {
    /// Integrator: `esdirk34` (default), `tr-bdf2` or `bdf`.
    #[serde(default)]
    pub method: SolverMethod,
    /// Relative tolerance of the stiff integrator.
    pub rtol: f64,
    /// Absolute tolerance on displacements, m (velocities, pressures scale from it).
    pub atol_displacement: f64,
    /// Pressure difference below which an orifice flow is laminar-like (the signed
    /// square root is replaced by a C1 cubic), Pa.
    pub laminar_pressure: f64,
    /// Half-width of the C1 rounding of the orifice-width clip at zero, m.
    pub width_smoothing: f64,
    /// Work budget of one simulation: steps allowed per simulated second, on top of a
    /// fixed allowance of [`Solver::STEP_ALLOWANCE`] steps. Checked as the run goes, so
    /// a run that needs far more steps than a valve should stops early with its time
    /// and state.
    #[serde(default = "Solver::default_max_steps_per_second")]
    pub max_steps_per_second: f64,
    /// Wall-clock guard of one simulation, s.
    #[serde(default = "Solver::default_max_wall_time")]
    pub max_wall_time: f64,
}

impl Solver {
    /// Steps every simulation may take whatever its duration (start-up, kinks).
    pub const STEP_ALLOWANCE: f64 = 2e4;

    fn default_max_steps_per_second() -> f64 {
        1e6
    }

    fn default_max_wall_time() -> f64 {
        300.0
    }

    /// The step budget of a simulation that has reached `t` s.
    pub fn step_budget(&self, t: f64) -> f64 {
        Self::STEP_ALLOWANCE + self.max_steps_per_second * t.max(0.0)
    }
}

impl Default for Solver {
    fn default() -> Self {
        Self {
            method: SolverMethod::Esdirk34,
            rtol: 3e-5,
            atol_displacement: 1e-10,
            laminar_pressure: 1e3,
            width_smoothing: 1e-6,
            max_steps_per_second: Self::default_max_steps_per_second(),
            max_wall_time: Self::default_max_wall_time(),
        }
    }
}

impl Fem {
    /// The guide stiffness ratio for the frame model: `None` when rigid.
    pub fn guide_ratio(&self) -> Option<f64> {
        (!self.rigid_guide).then_some(self.guide_stiffness_ratio)
    }
}
