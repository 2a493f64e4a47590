//! `phsv datasheet`: the virtual ISO 10770-1 test bench on the nonlinear valve.

use crate::common::{Common, model, print_json, progress_bar, write_atomic};
use anyhow::Result;
use phsv_report::datasheet as render;
use phsv_valve::datasheet::{Bench, datasheet};

/// Arguments of `phsv datasheet`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub common: Common,
    /// Period of the slow triangular flow cycle, s.
    #[arg(long, default_value_t = Bench::default().flow_cycle_s, value_parser = crate::common::seconds)]
    pub cycle: f64,
    /// Frequencies of each frequency response (1 Hz to 1 kHz).
    #[arg(long, default_value_t = Bench::default().frequency_points)]
    pub points: usize,
}

/// Run `phsv datasheet`.
pub fn run(a: &Args) -> Result<()> {
    let bench = Bench {
        flow_cycle_s: a.cycle,
        frequency_points: a.points,
        ..Bench::default()
    };
    bench.check()?;
    let p = a.common.params()?;
    let m = model(&p)?;
    let pb = progress_bar(6, "datasheet tests", a.common.progress());
    let d = datasheet(&m, &bench, &|| pb.inc(1))?;
    pb.finish_and_clear();
    let files = render::files(&d, &a.common.source_name(), &p)?;
    let mut paths = Vec::new();
    for (name, bytes) in &files {
        let path = a.common.out.join(name);
        write_atomic(&path, bytes)?;
        paths.push(path);
    }
    if a.common.json {
        let mut v = render::json(&d);
        v["files"] = serde_json::json!(paths);
        return print_json(&v);
    }
    print!("{}", render::text(&d));
    for p in &paths {
        println!("wrote {}", p.display());
    }
    Ok(())
}
