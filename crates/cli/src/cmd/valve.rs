//! `phsv simulate`, `phsv step`, `phsv bode`, `phsv loop`: the nonlinear valve model.

use crate::common::{Common, print_json, progress_bar, write_atomic};
use crate::plot::{self, Axes, Series};
use anyhow::{Result, bail};
use phsv_params::{BAR, ValveParams};
use phsv_valve::response::{
    self, BodePoint, ChirpConfig, SteppedSine, bandwidth_interpolated, bandwidth_stepped,
    log_frequencies,
};
use phsv_valve::{Input, SimOptions, ValveModel, idx, simulate};
use serde_json::json;

/// Build the valve model, with the flow-force table when the parameters ask for one.
pub fn model(p: &ValveParams) -> Result<ValveModel> {
    let ff = crate::cmd::jet::flow_force(p)?;
    Ok(ValveModel::with_flow_force(p, ff)?)
}

/// Demand signal kinds of `phsv simulate`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Signal {
    /// Step.
    Step,
    /// Sine.
    Sine,
    /// Logarithmic chirp from 1 Hz to --frequency.
    Chirp,
}

/// Arguments of `phsv simulate`.
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub common: Common,
    /// Demand signal.
    #[arg(long, value_enum, default_value = "sine")]
    pub input: Signal,
    /// Demand amplitude, V.
    #[arg(long, default_value_t = 30.0)]
    pub amplitude: f64,
    /// Sine frequency (or chirp end frequency), Hz.
    #[arg(long, default_value_t = 50.0)]
    pub frequency: f64,
    /// Simulated time, s.
    #[arg(long, default_value_t = 0.2)]
    pub duration: f64,
    /// Output sample rate, Hz.
    #[arg(long, default_value_t = 10_000.0)]
    pub rate: f64,
}

/// Run `phsv simulate`.
pub fn run_simulate(a: &SimulateArgs) -> Result<()> {
    let p = a.common.params()?;
    let m = model(&p)?;
    let input = match a.input {
        Signal::Step => Input::Step {
            amplitude: a.amplitude,
            rise: response::STEP_RISE,
        },
        Signal::Sine => Input::Sine {
            amplitude: a.amplitude,
            frequency: a.frequency,
        },
        Signal::Chirp => Input::Chirp {
            amplitude: a.amplitude,
            f0: 1.0,
            f1: a.frequency,
            duration: a.duration,
        },
    };
    if !(a.rate.is_finite() && a.rate > 0.0) {
        bail!("--rate {} must be a positive sample rate in Hz", a.rate);
    }
    let tr = simulate(&m, &input, &SimOptions::uniform(a.duration, a.rate))?;
    let names = [
        "t_s",
        "v_V",
        "x_d_m",
        "v_d_m_per_s",
        "x_s_m",
        "v_s_m_per_s",
        "p_pa_Pa",
        "p_pb_Pa",
        "n_m",
    ];
    let units = ["s", "V", "m", "m/s", "m", "m/s", "Pa", "Pa", "m"];
    let mut cols: Vec<Vec<f64>> = vec![tr.t.clone(), tr.input.clone()];
    for i in 0..phsv_valve::NSTATES {
        cols.push(tr.component(i));
    }
    let refs: Vec<&[f64]> = cols.iter().map(Vec::as_slice).collect();
    let csv_path = a.common.out.join("simulate.csv");
    write_atomic(
        &csv_path,
        phsv_io::csv_table::format(&names, &refs).as_bytes(),
    )?;
    let mut h5 = phsv_io::h5::Writer::new();
    h5.attr("", "source", &a.common.source_name());
    for ((n, u), c) in names.iter().zip(units).zip(&cols) {
        h5.vector(&format!("timeseries/{n}"), c, u);
    }
    let h5_path = a.common.out.join("simulate.h5");
    write_atomic(&h5_path, &h5.to_bytes()?)?;
    let svg = plot::stacked(&[
        (
            Axes {
                title: "Spool and deflector displacement".into(),
                x_label: "t (s)".into(),
                y_label: "mm".into(),
                log_x: false,
            },
            vec![
                Series::line(
                    "x_s",
                    tr.t.iter()
                        .zip(&cols[4])
                        .map(|(t, x)| (*t, x * 1e3))
                        .collect(),
                ),
                Series::line(
                    "x_d",
                    tr.t.iter()
                        .zip(&cols[2])
                        .map(|(t, x)| (*t, x * 1e3))
                        .collect(),
                ),
            ],
        ),
        (
            Axes {
                title: "Control-port pressures".into(),
                x_label: "t (s)".into(),
                y_label: "bar".into(),
                log_x: false,
            },
            vec![
                Series::line(
                    "P_pa",
                    tr.t.iter()
                        .zip(&cols[6])
                        .map(|(t, x)| (*t, x / BAR))
                        .collect(),
                ),
                Series::line(
                    "P_pb",
                    tr.t.iter()
                        .zip(&cols[7])
                        .map(|(t, x)| (*t, x / BAR))
                        .collect(),
                ),
            ],
        ),
    ])?;
    let svg_path = a.common.out.join("simulate.svg");
    write_atomic(&svg_path, svg.as_bytes())?;
    let xs = tr.component(idx::XS);
    let peak = xs.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if a.common.json {
        return print_json(&json!({
            "samples": tr.t.len(),
            "peak_spool_displacement": peak,
            "final_spool_displacement": xs.last().copied().unwrap_or(0.0),
            "solver": tr.stats,
            "files": { "csv": csv_path, "hdf5": h5_path, "figure": svg_path },
        }));
    }
    println!(
        "simulated {} s ({} samples): peak |x_s| = {:.4} mm",
        a.duration,
        tr.t.len(),
        peak * 1e3
    );
    println!("solver: {:?}", tr.stats);
    println!(
        "wrote {}, {}, {}",
        csv_path.display(),
        h5_path.display(),
        svg_path.display()
    );
    Ok(())
}

