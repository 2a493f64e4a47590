//! Which thesis prototype a design is, and the table of this model vs the thesis model
//! vs the measured prototypes.

use super::html::Html;
use crate::cmd::valve::BodeCurve;
use crate::common::percent;
use anyhow::{Result, anyhow};
use phsv_params::thesis::{self, Kind, Reference};
use phsv_params::{Source, ValveParams};
use phsv_valve::ValveModel;
use phsv_valve::response::{self, StepResponse};
use serde_json::json;

/// Which thesis prototype a parameter set is, if any.
pub fn prototype(p: &ValveParams) -> Option<(&'static str, &'static [Reference])> {
    let is = |name: &str| {
        phsv_params::load(&Source::Preset(name.into()), &[])
            .map(|q| &q == p)
            .unwrap_or(false)
    };
    if is("mark1") {
        Some(("Mark-1", thesis::MARK1))
    } else if is("mark2") {
        Some(("Mark-2", thesis::MARK2))
    } else {
        None
    }
}

/// The comparison section: one row per published figure, this model's value computed
/// from the frequency responses (`curves`: pressure bar, amplitude V, response) and the
/// step already run, or by a further simulation. Returns the rows as JSON.
pub fn comparison(
    html: &mut Html,
    proto_name: &str,
    refs: &[Reference],
    curves: &[(f64, f64, BodeCurve)],
    m: &ValveModel,
    stp: &StepResponse,
) -> Result<serde_json::Value> {
    html.section(
        "thesis",
        &format!("{proto_name}: this model vs the thesis model vs the measured prototypes"),
    );
    let value = |r: &Reference| -> Result<f64> {
        let find = || {
            curves
                .iter()
                .find(|c| (c.0 - r.pressure_bar).abs() < 1e-6 && (c.1 - r.amplitude).abs() < 1e-9)
                .map(|c| &c.2)
                .ok_or_else(|| {
                    anyhow!(
                        "no frequency response at {} bar, {} V for `{}`",
                        r.pressure_bar,
                        r.amplitude,
                        r.quantity
                    )
                })
        };
        Ok(match r.kind {
            Kind::Bandwidth => find()?.bandwidth.bandwidth_3db_hz,
            Kind::Phase90 => find()?.bandwidth.phase_90_hz,
            Kind::Gain => find()?.bandwidth.low_frequency_gain * 1e3,
            Kind::Step if (r.amplitude - stp.amplitude).abs() < 1e-12 => stp.steady_state * 1e3,
            Kind::Step => response::step(m, r.amplitude, 0.05)?.steady_state * 1e3,
            Kind::Stroke => response::hysteresis_loop(m, r.amplitude, 1.0)?.stroke * 1e3,
        })
    };
    let mut rows = vec![];
    let mut cmp = vec![];
    for r in refs {
        let v = value(r)?;
        let th = r
            .thesis_model
            .map(|t| format!("{t} ({:+.1} %)", percent(v, t)))
            .unwrap_or_else(|| "-".into());
        let meas = if r.measured.is_empty() {
            "-".into()
        } else {
            r.measured
                .iter()
                .map(|(n, x)| format!("{n} {x} ({:+.1} %)", percent(v, *x)))
                .collect::<Vec<_>>()
                .join("; ")
        };
        rows.push(vec![
            r.quantity.to_string(),
            r.unit.to_string(),
            format!("{v:.4}"),
            th,
            meas,
            r.source.to_string(),
        ]);
        cmp.push(json!({"quantity": r.quantity, "unit": r.unit, "model": v, "thesis_model": r.thesis_model, "measured": r.measured.iter().map(|(n, x)| json!({"prototype": n, "value": x})).collect::<Vec<_>>(), "source": r.source}));
    }
    html.table(
        &[
            "quantity",
            "unit",
            "this model",
            "thesis model (this vs it)",
            "measured (this vs it)",
            "source",
        ],
        &rows,
    );
    html.p("Percentages are this model's difference from each reference. The thesis model misses the measured 70 bar drop of the Mark-1 prototypes (pressure losses upstream of the control ports, neglected in both models).");
    Ok(json!(cmp))
}
