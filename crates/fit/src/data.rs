//! Measured loops: reading (CSV columns or HDF5 datasets by name), checks, and the
//! pre-processing measured data usually needs, each step recorded for the report.

use crate::FitError;
use serde::Serialize;
use std::path::Path;

/// One measured loop: input and output samples (and time).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Loop {
    /// Where it came from.
    pub name: String,
    /// Time, s (strictly increasing).
    pub t: Vec<f64>,
    /// Input (e.g. voltage).
    pub input: Vec<f64>,
    /// Output (e.g. displacement).
    pub output: Vec<f64>,
}

/// How to read a data file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Columns {
    /// Input column (CSV) or dataset (HDF5).
    pub input: String,
    /// Output column or dataset.
    pub output: String,
    /// Time column or dataset; `None` means uniform samples at `sample_rate`.
    pub time: Option<String>,
}

fn bad(name: &str, message: String) -> FitError {
    FitError::BadData {
        source_name: name.into(),
        message,
    }
}

/// Read a loop from CSV (header row with column names) or HDF5 (by extension). When the
/// time column is absent and `sample_rate` is given, samples are uniform.
pub fn read(path: &Path, cols: &Columns, sample_rate: Option<f64>) -> Result<Loop, FitError> {
    let name = path.display().to_string();
    let is_h5 = matches!(
        path.extension().and_then(|e| e.to_str()),
        Some("h5" | "hdf5")
    );
    let (input, output, time) = if is_h5 {
        let r = phsv_io::h5::Reader::open(path)?;
        let get = |n: &str| r.read(n).map(|x| x.0);
        (
            get(&cols.input)?,
            get(&cols.output)?,
            cols.time.as_deref().map(get).transpose()?,
        )
    } else {
        let c = phsv_io::csv_table::read(path)?;
        let get = |n: &str| c.get(n, &name).map(<[f64]>::to_vec);
        (
            get(&cols.input)?,
            get(&cols.output)?,
            cols.time.as_deref().map(get).transpose()?,
        )
    };
    let t = match (time, sample_rate) {
        (Some(t), _) => t,
        (None, Some(fs)) if fs > 0.0 && fs.is_finite() => {
            (0..input.len()).map(|k| k as f64 / fs).collect()
        }
        _ => {
            return Err(bad(
                &name,
                "no time column given and no valid sample rate".into(),
            ));
        }
    };
    let l = Loop {
        name: name.clone(),
        t,
        input,
        output,
    };
    l.check(cols)?;
    Ok(l)
}

impl Loop {
    /// Check the samples: at least 3, equal lengths, finite, strictly increasing time,
    /// non-constant input.
    pub fn check(&self, cols: &Columns) -> Result<(), FitError> {
        let n = self.input.len();
        if n == 0 {
            return Err(bad(&self.name, "no samples (empty file)".into()));
        }
        if n < 3 {
            return Err(bad(
                &self.name,
                format!("{n} sample(s): a loop needs at least 3"),
            ));
        }
        if self.output.len() != n || self.t.len() != n {
            return Err(bad(
                &self.name,
                format!(
                    "columns differ in length: input {n}, output {}, time {}",
                    self.output.len(),
                    self.t.len()
                ),
            ));
        }
        for (col, v) in [
            (cols.input.as_str(), &self.input),
            (cols.output.as_str(), &self.output),
            (cols.time.as_deref().unwrap_or("time"), &self.t),
        ] {
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Err(bad(
                    &self.name,
                    format!("column `{col}` sample {k} is {} (not finite)", v[k]),
                ));
            }
        }
        if let Some(k) = (1..n).find(|&k| self.t[k] <= self.t[k - 1]) {
            return Err(bad(
                &self.name,
                format!(
                    "time is not strictly increasing at sample {k} ({} after {})",
                    self.t[k],
                    self.t[k - 1]
                ),
            ));
        }
        let (lo, hi) = self
            .input
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        if hi - lo <= 1e-12 * hi.abs().max(lo.abs()).max(f64::MIN_POSITIVE) {
            return Err(bad(
                &self.name,
                format!(
                    "input column `{}` is constant ({lo}): nothing to fit",
                    cols.input
                ),
            ));
        }
        Ok(())
    }

    /// Range (max − min) of the output.
    pub fn output_range(&self) -> f64 {
        let (lo, hi) = self
            .output
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        hi - lo
    }

    /// Mean sample step, s.
    pub fn dt(&self) -> f64 {
        (self.t[self.t.len() - 1] - self.t[0]) / (self.t.len() - 1) as f64
    }
}

/// Pre-processing applied (identically) to every loop of a fit and its validation.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct Preprocess {
    /// Subtract the output's mean.
    pub remove_output_mean: bool,
    /// Multiply the input by this (unit conversion).
    pub input_scale: Option<f64>,
    /// Multiply the output by this (unit conversion).
    pub output_scale: Option<f64>,
    /// Drop samples before this time, s.
    pub trim_start: Option<f64>,
    /// Drop samples after this time, s.
    pub trim_end: Option<f64>,
    /// Keep every k-th sample (decimation by plain selection; the loops here are slow
    /// against their sample rate).
    pub keep_every: Option<usize>,
}

impl Preprocess {
    /// Apply to a loop; returns it and the steps taken, in words.
    pub fn apply(&self, l: &Loop) -> Result<(Loop, Vec<String>), FitError> {
        let mut steps = vec![];
        let mut idx: Vec<usize> = (0..l.t.len()).collect();
        if let Some(a) = self.trim_start {
            idx.retain(|&k| l.t[k] >= a);
            steps.push(format!("dropped samples before t = {a} s"));
        }
        if let Some(b) = self.trim_end {
            idx.retain(|&k| l.t[k] <= b);
            steps.push(format!("dropped samples after t = {b} s"));
        }
        if let Some(k) = self.keep_every.filter(|&k| k > 1) {
            idx = idx.into_iter().step_by(k).collect();
            steps.push(format!("kept every {k}th sample"));
        }
        let pick = |v: &[f64]| idx.iter().map(|&k| v[k]).collect::<Vec<f64>>();
        let mut out = Loop {
            name: l.name.clone(),
            t: pick(&l.t),
            input: pick(&l.input),
            output: pick(&l.output),
        };
        if out.t.len() < 3 {
            return Err(bad(
                &l.name,
                format!("only {} samples left after trimming", out.t.len()),
            ));
        }
        if let Some(s) = self.input_scale {
            out.input.iter_mut().for_each(|x| *x *= s);
            steps.push(format!("input scaled by {s}"));
        }
        if let Some(s) = self.output_scale {
            out.output.iter_mut().for_each(|x| *x *= s);
            steps.push(format!("output scaled by {s}"));
        }
        if self.remove_output_mean {
            let m = out.output.iter().sum::<f64>() / out.output.len() as f64;
            out.output.iter_mut().for_each(|x| *x -= m);
            steps.push(format!("output mean removed ({m:e})"));
        }
        Ok((out, steps))
    }
}
