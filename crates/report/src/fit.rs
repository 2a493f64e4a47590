//! What `phsv fit` writes: `fit-report.json`, the loop and residual figures, and their
//! data (`fit-data.csv`, `fit.h5`).

use crate::{ReportError, figures, plot};
use phsv_fit::fitter::LoopFit;
use phsv_fit::study::{Request, Study};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// The validation rule, as `fit-report.json` states it.
pub const PREPROCESSING_RULE: &str = "validation data are predicted by the fitted model alone: the same fixed steps (scales, trim times, decimation) apply to every file, and the only data-derived step, the optional output-mean removal, uses the fit data's mean for fit and validation data alike; nothing is removed by default (the models carry an offset)";

fn loop_json(path: &Path, f: &LoopFit) -> Value {
    json!({"data": path, "rms": f.rms, "nrmse": f.nrmse, "relative_rms": f.relative_rms, "samples": f.samples})
}

/// `fit-report.json`: model, parameters with standard errors and correlations, the
/// identifiable combinations, fit and validation errors, the pre-processing, the model
/// choice, the straight-line floor and the files written.
pub fn report_json(
    s: &Study,
    req: &Request,
    figures: &[PathBuf],
    data_files: &[PathBuf],
    fragment: Option<&str>,
) -> Value {
    let o = &s.outcome;
    let by_name = |v: &[f64]| -> serde_json::Map<String, Value> {
        o.names
            .iter()
            .zip(v)
            .map(|(n, x)| (n.clone(), json!(x)))
            .collect()
    };
    let beaten = s.beats_straight_line();
    let first = o.loops.first();
    json!({
        "model": o.kind.label(),
        "data": req.data,
        "columns": {"input": s.columns.input, "output": s.columns.output, "time": s.columns.time, "notes": s.column_notes},
        "parameters": by_name(&o.values),
        "standard_errors": by_name(&o.std),
        "correlation": o.correlation,
        "combinations": o.combinations,
        "rms": first.map(|l| l.rms),
        "nrmse": first.map(|l| l.nrmse),
        "relative_rms": first.map(|l| l.relative_rms),
        "samples": first.map(|l| l.samples),
        "fit": req.data.iter().zip(&o.loops).map(|(p, f)| loop_json(p, f)).collect::<Vec<_>>(),
        "fit_nrmse": s.fit_nrmse(),
        "cost": o.cost,
        "iterations": o.iterations,
        "evaluations": o.evaluations,
        "time_s": s.seconds,
        "notes": o.notes,
        "at_bounds": o.at_bounds,
        "fitted_max_input": s.max_input(),
        "warnings": fit_warnings(s),
        "preprocessing": {
            "rule": PREPROCESSING_RULE,
            "steps": s.applied.steps,
            "remove_output_mean": req.preprocess.remove_output_mean,
            "output_shift": s.applied.output_shift,
        },
        "validation": req.validate.iter().zip(&s.validation_fits).map(|(p, f)| loop_json(p, f)).collect::<Vec<_>>(),
        "validation_nrmse": s.validation_nrmse(),
        "selection": s.selection,
        "candidates": s.candidates().iter().map(|(m, f, v, t)| json!({"model": m, "fit_nrmse": f, "validation_nrmse": v, "time_s": t})).collect::<Vec<_>>(),
        "straight_line": {
            "fit_nrmse": phsv_fit::study::mean(&s.straight_line.0.iter().map(|l| l.nrmse).collect::<Vec<_>>()),
            "validation_nrmse": phsv_fit::study::mean(&s.straight_line.1.iter().map(|l| l.nrmse).collect::<Vec<_>>()),
            "beaten": beaten,
            "note": if beaten { "the model beats a straight line y = a V + b fitted to the same data" } else { "the model does NOT beat a straight line y = a V + b fitted to the same data: it explains nothing a gain and an offset do not" },
        },
        "figures": figures,
        "data_files": data_files,
        "parameter_fragment": fragment,
    })
}

