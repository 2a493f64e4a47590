//! The report's HDF5 file: every series and table of a study, self-describing. Each
//! dataset is named with its unit (`frequency_hz`, `x_s_m`) and carries a `units`
//! attribute (variable-length UTF-8); scalars are rank-0 datasets; the coordinates of a
//! series or grid are dimension scales (`CLASS = "DIMENSION_SCALE"`) that the data name
//! in their `dimensions` attribute (slowest axis first); a table is a group of
//! equal-length columns (`kind = "table"`), which `pandas.DataFrame({k: g[k][()] ...})`
//! turns into a frame. Everything is SI. The listing is in docs/files.md ("results.h5").

use crate::{ReportError, Study};
use phsv_io::h5::Writer;

mod tables;
use tables::{comparison, parameters, stiffness};

/// Row-major values of a 2-D grid.
fn flat(a: &ndarray::Array2<f64>) -> Vec<f64> {
    a.iter().copied().collect()
}

/// A series `y(x)` in `group`: `x` a dimension scale, every `y` naming it.
pub(crate) fn series(
    w: &mut Writer,
    group: &str,
    x: (&str, &[f64], &str),
    ys: &[(&str, &[f64], &str)],
) {
    w.scale(&format!("{group}/{}", x.0), x.1, x.2);
    for (name, y, unit) in ys {
        let p = format!("{group}/{name}");
        w.vector(&p, y, unit).dataset_attr(&p, "dimensions", x.0);
    }
}

/// A table: equal-length numeric columns `(name, values, unit)` and string columns.
fn table(
    w: &mut Writer,
    group: &str,
    num: &[(&str, Vec<f64>, &str)],
    text: &[(&str, Vec<String>)],
) {
    w.attr(group, "kind", "table");
    let mut order: Vec<&str> = Vec::new();
    for (name, values) in text {
        w.strings(&format!("{group}/{name}"), values);
        order.push(name);
    }
    for (name, values, unit) in num {
        w.vector(&format!("{group}/{name}"), values, unit);
        order.push(name);
    }
    w.attr(group, "columns", &order.join(","));
}

fn flow_force(w: &mut Writer, s: &Study) {
    let c = &s.flow_force;
    w.scale("flow_force/x_d_m", &c.x_d, "m").scale(
        "flow_force/supply_pressure_pa",
        &c.supply_pressures,
        "Pa",
    );
    let shape = [c.supply_pressures.len(), c.x_d.len()];
    let dims = "supply_pressure_pa,x_d_m";
    let force: Vec<f64> = c.force.iter().flatten().copied().collect();
    let rec: Vec<f64> = c.recovery.iter().flatten().copied().collect();
    w.dataset("flow_force/force_n", &force, &shape, "N")
        .dataset_attr("flow_force/force_n", "dimensions", dims)
        .dataset_attr("flow_force/force_n", "model", c.model);
    w.dataset("flow_force/recovery", &rec, &shape, "1")
        .dataset_attr("flow_force/recovery", "dimensions", dims)
        .dataset_attr(
            "flow_force/recovery",
            "long_name",
            "flow recovery, fraction of the supply flow (orifice model, Eqs 67-73)",
        );
    w.scalar("flow_force/stiffness_n_per_m", c.stiffness, "N/m");
}

fn responses(w: &mut Writer, s: &Study) {
    let st = &s.step;
    series(
        w,
        "step",
        ("t_s", &st.t, "s"),
        &[("x_s_m", &st.x_s, "m"), ("x_d_m", &st.x_d, "m")],
    );
    for (n, v, u) in [
        ("amplitude_v", st.amplitude, "V"),
        ("steady_state_m", st.steady_state, "m"),
        ("time_constant_s", st.time_constant, "s"),
        ("overshoot_percent", st.overshoot_percent, "%"),
        ("delay_s", st.delay, "s"),
    ] {
        w.scalar(&format!("step/{n}"), v, u);
    }
    let l = &s.hysteresis_loop;
    series(
        w,
        "loop",
        ("voltage_v", &l.voltage, "V"),
        &[("x_s_m", &l.x_s, "m")],
    );
    w.scalar("loop/stroke_m", l.stroke, "m")
        .scalar("loop/hysteresis_percent", l.hysteresis_percent, "%")
        .scalar("loop/frequency_hz", l.frequency_hz, "Hz")
        .scalar("loop/amplitude_v", s.options.hysteresis_loop.0, "V");
    let delay = s.params.drive.delay;
    let mut rows: [Vec<f64>; 5] = Default::default();
    for c in &s.bode {
        let g = format!("bode/{:.0}bar_{}V", c.pressure_bar, c.amplitude);
        let pts = crate::figures_bode::merged(&c.curve.points, &c.resonance_points);
        bode_series(w, &g, &pts, delay);
        let b = &c.curve.bandwidth;
        w.scalar(
            &format!("{g}/supply_pressure_pa"),
            c.pressure_bar * phsv_params::BAR,
            "Pa",
        )
        .scalar(&format!("{g}/amplitude_v"), c.amplitude, "V")
        .scalar(&format!("{g}/bandwidth_3db_hz"), b.bandwidth_3db_hz, "Hz")
        .scalar(&format!("{g}/phase_90_hz"), b.phase_90_hz, "Hz")
        .scalar(
            &format!("{g}/low_frequency_gain_m_per_v"),
            b.low_frequency_gain,
            "m/V",
        );
        w.attr(&g, "phase_90_hz", "with the amplifier delay");
        if let Some(v) = b.phase_90_without_delay_hz {
            w.scalar(&format!("{g}/phase_90_without_delay_hz"), v, "Hz");
        }
        for (r, v) in rows.iter_mut().zip([
            c.pressure_bar * phsv_params::BAR,
            c.amplitude,
            b.bandwidth_3db_hz,
            b.phase_90_hz,
            b.low_frequency_gain,
        ]) {
            r.push(v);
        }
    }
    let [p, a, f3, f90, g] = rows;
    table(
        w,
        "bode/summary",
        &[
            ("supply_pressure_pa", p, "Pa"),
            ("amplitude_v", a, "V"),
            ("bandwidth_3db_hz", f3, "Hz"),
            ("phase_90_hz", f90, "Hz"),
            ("low_frequency_gain_m_per_v", g, "m/V"),
        ],
        &[],
    );
}

