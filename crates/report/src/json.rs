//! JSON shapes: what `phsv COMMAND --json` prints and the report's `summary.json`. Values
//! are SI; the keys scripts rely on are kept exactly (docs/files.md, "Units in files and JSON").

use crate::Study;
use phsv_beam::compare::StiffnessComparison;
use phsv_params::thesis::table_3_2_fea as fea;
use phsv_valve::linear::LinearAnalysis;
use phsv_valve::response::BodeCurve;
use serde_json::{Value, json};

/// The stiffness comparison (`phsv stiffness --json`, `summary.json` `stiffness`).
pub fn stiffness(s: &StiffnessComparison) -> Value {
    let f = s.fem_compliances();
    let a = &s.analytic;
    let st = &s.stiffness;
    json!({
        "analytic": {
            "k1": a.k1, "k2": a.k2, "k3": a.k3,
            "n1": a.n1, "n2": a.n2, "n3": a.n3,
            "k4": st.k4, "k5": st.k5, "k6": st.k6, "n4": st.n4, "n5": st.n5, "n6": st.n6,
        },
        "fem": {
            "k1": f.k1, "k2": f.k2, "k3": f.k3, "n1": f.n1, "n2": f.n2, "n3": f.n3,
            "elements": s.fem_elements(),
            "converged": s.fem.converged,
            "last_change": s.fem.last_change,
            "levels": s.fem.levels.iter().map(|l| json!({"elements": l.elements, "n3": l.compliances.n3, "k1": l.compliances.k1})).collect::<Vec<_>>(),
        },
        "thesis_fea": {
            "k1": fea::K1.value, "k2": fea::K2.value, "k3": fea::K3.value,
            "n1": fea::N1.value, "n2": fea::N2.value, "n3": fea::N3.value,
        },
        "piezo_moment_30v": 30.0 * s.assembly.moment_per_volt(),
        "units": "k1, n1: m/V; k2, k3, n2, n3: m/N; k4, n4: N/V; k5, k6, n5, n6: N/m; moment: N m",
    })
}

/// A linear analysis (`phsv linear --json`, `summary.json` `linear`).
pub fn linear(a: &LinearAnalysis) -> Value {
    json!({
        "poles": a.poles.iter().map(|p| json!({"re": p.re, "im": p.im, "natural_frequency": p.natural_frequency, "natural_frequency_hz": p.natural_frequency / (2.0 * std::f64::consts::PI), "damping": p.damping})).collect::<Vec<_>>(),
        "zeros": a.zeros.iter().map(|p| json!({"re": p.re, "im": p.im})).collect::<Vec<_>>(),
        "zpk_gain": a.zpk_gain,
        "numerator": a.numerator,
        "denominator": a.denominator,
        "dc_gain": a.dc_gain,
        "bandwidth_3db_hz": a.bandwidth.bandwidth_3db_hz,
        "phase_90_hz": a.bandwidth.phase_90_hz,
        "phase_90_with_delay_hz": a.bandwidth.phase_90_hz,
        "phase_90_without_delay_hz": a.bandwidth.phase_90_without_delay_hz,
        "flow_coefficients": a.flow,
        "reduced": {
            "gain": a.reduced.gain,
            "pole": a.reduced.pole,
            "steady_state_gain": a.reduced.steady_state_gain,
            "bandwidth_hz": a.reduced.bandwidth_hz,
        },
    })
}

/// One frequency response (`phsv bode --json`).
pub fn bode_curve(c: &BodeCurve) -> Value {
    json!({
        "supply_pressure": c.supply_pressure,
        "supply_pressure_pa": c.supply_pressure,
        "bandwidth_3db_hz": c.bandwidth.bandwidth_3db_hz,
        "phase_90_hz": c.bandwidth.phase_90_hz,
        "phase_90_with_delay_hz": c.bandwidth.phase_90_hz,
        "phase_90_without_delay_hz": c.bandwidth.phase_90_without_delay_hz,
        "low_frequency_gain": c.bandwidth.low_frequency_gain,
        "points": c.points,
    })
}

