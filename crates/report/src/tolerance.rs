//! A tolerance study's figures and data: one histogram per output with the nominal
//! valve and the measured prototypes marked, the total Sobol indices as bars, and every
//! sample as a table (CSV + HDF5 beside each figure and for the samples).

use crate::ReportError;
use crate::data::DataTable;
use crate::plot::{Axes, Reference, Series, grouped_bars, line_chart};
use phsv_tolerance::{Sample, Study};

type Result<T> = std::result::Result<T, ReportError>;

/// Bins of a histogram of `n` values: Sturges' rule above 10 bins (Rice below it).
fn bins(n: usize) -> usize {
    ((n as f64).log2().ceil() as usize + 1).clamp(6, 60)
}

/// A file-name-safe form of an output id.
pub fn slug(id: &str) -> String {
    id.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Display scale of an SI unit: (factor, unit) for axis labels.
fn display(unit: &str) -> (f64, &'static str) {
    match unit {
        "m" => (1e3, "mm"),
        "s" => (1e3, "ms"),
        "Hz" => (1.0, "Hz"),
        "%" => (1.0, "%"),
        _ => (1.0, ""),
    }
}

/// One output's histogram (density of the feasible samples) as an SVG and its data.
pub fn histogram(study: &Study, samples: &[Sample], k: usize) -> Result<(String, DataTable)> {
    let d = &study.outputs[k];
    let y: Vec<f64> = samples
        .iter()
        .filter(|s| s.failure.is_none())
        .map(|s| s.outputs[k])
        .filter(|v| v.is_finite())
        .collect();
    let nb = bins(y.len());
    let (lo, hi) = (d.min, d.max);
    let width = if hi > lo { (hi - lo) / nb as f64 } else { 1.0 };
    let mut counts = vec![0.0; nb];
    for v in &y {
        let b = (((v - lo) / width) as usize).min(nb - 1);
        counts[b] += 1.0;
    }
    let n = y.len().max(1) as f64;
    let density: Vec<f64> = counts.iter().map(|c| c / (n * width)).collect();
    let (f, unit) = display(&d.unit);
    let mut outline = Vec::with_capacity(2 * nb + 2);
    outline.push((lo * f, 0.0));
    for (b, dens) in density.iter().enumerate() {
        let x0 = lo + b as f64 * width;
        outline.push((x0 * f, dens / f));
        outline.push(((x0 + width) * f, dens / f));
    }
    outline.push((hi * f, 0.0));
    let mut refs = vec![Reference::Vertical(d.nominal * f, "nominal".into())];
    let (mut left, mut right) = (lo, hi);
    for m in study.measured.iter().filter(|m| m.output == d.output.id) {
        refs.push(Reference::Vertical(
            m.value * f,
            format!("{} ({:.1} %)", m.prototype, m.percentile),
        ));
        left = left.min(m.value);
        right = right.max(m.value);
    }
    // The axis spans the measured points too (a prototype far outside the distribution
    // is the finding, not something to clip).
    let pad = 0.03 * (right - left);
    outline.insert(0, ((left - pad) * f, 0.0));
    outline.push(((right + pad) * f, 0.0));
    let axes = Axes {
        title: format!(
            "{}: {} of {} feasible samples ({})",
            d.output.id,
            d.output.quantity.label(),
            y.len(),
            study.spec
        ),
        x_label: format!("{} [{unit}]", d.output.quantity.label()),
        y_label: format!("probability density [1/{unit}]"),
        references: refs,
        ..Axes::default()
    };
    let svg = line_chart(&axes, &[Series::line("samples", outline)])?;
    let lower: Vec<f64> = (0..nb).map(|b| lo + b as f64 * width).collect();
    let data = DataTable::new(format!(
        "histogram of {} over the feasible samples of tolerance study {} (SI)",
        d.output.id, study.spec
    ))
    .col("bin_lower", &d.unit, lower.clone())
    .col(
        "bin_upper",
        &d.unit,
        lower.iter().map(|l| l + width).collect(),
    )
    .col("count", "1", counts)
    .col("density", &format!("1/{}", d.unit), density);
    Ok((svg, data))
}

/// The total Sobol index of every parameter for every output, as grouped bars, and the
/// table of first-order and total indices and SRCs.
pub fn sensitivity(study: &Study) -> Result<(String, DataTable)> {
    let keys: Vec<String> = study.parameters.iter().map(|t| t.key.clone()).collect();
    let outputs: Vec<&String> = study.sensitivity.keys().collect();
    let columns: Vec<(String, Vec<f64>)> = outputs
        .iter()
        .map(|o| {
            let ix = &study.sensitivity[*o];
            (
                (*o).clone(),
                keys.iter()
                    .map(|k| ix.get(k).map_or(f64::NAN, |i| i.sobol_total))
                    .collect(),
            )
        })
        .collect();
    let short: Vec<String> = keys
        .iter()
        .map(|k| k.rsplit('.').next().unwrap_or(k).to_string())
        .collect();
    let svg = grouped_bars(
        &format!("Total Sobol indices (quadratic surrogate), {}", study.spec),
        "total Sobol index",
        &short,
        &columns,
    )?;
    let mut t = DataTable::new(format!(
        "sensitivity of every output to every tolerance in study {}: first-order and total Sobol indices of the quadratic surrogate, standardized regression coefficients",
        study.spec
    ))
    .labels("parameter", keys.clone());
    for o in &outputs {
        let ix = &study.sensitivity[*o];
        let get = |f: &dyn Fn(&phsv_tolerance::stats::Indices) -> f64| {
            keys.iter()
                .map(|k| ix.get(k).map_or(f64::NAN, f))
                .collect::<Vec<f64>>()
        };
        let s = slug(o);
        t = t
            .col(&format!("{s}__sobol_first"), "1", get(&|i| i.sobol_first))
            .col(&format!("{s}__sobol_total"), "1", get(&|i| i.sobol_total))
            .col(&format!("{s}__src"), "1", get(&|i| i.src));
    }
    Ok((svg, t))
}

/// Every sample: its index, feasibility, parameter values and outputs (SI).
pub fn samples_table(study: &Study, samples: &[Sample]) -> DataTable {
    let mut t = DataTable::new(format!(
        "every sample of tolerance study {} (seed {}): parameter values and outputs, SI; infeasible samples have NaN outputs",
        study.spec, study.seed
    ))
    .col(
        "sample",
        "1",
        samples.iter().map(|s| s.index as f64).collect(),
    )
    .col(
        "feasible",
        "1",
        samples
            .iter()
            .map(|s| f64::from(u8::from(s.failure.is_none())))
            .collect(),
    );
    for (j, p) in study.parameters.iter().enumerate() {
        t = t.col(
            &p.key,
            &p.unit,
            samples.iter().map(|s| s.values[j]).collect(),
        );
    }
    for (k, o) in study.outputs.iter().enumerate() {
        t = t.col(
            &slug(&o.output.id),
            &o.unit,
            samples.iter().map(|s| s.outputs[k]).collect(),
        );
    }
    t
}

/// Every file of a study: `(name, bytes)`: per output `tolerance-ID.svg` with its
/// `.csv` and `.h5`, `tolerance-sensitivity.{svg,csv,h5}`, `tolerance-samples.{csv,h5}`.
pub fn files(study: &Study, samples: &[Sample]) -> Result<Vec<(String, Vec<u8>)>> {
    let mut out = Vec::new();
    let mut push = |stem: &str, svg: Option<String>, t: &DataTable| -> Result<()> {
        if let Some(svg) = svg {
            out.push((format!("{stem}.svg"), svg.into_bytes()));
        }
        out.push((format!("{stem}.csv"), t.csv()?.into_bytes()));
        out.push((format!("{stem}.h5"), t.h5()?));
        Ok(())
    };
    for k in 0..study.outputs.len() {
        if study.outputs[k].mean.is_finite() {
            let (svg, t) = histogram(study, samples, k)?;
            push(
                &format!("tolerance-{}", slug(&study.outputs[k].output.id)),
                Some(svg),
                &t,
            )?;
        }
    }
    if !study.sensitivity.is_empty() {
        let (svg, t) = sensitivity(study)?;
        push("tolerance-sensitivity", Some(svg), &t)?;
    }
    push("tolerance-samples", None, &samples_table(study, samples))?;
    Ok(out)
}