/// What a user of the fit must know: parameters that ended on a bound of their search
/// box, and a model that does not beat a straight line.
pub fn fit_warnings(s: &Study) -> Vec<String> {
    let mut w = Vec::new();
    if !s.outcome.at_bounds.is_empty() {
        w.push(format!(
            "the fit ends on a bound of its search box: {} (the data would move it further; its standard error does not describe it)",
            s.outcome.at_bounds.join(", ")
        ));
    }
    if !s.beats_straight_line() {
        w.push("the model does not beat a straight line fitted to the same data".to_string());
    }
    w
}

/// At most 4000 points of a long record, for a figure.
fn thin<T: Copy>(v: &[T]) -> Vec<T> {
    let every = v.len().div_ceil(4000).max(1);
    v.iter().step_by(every).copied().collect()
}

fn loop_figure(
    input: &[f64],
    measured: &[f64],
    fitted: &[f64],
    title: &str,
    s: &Study,
) -> Result<String, ReportError> {
    figures::fitted_loop(
        &thin(input),
        &thin(measured),
        &thin(fitted),
        title,
        &s.columns.input,
        &s.columns.output,
    )
}

/// Write the figures and data of a fit into `out`; returns `(figures, data files)`.
pub fn write_outputs(
    s: &Study,
    req: &Request,
    out: &Path,
) -> Result<(Vec<PathBuf>, Vec<PathBuf>), ReportError> {
    let write = |p: &Path, b: &[u8]| phsv_io::atomic::write(p, b);
    let (l, y) = match (s.fit.first(), s.predicted.first()) {
        (Some(l), Some(y)) => (l, y),
        _ => {
            return Err(ReportError::Missing {
                message: "the fit holds no loop".into(),
            });
        }
    };
    let o = &s.outcome;
    let nrmse = o.loops.first().map(|f| f.nrmse).unwrap_or(f64::NAN);
    let fl = out.join("fit-loop.svg");
    let title = format!(
        "Measured and fitted loop, {} (nrmse {:.2} %)",
        o.kind.label(),
        100.0 * nrmse
    );
    write(
        &fl,
        loop_figure(&l.input, &l.output, y, &title, s)?.as_bytes(),
    )?;
    let residual: Vec<(f64, f64)> = thin(
        &l.t.iter()
            .zip(y.iter().zip(&l.output))
            .map(|(t, (f, m))| (*t, f - m))
            .collect::<Vec<_>>(),
    );
    let res = plot::line_chart(
        &plot::Axes {
            title: "Residual (fitted − measured)".into(),
            x_label: "t (s)".into(),
            y_label: s.columns.output.clone(),
            log_x: false,
            ..Default::default()
        },
        &[plot::Series::line("residual", residual)],
    )?;
    let fr = out.join("fit-residuals.svg");
    write(&fr, res.as_bytes())?;
    let mut figures = vec![fl, fr];
    let csv = out.join("fit-data.csv");
    write(
        &csv,
        phsv_io::csv_table::format(
            &["t_s", "input", "measured", "fitted"],
            &[&l.t, &l.input, &l.output, y],
        )
        .as_bytes(),
    )?;
    let mut h5 = phsv_io::h5::Writer::new();
    for (k, (l, y)) in s.fit.iter().zip(&s.predicted).enumerate() {
        let g = format!("fit/{k}");
        h5.vector(&format!("{g}/t"), &l.t, "s")
            .vector(&format!("{g}/input"), &l.input, "input units")
            .vector(&format!("{g}/measured"), &l.output, "output units")
            .vector(&format!("{g}/fitted"), y, "output units");
    }
    for (k, (l, path)) in s.validation.iter().zip(&req.validate).enumerate() {
        let y = o.fitted.predict(l);
        let g = format!("validation/{k}");
        h5.vector(&format!("{g}/t"), &l.t, "s")
            .vector(&format!("{g}/input"), &l.input, "input units")
            .vector(&format!("{g}/measured"), &l.output, "output units")
            .vector(&format!("{g}/predicted"), &y, "output units");
        let f = out.join(format!("fit-validation-{k}.svg"));
        let title = format!("Validation on {}", path.display());
        write(
            &f,
            loop_figure(&l.input, &l.output, &y, &title, s)?.as_bytes(),
        )?;
        figures.push(f);
    }
    let h5p = out.join("fit.h5");
    write(&h5p, &h5.to_bytes()?)?;
    Ok((figures, vec![csv, h5p]))
}
