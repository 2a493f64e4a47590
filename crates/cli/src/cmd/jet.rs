//! `phsv jet`: the first-stage flow force (linear law or table) and the flow recovery;
//! `phsv jet convert IN OUT` (CSV <-> HDF5); `phsv jet generate OUT` (the synthetic
//! example table).

use crate::common::{Common, check_output_file, print_json, write_atomic};
use anyhow::Result;
use phsv_jet::{JetTable, io, recovery};
use phsv_params::BAR;
use phsv_report::figures;
use phsv_report::jet::JetView;

use serde_json::json;
use std::path::{Path, PathBuf};

/// Arguments of `phsv jet`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    #[command(subcommand)]
    pub action: Option<Action>,
    #[command(flatten)]
    pub common: Common,
}

/// `phsv jet` sub-commands.
#[derive(Debug, clap::Subcommand)]
pub enum Action {
    /// Convert a jet table between CSV and HDF5 (by the extensions of IN and OUT).
    Convert {
        /// Input table (.csv, .h5).
        input: PathBuf,
        /// Output table (.csv, .h5).
        output: PathBuf,
    },
    /// Write the synthetic example table (linear law with a saturation; not CFD data).
    Generate {
        /// Output table (.csv, .h5).
        output: PathBuf,
        #[command(flatten)]
        common: Common,
    },
}

/// The extensions of a jet table file: CSV, or HDF5 ([`io::is_hdf5`]).
const TABLE_EXTENSIONS: &[&str] = &["csv", "h5", "hdf5", "he5"];

fn write_table(t: &JetTable, out: &Path) -> Result<()> {
    let bytes = if io::is_hdf5(out) {
        io::to_hdf5(t)?
    } else {
        io::to_csv(t).into_bytes()
    };
    write_atomic(out, &bytes)
}

/// Run `phsv jet`.
pub fn run(a: &Args) -> Result<()> {
    match &a.action {
        Some(Action::Convert { input, output }) => {
            check_output_file("OUT", output, TABLE_EXTENSIONS, &[input])?;
            let t = io::read(input, Default::default(), Default::default())?;
            write_table(&t, output)?;
            println!(
                "converted {} -> {} ({} x {} nodes{})",
                input.display(),
                output.display(),
                t.force.x.len(),
                t.force.p.len(),
                if t.recovery.is_some() {
                    ", with recovery"
                } else {
                    ""
                }
            );
            return Ok(());
        }
        Some(Action::Generate { output, common }) => {
            check_output_file("OUT", output, TABLE_EXTENSIONS, &[])?;
            let p = common.params()?;
            let t = recovery::synthetic_table(&p)?;
            write_table(&t, output)?;
            println!(
                "wrote the synthetic table (linear law + tanh saturation, orifice recovery) to {}",
                output.display()
            );
            return Ok(());
        }
        None => {}
    }
    let p = a.common.params()?;
    let v = JetView::of(&p, Path::new("."))?;
    let svg = figures::jet(&v, &a.common.made_by(&p))?;
    let path = a.common.out.join("jet.svg");
    write_atomic(&path, svg.as_bytes())?;
    let data = a.common.write_data(&p, phsv_report::jet::data(&v), &path)?;
    if a.common.json {
        return print_json(&json!({
            "data": data,
            "model": v.model,
            "stiffness": v.stiffness,
            "curves": v.active.iter().map(|(ps, f)| json!({"supply_pressure": ps, "x_d": v.x, "force": f})).collect::<Vec<_>>(),
            "linear_curves": v.linear.iter().map(|(ps, f)| json!({"supply_pressure": ps, "x_d": v.x, "force": f})).collect::<Vec<_>>(),
            "recovery": v.recovery.iter().map(|(ps, r)| json!({"supply_pressure": ps, "x_d": v.x, "recovery": r})).collect::<Vec<_>>(),
            "figure": path,
        }));
    }
    println!(
        "flow-force model: {}; stiffness dF/dx_d at null: {:.1} N/m",
        v.model, v.stiffness
    );
    let last = v.x.len() - 1;
    for (ps, f) in &v.active {
        println!(
            "  {:.0} bar: F_f({:+.0} µm) = {:+.4} N",
            ps / BAR,
            v.x[last] * 1e6,
            f[last]
        );
    }
    println!("figure: {}", path.display());
    println!(
        "data: {}, {}",
        data["csv"].as_str().unwrap_or(""),
        data["hdf5"].as_str().unwrap_or("")
    );
    Ok(())
}
