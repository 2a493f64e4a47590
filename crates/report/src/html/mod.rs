//! The report page: every section of a [`Study`] as text, tables and inline SVG.

mod page;

pub use page::{Html, esc, f};

use crate::{ReportError, Study, figures};
use phsv_params::BAR;
use phsv_params::thesis::EQ_141;

/// Relative difference in percent.
pub fn percent(model: f64, reference: f64) -> f64 {
    100.0 * (model - reference) / reference
}

/// The page of a study: `(html, number of figures)`.
pub fn render(s: &Study) -> Result<(String, usize), ReportError> {
    let mut h = Html {
        body: String::new(),
        toc: vec![],
        figures: 0,
    };
    parameters(&mut h, s);
    stiffness(&mut h, s)?;
    jet(&mut h, s)?;
    nonlinear(&mut h, s)?;
    bode(&mut h, s)?;
    linear(&mut h, s)?;
    tradeoff(&mut h, s)?;
    if let (Some(name), Some(rows)) = (s.prototype, &s.comparison) {
        comparison(&mut h, name, rows);
    }
    if let Some(fit) = &s.fit {
        measured_fit(&mut h, fit)?;
    }
    if let Some(c) = &s.calibration {
        crate::calibration::html(&mut h, c)?;
    }
    if let Some(t) = &s.tolerance {
        crate::tolerance::html(&mut h, t)?;
    }
    crate::datasheet::section(&mut h, &s.datasheet)?;
    if let Some(c) = &s.cfd {
        c.section(&mut h)?;
    }
    let title = format!("phsv report: {}", s.source);
    Ok((h.finish(&title), h.figures))
}

fn parameters(h: &mut Html, s: &Study) {
    let (p, d) = (&s.params, &s.derived);
    h.section("params", "Parameters and derived ratios");
    h.p(&format!("Parameter set: {}. SI units. Ratios of chapter 5: L_r = L_b/L_f, k_r = E_b I_b/(E_f I_f), L_dr = L_d/L_f.", s.source));
    h.table(
        &["quantity", "value"],
        &[
            vec![
                "bimorph free length L_b (m)".into(),
                format!("{:.4e}", p.bimorph.free_length),
            ],
            vec![
                "deflector guide length L_d (m)".into(),
                format!("{:.4e}", p.deflector.guide_length),
            ],
            vec![
                "feedback wire length L_f (m)".into(),
                format!("{:.4e}", p.feedback_wire.length),
            ],
            vec![
                "I_b = 2bh^3/3 (m^4, Eq 5)".into(),
                format!("{:.4e}", d.bimorph_second_moment),
            ],
            vec![
                "x0 = (J_w - S_w)/2 (m, Eq 68)".into(),
                format!("{:.3e}", d.initial_width),
            ],
            vec!["L_r".into(), f(d.length_ratio, 4)],
            vec!["k_r".into(), f(d.stiffness_ratio, 3)],
            vec!["L_dr".into(), f(d.guide_ratio, 4)],
            vec![
                "piezo moment at 30 V (N mm, Eq 4)".into(),
                f(d.piezo_moment_30v * 1e3, 3),
            ],
            vec![
                "supply / return pressure (bar)".into(),
                format!(
                    "{} / {}",
                    p.operating.supply_pressure / BAR,
                    p.operating.return_pressure / BAR
                ),
            ],
            vec![
                "K_ff at P_s (N/m, Eq 62)".into(),
                f(s.flow_force_stiffness, 1),
            ],
            vec![
                "flow-force model / hysteresis model".into(),
                format!("{:?} / {:?}", p.flow_force.model, p.hysteresis.model),
            ],
        ],
    );
}

