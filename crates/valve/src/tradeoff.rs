//! The chapter-5 design trade-off (Eqs 143–170): bandwidth and steady-state stroke as
//! functions of the ratios `L_r = L_b/L_f`, `k_r = E_b I_b/(E_f I_f)` and
//! `L_dr = L_d/L_f`.
//!
//! The ratio form holds the feedback wire (`L_f`, `E_f I_f`), the first stage (`w1 + w2`
//! at the supply pressure, `A_s`) and the bimorph's free curvature per volt
//! `3 d31 n_l / (2 h^2)` fixed (Eqs 167–168 keep `d31/h^2`). A design maps back to
//! physical dimensions as `L_b = L_r L_f`, `L_d = L_dr L_f` and
//! `E_b I_b = k_r E_f I_f`, i.e. a bimorph width `b = 3 k_r E_f I_f / (2 E_b h^3)` at the
//! same segment thickness and layer count (or `k_r / k_r0` actuators side by side);
//! stacking actuators changes the curvature per volt and is not what the ratio form
//! describes.
//!
//! Bandwidth is that of the reduced model, `w_b = k6 (w1 + w2) / (A_s (k5 + K_ff))`
//! (Eq 140), and the stroke `K_ss V = (k4 / k6) V` (Eq 138), both from the stiffness
//! constants of `phsv-beam` for the ratio design.

use crate::linear::flow_coefficients;
use crate::{ValveError, ValveModel};
use phsv_beam::Assembly;
use serde::Serialize;
use std::f64::consts::PI;

/// A point of the trade-off.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Design {
    /// `L_r`.
    pub length_ratio: f64,
    /// `k_r`.
    pub stiffness_ratio: f64,
    /// `L_dr`.
    pub guide_ratio: f64,
    /// −3 dB bandwidth of the reduced model, Hz.
    pub bandwidth_hz: f64,
    /// Steady-state spool stroke at the amplitude, m.
    pub stroke: f64,
}

/// Whether a steady stroke runs against (or without) its demand `amplitude`: no working
/// valve (the feedback wire outweighs the bimorph, Eq 138).
pub fn against_demand(stroke: f64, amplitude: f64) -> bool {
    !(stroke.is_finite() && stroke * amplitude > 0.0)
}

impl Design {
    /// Why the design is no working valve, if it is not: a stroke of the opposite sign to
    /// the demand `amplitude` (the feedback wire's reaction outweighs the bimorph: the
    /// spool settles against its demand, Eq 138), or no positive bandwidth. Such a point
    /// of the ratio map is reported with this reason, never as a plain design.
    pub fn infeasible(&self, amplitude: f64) -> Option<String> {
        if against_demand(self.stroke, amplitude) {
            return Some(format!(
                "the steady stroke {:.4} mm has the opposite sign of the {amplitude} V demand (or none): the feedback wire outweighs the bimorph at L_r = {}, k_r = {}, and the spool settles against its demand (Eq 138)",
                self.stroke * 1e3,
                self.length_ratio,
                self.stiffness_ratio
            ));
        }
        if !(self.bandwidth_hz.is_finite() && self.bandwidth_hz > 0.0) {
            return Some(format!(
                "the reduced-model bandwidth {} Hz is not positive (Eq 140)",
                self.bandwidth_hz
            ));
        }
        None
    }
}

/// Everything the ratio form holds fixed, taken from a base valve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TradeoffBase {
    /// The base assembly (wire, curvature per volt).
    pub assembly: Assembly,
    /// `w1 + w2` at the base supply pressure, m^2/s (Eq 96).
    pub flow_gain: f64,
    /// `A_s`, m^2.
    pub spool_area: f64,
    /// `K_ff` at null and the base supply pressure, N/m (0 for "without flow force").
    pub flow_force_stiffness: f64,
    /// Demand amplitude, V.
    pub amplitude: f64,
}

impl TradeoffBase {
    /// The base of a valve model at `amplitude` volts, with or without flow force.
    pub fn of(m: &ValveModel, amplitude: f64, with_flow_force: bool) -> Result<Self, ValveError> {
        if !(amplitude.is_finite() && amplitude != 0.0) {
            return Err(ValveError::BadInput {
                message: format!("demand amplitude {amplitude} V must be finite and non-zero"),
            });
        }
        let fc = flow_coefficients(m);
        Ok(Self {
            assembly: Assembly::from_params(m.params()),
            flow_gain: fc.w1 + fc.w2,
            spool_area: m.params().spool.area,
            flow_force_stiffness: if with_flow_force {
                m.flow_force_stiffness()?
            } else {
                0.0
            },
            amplitude,
        })
    }

    /// Bandwidth and stroke of the design `(L_r, k_r, L_dr)`.
    pub fn evaluate(
        &self,
        length_ratio: f64,
        stiffness_ratio: f64,
        guide_ratio: f64,
    ) -> Result<Design, ValveError> {
        for (name, v) in [
            ("length ratio L_r", length_ratio),
            ("stiffness ratio k_r", stiffness_ratio),
            ("guide ratio L_dr", guide_ratio),
        ] {
            if !(v.is_finite() && v >= 0.0) || (name != "guide ratio L_dr" && v <= 0.0) {
                return Err(ValveError::BadInput {
                    message: format!("{name} = {v} must be finite and > 0 (L_dr >= 0)"),
                });
            }
        }
        let a = Assembly::from_ratios(&self.assembly, length_ratio, stiffness_ratio, guide_ratio);
        let s = a.stiffnesses()?;
        let wb = s.k6 * self.flow_gain / (self.spool_area * (s.k5 + self.flow_force_stiffness)); // Eq 140
        Ok(Design {
            length_ratio,
            stiffness_ratio,
            guide_ratio,
            bandwidth_hz: wb / (2.0 * PI),
            stroke: s.steady_state_gain() * self.amplitude, // Eq 138
        })
    }
}