/// Arguments of `phsv step`.
#[derive(Debug, clap::Args)]
pub struct StepArgs {
    #[command(flatten)]
    pub common: Common,
    /// Step amplitude, V.
    #[arg(long, default_value_t = 30.0)]
    pub amplitude: f64,
    /// Simulated time, s.
    #[arg(long, default_value_t = 0.05)]
    pub duration: f64,
}

/// Step figure.
pub fn step_figure(s: &response::StepResponse) -> Result<String> {
    plot::line_chart(
        &Axes {
            title: format!("Step response, {} V", s.amplitude),
            x_label: "t (ms)".into(),
            y_label: "displacement (mm)".into(),
            log_x: false,
        },
        &[
            Series::line(
                "spool x_s",
                s.t.iter()
                    .zip(&s.x_s)
                    .map(|(t, x)| (t * 1e3, x * 1e3))
                    .collect(),
            ),
            Series::line(
                "deflector x_d",
                s.t.iter()
                    .zip(&s.x_d)
                    .map(|(t, x)| (t * 1e3, x * 1e3))
                    .collect(),
            ),
        ],
    )
}

/// Run `phsv step`.
pub fn run_step(a: &StepArgs) -> Result<()> {
    let p = a.common.params()?;
    let s = response::step(&model(&p)?, a.amplitude, a.duration)?;
    let path = a.common.out.join("step.svg");
    write_atomic(&path, step_figure(&s)?.as_bytes())?;
    if a.common.json {
        return print_json(&json!({
            "amplitude": s.amplitude,
            "steady_state": s.steady_state,
            "time_constant": s.time_constant,
            "overshoot_percent": s.overshoot_percent,
            "delay": s.delay,
            "figure": path,
        }));
    }
    println!(
        "step {} V: steady state {:.4} mm, time constant {:.3} ms (after the {} ms delay), overshoot {:.2} %",
        a.amplitude,
        s.steady_state * 1e3,
        s.time_constant * 1e3,
        s.delay * 1e3,
        s.overshoot_percent
    );
    println!("figure: {}", path.display());
    Ok(())
}

/// Frequency-response method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// Stepped sine with harmonic fitting; crossings refined by further simulations.
    Stepped,
    /// Chirp with Welch-averaged cross/auto spectra.
    Chirp,
}