fn stiffness(h: &mut Html, s: &Study) -> Result<(), ReportError> {
    let c = &s.stiffness;
    h.section(
        "stiffness",
        "Stiffness constants: analytic vs FEM vs thesis FEA (Table 3-2)",
    );
    let rows: Vec<Vec<String>> = c
        .rows()
        .into_iter()
        .map(|(n, an, fe, th)| {
            let sc = if n.ends_with('1') { 30e3 } else { 1e3 };
            vec![
                if n.ends_with('1') {
                    format!("{n} × 30 V (mm)")
                } else {
                    format!("{n} (mm/N)")
                },
                f(an * sc, 4),
                f(fe * sc, 4),
                format!("{:.1e}", (fe - an).abs() / an.abs()),
                f(th * sc, 3),
                format!("{:+.1}", percent(an, th)),
            ]
        })
        .collect();
    h.table(
        &[
            "constant",
            "analytic",
            "FEM",
            "|FEM-analytic|/analytic",
            "thesis FEA",
            "analytic vs FEA (%)",
        ],
        &rows,
    );
    let st = &c.stiffness;
    h.p(&format!(
        "Stiffness constants (Eqs 51-59, D = k2 n3 - k3 n2 > 0): k4 = {:.4e} N/V, k5 = {:.4e} N/m, k6 = {:.4e} N/m, n4 = {:.4e} N/V, n5 = {:.4e} N/m, n6 = {:.4e} N/m. FEM: {} elements after a {}-level mesh study (last change {:.1e}). The thesis's ANSYS column was computed with L_d = 6 mm (Table 3-1; preset mark1-table3-1) and breaks Maxwell-Betti reciprocity (k3 0.28 vs n2 0.26), so no linear frame model can match it exactly.",
        st.k4, st.k5, st.k6, st.n4, st.n5, st.n6, c.fem_elements(), c.fem.levels.len(), c.fem.last_change
    ));
    h.figure(
        &figures::stiffness(c, &figures::made_by(&s.source, &s.params))?,
        "Assembly compliances: analytic (Eqs 32-45), finite elements, thesis FEA.",
    );
    Ok(())
}

fn jet(h: &mut Html, s: &Study) -> Result<(), ReportError> {
    h.section("jet", "First stage: flow force and flow recovery");
    h.p(&format!(
        "Flow-force model: {} (K_ff at null = {:.1} N/m at {:.0} bar).",
        s.flow_force.model,
        s.flow_force.stiffness,
        s.params.operating.supply_pressure / BAR
    ));
    h.figure(
        &figures::flow_force(&s.flow_force)?,
        "Flow force on the deflector and flow recovery of the receivers.",
    );
    Ok(())
}

fn nonlinear(h: &mut Html, s: &Study) -> Result<(), ReportError> {
    let (stp, lp) = (&s.step, &s.hysteresis_loop);
    h.section("nonlinear", "Nonlinear model: step and hysteresis loop");
    h.p(&format!(
        "30 V step: steady spool displacement {:.4} mm, 63 % time {:.2} ms after the {:.1} ms amplifier delay, overshoot {:.2} %. Loop at 30 V, 0.5 Hz: stroke {:.4} mm peak to peak, loop half-width ±{:.2} % of the stroke (the thesis's measure at 0.5 Hz; the datasheet's quasi-static hysteresis is in % of rated signal over a 100 s cycle) ({}).",
        stp.steady_state * 1e3, stp.time_constant * 1e3, stp.delay * 1e3, stp.overshoot_percent, lp.stroke * 1e3, lp.hysteresis_percent,
        if s.params.hysteresis.model == phsv_params::HysteresisModel::None { "no Bouc-Wen parameters: the loop width is the dynamic lag only; Table 3-5 is empty, fit them with phsv fit" } else { "Bouc-Wen" }
    ));
    let by = figures::made_by(&s.source, &s.params);
    h.figure(
        &figures::step(stp, &by)?,
        "Step response to 30 V (Fig 3.20).",
    );
    h.figure(
        &figures::hysteresis_loop(lp, &by)?,
        "Spool displacement against demand at 0.5 Hz (Fig 3.21).",
    );
    Ok(())
}

fn bode(h: &mut Html, s: &Study) -> Result<(), ReportError> {
    h.section("bode", "Nonlinear model: frequency responses");
    let rows: Vec<Vec<String>> = s
        .bode
        .iter()
        .map(|c| {
            let b = &c.curve.bandwidth;
            vec![
                f(c.pressure_bar, 0),
                f(c.amplitude, 1),
                f(b.bandwidth_3db_hz, 2),
                f(b.phase_90_hz, 2),
                b.phase_90_without_delay_hz
                    .map_or_else(|| "beyond 1 kHz".to_string(), |v| f(v, 2)),
                format!("{:.4e}", b.low_frequency_gain * 1e3),
            ]
        })
        .collect();
    h.table(
        &[
            "P_s (bar)",
            "amplitude (V)",
            "-3 dB (Hz)",
            "-90° with the delay (Hz)",
            "-90° without the delay (Hz)",
            "gain at 1 Hz (mm/V)",
        ],
        &rows,
    );
    let o = bode_options(s);
    for (v, caption) in [
        (
            30.0,
            "Stepped-sine frequency response at 30 V (Fig 3.18): amplitude ratio re the 1 Hz gain, phase lag without the amplifier delay (the table gives −90° with and without it); circles mark the −3 dB and −90° crossings, extra points resolve the resonance.",
        ),
        (
            22.5,
            "The prototypes' drive, 22.5 V (chapter 4): the model's frequency responses with the measured −3 dB frequencies of the prototypes (points on the −3 dB line, source in the legend; phsv_params::thesis).",
        ),
    ] {
        let traces = nonlinear_traces(s, v);
        if traces.is_empty() {
            continue;
        }
        let mut o = o.clone();
        o.measured = measured(s, v);
        h.figure(
            &figures::bode(
                &format!(
                    "Nonlinear valve, {v} V ({})",
                    figures::made_by(&s.source, &s.params)
                ),
                &traces,
                &o,
            )?,
            caption,
        );
    }
    Ok(())
}

