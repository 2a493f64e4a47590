//! # phsv-vortex — lumped vortex valves (thesis Appendix A)
//!
//! Steady, incompressible lumped models of the two concepts of the SCFP'11 paper:
//!
//! * the **vortex-amplifier valve**: supply ports and exit as discharge-coefficient
//!   orifices (`Q_e = A_e C_de sqrt(2 (P_s − P_b) / rho)` with no control flow, Eq 171),
//!   control jets whose tangential momentum mixes into the supply flow at the chamber
//!   periphery (efficiency `eta`), a free vortex with loss exponent `n` (`v r^n = const`)
//!   from `r_o` to `r_e`, whose swirl takes kinetic energy from the exit flow and so
//!   throttles the supply, and a flow pick-off that recovers the exit jet until the swirl
//!   opens it into a hollow cone wider than the pick-off;
//! * the **rotary vortex valve**: no control flow, the chamber angle turns the supply
//!   inflow so that it carries a tangential component `v_in sin(theta)`.
//!
//! Both split the exit flow between the engine outlet (pick-off) and the return outlet;
//! an outlet pressure difference shifts the split by its ratio to the pressure the
//! pick-off recovers (`kappa` times the jet's dynamic pressure), so beyond a limit the
//! flow goes to the lower-pressure outlet whatever the demand.
//!
//! The operating point (chamber pressure `P_o`) solves the continuity equation
//! `Q_s(P_o) + Q_c = Q_e(P_o)` by Newton's method safeguarded by bisection.
#![deny(clippy::float_cmp)]
#![warn(missing_docs)]

pub mod calibrate;
pub mod compare;

use phsv_params::{RotaryVortex, Vortex};
use serde::Serialize;

/// Litres per minute in m^3/s.
pub const LPM: f64 = 1e-3 / 60.0;

/// Errors of the vortex models.
#[derive(Debug, thiserror::Error)]
pub enum VortexError {
    /// Invalid parameters.
    #[error(transparent)]
    Params(#[from] phsv_params::ParamError),
    /// No steady operating point.
    #[error(
        "no operating point: {message} (control flow {control_flow:e} m^3/s, angle {angle_deg} deg)"
    )]
    NoOperatingPoint {
        /// Why.
        message: String,
        /// Control flow asked for, m^3/s.
        control_flow: f64,
        /// Chamber angle, degrees.
        angle_deg: f64,
    },
    /// A bad request.
    #[error("{message}")]
    BadInput {
        /// What is wrong.
        message: String,
    },
    /// Calibration failed.
    #[error("calibration: {message}")]
    Calibration {
        /// What went wrong.
        message: String,
    },
}

/// A solved operating point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OperatingPoint {
    /// Control flow, m^3/s.
    pub control_flow: f64,
    /// Chamber angle (rotary valve), degrees.
    pub angle_deg: f64,
    /// Supply flow, m^3/s.
    pub supply_flow: f64,
    /// Exit flow, m^3/s.
    pub exit_flow: f64,
    /// Flow to the engine (pick-off), m^3/s.
    pub engine_flow: f64,
    /// Flow to the return outlet, m^3/s.
    pub return_flow: f64,
    /// Chamber periphery pressure, Pa.
    pub chamber_pressure: f64,
    /// Control-port pressure, Pa.
    pub control_pressure: f64,
    /// Tangential velocity at the exit radius, m/s.
    pub exit_swirl: f64,
    /// Axial velocity of the exit jet, m/s.
    pub exit_axial: f64,
    /// Fraction of the exit flow the pick-off catches before outlet pressures act.
    pub pickoff_fraction: f64,
}

/// Geometry derived from the parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Geometry {
    r_e: f64,
    r_o: f64,
    a_s: f64,
    a_c: f64,
}

/// A vortex valve (conventional or rotary) with its parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct VortexValve {
    /// Parameters.
    pub p: Vortex,
    /// Rotary settings.
    pub rotary: RotaryVortex,
    g: Geometry,
}

impl VortexValve {
    /// Build from validated parameter sections.
    pub fn new(p: &Vortex, rotary: &RotaryVortex) -> Result<Self, VortexError> {
        let r_e = (p.exit_area / std::f64::consts::PI).sqrt();
        Ok(Self {
            p: p.clone(),
            rotary: rotary.clone(),
            g: Geometry {
                r_e,
                r_o: r_e / p.exit_radius_ratio,
                a_s: p.supply_area_ratio * p.exit_area,
                a_c: p.control_area_ratio * p.exit_area,
            },
        })
    }