/// Arguments of `phsv bode`.
#[derive(Debug, clap::Args)]
pub struct BodeArgs {
    #[command(flatten)]
    pub common: Common,
    /// Demand amplitude, V.
    #[arg(long, default_value_t = 30.0)]
    pub amplitude: f64,
    /// Method.
    #[arg(long, value_enum, default_value = "stepped")]
    pub method: Method,
    /// Supply pressures in bar (comma separated); default: the parameter set's.
    #[arg(long, value_delimiter = ',')]
    pub pressures: Vec<f64>,
    /// Frequencies of the stepped sweep (log-spaced from 1 Hz to 1 kHz).
    #[arg(long, default_value_t = 30)]
    pub points: usize,
}

/// One pressure's frequency response with its bandwidth figures.
pub struct BodeCurve {
    /// Supply pressure, Pa.
    pub supply_pressure: f64,
    /// Points.
    pub points: Vec<BodePoint>,
    /// Bandwidth figures.
    pub bandwidth: response::Bandwidth,
}

/// Measure the frequency response at one parameter set.
pub fn bode_curve(
    p: &ValveParams,
    amplitude: f64,
    method: Method,
    points: usize,
    tick: &(dyn Fn() + Sync),
) -> Result<BodeCurve> {
    let m = model(p)?;
    let (pts, bw) = match method {
        Method::Stepped => {
            let cfg = SteppedSine::new(amplitude);
            let pts = response::stepped_sine(
                &m,
                &cfg,
                &log_frequencies(1.0, 1000.0, points.max(8)),
                tick,
            )?;
            let bw = bandwidth_stepped(&m, &cfg, &pts, 0.01)?;
            (pts, bw)
        }
        Method::Chirp => {
            let pts = response::chirp(&m, &ChirpConfig::new(amplitude))?;
            tick();
            let bw = bandwidth_interpolated(&pts)?;
            (pts, bw)
        }
    };
    Ok(BodeCurve {
        supply_pressure: p.operating.supply_pressure,
        points: pts,
        bandwidth: bw,
    })
}

/// JSON of one curve.
pub fn curve_json(c: &BodeCurve) -> serde_json::Value {
    json!({
        "supply_pressure": c.supply_pressure,
        "bandwidth_3db_hz": c.bandwidth.bandwidth_3db_hz,
        "phase_90_hz": c.bandwidth.phase_90_hz,
        "low_frequency_gain": c.bandwidth.low_frequency_gain,
        "points": c.points,
    })
}

/// Bode figure of several labelled curves (magnitude normalised to dB re 1 mm/V).
pub fn bode_figure(title: &str, curves: &[(String, Vec<BodePoint>)]) -> Result<String> {
    let mag = curves
        .iter()
        .map(|(l, p)| {
            Series::line(
                l.clone(),
                p.iter()
                    .map(|q| (q.frequency_hz, 20.0 * (q.magnitude * 1e3).log10()))
                    .collect(),
            )
        })
        .collect();
    let ph = curves
        .iter()
        .map(|(l, p)| {
            Series::line(
                l.clone(),
                p.iter().map(|q| (q.frequency_hz, q.phase_deg)).collect(),
            )
        })
        .collect();
    plot::stacked(&[
        (
            Axes {
                title: format!("{title}: magnitude"),
                x_label: "frequency (Hz)".into(),
                y_label: "dB re 1 mm/V".into(),
                log_x: true,
            },
            mag,
        ),
        (
            Axes {
                title: format!("{title}: phase (with the amplifier delay)"),
                x_label: "frequency (Hz)".into(),
                y_label: "degrees".into(),
                log_x: true,
            },
            ph,
        ),
    ])
}

