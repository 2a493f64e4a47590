//! Measured loops: reading (CSV columns, HDF5 datasets or MATLAB v5 variables by name,
//! the container told by its signature), choosing the columns when they are not named,
//! and the checks every loop passes.
//!
//! **Column choice.** Without `--input-column`/`--output-column`, a table with a time
//! column (named `t`, `time`, `t_s`, …) and two others is read by their names: the input
//! is the one named like a drive (`V`, `volt`, `voltage`, `u`, `input`, `drive`,
//! `control`, `command`, `F`, `force`), the output the one named like a response (`x`, `y`,
//! `z`, `d`, `disp`, `displacement`, `position`, `stroke`, `um`, `output`, `sensor`). A
//! file where that is not clear gets an error listing its columns.
//!
//! **Bounded work.** Files are refused before reading when larger than the readers'
//! limits (1 GiB), and loops over [`MAX_SAMPLES`] samples after reading: decimate
//! (`keep_every`) or trim first.

use crate::FitError;
pub use crate::preprocess::{Applied, Preprocess};
use serde::Serialize;
use std::path::Path;

/// Most samples of one loop that a fit accepts (2 million): the linear models' work grows
/// with samples × weights², and 2e6 samples take about a minute for all candidates.
pub const MAX_SAMPLES: usize = 2_000_000;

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
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Columns {
    /// Input column (CSV), dataset (HDF5) or variable (MAT).
    pub input: String,
    /// Output column, dataset or variable.
    pub output: String,
    /// Time column, dataset or variable; `None` means uniform samples at `sample_rate`.
    pub time: Option<String>,
}

/// Columns as asked for: each may be left to the detection by name.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ColumnRequest {
    /// Input column, if named.
    pub input: Option<String>,
    /// Output column, if named.
    pub output: Option<String>,
    /// Time column, if named.
    pub time: Option<String>,
}

pub(crate) fn bad(name: &str, message: String) -> FitError {
    FitError::BadData {
        source_name: name.into(),
        message,
    }
}

/// A data file's named numeric columns, whatever the container.
pub enum Table {
    /// A CSV table.
    Csv(phsv_io::csv_table::Columns),
    /// An HDF5 file (datasets at the root).
    Hdf5(phsv_io::h5::Reader),
    /// A MATLAB v5 file.
    Mat(phsv_io::mat::MatFile),
}

impl Table {
    /// Open `path`, telling the format by its signature.
    pub fn open(path: &Path) -> Result<Self, FitError> {
        let format = phsv_io::sniff(path)?;
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        // A name that promises a binary format the signature does not show is said so, not
        // read as CSV text.
        let promised = match ext.as_deref() {
            Some("mat") => Some((
                "a MATLAB v5 or v7.3 MAT-file",
                "no `MATLAB 5.0 MAT-file` header and no HDF5 signature: a MATLAB v4 file (save with save(FILE, '-v7')) or a truncated one",
            )),
            Some("h5" | "hdf5" | "he5") => Some((
                "an HDF5 file",
                "no HDF5 signature at byte 0, 512, 1024 or 2048: a truncated file or another format",
            )),
            _ => None,
        };
        if let (phsv_io::Format::Text, Some((what, why))) = (format, promised) {
            return Err(FitError::BadData {
                source_name: path.display().to_string(),
                message: format!("is named as {what} but is not one ({why})"),
            });
        }
        Ok(match format {
            phsv_io::Format::Hdf5 => Table::Hdf5(phsv_io::h5::Reader::open(path)?),
            phsv_io::Format::Mat5 => Table::Mat(phsv_io::mat::MatFile::open(path)?),
            phsv_io::Format::Text => Table::Csv(phsv_io::csv_table::read(path)?),
        })
    }

    /// Names of the columns (datasets, variables) that hold numbers.
    pub fn names(&self) -> Vec<String> {
        match self {
            Table::Csv(c) => c.names.clone(),
            Table::Hdf5(r) => r.datasets("/").unwrap_or_default(),
            Table::Mat(m) => m.names(),
        }
    }

    /// Names of the columns that hold only finite numbers (candidates for detection).
    fn numeric_names(&self) -> Vec<String> {
        match self {
            Table::Csv(c) => c
                .names
                .iter()
                .enumerate()
                .filter(|(k, _)| c.is_numeric(*k))
                .map(|(_, n)| n.clone())
                .collect(),
            _ => self.names(),
        }
    }

    /// The column `name`.
    pub fn get(&self, name: &str, file: &str) -> Result<Vec<f64>, FitError> {
        Ok(match self {
            Table::Csv(c) => c.get(name, file)?.to_vec(),
            Table::Hdf5(r) => r.read(name)?.0,
            Table::Mat(m) => m.vector(name)?,
        })
    }
}

/// Words of a column name, lower case (`Cap_sensor displacement (um)` → cap, sensor,
/// displacement, um).
fn words(name: &str) -> Vec<String> {
    name.split(|c: char| !c.is_alphanumeric())
        .filter(|w| !w.is_empty())
        .map(|w| w.to_lowercase().replace(['µ', 'μ'], "u"))
        .collect()
}

