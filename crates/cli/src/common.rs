//! What every command shares: the parameter source (`--preset NAME` or a TOML file),
//! `--set key=value` overrides, `--json`, the output folder, atomic file writes and
//! progress bars.

use anyhow::Result;
use phsv_params::{Source, ValveParams};
use phsv_valve::ValveModel;
use std::path::{Path, PathBuf};

/// Parameter source and output options, flattened into every command.
#[derive(Debug, Clone, clap::Args)]
pub struct Common {
    /// A shipped preset: mark1 (default), mark1-table3-1, mark2.
    #[arg(long, value_name = "NAME", conflicts_with = "file")]
    pub preset: Option<String>,
    /// A TOML parameter file (merged over `mark1`, or over the preset named by its
    /// top-level `base = "NAME"`).
    #[arg(value_name = "FILE")]
    pub file: Option<PathBuf>,
    /// Override one parameter, e.g. `--set operating.supply_pressure=100e5` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Print one JSON object on standard output instead of the readable text.
    #[arg(long)]
    pub json: bool,
    /// Folder for figures and data files.
    #[arg(long, value_name = "DIR", default_value = "phsv-out")]
    pub out: PathBuf,
    /// No progress bars.
    #[arg(long)]
    pub quiet: bool,
}

impl Common {
    /// Where the parameters come from.
    pub fn source(&self) -> Source {
        match (&self.preset, &self.file) {
            (Some(p), _) => Source::Preset(p.clone()),
            (None, Some(f)) => Source::File(f.clone()),
            (None, None) => Source::Default,
        }
    }

    /// Load and validate the parameters (before anything is computed).
    pub fn params(&self) -> Result<ValveParams> {
        self.check_out()?;
        let refs: Vec<&str> = self.overrides.iter().map(String::as_str).collect();
        Ok(phsv_params::load(&self.source(), &refs)?)
    }

    /// Refuse an `--out` that names an existing file (or anything but a folder) before any
    /// work, rather than after it.
    pub fn check_out(&self) -> Result<()> {
        if let Ok(m) = std::fs::metadata(&self.out)
            && !m.is_dir()
        {
            anyhow::bail!(
                "--out {}: exists and is not a folder; name a folder (created if missing)",
                self.out.display()
            );
        }
        Ok(())
    }

    /// A readable name of the parameter source.
    pub fn source_name(&self) -> String {
        match self.source() {
            Source::Default => "mark1 (default)".into(),
            Source::Preset(p) => p,
            Source::File(f) => f.display().to_string(),
        }
    }

    /// Write a figure's data beside it (`NAME.csv`, `NAME.h5`), the HDF5 file naming
    /// the parameter set and force model that made it, with every resolved parameter;
    /// returns the JSON of both paths.
    pub fn write_data(
        &self,
        p: &ValveParams,
        t: phsv_report::data::DataTable,
        figure: &Path,
    ) -> Result<serde_json::Value> {
        let (csv, h5) = t.made_by(&self.source_name(), p).write_beside(figure)?;
        Ok(serde_json::json!({"csv": csv, "hdf5": h5}))
    }

    /// The parameter set and force model, for a figure's title: `mark1, linear flow
    /// force`.
    pub fn made_by(&self, p: &ValveParams) -> String {
        phsv_report::figures::made_by(&self.source_name(), p)
    }

    /// Whether progress bars should be drawn.
    pub fn progress(&self) -> bool {
        !self.quiet && !self.json
    }
}

/// Write `bytes` to `path` by the output rules of [`phsv_io::atomic`]: whole or not at
/// all, umask respected, links followed, nothing else touched.
/// Check an output file named on the command line before any work: its extension must be
/// one of `extensions` (so that a typo such as `notes.txt` never replaces a file of
/// another kind), and it must not be one of the command's `inputs` (a table is never
/// rewritten in place).
pub fn check_output_file(
    option: &str,
    path: &Path,
    extensions: &[&str],
    inputs: &[&Path],
) -> Result<()> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if !extensions.contains(&ext) {
        anyhow::bail!(
            "{option} {}: the extension must be one of .{} (the file's format is chosen by it)",
            path.display(),
            extensions.join(", .")
        );
    }
    use std::os::unix::fs::MetadataExt;
    if let Ok(out) = std::fs::metadata(path) {
        for input in inputs {
            if let Ok(i) = std::fs::metadata(input)
                && (i.dev(), i.ino()) == (out.dev(), out.ino())
            {
                anyhow::bail!(
                    "{option} {}: is the input file {}; write to another file (the input is never rewritten in place)",
                    path.display(),
                    input.display()
                );
            }
        }
    }
    Ok(())
}

pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    Ok(phsv_io::atomic::write(path, bytes)?)
}

/// The valve model of a parameter set, flow-force table included.
pub fn model(p: &ValveParams) -> Result<ValveModel> {
    Ok(ValveModel::from_params(p, Path::new("."))?)
}

