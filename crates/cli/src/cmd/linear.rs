//! `phsv linear`: the linearised model (poles, zeros, transfer function, Eq 130-131), the
//! reduced model (Eq 137), and the three fidelity levels on one Bode plot.

use crate::cmd::valve::{bode_figure, model};
use crate::common::{Common, print_json, write_atomic};
use anyhow::Result;
use phsv_valve::linear::{self, LinearAnalysis};
use phsv_valve::response::{BodePoint, SteppedSine, log_frequencies, stepped_sine};
use serde_json::json;
use std::f64::consts::PI;

/// Arguments of `phsv linear`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub common: Common,
    /// Amplitude of the nonlinear stepped sine drawn beside the linear models, V (0: none).
    #[arg(long, default_value_t = 3.0)]
    pub amplitude: f64,
}

/// Bode points of the linear and reduced models at `f`.
pub fn linear_points(
    ss: &linear::StateSpace,
    r: &linear::Reduced,
    f: &[f64],
) -> Result<(Vec<BodePoint>, Vec<BodePoint>)> {
    let mut lin = Vec::new();
    let mut red = Vec::new();
    for &fi in f {
        let (g, _) = ss.response(fi)?;
        lin.push(BodePoint {
            frequency_hz: fi,
            magnitude: g,
            phase_deg: ss.unwrapped_phase(fi)?,
        });
        let w = 2.0 * PI * fi;
        let g_r = r.gain / (w * w + r.pole * r.pole).sqrt();
        red.push(BodePoint {
            frequency_hz: fi,
            magnitude: g_r,
            phase_deg: -(w / r.pole).atan().to_degrees() - 360.0 * fi * ss.delay,
        });
    }
    Ok((lin, red))
}

/// JSON of a linear analysis (fields relied on by scripts).
pub fn to_json(a: &LinearAnalysis) -> serde_json::Value {
    json!({
        "poles": a.poles.iter().map(|p| json!({"re": p.re, "im": p.im, "natural_frequency": p.natural_frequency, "damping": p.damping})).collect::<Vec<_>>(),
        "zeros": a.zeros.iter().map(|p| json!({"re": p.re, "im": p.im})).collect::<Vec<_>>(),
        "zpk_gain": a.zpk_gain,
        "numerator": a.numerator,
        "denominator": a.denominator,
        "dc_gain": a.dc_gain,
        "bandwidth_3db_hz": a.bandwidth.bandwidth_3db_hz,
        "phase_90_hz": a.bandwidth.phase_90_hz,
        "flow_coefficients": a.flow,
        "reduced": {
            "gain": a.reduced.gain,
            "pole": a.reduced.pole,
            "steady_state_gain": a.reduced.steady_state_gain,
            "bandwidth_hz": a.reduced.bandwidth_hz,
        },
    })
}

/// The factored transfer function as text, like Eq 131.
pub fn factored(a: &LinearAnalysis) -> String {
    let term = |re: f64, im: f64| {
        if im.abs() < 1e-9 * re.abs().max(1.0) {
            format!("(s {} {:.4e})", if re < 0.0 { "+" } else { "-" }, re.abs())
        } else {
            format!(
                "(s^2 {} {:.4e} s + {:.4e})",
                if re < 0.0 { "+" } else { "-" },
                2.0 * re.abs(),
                re * re + im * im
            )
        }
    };
    let group = |v: &[phsv_valve::linear::Pole]| {
        v.iter()
            .filter(|p| p.im >= 0.0)
            .map(|p| term(p.re, p.im))
            .collect::<Vec<_>>()
            .join("")
    };
    format!(
        "{:.4e} {} / {}",
        a.zpk_gain,
        group(&a.zeros),
        group(&a.poles)
    )
}

/// Run `phsv linear`.
pub fn run(a: &Args) -> Result<()> {
    let p = a.common.params()?;
    let m = model(&p)?;
    let an = linear::analyse(&m)?;
    let ss = linear::analytic(&m)?;
    let f = log_frequencies(1.0, 1000.0, 60);
    let (lin, red) = linear_points(&ss, &an.reduced, &f)?;
    let mut curves = vec![
        ("linear (Eq 130)".to_string(), lin),
        ("reduced (Eq 137)".to_string(), red),
    ];
    if a.amplitude > 0.0 {
        let nl = stepped_sine(
            &m,
            &SteppedSine::new(a.amplitude),
            &log_frequencies(1.0, 1000.0, 30),
            &|| {},
        )?;
        curves.insert(0, (format!("nonlinear, {} V", a.amplitude), nl));
    }
    let path = a.common.out.join("linear.svg");
    write_atomic(
        &path,
        bode_figure("Three fidelity levels", &curves)?.as_bytes(),
    )?;
    if a.common.json {
        let mut v = to_json(&an);
        v["figure"] = json!(path);
        return print_json(&v);
    }
    println!(
        "Linearised valve about null (P_pae = {:.3} bar, Eq 83)",
        an.flow.null_pressure / 1e5
    );
    println!(
        "w1 = {:.4e}, w2 = {:.4e} m^2/s; u1 = {:.4e}, u2 = {:.4e} m^3/(s Pa) (Eqs 96-98)",
        an.flow.w1, an.flow.w2, an.flow.u1, an.flow.u2
    );
    println!("poles:");
    for q in &an.poles {
        println!(
            "  {:>12.3} {:+12.3}i   wn = {:>10.2} rad/s ({:>8.2} Hz), zeta = {:.4}",
            q.re,
            q.im,
            q.natural_frequency,
            q.natural_frequency / (2.0 * PI),
            q.damping
        );
    }
    println!("zeros:");
    for q in &an.zeros {
        println!("  {:>12.3} {:+12.3}i", q.re, q.im);
    }
    println!("x_s/V = {}", factored(&an));
    println!(
        "DC gain {:.4e} m/V ({:.4} mm at 30 V); -3 dB {:.2} Hz; -90° (with delay) {:.2} Hz",
        an.dc_gain,
        an.dc_gain * 30e3,
        an.bandwidth.bandwidth_3db_hz,
        an.bandwidth.phase_90_hz
    );
    println!(
        "reduced (Eq 137): {:.4e} / (s + {:.2}) -> {:.2} Hz, K_ss = {:.4e} m/V",
        an.reduced.gain, an.reduced.pole, an.reduced.bandwidth_hz, an.reduced.steady_state_gain
    );
    println!("figure: {}", path.display());
    Ok(())
}