/// The time unit a column's name states (`t_ms`, `time [us]`, `Time (µs)`, `t_s`):
/// `(factor to seconds, unit)`; `None` when it states none (then the values are seconds).
pub fn time_unit(name: &str) -> Option<(f64, &'static str)> {
    words(name).iter().rev().find_map(|w| match w.as_str() {
        "s" | "sec" | "secs" | "seconds" => Some((1.0, "s")),
        "ms" | "msec" => Some((1e-3, "ms")),
        "us" | "usec" => Some((1e-6, "µs")),
        "ns" => Some((1e-9, "ns")),
        "min" => Some((60.0, "min")),
        _ => None,
    })
}

fn is_time(name: &str) -> bool {
    let w = words(name);
    w.first()
        .is_some_and(|f| matches!(f.as_str(), "t" | "time" | "zeit" | "tempo" | "temps"))
        || w.iter().any(|x| x == "time")
}

const INPUT_WORDS: &[&str] = &[
    "v",
    "u",
    "volt",
    "volts",
    "voltage",
    "input",
    "in",
    "drive",
    "control",
    "command",
    "cmd",
    "excitation",
    "vin",
    "uin",
    "f",
    "force",
    "ui",
];
const OUTPUT_WORDS: &[&str] = &[
    "x",
    "y",
    "z",
    "d",
    "disp",
    "displacement",
    "position",
    "pos",
    "stroke",
    "um",
    "mm",
    "nm",
    "m",
    "output",
    "out",
    "sensor",
    "response",
    "yout",
    "xout",
    "deflection",
];

fn score(name: &str, vocab: &[&str]) -> usize {
    words(name)
        .iter()
        .filter(|w| vocab.contains(&w.as_str()))
        .count()
}

