//! The vortex valves of Appendix A: the lumped vortex amplifier with a flow pick-off and
//! the rotary vortex valve.

use serde::{Deserialize, Serialize};

/// Lumped vortex-amplifier valve with a flow pick-off (Appendix A). The defaults are the
/// aero-engine fuel valve of the SCFP'11 paper: the four geometric ratios it names
/// (`r_e/r_o = 1/3`, `h/r_i = 0.3`, `A_s/A_e = 3.5`, `A_c/A_e = 0.1`), an exit sized
/// for the design flow, and the calibrated coefficients (`phsv vortex calibrate`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Vortex {
    /// Exit (outlet orifice) area `A_e`, m^2.
    pub exit_area: f64,
    /// `r_e / r_o`: exit to chamber radius (proportional below ~0.1, bistable above 0.12).
    pub exit_radius_ratio: f64,
    /// `h / r_i`: chamber aspect ratio.
    pub aspect_ratio: f64,
    /// `A_s / A_e`: supply to exit area (design rule 3-4).
    pub supply_area_ratio: f64,
    /// `A_c / A_e`: control port to exit area (insensitive below 0.1).
    pub control_area_ratio: f64,
    /// Discharge coefficient of the supply ports.
    pub supply_discharge_coefficient: f64,
    /// Discharge coefficient of the exit orifice `C_de`.
    pub exit_discharge_coefficient: f64,
    /// Discharge coefficient of the control ports.
    pub control_discharge_coefficient: f64,
    /// Pick-off radius over exit radius.
    pub pickoff_radius_ratio: f64,
    /// Pick-off distance from the exit over exit radius.
    pub pickoff_distance_ratio: f64,
    /// Calibrated: share of the control jets' tangential momentum that reaches the
    /// chamber periphery.
    pub momentum_efficiency: f64,
    /// Calibrated: free-vortex exponent `n` in `v r^n = const` (1 = loss-free).
    pub vortex_exponent: f64,
    /// Calibrated: spread of the hollow-cone jet at the pick-off, in exit radii.
    pub pickoff_spread: f64,
    /// Calibrated: pressure recovered by the pick-off, as a fraction of the exit jet's
    /// dynamic pressure (sets how much outlet pressure difference it resists).
    pub pickoff_recovery: f64,
    /// Supply pressure, Pa.
    pub supply_pressure: f64,
    /// Back (outlet) pressure, Pa.
    pub back_pressure: f64,
    /// Fluid density, kg/m^3 (aviation fuel ~ 800).
    pub density: f64,
}

impl Default for Vortex {
    fn default() -> Self {
        Self {
            exit_area: 1.6e-4,
            exit_radius_ratio: 1.0 / 3.0,
            aspect_ratio: 0.3,
            supply_area_ratio: 3.5,
            control_area_ratio: 0.1,
            supply_discharge_coefficient: 0.8,
            exit_discharge_coefficient: 0.8426,
            control_discharge_coefficient: 0.8,
            pickoff_radius_ratio: 1.3,
            pickoff_distance_ratio: 2.0,
            momentum_efficiency: 0.8837,
            vortex_exponent: 0.9888,
            pickoff_spread: 0.2,
            pickoff_recovery: 0.0909,
            supply_pressure: 140e5,
            back_pressure: 134e5,
            density: 800.0,
        }
    }
}

/// Rotary vortex valve (Appendix A): the chamber's rotation angle gives the supply
/// inflow its tangential component; two outlets (engine through the pick-off, return).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RotaryVortex {
    /// Largest chamber angle, degrees.
    pub max_angle_deg: f64,
    /// Engine (pick-off) outlet pressure minus return outlet pressure, Pa.
    pub outlet_pressure_difference: f64,
}

impl Default for RotaryVortex {
    fn default() -> Self {
        Self {
            max_angle_deg: 60.0,
            outlet_pressure_difference: 0.0,
        }
    }
}