/// Print each warning on stderr (`warning: …`) and hand them back for the JSON's
/// `warnings` list.
pub fn warn(warnings: Vec<String>) -> Vec<String> {
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    warnings
}

/// Print a JSON value on standard output.
pub fn print_json(value: &serde_json::Value) -> Result<()> {
    println!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}

/// A progress bar of `len` steps (hidden when `show` is false).
pub fn progress_bar(len: u64, message: &str, show: bool) -> indicatif::ProgressBar {
    if !show {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(len);
    let style = indicatif::ProgressStyle::with_template(
        "{msg:24} [{bar:40}] {pos}/{len} {elapsed} (ETA {eta})",
    )
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
    .progress_chars("=> ");
    pb.set_style(style);
    pb.set_message(message.to_string());
    pb
}

/// An operating point: a steady demand and port pressures (each defaults to the
/// parameter set's).
#[derive(Debug, Clone, clap::Args)]
pub struct OperatingPointArgs {
    /// Steady demand voltage of the operating point, V (default 0: null).
    #[arg(long, value_name = "V", value_parser = volts)]
    pub demand: Option<f64>,
    /// Supply pressure of the operating point, Pa (default: operating.supply_pressure).
    #[arg(long, value_name = "PA", value_parser = pascals)]
    pub supply_pressure: Option<f64>,
    /// Return pressure, Pa (default: operating.return_pressure).
    #[arg(long, value_name = "PA", value_parser = pascals)]
    pub return_pressure: Option<f64>,
    /// Load port A pressure, Pa (default: second_stage.load_pressure_a, else no load).
    #[arg(long, value_name = "PA", requires = "load_pressure_b", value_parser = pascals)]
    pub load_pressure_a: Option<f64>,
    /// Load port B pressure, Pa (default: second_stage.load_pressure_b, else no load).
    #[arg(long, value_name = "PA", requires = "load_pressure_a", value_parser = pascals)]
    pub load_pressure_b: Option<f64>,
}

impl OperatingPointArgs {
    /// The options given, by name (they only act with `--export`).
    pub fn given(&self) -> Vec<&'static str> {
        [
            ("--demand", self.demand.is_some()),
            ("--supply-pressure", self.supply_pressure.is_some()),
            ("--return-pressure", self.return_pressure.is_some()),
            ("--load-pressure-a", self.load_pressure_a.is_some()),
            ("--load-pressure-b", self.load_pressure_b.is_some()),
        ]
        .into_iter()
        .filter_map(|(n, g)| g.then_some(n))
        .collect()
    }

    /// The operating point on `m`, checked.
    pub fn resolve(&self, m: &ValveModel) -> Result<phsv_valve::linear::operating::OperatingPoint> {
        let mut ports = *m.ports();
        if let Some(v) = self.supply_pressure {
            ports.supply = v;
        }
        if let Some(v) = self.return_pressure {
            ports.ret = v;
        }
        if let (Some(a), Some(b)) = (self.load_pressure_a, self.load_pressure_b) {
            ports.load = Some((a, b));
        }
        let op = phsv_valve::linear::operating::OperatingPoint {
            demand_voltage: self.demand.unwrap_or(0.0),
            ports,
        };
        op.validate(m)?;
        Ok(op)
    }
}

/// Value parsers of numbers people type, with units (`phsv_params::units`): a bare
/// number is in the unit the option's help names.
fn with_unit(s: &str, dim: phsv_params::units::Dimension, default: &str) -> Result<f64, String> {
    phsv_params::units::parse(s, dim, default).map_err(|e| e.to_string())
}

/// A voltage, V.
pub fn volts(s: &str) -> Result<f64, String> {
    with_unit(s, phsv_params::units::Dimension::Voltage, "V")
}

/// A pressure, Pa.
pub fn pascals(s: &str) -> Result<f64, String> {
    with_unit(s, phsv_params::units::Dimension::Pressure, "Pa")
}

/// A time, s.
pub fn seconds(s: &str) -> Result<f64, String> {
    with_unit(s, phsv_params::units::Dimension::Time, "s")
}

/// A frequency, Hz.
pub fn hertz(s: &str) -> Result<f64, String> {
    with_unit(s, phsv_params::units::Dimension::Frequency, "Hz")
}

/// A pressure given in bar (the option's unit), returned in bar; a bare number that is
/// plausible only in Pa is refused with the likely mistake named.
pub fn pressure_in_bar(s: &str) -> Result<f64, String> {
    let pa = with_unit(s, phsv_params::units::Dimension::Pressure, "bar")?;
    let bare = s.trim().parse::<f64>().is_ok();
    if bare && pa > 1e9 {
        return Err(format!(
            "`{s}` bar is {} Pa, beyond any servovalve: this option is in bar; did you mean {}bar (or write the unit, `{s}Pa`)?",
            phsv_params::display::Num(pa),
            phsv_params::display::Num(pa / 1e10)
        ));
    }
    Ok(pa / 1e5)
}
