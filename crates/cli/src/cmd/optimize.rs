//! `phsv optimize`: the design of largest bandwidth at a required stroke, and the Pareto
//! front of bandwidth against stroke (argmin: particle swarm, then Nelder–Mead).

use crate::common::{Common, model, print_json, progress_bar, write_atomic};
use anyhow::{Result, bail};
use phsv_params::BAR;
use phsv_params::thesis::DESIGN_POINTS;
use phsv_report::figures;
use phsv_valve::design::{self, Bounds, Optimum, nonlinear_bandwidth};
use phsv_valve::tradeoff::TradeoffBase;
use serde_json::json;

/// Arguments of `phsv optimize`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub common: Common,
    /// Required stroke, m.
    #[arg(long, default_value_t = 0.5e-3)]
    pub stroke: f64,
    /// Target bandwidth, Hz (reported as met or not).
    #[arg(long, default_value_t = 60.0)]
    pub bandwidth: f64,
    /// Demand amplitude, V.
    #[arg(long, default_value_t = 30.0)]
    pub amplitude: f64,
    /// L_r bounds.
    #[arg(long, value_delimiter = ',', default_values_t = [0.3, 3.0])]
    pub lr_bounds: Vec<f64>,
    /// k_r bounds.
    #[arg(long, value_delimiter = ',', default_values_t = [1.0, 60.0])]
    pub kr_bounds: Vec<f64>,
    /// L_dr bounds.
    #[arg(long, value_delimiter = ',', default_values_t = [0.1, 1.5])]
    pub ldr_bounds: Vec<f64>,
    /// Points on the Pareto front (0: none).
    #[arg(long, default_value_t = 24)]
    pub pareto: usize,
    /// Re-check the optimum with the nonlinear model.
    #[arg(long)]
    pub nonlinear: bool,
}

fn design_json(o: &Optimum) -> serde_json::Value {
    json!({
        "length_ratio": o.design.length_ratio, "stiffness_ratio": o.design.stiffness_ratio, "guide_ratio": o.design.guide_ratio,
        "bandwidth_hz": o.design.bandwidth_hz, "stroke": o.design.stroke, "feasible": o.feasible, "evaluations": o.evaluations,
    })
}

/// Run `phsv optimize`.
pub fn run(a: &Args) -> Result<()> {
    let p = a.common.params()?;
    let m = model(&p)?;
    let base = TradeoffBase::of(&m, a.amplitude, true)?;
    let pair = |v: &[f64], name: &str| -> Result<(f64, f64)> {
        if v.len() != 2 {
            bail!("--{name} takes MIN,MAX")
        } else {
            Ok((v[0], v[1]))
        }
    };
    let bounds = Bounds {
        length_ratio: pair(&a.lr_bounds, "lr-bounds")?,
        stiffness_ratio: pair(&a.kr_bounds, "kr-bounds")?,
        guide_ratio: pair(&a.ldr_bounds, "ldr-bounds")?,
    };
    let best = design::maximise_bandwidth(&base, bounds, a.stroke, 42)?;
    let q = design::design_params(&p, &best.design)?;
    let pb = progress_bar(a.pareto as u64, "Pareto front", a.common.progress());
    let front = if a.pareto > 0 {
        design::pareto_front(&base, bounds, (0.1e-3, 2.0e-3), a.pareto, &|| pb.inc(1))?
    } else {
        vec![]
    };
    pb.finish_and_clear();
    let nonlinear = if a.nonlinear {
        Some(nonlinear_bandwidth(&m, &best.design, a.amplitude)?)
    } else {
        None
    };
    let thesis: Vec<(f64, f64)> = DESIGN_POINTS
        .iter()
        .map(|t| {
            base.evaluate(t.length_ratio, t.stiffness_ratio, t.guide_ratio)
                .map(|d| (d.stroke, d.bandwidth_hz))
        })
        .collect::<Result<_, _>>()?;
    let path = a.common.out.join("pareto.svg");
    write_atomic(
        &path,
        figures::pareto(
            &format!(
                "Bandwidth vs stroke, {:.0} bar, {} V ({})",
                p.operating.supply_pressure / BAR,
                a.amplitude,
                a.common.made_by(&p)
            ),
            &front
                .iter()
                .map(|o| (o.design.stroke, o.design.bandwidth_hz))
                .collect::<Vec<_>>(),
            &thesis,
            (best.design.stroke, best.design.bandwidth_hz),
        )?
        .as_bytes(),
    )?;
    let row = |d: &phsv_valve::tradeoff::Design| {
        (
            d.length_ratio,
            d.stiffness_ratio,
            d.guide_ratio,
            d.stroke,
            d.bandwidth_hz,
        )
    };
    let thesis_rows: Vec<_> = DESIGN_POINTS
        .iter()
        .zip(&thesis)
        .map(|(t, (s, b))| (t.length_ratio, t.stiffness_ratio, t.guide_ratio, *s, *b))
        .collect();
    let data = a.common.write_data(
        &p,
        phsv_report::data::pareto(&[
            &front.iter().map(|o| row(&o.design)).collect::<Vec<_>>(),
            &thesis_rows,
            &[row(&best.design)],
        ]),
        &path,
    )?;
    let meets = best.feasible && best.design.bandwidth_hz >= a.bandwidth;
    if a.common.json {
        return print_json(&json!({
            "optimum": design_json(&best),
            "meets_targets": meets,
            "targets": {"bandwidth_hz": a.bandwidth, "stroke": a.stroke},
            "dimensions": { "bimorph_free_length": q.bimorph.free_length, "guide_length": q.deflector.guide_length, "bimorph_width": q.bimorph.width },
            "nonlinear_bandwidth_hz": nonlinear,
            "pareto": front.iter().map(design_json).collect::<Vec<_>>(),
            "figure": path,
            "data": data,
        }));
    }
    println!(
        "largest bandwidth with stroke >= {:.3} mm (L_r in {:?}, k_r in {:?}, L_dr in {:?}):",
        a.stroke * 1e3,
        bounds.length_ratio,
        bounds.stiffness_ratio,
        bounds.guide_ratio
    );
    println!(
        "  L_r = {:.4}, k_r = {:.3}, L_dr = {:.4} -> {:.2} Hz, {:.4} mm ({} evaluations)",
        best.design.length_ratio,
        best.design.stiffness_ratio,
        best.design.guide_ratio,
        best.design.bandwidth_hz,
        best.design.stroke * 1e3,
        best.evaluations
    );
    println!(
        "  dimensions: L_b = {:.2} mm, L_d = {:.2} mm, bimorph width {:.2} mm",
        q.bimorph.free_length * 1e3,
        q.deflector.guide_length * 1e3,
        q.bimorph.width * 1e3
    );
    println!(
        "  targets {} Hz at {} mm: {}",
        a.bandwidth,
        a.stroke * 1e3,
        if meets { "met" } else { "NOT met" }
    );
    if let Some(nl) = nonlinear {
        println!(
            "  nonlinear re-check: {nl:.2} Hz ({:+.1} % from the reduced model)",
            100.0 * (nl - best.design.bandwidth_hz) / best.design.bandwidth_hz
        );
    }
    println!("figure: {}", path.display());
    Ok(())
}