/// Frequency, gain, phase (with and without the delay) and the amplitude ratio.
fn bode_series(w: &mut Writer, g: &str, pts: &[phsv_valve::response::BodePoint], delay: f64) {
    let f: Vec<f64> = pts.iter().map(|q| q.frequency_hz).collect();
    let m: Vec<f64> = pts.iter().map(|q| q.magnitude).collect();
    let ph: Vec<f64> = pts.iter().map(|q| q.phase_deg).collect();
    let nd = crate::figures_bode::phase_without_delay(pts, delay);
    let db = crate::figures_bode::amplitude_ratio_db(pts);
    series(
        w,
        g,
        ("frequency_hz", &f, "Hz"),
        &[
            ("magnitude_m_per_v", &m, "m/V"),
            ("phase_deg", &ph, "deg"),
            ("phase_without_delay_deg", &nd, "deg"),
            ("amplitude_ratio_db", &db, "dB re the first point"),
        ],
    );
}

fn linear(w: &mut Writer, s: &Study) {
    let an = &s.linear.analysis;
    let col = |v: &[phsv_valve::linear::Pole], f: fn(&phsv_valve::linear::Pole) -> f64| {
        v.iter().map(f).collect::<Vec<_>>()
    };
    table(
        w,
        "linear/poles",
        &[
            ("re_per_s", col(&an.poles, |p| p.re), "1/s"),
            ("im_rad_s", col(&an.poles, |p| p.im), "rad/s"),
            (
                "natural_frequency_rad_s",
                col(&an.poles, |p| p.natural_frequency),
                "rad/s",
            ),
            (
                "natural_frequency_hz",
                col(&an.poles, |p| {
                    p.natural_frequency / (2.0 * std::f64::consts::PI)
                }),
                "Hz",
            ),
            ("damping", col(&an.poles, |p| p.damping), "1"),
        ],
        &[],
    );
    table(
        w,
        "linear/zeros",
        &[
            ("re_per_s", col(&an.zeros, |p| p.re), "1/s"),
            ("im_rad_s", col(&an.zeros, |p| p.im), "rad/s"),
        ],
        &[],
    );
    if let Some(v) = an.bandwidth.phase_90_without_delay_hz {
        w.scalar("linear/phase_90_without_delay_hz", v, "Hz");
    }
    w.scalar("linear/dc_gain_m_per_v", an.dc_gain, "m/V")
        .scalar(
            "linear/bandwidth_3db_hz",
            an.bandwidth.bandwidth_3db_hz,
            "Hz",
        )
        .scalar("linear/phase_90_hz", an.bandwidth.phase_90_hz, "Hz")
        .scalar("linear/zpk_gain", an.zpk_gain, "m/V s^(poles - zeros)")
        .scalar("linear/reduced/gain_m_per_v_s", an.reduced.gain, "m/(V s)")
        .scalar("linear/reduced/pole_per_s", an.reduced.pole, "1/s")
        .scalar("linear/reduced/bandwidth_hz", an.reduced.bandwidth_hz, "Hz")
        .scalar(
            "linear/reduced/steady_state_gain_m_per_v",
            an.reduced.steady_state_gain,
            "m/V",
        );
    w.attr(
        "linear/reduced",
        "transfer_function",
        "gain / (s + pole), m/V (Eq 137)",
    );
    w.attr(
        "linear",
        "transfer_function",
        &crate::transfer::factored(an),
    );
    bode_series(
        w,
        "linear/response_linear",
        &s.linear.linear_points,
        s.params.drive.delay,
    );
    bode_series(
        w,
        "linear/response_reduced",
        &s.linear.reduced_points,
        s.params.drive.delay,
    );
}