/// The headline numbers of a study (`summary.json`); `figures` is the number of figures
/// of its page.
pub fn summary(s: &Study, figures: usize) -> Result<Value, serde_json::Error> {
    let mut v = json!({ "source": s.source, "prototype": s.prototype });
    v["derived"] = serde_json::to_value(s.derived)?;
    v["stiffness"] = stiffness(&s.stiffness);
    let (sa, _) = s.options.step;
    v["step"] = json!({"amplitude": sa, "steady_state": s.step.steady_state, "time_constant": s.step.time_constant, "overshoot_percent": s.step.overshoot_percent});
    let (la, lf) = s.options.hysteresis_loop;
    v["loop"] = json!({"amplitude": la, "frequency_hz": lf, "stroke": s.hysteresis_loop.stroke, "hysteresis_percent": s.hysteresis_loop.hysteresis_percent});
    v["bode"] = json!(
        s.bode
            .iter()
            .map(|c| json!({"supply_pressure_bar": c.pressure_bar, "supply_pressure_pa": c.pressure_bar * phsv_params::BAR, "amplitude": c.amplitude, "amplitude_v": c.amplitude, "bandwidth_3db_hz": c.curve.bandwidth.bandwidth_3db_hz, "phase_90_hz": c.curve.bandwidth.phase_90_hz, "phase_90_with_delay_hz": c.curve.bandwidth.phase_90_hz, "phase_90_without_delay_hz": c.curve.bandwidth.phase_90_without_delay_hz, "low_frequency_gain": c.curve.bandwidth.low_frequency_gain}))
            .collect::<Vec<_>>()
    );
    v["linear"] = linear(&s.linear.analysis);
    v["linear"]["jacobian_pole_difference"] = json!(s.linear.jacobian_pole_difference);
    v["tradeoff"] =
        json!({"bandwidth_hz": s.tradeoff.here.bandwidth_hz, "stroke": s.tradeoff.here.stroke});
    if let Some(rows) = &s.comparison {
        v["thesis_comparison"] = json!(rows.iter().map(|r| {
            let (k, si) = si_of(r.unit);
            json!({"quantity": r.quantity, "unit": r.unit, "model": r.model, "thesis_model": r.thesis_model, "measured": r.measured.iter().map(|(n, x)| json!({"prototype": n, "value": x, "value_si": x * k})).collect::<Vec<_>>(), "source": r.source, "si_unit": si, "model_si": r.model * k, "thesis_model_si": r.thesis_model.map(|x| x * k)})
        }).collect::<Vec<_>>());
    }
    if let Some(f) = &s.fit {
        v["fit"] = json!({"parameters": f.names.iter().zip(&f.values).map(|(n, x)| (n.clone(), json!(x))).collect::<serde_json::Map<_, _>>(), "rms": f.rms, "nrmse": f.nrmse});
    }
    if let Some(c) = &s.calibration {
        v["calibration"] = crate::calibration::summary(c);
    }
    if let Some(t) = &s.tolerance {
        v["tolerance"] = serde_json::to_value(&t.study)?;
    }
    v["datasheet"] = crate::datasheet::json(&s.datasheet);
    if let Some(c) = &s.cfd {
        v["cfd_map"] = c.json();
    }
    v["figures"] = json!(figures);
    Ok(v)
}

/// Factor and SI unit of a display unit of the thesis's tables (`mm` → 1e-3 m).
pub fn si_of(unit: &str) -> (f64, &'static str) {
    match unit {
        "mm" => (1e-3, "m"),
        "mm/V" => (1e-3, "m/V"),
        "µm" | "um" => (1e-6, "m"),
        "bar" => (phsv_params::BAR, "Pa"),
        "l/min" => (1e-3 / 60.0, "m3/s"),
        "%" => (1.0, "%"),
        "Hz" => (1.0, "Hz"),
        _ => (f64::NAN, "unknown"),
    }
}

/// A vortex-valve summary without its characteristic (`phsv vortex compare --json`):
/// the library's SI fields and, beside them, the keys issue 7 fixed for scripts in
/// display units (`max_flow_lpm`, `outlet_pressure_limit_bar`,
/// `shutoff_control_flow_lpm`, and `flow_gain` in l/min per degree for the rotary valve).
pub fn vortex_summary(s: &phsv_vortex::compare::Summary) -> Result<Value, serde_json::Error> {
    let mut v = serde_json::to_value(s)?;
    if let Some(o) = v.as_object_mut() {
        o.remove("characteristic");
        let lpm = phsv_vortex::LPM;
        o.insert("max_flow_lpm".into(), json!(s.max_flow_m3_s / lpm));
        o.insert(
            "outlet_pressure_limit_bar".into(),
            json!(s.outlet_pressure_limit_pa / phsv_params::BAR),
        );
        if let Some(q) = s.shutoff_control_flow_m3_s {
            o.insert("shutoff_control_flow_lpm".into(), json!(q / lpm));
        }
        if let Some(g) = s.flow_gain_m3_s_per_deg {
            o.insert("flow_gain".into(), json!(g / lpm));
        }
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::si_of;

    #[test]
    fn every_published_unit_has_an_si_form() {
        for r in phsv_params::thesis::MARK1
            .iter()
            .chain(phsv_params::thesis::MARK2)
        {
            let (k, u) = si_of(r.unit);
            assert!(
                k.is_finite() && u != "unknown",
                "{}: {}",
                r.quantity,
                r.unit
            );
        }
        assert!((si_of("mm").0 - 1e-3).abs() < 1e-18);
    }
}
