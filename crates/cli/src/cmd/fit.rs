//! `phsv fit DATA --input-column V --output-column y`: Bouc–Wen fitted to a measured loop
//! (CSV or HDF5), with an optional validation set, a JSON report, figures and the
//! parameter-file fragment the valve model reads.

use crate::common::{Common, print_json, progress_bar, write_atomic};
use crate::plot::{self, Axes, Series};
use anyhow::{Result, bail};
use phsv_fit::data::{self, Columns, Preprocess};
use phsv_fit::fitter::{self, Model, Problem};
use phsv_fit::models::General;
use serde_json::json;
use std::path::PathBuf;

/// Model choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Form {
    /// The thesis's actuator form, Eq 64 (quasi-static).
    Thesis,
    /// The general Bouc–Wen oscillator (benchmark form, nu fixed at 1).
    General,
}

/// Arguments of `phsv fit`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Measured data (CSV with a header, or HDF5 with one dataset per column).
    pub data: PathBuf,
    /// Input column (e.g. the voltage).
    #[arg(long)]
    pub input_column: String,
    /// Output column (e.g. the displacement).
    #[arg(long)]
    pub output_column: String,
    /// Time column; without it, samples are uniform at --sample-rate.
    #[arg(long)]
    pub time_column: Option<String>,
    /// Sample rate, Hz, when there is no time column.
    #[arg(long)]
    pub sample_rate: Option<f64>,
    /// Model form.
    #[arg(long, value_enum, default_value = "thesis")]
    pub model: Form,
    /// A second data set (same columns) to validate on with the fitted parameters.
    #[arg(long)]
    pub validate: Option<PathBuf>,
    /// Keep the output's mean (by default it is removed from fit and validation data).
    #[arg(long)]
    pub keep_mean: bool,
    /// Multiply the input by this (unit conversion).
    #[arg(long)]
    pub input_scale: Option<f64>,
    /// Multiply the output by this (unit conversion), e.g. 1e-6 for µm to m.
    #[arg(long)]
    pub output_scale: Option<f64>,
    /// Drop samples before this time, s.
    #[arg(long)]
    pub trim_start: Option<f64>,
    /// Drop samples after this time, s.
    #[arg(long)]
    pub trim_end: Option<f64>,
    /// Keep every k-th sample.
    #[arg(long)]
    pub keep_every: Option<usize>,
    /// Nelder–Mead iteration limit.
    #[arg(long, default_value_t = 4000)]
    pub max_iters: u64,
    #[command(flatten)]
    pub common: Common,
}

/// Measured against fitted output, plotted against the input.
pub fn loop_figure(
    l: &data::Loop,
    fitted: &[f64],
    title: &str,
    x_label: &str,
    y_label: &str,
) -> Result<String> {
    plot::line_chart(
        &Axes {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            log_x: false,
        },
        &[
            Series::line(
                "measured",
                l.input
                    .iter()
                    .zip(&l.output)
                    .map(|(x, y)| (*x, *y))
                    .collect(),
            ),
            Series::dashed(
                "fitted",
                l.input.iter().zip(fitted).map(|(x, y)| (*x, *y)).collect(),
            ),
        ],
    )
}