/// Run `phsv bode`.
pub fn run_bode(a: &BodeArgs) -> Result<()> {
    let p = a.common.params()?;
    let pressures: Vec<f64> = if a.pressures.is_empty() {
        vec![p.operating.supply_pressure / BAR]
    } else {
        a.pressures.clone()
    };
    let mut sets = Vec::new();
    for bar in &pressures {
        let mut q = p.clone();
        q.operating.supply_pressure = bar * BAR;
        q.validate()?;
        sets.push(q);
    }
    let per = match a.method {
        Method::Stepped => a.points.max(8) as u64,
        Method::Chirp => 1,
    };
    let pb = progress_bar(
        per * sets.len() as u64,
        "frequency response",
        a.common.progress(),
    );
    let tick = || pb.inc(1);
    let mut curves = Vec::new();
    for q in &sets {
        curves.push(bode_curve(q, a.amplitude, a.method, a.points, &tick)?);
    }
    pb.finish_and_clear();
    let labelled: Vec<(String, Vec<BodePoint>)> = curves
        .iter()
        .map(|c| {
            (
                format!("{:.0} bar", c.supply_pressure / BAR),
                c.points.clone(),
            )
        })
        .collect();
    let path = a.common.out.join("bode.svg");
    write_atomic(
        &path,
        bode_figure(&format!("Nonlinear valve, {} V", a.amplitude), &labelled)?.as_bytes(),
    )?;
    if a.common.json {
        let mut v = curve_json(&curves[0]);
        v["amplitude"] = json!(a.amplitude);
        v["method"] = json!(format!("{:?}", a.method).to_lowercase());
        v["pressures"] = json!(curves.iter().map(curve_json).collect::<Vec<_>>());
        v["figure"] = json!(path);
        return print_json(&v);
    }
    println!(
        "{:>10} {:>12} {:>12} {:>16}",
        "P_s (bar)", "-3 dB (Hz)", "-90° (Hz)", "gain (mm/V)"
    );
    for c in &curves {
        println!(
            "{:>10.1} {:>12.2} {:>12.2} {:>16.4e}",
            c.supply_pressure / BAR,
            c.bandwidth.bandwidth_3db_hz,
            c.bandwidth.phase_90_hz,
            c.bandwidth.low_frequency_gain * 1e3
        );
    }
    println!("figure: {}", path.display());
    Ok(())
}

/// Arguments of `phsv loop`.
#[derive(Debug, clap::Args)]
pub struct LoopArgs {
    #[command(flatten)]
    pub common: Common,
    /// Demand amplitude, V.
    #[arg(long, default_value_t = 30.0)]
    pub amplitude: f64,
    /// Frequency, Hz (Fig 3.21: 0.5 Hz).
    #[arg(long, default_value_t = 0.5)]
    pub frequency: f64,
}

/// Loop figure.
pub fn loop_figure(l: &response::HysteresisLoop) -> Result<String> {
    plot::line_chart(
        &Axes {
            title: format!(
                "Spool displacement vs demand, {} Hz (hysteresis ±{:.2} %)",
                l.frequency_hz, l.hysteresis_percent
            ),
            x_label: "demand (V)".into(),
            y_label: "x_s (mm)".into(),
            log_x: false,
        },
        &[Series::line(
            "x_s",
            l.voltage
                .iter()
                .zip(&l.x_s)
                .map(|(v, x)| (*v, x * 1e3))
                .collect(),
        )],
    )
}

/// Run `phsv loop`.
pub fn run_loop(a: &LoopArgs) -> Result<()> {
    let p = a.common.params()?;
    if !(a.frequency.is_finite() && a.frequency > 0.0) {
        bail!("--frequency {} must be > 0 Hz", a.frequency);
    }
    let l = response::hysteresis_loop(&model(&p)?, a.amplitude, a.frequency)?;
    let path = a.common.out.join("loop.svg");
    write_atomic(&path, loop_figure(&l)?.as_bytes())?;
    if a.common.json {
        return print_json(&json!({
            "amplitude": l.amplitude,
            "frequency_hz": l.frequency_hz,
            "hysteresis_percent": l.hysteresis_percent,
            "stroke": l.stroke,
            "hysteresis_model": p.hysteresis.model,
            "figure": path,
        }));
    }
    println!(
        "loop at {} V, {} Hz: stroke {:.4} mm peak to peak, hysteresis ±{:.2} % (model: {:?})",
        a.amplitude,
        a.frequency,
        l.stroke * 1e3,
        l.hysteresis_percent,
        p.hysteresis.model
    );
    println!("figure: {}", path.display());
    Ok(())
}
