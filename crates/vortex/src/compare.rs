//! Characteristics and the comparison of the two concepts.

use crate::calibrate::SHUTOFF_FRACTION;
use crate::{OperatingPoint, VortexError, VortexValve};
use rayon::prelude::*;
use serde::Serialize;

/// Figures of merit of one concept.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Maximum engine flow (at zero demand), m³/s.
    pub max_flow_m3_s: f64,
    /// Exit-flow turndown: the exit flow at zero demand over the exit flow at shut-off
    /// (how far the valve turns its outlet flow down; 1: not at all).
    pub turndown: f64,
    /// Flow gain of the conventional valve: maximum flow over the control flow that
    /// shuts it (m³/s per m³/s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flow_gain: Option<f64>,
    /// Flow gain of the rotary valve: maximum flow per degree of chamber angle to
    /// shut-off, m³/s per degree.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flow_gain_m3_s_per_deg: Option<f64>,
    /// Control-port pressure at shut-off over the supply pressure (1 for the rotary valve).
    pub control_pressure_ratio: f64,
    /// Return (leakage) flow at zero demand, % of the exit flow.
    pub quiescent_leakage_percent: f64,
    /// Largest deviation of the characteristic from the straight line between its ends,
    /// % of the maximum flow.
    pub nonlinearity_percent: f64,
    /// Outlet pressure difference beyond which the flow follows the outlet pressures
    /// instead of the demand, Pa.
    pub outlet_pressure_limit_pa: f64,
    /// Maximum flow with water over maximum flow with the parameter set's fluid.
    pub water_flow_ratio: f64,
    /// Control flow that shuts the engine flow, m³/s (conventional only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shutoff_control_flow_m3_s: Option<f64>,
    /// Chamber angle that shuts the engine flow, degrees (rotary only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shutoff_angle_deg: Option<f64>,
    /// The characteristic: (demand: control flow m³/s or chamber angle degrees, engine
    /// flow m³/s).
    pub characteristic: Vec<(f64, f64)>,
}

fn nonlinearity(c: &[(f64, f64)]) -> f64 {
    let (a, b) = (c[0], c[c.len() - 1]);
    let q0 = c.iter().fold(0.0f64, |m, p| m.max(p.1));
    c.iter()
        .map(|(x, y)| (y - (a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0))).abs())
        .fold(0.0, f64::max)
        / q0
        * 100.0
}

fn water(v: &VortexValve) -> Result<f64, VortexError> {
    let mut w = v.p.clone();
    w.density = 1000.0;
    let vw = VortexValve::new(&w, &v.rotary)?;
    Ok(vw.operate(0.0, 0.0, 0.0)?.engine_flow / v.operate(0.0, 0.0, 0.0)?.engine_flow)
}

/// Most points of a characteristic.
pub const MAX_POINTS: usize = 100_000;

fn check_points(n: usize) -> Result<usize, VortexError> {
    if (2..=MAX_POINTS).contains(&n) {
        Ok(n)
    } else {
        Err(VortexError::BadInput {
            message: format!("{n} points: a characteristic takes 2 to {MAX_POINTS}"),
        })
    }
}

/// The conventional valve's characteristic over `n` control flows up to shut-off
/// (`2 <= n <= MAX_POINTS`).
pub fn conventional(v: &VortexValve, n: usize) -> Result<Summary, VortexError> {
    let n = check_points(n)?;
    let shut = v.shutoff_control_flow(SHUTOFF_FRACTION)?;
    let q: Vec<f64> = (0..n).map(|k| shut * k as f64 / (n - 1) as f64).collect();
    let pts: Vec<OperatingPoint> = q
        .par_iter()
        .map(|&qc| v.operate(qc, 0.0, 0.0))
        .collect::<Result<_, _>>()?;
    let zero = pts[0];
    let at_shut = v.operate(shut, 0.0, 0.0)?;
    let char: Vec<(f64, f64)> = pts
        .iter()
        .map(|o| (o.control_flow, o.engine_flow))
        .collect();
    let within: Vec<(f64, f64)> = char.iter().copied().filter(|p| p.0 <= shut).collect();
    Ok(Summary {
        max_flow_m3_s: zero.engine_flow,
        turndown: zero.exit_flow / at_shut.exit_flow,
        flow_gain: Some(zero.engine_flow / shut),
        flow_gain_m3_s_per_deg: None,
        control_pressure_ratio: at_shut.control_pressure / v.p.supply_pressure,
        quiescent_leakage_percent: 100.0 * zero.return_flow / zero.exit_flow,
        nonlinearity_percent: nonlinearity(&within),
        outlet_pressure_limit_pa: v.outlet_pressure_limit()?,
        water_flow_ratio: water(v)?,
        shutoff_control_flow_m3_s: Some(shut),
        shutoff_angle_deg: None,
        characteristic: char,
    })
}

/// The rotary valve's characteristic over `n` angles up to its maximum angle.
pub fn rotary(v: &VortexValve, n: usize) -> Result<Summary, VortexError> {
    let n = check_points(n)?;
    let shut = v.shutoff_angle(SHUTOFF_FRACTION)?;
    let amax = v.rotary.max_angle_deg.max(shut);
    let a: Vec<f64> = (0..n).map(|k| amax * k as f64 / (n - 1) as f64).collect();
    let pts: Vec<OperatingPoint> = a
        .par_iter()
        .map(|&ang| v.operate(0.0, ang, 0.0))
        .collect::<Result<_, _>>()?;
    let zero = pts[0];
    let at_shut = v.operate(0.0, shut, 0.0)?;
    let char: Vec<(f64, f64)> = pts.iter().map(|o| (o.angle_deg, o.engine_flow)).collect();
    let within: Vec<(f64, f64)> = char.iter().copied().filter(|p| p.0 <= shut).collect();
    Ok(Summary {
        max_flow_m3_s: zero.engine_flow,
        turndown: zero.exit_flow / at_shut.exit_flow,
        flow_gain: None,
        flow_gain_m3_s_per_deg: Some(zero.engine_flow / shut),
        control_pressure_ratio: 1.0,
        quiescent_leakage_percent: 100.0 * zero.return_flow / zero.exit_flow,
        nonlinearity_percent: nonlinearity(&within),
        outlet_pressure_limit_pa: v.outlet_pressure_limit()?,
        water_flow_ratio: water(v)?,
        shutoff_control_flow_m3_s: None,
        shutoff_angle_deg: Some(shut),
        characteristic: char,
    })
}

/// One curve of the outlet study: the angle (degrees) and (outlet difference Pa,
/// engine flow m³/s) points.
pub type Curve = (f64, Vec<(f64, f64)>);

/// Engine flow (m³/s) of the rotary valve against outlet pressure difference (Pa) at
/// the given angles (degrees): the outlet-pressure study.
pub fn outlet_study(
    v: &VortexValve,
    angles: &[f64],
    dp_pa: &[f64],
) -> Result<Vec<Curve>, VortexError> {
    angles
        .iter()
        .map(|&a| {
            Ok((
                a,
                dp_pa
                    .iter()
                    .map(|&d| v.operate(0.0, a, d).map(|o| (d, o.engine_flow)))
                    .collect::<Result<Vec<_>, _>>()?,
            ))
        })
        .collect()
}