/// Palette index of a supply pressure (the same colour in every Bode figure).
fn pressure_colour(s: &Study, bar: f64) -> usize {
    let mut seen: Vec<f64> = Vec::new();
    for c in &s.bode {
        if !seen.iter().any(|b| (b - c.pressure_bar).abs() < 1e-9) {
            seen.push(c.pressure_bar);
        }
    }
    seen.iter()
        .position(|b| (b - bar).abs() < 1e-9)
        .unwrap_or(0)
}

fn bode_options(s: &Study) -> figures::BodeOptions {
    figures::BodeOptions {
        delay_s: s.params.drive.delay,
        include_delay: false,
        measured: vec![],
    }
}

fn nonlinear_traces(s: &Study, v: f64) -> Vec<figures::BodeTrace> {
    s.bode
        .iter()
        .filter(|c| (c.amplitude - v).abs() < 1e-9)
        .map(|c| figures::BodeTrace {
            label: format!("{:.0} bar", c.pressure_bar),
            points: crate::figures_bode::merged(&c.curve.points, &c.resonance_points),
            bandwidth_3db_hz: Some(c.curve.bandwidth.bandwidth_3db_hz),
            phase_90_with_delay_hz: Some(c.curve.bandwidth.phase_90_hz),
            colour: Some(pressure_colour(s, c.pressure_bar)),
            dashed: false,
        })
        .collect()
}

/// The measured −3 dB frequencies of this prototype at `v` volts, one entry a pressure.
fn measured(s: &Study, v: f64) -> Vec<figures::MeasuredBandwidth> {
    let Some((_, refs)) = crate::prototype::prototype(&s.params) else {
        return vec![];
    };
    s.bode
        .iter()
        .filter(|c| (c.amplitude - v).abs() < 1e-9)
        .filter_map(|c| {
            figures::MeasuredBandwidth::from_references(
                refs,
                c.pressure_bar,
                v,
                pressure_colour(s, c.pressure_bar),
            )
        })
        .collect()
}

pub use crate::transfer::{CANCEL_TOLERANCE, factored, factored_in};

fn linear(h: &mut Html, s: &Study) -> Result<(), ReportError> {
    let an = &s.linear.analysis;
    h.section("linear", "Linearised and reduced models (Eqs 78-141)");
    let prow: Vec<Vec<String>> = an
        .poles
        .iter()
        .map(|q| {
            vec![
                f(q.re, 2),
                f(q.im, 2),
                f(q.natural_frequency / (2.0 * std::f64::consts::PI), 2),
                f(q.damping, 4),
            ]
        })
        .collect();
    h.table(
        &[
            "Re (1/s)",
            "Im (rad/s)",
            "natural frequency (Hz)",
            "damping ratio",
        ],
        &prow,
    );
    h.p(&format!(
        "x_s/V = {} (mm/V; pole–zero pairs within {:.0e} relative cancelled). DC gain {:.4e} mm/V; -3 dB {:.2} Hz; -90° (with delay) {:.2} Hz. Analytic linearisation vs the nonlinear model's Jacobian: largest pole difference {:.1e} (relative). Reduced model (Eq 137): {:.4} / (s + {:.2}) in mm/V ({:.2} Hz); thesis Eq 141: {} / (s + {}).",
        factored_in(an, 1e3), CANCEL_TOLERANCE, an.dc_gain * 1e3, an.bandwidth.bandwidth_3db_hz, an.bandwidth.phase_90_hz, s.linear.jacobian_pole_difference, an.reduced.gain * 1e3, an.reduced.pole, an.reduced.bandwidth_hz, EQ_141.0, EQ_141.1
    ));
    let supply_bar = s.params.operating.supply_pressure / BAR;
    let mut three: Vec<figures::BodeTrace> = nonlinear_traces(s, 3.0)
        .into_iter()
        .filter(|t| t.label == format!("{supply_bar:.0} bar"))
        .map(|mut t| {
            t.label = format!("nonlinear 3 V, {supply_bar:.0} bar");
            t.colour = Some(0);
            t
        })
        .collect();
    three.push(figures::BodeTrace {
        colour: Some(1),
        dashed: true,
        ..figures::BodeTrace::new("linear (Eq 130)", s.linear.linear_points.clone())
    });
    three.push(figures::BodeTrace {
        colour: Some(2),
        dashed: true,
        ..figures::BodeTrace::new("reduced (Eq 137)", s.linear.reduced_points.clone())
    });
    let mut o = bode_options(s);
    o.measured = measured(s, 3.0)
        .into_iter()
        .filter(|m| m.label.contains(&format!(" {supply_bar:.0} bar")))
        .map(|mut m| {
            m.colour = 0;
            m
        })
        .collect();
    h.figure(
        &figures::bode(
            &format!(
                "Three fidelity levels ({})",
                figures::made_by(&s.source, &s.params)
            ),
            &three,
            &o,
        )?,
        "Nonlinear (3 V), linearised and reduced models on one Bode plot (Figs 3.22, 3.23), amplitude ratio re 1 Hz and phase lag without the amplifier delay; measured −3 dB frequencies at 3 V where the prototypes have them.",
    );
    Ok(())
}