/// Run `phsv fit`.
pub fn run(a: &Args) -> Result<()> {
    // The valve parameters (preset, file, --set) are validated like everywhere else;
    // the fragment's `d_v` note refers to them.
    let _valve = a.common.params()?;
    if a.keep_every == Some(0) {
        bail!("--keep-every 0: must be >= 1");
    }
    let cols = Columns {
        input: a.input_column.clone(),
        output: a.output_column.clone(),
        time: a.time_column.clone(),
    };
    let prep = Preprocess {
        remove_output_mean: !a.keep_mean,
        input_scale: a.input_scale,
        output_scale: a.output_scale,
        trim_start: a.trim_start,
        trim_end: a.trim_end,
        keep_every: a.keep_every,
    };
    let raw = data::read(&a.data, &cols, a.sample_rate)?;
    let (loop_, steps) = prep.apply(&raw)?;
    let val = match &a.validate {
        Some(p) => Some(prep.apply(&data::read(p, &cols, a.sample_rate)?)?.0),
        None => None,
    };
    let (model, params) = match a.model {
        Form::Thesis => (
            Model::Thesis,
            fitter::thesis_specs(std::slice::from_ref(&loop_)),
        ),
        Form::General => {
            // Start from the linear part: k from the static gain, m and c from nominal
            // ratios of the benchmark; wide factor-of-100 boxes.
            let g = General::benchmark();
            (
                Model::General {
                    substeps: 20,
                    periodic: false,
                },
                fitter::general_specs(&g, 100.0),
            )
        }
    };
    let pb = progress_bar(1, "fitting", a.common.progress());
    pb.tick();
    let problem = Problem {
        model,
        params,
        loops: vec![loop_.clone()],
        swarm: (30, 60),
        local: (a.max_iters, 1e-14),
        seed: 11,
    };
    let r = fitter::fit(&problem)?;
    pb.finish_and_clear();
    let validation = val
        .as_ref()
        .map(|v| fitter::evaluate(&model, &r.values, std::slice::from_ref(v)).remove(0));
    // Figures: measured vs fitted loop, residuals vs time.
    let y = model.simulate(&r.values, &loop_);
    let loop_svg = loop_figure(
        &loop_,
        &y,
        &format!(
            "Measured and fitted loop (nrmse {:.2} %)",
            100.0 * r.loops[0].nrmse
        ),
        &a.input_column,
        &a.output_column,
    )?;
    let res_svg = plot::line_chart(
        &Axes {
            title: "Residual (fitted − measured)".into(),
            x_label: "t (s)".into(),
            y_label: a.output_column.clone(),
            log_x: false,
        },
        &[Series::line(
            "residual",
            loop_
                .t
                .iter()
                .zip(y.iter().zip(&loop_.output))
                .map(|(t, (f, m))| (*t, f - m))
                .collect(),
        )],
    )?;
    let fl = a.common.out.join("fit-loop.svg");
    let fr = a.common.out.join("fit-residuals.svg");
    write_atomic(&fl, loop_svg.as_bytes())?;
    write_atomic(&fr, res_svg.as_bytes())?;
    // The parameter-file fragment the valve model reads (thesis form only).
    let fragment = match model {
        Model::Thesis => {
            let s = format!(
                "d_v = {:e} output units per input unit{}; alpha, beta, gamma as fitted; set hysteresis.d_v for the deflector in m/V (default k1)",
                r.values[0],
                a.output_scale
                    .map(|s| format!(" (output scaled by {s})"))
                    .unwrap_or_default()
            );
            Some(format!(
                "# Bouc-Wen (Eq 64) fitted by phsv fit to {}\n# {s}\n[hysteresis]\nmodel = \"bouc-wen\"\nalpha = {:e}\nbeta = {:e}\ngamma = {:e}\n",
                a.data.display(),
                r.values[1],
                r.values[2],
                r.values[3]
            ))
        }
        Model::General { .. } | Model::GeneralDecimated { .. } => None,
    };
    if let Some(f) = &fragment {
        write_atomic(&a.common.out.join("hysteresis.toml"), f.as_bytes())?;
    }
    let params: serde_json::Map<String, serde_json::Value> = r
        .names
        .iter()
        .zip(&r.values)
        .map(|(n, v)| (n.clone(), json!(v)))
        .collect();
    let stds: serde_json::Map<String, serde_json::Value> = r
        .names
        .iter()
        .zip(&r.std)
        .map(|(n, v)| (n.clone(), json!(v)))
        .collect();
    let report = json!({
        "model": format!("{:?}", a.model).to_lowercase(),
        "data": a.data,
        "parameters": params,
        "standard_errors": stds,
        "correlation": r.correlation,
        "combinations": r.combinations,
        "rms": r.loops[0].rms,
        "nrmse": r.loops[0].nrmse,
        "relative_rms": r.loops[0].relative_rms,
        "samples": r.loops[0].samples,
        "cost": r.cost,
        "iterations": r.iterations,
        "evaluations": r.evaluations,
        "preprocessing": steps,
        "validation": validation.as_ref().map(|v| json!({"data": a.validate, "rms": v.rms, "nrmse": v.nrmse, "relative_rms": v.relative_rms, "samples": v.samples, "note": "fitted parameters applied unchanged, same pre-processing"})),
        "figures": [fl, fr],
        "parameter_fragment": fragment,
    });
    write_atomic(
        &a.common.out.join("fit-report.json"),
        serde_json::to_string_pretty(&report)?.as_bytes(),
    )?;
    if a.common.json {
        return print_json(&report);
    }
    println!(
        "fitted {:?} Bouc–Wen to {} ({} samples):",
        a.model,
        a.data.display(),
        r.loops[0].samples
    );
    for ((n, v), s) in r.names.iter().zip(&r.values).zip(&r.std) {
        println!("  {n:>7} = {v:>14.6e} ± {s:.2e}");
    }
    println!(
        "  rms {:.4e}, nrmse {:.3} % of the output range ({} iterations, {} evaluations)",
        r.loops[0].rms,
        100.0 * r.loops[0].nrmse,
        r.iterations,
        r.evaluations
    );
    if let Some(v) = &validation {
        println!(
            "  validation: rms {:.4e}, nrmse {:.3} %",
            v.rms,
            100.0 * v.nrmse
        );
    }
    println!(
        "  pre-processing: {}",
        if steps.is_empty() {
            "none".to_string()
        } else {
            steps.join("; ")
        }
    );
    let combo = |c: &phsv_fit::fitter::Combination| {
        let e: Vec<String> = c
            .exponents
            .iter()
            .map(|(n, e)| format!("{n}^{e:.2}"))
            .collect();
        format!("{} (±{:.2e} relative)", e.join(" "), c.relative_std)
    };
    if let (Some(best), Some(worst)) = (r.combinations.first(), r.combinations.last()) {
        println!("  best determined: {}", combo(best));
        println!("  least determined: {}", combo(worst));
    }
    println!(
        "wrote {}, {}, {}",
        a.common.out.join("fit-report.json").display(),
        fl.display(),
        fr.display()
    );
    if fragment.is_some() {
        println!(
            "parameter fragment: {}",
            a.common.out.join("hysteresis.toml").display()
        );
    }
    Ok(())
}
