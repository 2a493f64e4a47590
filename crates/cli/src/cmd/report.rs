//! `phsv report`: every fidelity level of one valve in one run — `DIR/index.html`
//! (self-contained, inline SVG), `DIR/results.h5` and `DIR/summary.json`.

use crate::common::{Common, model, progress_bar};
use anyhow::Result;
use phsv_report::calibration::CalibrationOptions;
use phsv_report::options::MeasuredLoop;
use phsv_report::study::SECTIONS;
use phsv_report::tolerance::ToleranceOptions;
use phsv_report::{Options, Study, write};

/// Arguments of `phsv report`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub common: Common,
    /// A measured hysteresis loop (CSV or HDF5) to fit Bouc–Wen to (thesis form).
    #[arg(long)]
    pub measured: Option<std::path::PathBuf>,
    /// Input column of the measured loop.
    #[arg(long, default_value = "voltage_V")]
    pub input_column: String,
    /// Output column of the measured loop.
    #[arg(long, default_value = "displacement_um")]
    pub output_column: String,
    /// Time column of the measured loop.
    #[arg(long, default_value = "t_s")]
    pub time_column: String,
    /// A prototype's measurements (TOML, see `phsv calibrate`): adds a section measured
    /// vs calibrated vs uncalibrated, with Bode plots and the measured points.
    #[arg(long, value_name = "FILE")]
    pub measurements: Option<std::path::PathBuf>,
    /// Parameters the calibration fits (default: the file's `free`, else the best
    /// mechanism by leave-one-out error).
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "KEYS",
        requires = "measurements"
    )]
    pub free: Vec<String>,
    /// A named loss mechanism for the calibration (see `phsv calibrate
    /// --compare-mechanisms`), instead of --free.
    #[arg(
        long,
        value_name = "NAME",
        requires = "measurements",
        conflicts_with = "free"
    )]
    pub mechanism: Option<String>,
    /// Point ids the calibration fits on (default: all).
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "IDS",
        requires = "measurements"
    )]
    pub fit_on: Vec<String>,
    /// A tolerance specification (see `phsv tolerance`, e.g.
    /// data/tolerances/mark1.toml): adds a Monte-Carlo tolerance section on this valve,
    /// with the points of --measurements placed in its distributions.
    #[arg(long, value_name = "FILE")]
    pub tolerance_spec: Option<std::path::PathBuf>,
    /// Samples of the tolerance study [default: 1024].
    #[arg(long, value_name = "N", requires = "tolerance_spec")]
    pub tolerance_samples: Option<u64>,
    /// Seed of the tolerance study's scrambled Sobol points [default: 1].
    #[arg(long, value_name = "S", requires = "tolerance_spec")]
    pub tolerance_seed: Option<u64>,
}

/// Samples of a report's tolerance study unless `--tolerance-samples` says otherwise: a
/// few seconds on two cores, percentiles to about a tenth of a hertz.
pub const REPORT_TOLERANCE_SAMPLES: u64 = 1024;

/// Run `phsv report`.
pub fn run(a: &Args) -> Result<()> {
    // Parameters first: a broken file fails before anything is computed.
    let p = a.common.params()?;
    let m = model(&p)?;
    // The tolerance study's specification and sample count, checked before the other
    // sections' minutes of work.
    if let Some(spec) = &a.tolerance_spec {
        phsv_tolerance::Spec::read(spec, &p)?;
        phsv_tolerance::Settings::new(
            a.tolerance_samples.unwrap_or(REPORT_TOLERANCE_SAMPLES),
            a.tolerance_seed.unwrap_or(1),
        )
        .map_err(|e| anyhow::anyhow!("--tolerance-samples: {e}"))?;
    }
    let options = Options {
        measured: a.measured.clone().map(|path| MeasuredLoop {
            path,
            input_column: a.input_column.clone(),
            output_column: a.output_column.clone(),
            time_column: a.time_column.clone(),
        }),
        calibration: a
            .measurements
            .clone()
            .map(|measurements| CalibrationOptions {
                measurements,
                free: a.free.clone(),
                mechanism: a.mechanism.clone(),
                fit_on: (!a.fit_on.is_empty()).then(|| a.fit_on.clone()),
            }),
        tolerance: a.tolerance_spec.clone().map(|spec| ToleranceOptions {
            spec,
            samples: a.tolerance_samples.unwrap_or(REPORT_TOLERANCE_SAMPLES),
            seed: a.tolerance_seed.unwrap_or(1),
            measurements: a.measurements.iter().cloned().collect(),
        }),
        ..Options::default()
    };
    let pb = progress_bar(SECTIONS.len() as u64, "report", a.common.progress());
    let study = Study::run(&m, &a.common.source_name(), &options, &|section| {
        pb.inc(1);
        pb.set_message(section.to_string());
    })?;
    pb.set_message("writing");
    let out = &a.common.out;
    let (files, summary) = write::report_folder(&study, out)?;
    pb.finish_and_clear();
    if a.common.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        println!(
            "report: {} ({} figures), {}, {}",
            files[0].display(),
            summary["figures"],
            files[1].display(),
            files[2].display()
        );
    }
    Ok(())
}
