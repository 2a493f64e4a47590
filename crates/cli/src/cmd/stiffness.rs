//! `phsv stiffness`: the Table 3-2 comparison — analytic constants, the finite-element
//! cross-check with its mesh-convergence study, and the thesis's FEA column.

use crate::common::{Common, percent, print_json, write_atomic};
use crate::plot;
use anyhow::Result;
use phsv_beam::Assembly;
use phsv_beam::fem::{AssemblyFem, Convergence};
use phsv_params::{ValveParams, thesis::table_3_2_fea as fea};
use serde_json::json;

/// Arguments of `phsv stiffness`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub common: Common,
}

/// Everything the stiffness comparison computes.
pub struct Stiffness {
    /// The analytic assembly.
    pub assembly: Assembly,
    /// Analytic compliances.
    pub analytic: phsv_beam::Compliances,
    /// Analytic stiffnesses.
    pub stiffness: phsv_beam::Stiffnesses,
    /// FEM convergence study (its last level is the FEM answer).
    pub fem: Convergence,
}

/// Compute the comparison for a parameter set.
pub fn compute(p: &ValveParams) -> Result<Stiffness> {
    let assembly = Assembly::from_params(p);
    let analytic = assembly.compliances();
    let stiffness = analytic.stiffnesses()?;
    let start = p.fem.elements_per_segment as usize;
    let fem =
        AssemblyFem::new(assembly, p.fem.guide_ratio(), start).convergence(p.fem.tolerance, 8)?;
    Ok(Stiffness {
        assembly,
        analytic,
        stiffness,
        fem,
    })
}

/// Rows: name, analytic, FEM, thesis FEA (SI; k1, n1 per volt).
pub fn rows(s: &Stiffness) -> Vec<(&'static str, f64, f64, f64)> {
    let a = &s.analytic;
    let f = &s.fem.levels.last().map(|l| l.compliances).unwrap_or(*a);
    vec![
        ("k1", a.k1, f.k1, fea::K1.value),
        ("k2", a.k2, f.k2, fea::K2.value),
        ("k3", a.k3, f.k3, fea::K3.value),
        ("n1", a.n1, f.n1, fea::N1.value),
        ("n2", a.n2, f.n2, fea::N2.value),
        ("n3", a.n3, f.n3, fea::N3.value),
    ]
}

/// The JSON object of the comparison.
pub fn to_json(s: &Stiffness) -> serde_json::Value {
    let f = s
        .fem
        .levels
        .last()
        .map(|l| l.compliances)
        .unwrap_or(s.analytic);
    let st = &s.stiffness;
    let elements = s.fem.levels.last().map(|l| l.elements).unwrap_or(0);
    json!({
        "analytic": {
            "k1": s.analytic.k1, "k2": s.analytic.k2, "k3": s.analytic.k3,
            "n1": s.analytic.n1, "n2": s.analytic.n2, "n3": s.analytic.n3,
            "k4": st.k4, "k5": st.k5, "k6": st.k6, "n4": st.n4, "n5": st.n5, "n6": st.n6,
        },
        "fem": {
            "k1": f.k1, "k2": f.k2, "k3": f.k3, "n1": f.n1, "n2": f.n2, "n3": f.n3,
            "elements": elements,
            "converged": s.fem.converged,
            "last_change": s.fem.last_change,
            "levels": s.fem.levels.iter().map(|l| json!({"elements": l.elements, "n3": l.compliances.n3, "k1": l.compliances.k1})).collect::<Vec<_>>(),
        },
        "thesis_fea": {
            "k1": fea::K1.value, "k2": fea::K2.value, "k3": fea::K3.value,
            "n1": fea::N1.value, "n2": fea::N2.value, "n3": fea::N3.value,
        },
        "piezo_moment_30v": 30.0 * s.assembly.moment_per_volt(),
        "units": "k1, n1: m/V; k2, k3, n2, n3: m/N; k4, n4: N/V; k5, k6, n5, n6: N/m; moment: N m",
    })
}

/// The bar chart of Table 3-2 (displacements in mm at 30 V or per newton).
pub fn figure(s: &Stiffness) -> Result<String> {
    let r = rows(s);
    let scale = |name: &str| if name.ends_with('1') { 30.0e3 } else { 1e3 };
    let groups: Vec<String> = r
        .iter()
        .map(|(n, ..)| {
            if n.ends_with('1') {
                format!("{n}·30V")
            } else {
                n.to_string()
            }
        })
        .collect();
    let col = |k: usize| {
        r.iter()
            .map(|row| [row.1, row.2, row.3][k] * scale(row.0))
            .collect::<Vec<_>>()
    };
    plot::grouped_bars(
        "Table 3-2: assembly compliances (mm at 30 V, mm/N)",
        "displacement (mm or mm/N)",
        &groups,
        &[
            ("analytic (Eqs 32-45)".into(), col(0)),
            (
                format!(
                    "FEM ({} elements)",
                    s.fem.levels.last().map(|l| l.elements).unwrap_or(0)
                ),
                col(1),
            ),
            ("thesis FEA (ANSYS)".into(), col(2)),
        ],
    )
}

/// Run the command.
pub fn run(a: &Args) -> Result<()> {
    let p = a.common.params()?;
    let s = compute(&p)?;
    let svg = figure(&s)?;
    let path = a.common.out.join("stiffness.svg");
    write_atomic(&path, svg.as_bytes())?;
    if a.common.json {
        let mut v = to_json(&s);
        v["figure"] = json!(path.display().to_string());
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
    for (name, an, fe, th) in rows(&s) {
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