fn tradeoff(h: &mut Html, s: &Study) -> Result<(), ReportError> {
    let (p, t) = (&s.params, &s.tradeoff);
    h.section("tradeoff", "Design trade-off (chapter 5)");
    h.p(&format!("Reduced-model bandwidth (Eq 140) and 30 V stroke (Eq 138) over L_r × k_r at L_dr = {:.2}, {:.0} bar. This design: {:.2} Hz, {:.3} mm.", t.guide_ratio, p.operating.supply_pressure / BAR, t.here.bandwidth_hz, t.here.stroke * 1e3));
    let nested = phsv_sweep::GridData::nested;
    h.figure(
        &figures::tradeoff_map(
            &format!(
                "Reduced-model bandwidth (Eq 137, colour) and stroke (lines, mm), L_dr = {:.2}",
                t.guide_ratio
            ),
            &t.length_ratios,
            &t.stiffness_ratios,
            t.guide_ratio,
            &nested(&t.data.bandwidth_hz),
            &nested(&t.data.stroke_m),
            &s.options.stroke_levels_mm,
            (p.length_ratio(), p.stiffness_ratio()),
            false,
        )?,
        "Design trade-off (Figs 5.2, 5.5) with the current design marked.",
    );
    Ok(())
}

fn comparison(h: &mut Html, name: &str, rows: &[crate::prototype::ComparisonRow]) {
    h.section(
        "thesis",
        &format!("{name}: this model vs the thesis model vs the measured prototypes"),
    );
    let body: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            let v = r.model;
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
            vec![
                r.quantity.to_string(),
                r.unit.to_string(),
                format!("{v:.4}"),
                th,
                meas,
                r.source.to_string(),
            ]
        })
        .collect();
    h.table(
        &[
            "quantity",
            "unit",
            "this model",
            "thesis model (this vs it)",
            "measured (this vs it)",
            "source",
        ],
        &body,
    );
    h.p("Percentages are this model's difference from each reference. The thesis model misses the measured 70 bar drop of the Mark-1 prototypes (pressure losses upstream of the control ports, neglected in both models).");
}

fn measured_fit(h: &mut Html, fit: &crate::study::MeasuredFit) -> Result<(), ReportError> {
    let m = &fit.measured;
    h.section("fit", &format!("Bouc-Wen fit to {}", m.path.display()));
    let rows: Vec<Vec<String>> = fit
        .names
        .iter()
        .zip(fit.values.iter().zip(&fit.std))
        .map(|(n, (v, s))| vec![n.clone(), format!("{v:.5e}"), format!("{s:.2e}")])
        .collect();
    h.table(&["parameter (Eq 64)", "value", "standard error"], &rows);
    h.p(&format!(
        "RMS error {:.4e} ({:.2} % of the output range) over {} samples; pre-processing: {}.",
        fit.rms,
        100.0 * fit.nrmse,
        fit.samples,
        fit.steps.join("; ")
    ));
    h.figure(
        &figures::fitted_loop(
            &fit.input,
            &fit.output,
            &fit.fitted,
            "Measured and fitted loop",
            &m.input_column,
            &m.output_column,
        )?,
        "Bouc-Wen (thesis form) fitted to the measured loop.",
    );
    Ok(())
}
