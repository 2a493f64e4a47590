//! `phsv.vortex_compare`: the conventional vortex-amplifier valve against the rotary
//! vortex valve (Appendix A), as `phsv vortex compare` computes them.

use crate::convert::{self, array1};
use crate::errors::{Result, value};
use crate::params;
use phsv_vortex::VortexValve;
use phsv_vortex::compare::{Summary, conventional, rotary};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Most points of a characteristic.
const MAX_POINTS: usize = 100_000;

fn summary<'py>(py: Python<'py>, s: &Summary, demand: &str) -> Result<Bound<'py, PyDict>> {
    // The CLI's JSON of the summary (`phsv vortex compare --json`), then the arrays.
    let j = phsv_report::json::vortex_summary(s).map_err(|e| value(format!("serialising: {e}")))?;
    let d = convert::json(py, &j)?
        .cast_into::<PyDict>()
        .map_err(|_| value("vortex summary is not a dict"))?;
    d.set_item(
        demand,
        array1(py, s.characteristic.iter().map(|c| c.0).collect()),
    )?;
    d.set_item(
        "engine_flow_m3_s",
        array1(py, s.characteristic.iter().map(|c| c.1).collect()),
    )?;
    Ok(d)
}

/// The two vortex-valve concepts of Appendix A side by side (the lumped models
/// calibrated to the paper's CFD numbers; parameters from the ``[vortex]`` and
/// ``[rotary_vortex]`` sections): ``{"conventional": {...}, "rotary": {...}}``, each with
/// ``max_flow_m3_s``, ``turndown``, ``flow_gain`` (conventional, m³/s per m³/s) or
/// ``flow_gain_m3_s_per_deg`` (rotary), ``control_pressure_ratio``,
/// ``quiescent_leakage_percent``, ``nonlinearity_percent``,
/// ``outlet_pressure_limit_pa``, ``water_flow_ratio``, the shut-off point and the
/// characteristic as arrays (``control_flow_m3_s`` or ``angle_deg`` against
/// ``engine_flow_m3_s``, ``points`` values); SI, with the display-unit keys the CLI's
/// ``phsv vortex compare --json`` keeps for scripts (``max_flow_lpm``, ...).
#[pyfunction]
#[pyo3(signature = (p = None, points = 61))]
pub fn vortex_compare<'py>(
    py: Python<'py>,
    p: Option<&Bound<'py, PyAny>>,
    points: usize,
) -> Result<Bound<'py, PyDict>> {
    let p = params::extract(p)?;
    if !(2..=MAX_POINTS).contains(&points) {
        return Err(value(format!(
            "points = {points}: must be between 2 and {MAX_POINTS}"
        )));
    }
    let (c, r) = py.detach(|| -> Result<_> {
        let v = VortexValve::new(&p.vortex, &p.rotary_vortex)?;
        Ok((conventional(&v, points)?, rotary(&v, points)?))
    })?;
    let d = PyDict::new(py);
    d.set_item("conventional", summary(py, &c, "control_flow_m3_s")?)?;
    d.set_item("rotary", summary(py, &r, "angle_deg")?)?;
    Ok(d)
}