fn tradeoff(w: &mut Writer, s: &Study) {
    let t = &s.tradeoff;
    w.scale("tradeoff/length_ratio", &t.length_ratios, "1")
        .scale("tradeoff/stiffness_ratio", &t.stiffness_ratios, "1");
    let shape = [t.stiffness_ratios.len(), t.length_ratios.len()];
    let dims = "stiffness_ratio,length_ratio";
    for (n, a, u) in [
        ("bandwidth_hz", &t.data.bandwidth_hz, "Hz"),
        (
            "bandwidth_no_flow_force_hz",
            &t.data.bandwidth_no_flow_force_hz,
            "Hz",
        ),
        ("stroke_m", &t.data.stroke_m, "m"),
    ] {
        let p = format!("tradeoff/{n}");
        w.dataset(&p, &flat(a), &shape, u)
            .dataset_attr(&p, "dimensions", dims);
    }
    w.attr("tradeoff", "model", "reduced (Eqs 137-140)");
    w.scalar("tradeoff/guide_ratio", t.guide_ratio, "1")
        .scalar("tradeoff/here/bandwidth_hz", t.here.bandwidth_hz, "Hz")
        .scalar("tradeoff/here/stroke_m", t.here.stroke, "m");
}

/// The OpenFOAM flow-force map: the table on its axes, the stiffness per pressure, and
/// the bandwidths with the map against the linear law.
fn cfd_map(w: &mut Writer, c: &crate::cfd::CfdComparison) {
    let t = &c.table.force;
    w.scale("cfd_map/x_d_m", &t.x, "m")
        .scale("cfd_map/supply_pressure_pa", &t.p, "Pa");
    w.dataset("cfd_map/force_n", &t.values, &[t.p.len(), t.x.len()], "N")
        .dataset_attr("cfd_map/force_n", "dimensions", "supply_pressure_pa,x_d_m");
    let col =
        |g: fn(&crate::cfd::MapStiffness) -> f64| c.stiffness.iter().map(g).collect::<Vec<f64>>();
    table(
        w,
        "cfd_map/stiffness",
        &[
            ("supply_pressure_pa", col(|s| s.supply_pressure_pa), "Pa"),
            ("stiffness_n_per_m", col(|s| s.stiffness_n_per_m), "N/m"),
            (
                "stiffness_n_per_m_per_bar",
                col(|s| s.stiffness_per_bar),
                "N/m/bar",
            ),
        ],
        &[],
    );
    let b = |g: fn(&crate::cfd::MapBode) -> f64| c.bode.iter().map(g).collect::<Vec<f64>>();
    table(
        w,
        "cfd_map/bode",
        &[
            (
                "supply_pressure_pa",
                b(|b| b.linear.pressure_bar * phsv_params::BAR),
                "Pa",
            ),
            ("amplitude_v", b(|b| b.linear.amplitude), "V"),
            (
                "linear_law_bandwidth_3db_hz",
                b(|b| b.linear.curve.bandwidth.bandwidth_3db_hz),
                "Hz",
            ),
            (
                "map_bandwidth_3db_hz",
                b(|b| b.map.curve.bandwidth.bandwidth_3db_hz),
                "Hz",
            ),
            (
                "linear_law_phase_90_hz",
                b(|b| b.linear.curve.bandwidth.phase_90_hz),
                "Hz",
            ),
            (
                "map_phase_90_hz",
                b(|b| b.map.curve.bandwidth.phase_90_hz),
                "Hz",
            ),
        ],
        &[],
    );
}

/// The bytes of `results.h5`.
pub fn render(s: &Study) -> Result<Vec<u8>, ReportError> {
    let mut w = Writer::new();
    w.attr(
        "",
        "content",
        "phsv report results (SI units; see each dataset's `units`)",
    );
    w.attr("", "source", &s.source);
    if let Some(p) = s.prototype {
        w.attr("", "prototype", p);
    }
    parameters(&mut w, s);
    stiffness(&mut w, s);
    flow_force(&mut w, s);
    responses(&mut w, s);
    linear(&mut w, s);
    tradeoff(&mut w, s);
    comparison(&mut w, s);
    if let Some(f) = &s.fit {
        w.vector("fit/input", &f.input, "as measured")
            .vector("fit/measured", &f.output, "as measured")
            .vector("fit/fitted", &f.fitted, "as measured");
        table(
            &mut w,
            "fit/parameters",
            &[
                ("value", f.values.clone(), "SI"),
                ("std", f.std.clone(), "SI"),
            ],
            &[("name", f.names.clone())],
        );
        w.scalar("fit/rms", f.rms, "output units")
            .scalar("fit/nrmse", f.nrmse, "1");
    }
    if let Some(c) = &s.calibration {
        crate::calibration::h5(&mut w, c);
    }
    if let Some(t) = &s.tolerance {
        crate::tolerance::h5(&mut w, t);
    }
    if let Some(c) = &s.cfd {
        cfd_map(&mut w, c);
    }
    Ok(w.to_bytes()?)
}
