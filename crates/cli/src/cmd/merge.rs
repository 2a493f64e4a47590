//! `phsv merge`: the shard files of a sharded trade-off grid into one file, identical to
//! a single run's.

use crate::common::{check_output_file, print_json};
use anyhow::Result;
use serde_json::json;
use std::path::{Path, PathBuf};

/// Arguments of `phsv merge`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output file (HDF5).
    pub output: PathBuf,
    /// Shard files written by `phsv tradeoff --grid --shard I/N`.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Print a JSON summary.
    #[arg(long)]
    pub json: bool,
}

/// Run `phsv merge`.
pub fn run(a: &Args) -> Result<()> {
    let paths: Vec<&Path> = a.inputs.iter().map(PathBuf::as_path).collect();
    check_output_file("OUTPUT", &a.output, &["h5", "hdf5"], &paths)?;
    let merged = phsv_sweep::merge(&paths)?;
    merged.write(&a.output)?;
    let rows = merged.stiffness_ratios.len();
    if a.json {
        return print_json(&json!({"output": a.output, "shards": a.inputs.len(), "rows": rows}));
    }
    println!(
        "merged {} shards into {} ({} rows)",
        a.inputs.len(),
        a.output.display(),
        rows
    );
    Ok(())
}
