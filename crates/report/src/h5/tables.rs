//! The tables of `results.h5`: parameters and derived ratios, the Table 3-2
//! compliances and stiffness constants, the comparison with the thesis and the measured
//! prototypes.

use super::table;
use crate::Study;
use phsv_io::h5::Writer;

pub(super) fn stiffness(w: &mut Writer, s: &Study) {
    let a = &s.stiffness.analytic;
    let f = s.stiffness.fem_compliances();
    use phsv_params::thesis::table_3_2_fea as t;
    let fea = [t::K1, t::K2, t::K3, t::N1, t::N2, t::N3].map(|r| r.value);
    let names = ["k1", "k2", "k3", "n1", "n2", "n3"];
    let units = ["m/V", "m/N", "m/N", "m/V", "m/N", "m/N"];
    table(
        w,
        "stiffness/compliances",
        &[
            (
                "analytic",
                vec![a.k1, a.k2, a.k3, a.n1, a.n2, a.n3],
                "see unit",
            ),
            ("fem", vec![f.k1, f.k2, f.k3, f.n1, f.n2, f.n3], "see unit"),
            ("thesis_fea", fea.to_vec(), "see unit"),
        ],
        &[
            ("name", names.map(String::from).to_vec()),
            ("unit", units.map(String::from).to_vec()),
        ],
    );
    w.attr(
        "stiffness/compliances",
        "source",
        "Table 3-2 (thesis FEA, ANSYS)",
    );
    let st = &s.stiffness.stiffness;
    for (n, v, u) in [
        ("k4_n_per_v", st.k4, "N/V"),
        ("k5_n_per_m", st.k5, "N/m"),
        ("k6_n_per_m", st.k6, "N/m"),
        ("n4_n_per_v", st.n4, "N/V"),
        ("n5_n_per_m", st.n5, "N/m"),
        ("n6_n_per_m", st.n6, "N/m"),
    ] {
        w.scalar(&format!("stiffness/stiffness/{n}"), v, u);
    }
    w.scalar(
        "stiffness/fem_elements",
        s.stiffness.fem_elements() as f64,
        "1",
    );
}

pub(super) fn parameters(w: &mut Writer, s: &Study) {
    let mut keys = Vec::new();
    let mut values = Vec::new();
    let mut text_keys = Vec::new();
    let mut text_values = Vec::new();
    if let Ok(v) = serde_json::to_value(&s.params) {
        flatten("", &v, &mut |k, x| match x {
            serde_json::Value::Number(n) => {
                keys.push(k.to_string());
                values.push(n.as_f64().unwrap_or(f64::NAN));
            }
            serde_json::Value::Bool(b) => {
                keys.push(k.to_string());
                values.push(if *b { 1.0 } else { 0.0 });
            }
            serde_json::Value::String(t) => {
                text_keys.push(k.to_string());
                text_values.push(t.clone());
            }
            _ => {}
        });
    }
    table(
        w,
        "parameters/numeric",
        &[(
            "value",
            values,
            "SI (each key's unit: its doc comment, `phsv params`)",
        )],
        &[("key", keys)],
    );
    table(
        w,
        "parameters/text",
        &[],
        &[("key", text_keys), ("value", text_values)],
    );
    let d = &s.derived;
    for (n, v, u) in [
        ("bimorph_second_moment_m4", d.bimorph_second_moment, "m^4"),
        ("initial_width_m", d.initial_width, "m"),
        ("length_ratio", d.length_ratio, "1"),
        ("stiffness_ratio", d.stiffness_ratio, "1"),
        ("guide_ratio", d.guide_ratio, "1"),
        ("piezo_moment_30v_n_m", d.piezo_moment_30v, "N m"),
        ("free_tip_deflection_30v_m", d.free_tip_deflection_30v, "m"),
        (
            "flow_force_stiffness_n_per_m",
            s.flow_force_stiffness,
            "N/m",
        ),
    ] {
        w.scalar(&format!("derived/{n}"), v, u);
    }
}

fn flatten(prefix: &str, v: &serde_json::Value, f: &mut dyn FnMut(&str, &serde_json::Value)) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, x, f);
            }
        }
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                flatten(&format!("{prefix}[{i}]"), x, f);
            }
        }
        other => f(prefix, other),
    }
}

pub(super) fn comparison(w: &mut Writer, s: &Study) {
    let Some(rows) = &s.comparison else {
        return;
    };
    let si = |u: &str| crate::json::si_of(u);
    table(
        w,
        "thesis_comparison",
        &[
            (
                "model",
                rows.iter().map(|r| r.model * si(r.unit).0).collect(),
                "see unit",
            ),
            (
                "thesis_model",
                rows.iter()
                    .map(|r| r.thesis_model.map_or(f64::NAN, |x| x * si(r.unit).0))
                    .collect(),
                "see unit (NaN: not published)",
            ),
        ],
        &[
            (
                "quantity",
                rows.iter().map(|r| r.quantity.to_string()).collect(),
            ),
            (
                "unit",
                rows.iter().map(|r| si(r.unit).1.to_string()).collect(),
            ),
            (
                "source",
                rows.iter().map(|r| r.source.to_string()).collect(),
            ),
        ],
    );
    let mut q = Vec::new();
    let mut proto = Vec::new();
    let mut unit = Vec::new();
    let mut val = Vec::new();
    for r in rows {
        for (n, x) in r.measured {
            q.push(r.quantity.to_string());
            proto.push(n.to_string());
            unit.push(si(r.unit).1.to_string());
            val.push(x * si(r.unit).0);
        }
    }
    table(
        w,
        "thesis_comparison/measured",
        &[("value", val, "see unit")],
        &[("quantity", q), ("prototype", proto), ("unit", unit)],
    );
}