    /// Supply-port flow at chamber pressure `po`.
    fn supply(&self, po: f64) -> f64 {
        self.p.supply_discharge_coefficient
            * self.g.a_s
            * (2.0 * (self.p.supply_pressure - po).max(0.0) / self.p.density).sqrt()
    }

    /// Exit quantities at `po` for a given supply flow, control flow and inflow angle:
    /// (exit flow, exit swirl, exit axial velocity).
    fn exit(&self, po: f64, qs: f64, qc: f64, angle: f64) -> (f64, f64, f64) {
        let p = &self.p;
        let rho = p.density;
        // Tangential velocity at the periphery: control-jet momentum mixed into the
        // total flow (conventional), or the turned supply inflow (rotary).
        let v_c = qc / (p.control_discharge_coefficient * self.g.a_c);
        let v_in = qs / (p.supply_discharge_coefficient * self.g.a_s);
        let total = (qs + qc).max(f64::MIN_POSITIVE);
        let v_to =
            p.momentum_efficiency * qc * v_c / total + v_in * angle.to_radians().sin() * qs / total;
        let v_te = v_to * (self.g.r_o / self.g.r_e).powf(p.vortex_exponent);
        let v_ax2 = 2.0 * (po - p.back_pressure) / rho + v_to * v_to - v_te * v_te;
        let v_ax = v_ax2.max(0.0).sqrt();
        (
            p.exit_discharge_coefficient * p.exit_area * v_ax,
            v_te,
            v_ax,
        )
    }

    /// Solve the operating point for control flow `qc` (m^3/s) and chamber angle
    /// `angle_deg`, with an engine-minus-return outlet pressure difference `dp_out`.
    pub fn operate(
        &self,
        qc: f64,
        angle_deg: f64,
        dp_out: f64,
    ) -> Result<OperatingPoint, VortexError> {
        if !(qc.is_finite()
            && qc >= 0.0
            && angle_deg.is_finite()
            && (0.0..90.0).contains(&angle_deg)
            && dp_out.is_finite())
        {
            return Err(VortexError::BadInput {
                message: format!(
                    "control flow {qc} m^3/s must be >= 0, angle {angle_deg} in [0, 90) degrees, outlet difference {dp_out} Pa finite"
                ),
            });
        }
        let p = &self.p;
        let g = |po: f64| {
            let qs = self.supply(po);
            qs + qc - self.exit(po, qs, qc, angle_deg).0
        };
        // The physical branch is the one continuing from zero demand: the highest
        // chamber pressure where the residual falls through zero (more supply flow than
        // the exit passes below it, less above). Locate it on a grid, then refine.
        let n = 400;
        let grid: Vec<f64> = (0..=n)
            .map(|k| p.back_pressure + (p.supply_pressure - p.back_pressure) * k as f64 / n as f64)
            .collect();
        let vals: Vec<f64> = grid.iter().map(|&x| g(x)).collect();
        let k = (0..n).rev().find(|&k| vals[k] >= 0.0 && vals[k + 1] <= 0.0).ok_or_else(|| VortexError::NoOperatingPoint {
            message: "the exit cannot pass the supply and control flows at any chamber pressure up to the supply pressure (the vortex has cut the valve off)".into(),
            control_flow: qc,
            angle_deg,
        })?;
        let (mut lo, mut hi) = (grid[k], grid[k + 1]);
        // Safeguarded Newton on P_o: Newton steps from the bracket's midpoint, bisection
        // whenever a step leaves the bracket or does not shrink the residual enough.
        let mut x = 0.5 * (lo + hi);
        let span = (hi - lo).max(f64::MIN_POSITIVE);
        for _ in 0..200 {
            let gx = g(x);
            if gx > 0.0 {
                lo = x
            } else {
                hi = x
            }
            if (hi - lo) < 1e-13 * span || gx == 0.0 {
                break;
            }
            let h = 1e-7 * span;
            let d = (g(x + h) - g(x - h)) / (2.0 * h);
            let newton = x - gx / d;
            x = if d.is_finite()
                && d != 0.0
                && newton > lo
                && newton < hi
                && (newton - x).abs() < 0.5 * (hi - lo)
            {
                newton
            } else {
                0.5 * (lo + hi)
            };
        }
        let po = x;
        let qs = self.supply(po);
        let (qe, v_te, v_ax) = self.exit(po, qs, qc, angle_deg);
        // Pick-off: the exit jet's cone half-angle from its swirl.
        let r_p = p.pickoff_radius_ratio * self.g.r_e;
        let r_j = self.g.r_e
            + p.pickoff_distance_ratio
                * self.g.r_e
                * if v_ax > 0.0 {
                    v_te / v_ax
                } else {
                    f64::INFINITY
                };
        let f = if r_j <= r_p {
            1.0
        } else {
            (-((r_j - r_p) / (p.pickoff_spread * self.g.r_e)).powi(2)).exp()
        };
        let q_dyn = 0.5 * p.density * v_ax * v_ax;
        let share = if q_dyn > 0.0 {
            (f - dp_out / (2.0 * p.pickoff_recovery * q_dyn)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let v_c = qc / (p.control_discharge_coefficient * self.g.a_c);
        Ok(OperatingPoint {
            control_flow: qc,
            angle_deg,
            supply_flow: qs,
            exit_flow: qe,
            engine_flow: share * qe,
            return_flow: (1.0 - share) * qe,
            chamber_pressure: po,
            control_pressure: po + 0.5 * p.density * v_c * v_c,
            exit_swirl: v_te,
            exit_axial: v_ax,
            pickoff_fraction: f,
        })
    }

    /// Largest control flow with an operating point (beyond it the supply would have to
    /// reverse: the supply cut-off), m^3/s.
    pub fn cutoff_control_flow(&self) -> Result<f64, VortexError> {
        let q0 = self.operate(0.0, 0.0, 0.0)?.exit_flow;
        let (mut lo, mut hi) = (0.0, q0);
        while self.operate(hi, 0.0, 0.0).is_ok() {
            lo = hi;
            hi *= 2.0;
        }
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if self.operate(mid, 0.0, 0.0).is_ok() {
                lo = mid
            } else {
                hi = mid
            }
        }
        Ok(lo)
    }

    /// Smallest control flow (m^3/s) that cuts the engine flow below `fraction` of its
    /// maximum (bisection on the characteristic, which falls monotonically), within the
    /// supply cut-off.
    pub fn shutoff_control_flow(&self, fraction: f64) -> Result<f64, VortexError> {
        let q0 = self.operate(0.0, 0.0, 0.0)?.engine_flow;
        let cut = self.cutoff_control_flow()?;
        let at_cut = self.operate(cut, 0.0, 0.0)?.engine_flow;
        if at_cut > fraction * q0 {
            return Err(VortexError::NoOperatingPoint {
                message: format!(
                    "the engine flow is still {:.1} % of its maximum at the supply cut-off: the pick-off catches the swirling jet (pick-off too wide, or too little swirl)",
                    100.0 * at_cut / q0
                ),
                control_flow: cut,
                angle_deg: 0.0,
            });
        }
        let (mut lo, mut hi) = (0.0, cut);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if self.operate(mid, 0.0, 0.0)?.engine_flow > fraction * q0 {
                lo = mid
            } else {
                hi = mid
            }
        }
        Ok(hi)
    }