/// Resolve the columns of a table: the named ones as given, the others by their names
/// (module docs). Returns the columns and, for each one detected, a note saying so.
pub fn resolve_columns(
    table: &Table,
    req: &ColumnRequest,
    file: &str,
) -> Result<(Columns, Vec<String>), FitError> {
    let all = table.names();
    let numeric = table.numeric_names();
    let mut notes = vec![];
    let listing = || {
        all.iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let time = match &req.time {
        Some(t) => Some(t.clone()),
        None => {
            let found: Vec<&String> = numeric.iter().filter(|n| is_time(n)).collect();
            match found.as_slice() {
                [one] => {
                    notes.push(format!("time column `{one}` detected by its name"));
                    Some((*one).clone())
                }
                _ => None,
            }
        }
    };
    let rest: Vec<&String> = numeric
        .iter()
        .filter(|n| Some(n.as_str()) != time.as_deref())
        .filter(|n| Some(n.as_str()) != req.input.as_deref())
        .filter(|n| Some(n.as_str()) != req.output.as_deref())
        .collect();
    let pick = |vocab: &[&str], other: &[&str], what: &str| -> Result<String, FitError> {
        let mut best: Vec<(&String, isize)> = rest
            .iter()
            .map(|n| (*n, score(n, vocab) as isize - score(n, other) as isize))
            .filter(|(_, s)| *s > 0)
            .collect();
        best.sort_by_key(|b| std::cmp::Reverse(b.1));
        match best.as_slice() {
            [(n, _)] => Ok((*n).clone()),
            [(n, s), (_, s2), ..] if s > s2 => Ok((*n).clone()),
            [] => Err(bad(
                file,
                format!(
                    "cannot tell which column is the {what} from the names; the file has {}: name it with --{what}-column",
                    listing()
                ),
            )),
            _ => Err(bad(
                file,
                format!(
                    "several columns could be the {what} ({}); the file has {}: name it with --{what}-column",
                    best.iter()
                        .map(|(n, _)| format!("`{n}`"))
                        .collect::<Vec<_>>()
                        .join(", "),
                    listing()
                ),
            )),
        }
    };
    let input = match &req.input {
        Some(i) => i.clone(),
        None => {
            let i = pick(INPUT_WORDS, OUTPUT_WORDS, "input")?;
            notes.push(format!("input column `{i}` detected by its name"));
            i
        }
    };
    let output = match &req.output {
        Some(o) => o.clone(),
        None => {
            let o = pick(OUTPUT_WORDS, INPUT_WORDS, "output")?;
            if o == input {
                return Err(bad(
                    file,
                    format!(
                        "cannot tell the input from the output column; the file has {}: name them with --input-column and --output-column",
                        listing()
                    ),
                ));
            }
            notes.push(format!("output column `{o}` detected by its name"));
            o
        }
    };
    Ok((
        Columns {
            input,
            output,
            time,
        },
        notes,
    ))
}

/// Read a loop with the given columns. Without a time column, samples are uniform at
/// `sample_rate`.
pub fn read(path: &Path, cols: &Columns, sample_rate: Option<f64>) -> Result<Loop, FitError> {
    let table = Table::open(path)?;
    read_table(&table, path, cols, sample_rate)
}

/// Read a loop from an open table.
pub fn read_table(
    table: &Table,
    path: &Path,
    cols: &Columns,
    sample_rate: Option<f64>,
) -> Result<Loop, FitError> {
    read_table_noted(table, path, cols, sample_rate, &mut vec![])
}

/// A time column written with too few digits repeats values (e.g. `%.3f` at 10 kHz)
/// but never decreases: it is replaced by the uniform grid over the same span, and
/// `notes` says so. Anything else is left to [`Loop::check`].
fn untie_time(t: &mut [f64], name: &str, notes: &mut Vec<String>) {
    let n = t.len();
    if n < 3 || t[n - 1] <= t[0] {
        return;
    }
    let ties = (1..n).filter(|&k| t[k] <= t[k - 1]).count();
    let decreasing = (1..n).any(|k| t[k] < t[k - 1]);
    if ties == 0 || decreasing {
        return;
    }
    let (t0, dt) = (t[0], (t[n - 1] - t[0]) / (n - 1) as f64);
    for (k, v) in t.iter_mut().enumerate() {
        *v = t0 + k as f64 * dt;
    }
    notes.push(format!(
        "{name}: time column repeats {ties} value(s) (written with too few digits) and never decreases: replaced by the uniform grid t0 + k·{dt:e} s over the same span"
    ));
}

fn read_table_noted(
    table: &Table,
    path: &Path,
    cols: &Columns,
    sample_rate: Option<f64>,
    notes: &mut Vec<String>,
) -> Result<Loop, FitError> {
    let name = path.display().to_string();
    let input = table.get(&cols.input, &name)?;
    let output = table.get(&cols.output, &name)?;
    let time = cols
        .time
        .as_deref()
        .map(|t| table.get(t, &name))
        .transpose()?;
    let t = match (time, sample_rate) {
        (Some(mut t), _) => {
            // A column named in ms or µs is read in its unit (a `time_ms` column read as
            // seconds gave a time constant of 17.3 s).
            if let Some(column) = cols.time.as_deref()
                && let Some((factor, unit)) = time_unit(column)
                && unit != "s"
            {
                t.iter_mut().for_each(|v| *v *= factor);
                notes.push(format!(
                    "time column `{column}` read in {unit} (its name says so), converted to s"
                ));
            }
            untie_time(&mut t, &name, notes);
            t
        }
        (None, Some(fs)) if fs > 0.0 && fs.is_finite() => {
            (0..input.len()).map(|k| k as f64 / fs).collect()
        }
        (None, Some(fs)) => {
            return Err(bad(
                &name,
                format!("sample rate {fs} Hz: must be finite and > 0"),
            ));
        }
        (None, None) => {
            return Err(bad(
                &name,
                format!(
                    "no time column (none named `t`/`time`… among {}) and no sample rate: give --time-column or --sample-rate",
                    table.names().join(", ")
                ),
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

/// Read a loop, detecting the columns not named in `req` (see [`resolve_columns`]).
pub fn read_detected(
    path: &Path,
    req: &ColumnRequest,
    sample_rate: Option<f64>,
) -> Result<(Loop, Columns, Vec<String>), FitError> {
    let table = Table::open(path)?;
    let (cols, mut notes) = resolve_columns(&table, req, &path.display().to_string())?;
    let l = read_table_noted(&table, path, &cols, sample_rate, &mut notes)?;
    Ok((l, cols, notes))
}

fn range(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        })
}

impl Loop {
    /// Check the samples: at least 3, equal lengths, finite, strictly increasing time,
    /// non-constant input and output. (The [`MAX_SAMPLES`] limit applies after
    /// pre-processing, so that decimation can bring a long record within it.)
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
        for (col, v, what) in [
            (cols.input.as_str(), &self.input, "input"),
            (cols.output.as_str(), &self.output, "output"),
        ] {
            let (lo, hi) = range(v);
            if hi - lo <= 1e-12 * hi.abs().max(lo.abs()).max(f64::MIN_POSITIVE) {
                return Err(bad(
                    &self.name,
                    format!("{what} column `{col}` is constant ({lo}): nothing to fit"),
                ));
            }
        }
        Ok(())
    }

    /// Range (max − min) of the output.
    pub fn output_range(&self) -> f64 {
        let (lo, hi) = range(&self.output);
        hi - lo
    }

    /// Range (min, max) of the input.
    pub fn input_range(&self) -> (f64, f64) {
        range(&self.input)
    }

    /// Mean sample step, s.
    pub fn dt(&self) -> f64 {
        (self.t[self.t.len() - 1] - self.t[0]) / (self.t.len() - 1) as f64
    }

    /// Samples `[a, b)` as a loop of its own.
    pub fn slice(&self, a: usize, b: usize) -> Loop {
        Loop {
            name: self.name.clone(),
            t: self.t[a..b].to_vec(),
            input: self.input[a..b].to_vec(),
            output: self.output[a..b].to_vec(),
        }
    }

    /// Every `k`-th sample.
    pub fn every(&self, k: usize) -> Loop {
        let k = k.max(1);
        let pick = |v: &[f64]| v.iter().copied().step_by(k).collect();
        Loop {
            name: self.name.clone(),
            t: pick(&self.t),
            input: pick(&self.input),
            output: pick(&self.output),
        }
    }
}
