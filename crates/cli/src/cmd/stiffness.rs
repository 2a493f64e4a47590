//! `phsv stiffness`: the Table 3-2 comparison — analytic constants, the finite-element
//! cross-check with its mesh-convergence study, and the thesis's FEA column.

use crate::common::{Common, print_json, write_atomic};
use anyhow::Result;
use phsv_beam::compare::StiffnessComparison;
use phsv_report::html::percent;
use phsv_report::{figures, json as report_json};
use serde_json::json;

/// Arguments of `phsv stiffness`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub common: Common,
}

/// Run the command.
pub fn run(a: &Args) -> Result<()> {
    let p = a.common.params()?;
    let s = StiffnessComparison::of(&p)?;
    let svg = figures::stiffness(&s, &a.common.made_by(&p))?;
    let path = a.common.out.join("stiffness.svg");
    write_atomic(&path, svg.as_bytes())?;
    let data = a
        .common
        .write_data(&p, phsv_report::data::stiffness(&s), &path)?;
    if a.common.json {
        let mut v = report_json::stiffness(&s);
        v["figure"] = json!(path.display().to_string());
        v["data"] = data;
        return print_json(&v);
    }
    println!(
        "Stiffness constants of {} (Table 3-2)",
        a.common.source_name()
    );
    println!(
        "{:<4} {:>14} {:>14} {:>12} {:>14} {:>10}",
        "", "analytic", "FEM", "FEM-an. rel", "thesis FEA", "an.-FEA %"
    );
    for (name, an, fe, th) in s.rows() {
        let (unit, sc) = if name.ends_with('1') {
            ("mm@30V", 30e3)
        } else {
            ("mm/N", 1e3)
        };
        println!(
            "{name:<4} {:>10.4} {unit:<3} {:>10.4} {:>12.2e} {:>14.4} {:>+10.1}",
            an * sc,
            fe * sc,
            (fe - an).abs() / an.abs(),
            th * sc,
            percent(an, th)
        );
    }
    let st = &s.stiffness;
    println!();
    println!(
        "k4 = {:.5e} N/V   k5 = {:.5e} N/m   k6 = {:.5e} N/m   (Eqs 51-53, D = k2 n3 - k3 n2 > 0)",
        st.k4, st.k5, st.k6
    );
    println!(
        "n4 = {:.5e} N/V   n5 = {:.5e} N/m   n6 = {:.5e} N/m   (Eqs 57-59)",
        st.n4, st.n5, st.n6
    );
    println!(
        "piezo moment at 30 V = {:.3} N mm (Eq 4)",
        30e3 * s.assembly.moment_per_volt()
    );
    println!(
        "FEM convergence: {} levels, {} -> {} elements, last relative change {:.2e} ({})",
        s.fem.levels.len(),
        s.fem.levels.first().map(|l| l.elements).unwrap_or(0),
        s.fem.levels.last().map(|l| l.elements).unwrap_or(0),
        s.fem.last_change,
        if s.fem.converged {
            "converged"
        } else {
            "NOT converged"
        }
    );
    println!("figure: {}", path.display());
    Ok(())
}