    /// Smallest chamber angle (degrees) that cuts the engine flow below `fraction` of
    /// its maximum.
    pub fn shutoff_angle(&self, fraction: f64) -> Result<f64, VortexError> {
        let q0 = self.operate(0.0, 0.0, 0.0)?.engine_flow;
        let (mut lo, mut hi) = (0.0, 89.0);
        if self.operate(0.0, hi, 0.0)?.engine_flow > fraction * q0 {
            return Err(VortexError::NoOperatingPoint {
                message: "even 89 degrees does not shut the engine flow".into(),
                control_flow: 0.0,
                angle_deg: hi,
            });
        }
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if self.operate(0.0, mid, 0.0)?.engine_flow > fraction * q0 {
                lo = mid
            } else {
                hi = mid
            }
        }
        Ok(hi)
    }

    /// Outlet pressure difference (Pa) beyond which the engine flow no longer depends on
    /// the demand: at zero demand the pick-off's recovered pressure is overcome.
    pub fn outlet_pressure_limit(&self) -> Result<f64, VortexError> {
        let o = self.operate(0.0, 0.0, 0.0)?;
        Ok(2.0
            * self.p.pickoff_recovery
            * 0.5
            * self.p.density
            * o.exit_axial
            * o.exit_axial
            * o.pickoff_fraction)
    }

    /// The series-orifice flow with no swirl (analytic check):
    /// `Q = sqrt(2 (P_s − P_b) / rho / (1/(C_ds A_s)^2 + 1/(C_de A_e)^2))`.
    pub fn orifice_pair_flow(&self) -> f64 {
        let p = &self.p;
        let a = 1.0 / (p.supply_discharge_coefficient * self.g.a_s).powi(2)
            + 1.0 / (p.exit_discharge_coefficient * p.exit_area).powi(2);
        (2.0 * (p.supply_pressure - p.back_pressure) / p.density / a).sqrt()
    }
}
