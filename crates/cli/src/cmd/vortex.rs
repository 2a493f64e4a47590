//! `phsv vortex compare | characteristic | calibrate`: the lumped vortex valves of
//! Appendix A.

use crate::common::{Common, print_json, write_atomic};
use anyhow::Result;
use phsv_params::BAR;
use phsv_report::data::vortex as vortex_data;
use phsv_report::{figures, json as report_json};
use phsv_vortex::LPM;
use phsv_vortex::VortexValve;
use phsv_vortex::calibrate::{Targets, calibrate, held_back};
use phsv_vortex::compare::{Summary, conventional, outlet_study, rotary};
use serde_json::json;

/// Arguments of `phsv vortex`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub action: Action,
}

/// `phsv vortex` sub-commands.
#[derive(Debug, clap::Subcommand)]
pub enum Action {
    /// Conventional vortex valve vs rotary vortex valve, side by side.
    Compare {
        #[command(flatten)]
        common: Common,
    },
    /// The characteristic of one design.
    Characteristic {
        /// Which concept.
        #[arg(long, value_enum, default_value = "conventional")]
        concept: Concept,
        /// Points.
        #[arg(long, default_value_t = 61)]
        points: usize,
        #[command(flatten)]
        common: Common,
    },
    /// Calibrate the uncertain coefficients to the paper's CFD numbers.
    Calibrate {
        #[command(flatten)]
        common: Common,
    },
}

/// Vortex valve concept.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Concept {
    /// Control flows generate the vortex.
    Conventional,
    /// A rotating chamber generates the vortex.
    Rotary,
}

/// Rows of the figures of merit, in display units (name, conventional, rotary).
fn rows(c: &Summary, r: &Summary) -> Vec<(String, f64, f64)> {
    vec![
        (
            "maximum flow (l/min)".into(),
            c.max_flow_m3_s / LPM,
            r.max_flow_m3_s / LPM,
        ),
        (
            "exit-flow turndown (zero demand / shut-off)".into(),
            c.turndown,
            r.turndown,
        ),
        (
            "flow gain (l/min per l/min | l/min per deg)".into(),
            c.flow_gain.unwrap_or(f64::NAN),
            r.flow_gain_m3_s_per_deg.unwrap_or(f64::NAN) / LPM,
        ),
        (
            "control pressure / supply".into(),
            c.control_pressure_ratio,
            r.control_pressure_ratio,
        ),
        (
            "quiescent leakage (% of exit flow)".into(),
            c.quiescent_leakage_percent,
            r.quiescent_leakage_percent,
        ),
        (
            "non-linearity (% of max flow)".into(),
            c.nonlinearity_percent,
            r.nonlinearity_percent,
        ),
        (
            "outlet-difference limit (bar)".into(),
            c.outlet_pressure_limit_pa / BAR,
            r.outlet_pressure_limit_pa / BAR,
        ),
        (
            "water / fuel maximum flow".into(),
            c.water_flow_ratio,
            r.water_flow_ratio,
        ),
    ]
}

/// A characteristic's figure at `path` and its data beside it; the data's JSON.
fn characteristic_files(
    common: &Common,
    p: &phsv_params::ValveParams,
    name: &str,
    rotary: bool,
    s: &Summary,
    path: &std::path::Path,
) -> Result<serde_json::Value> {
    let svg =
        figures::vortex_characteristic(name, rotary, &s.characteristic, &common.source_name())?;
    write_atomic(path, svg.as_bytes())?;
    common.write_data(
        p,
        vortex_data::characteristic(rotary, &s.characteristic),
        path,
    )
}

/// Run `phsv vortex`.
pub fn run(a: &Args) -> Result<()> {
    match &a.action {
        Action::Compare { common } => {
            let p = common.params()?;
            let v = VortexValve::new(&p.vortex, &p.rotary_vortex)?;
            let c = conventional(&v, 61)?;
            let r = rotary(&v, 61)?;
            let study = outlet_study(
                &v,
                &[0.0, 10.0, 15.0, 20.0],
                &(0..=40)
                    .map(|k| (-2.0 + 0.1 * k as f64) * BAR)
                    .collect::<Vec<_>>(),
            )?;
            let svg = figures::vortex_compare(
                &c.characteristic,
                &r.characteristic,
                &study,
                &common.source_name(),
            )?;
            let path = common.out.join("vortex-compare.svg");
            write_atomic(&path, svg.as_bytes())?;
            let data = common.write_data(
                &p,
                vortex_data::compare(&c.characteristic, &r.characteristic, &study),
                &path,
            )?;
            if common.json {
                return print_json(
                    &json!({"conventional": report_json::vortex_summary(&c)?, "rotary": report_json::vortex_summary(&r)?, "figure": path, "data": data}),
                );
            }
            println!("{:<44} {:>14} {:>14}", "", "conventional", "rotary");
            for (n, x, y) in rows(&c, &r) {
                println!("{n:<44} {x:>14.3} {y:>14.3}");
            }
            println!(
                "shut-off: {:.2} l/min of control flow | {:.2} degrees",
                c.shutoff_control_flow_m3_s.unwrap_or(f64::NAN) / LPM,
                r.shutoff_angle_deg.unwrap_or(f64::NAN)
            );
            println!("figure: {}", path.display());
        }
        Action::Characteristic {
            concept,
            points,
            common,
        } => {
            let p = common.params()?;
            let v = VortexValve::new(&p.vortex, &p.rotary_vortex)?;
            let s = match concept {
                Concept::Conventional => conventional(&v, *points)?,
                Concept::Rotary => rotary(&v, *points)?,
            };
            let rotary_concept = *concept == Concept::Rotary;
            let name = if rotary_concept {
                "rotary"
            } else {
                "conventional"
            };
            let path = common.out.join(format!("vortex-{name}.svg"));
            let data = characteristic_files(common, &p, name, rotary_concept, &s, &path)?;
            if common.json {
                let mut v = serde_json::to_value(&s)?;
                v["figure"] = json!(path);
                v["data"] = data;
                return print_json(&v);
            }
            let (xl, xs) = if rotary_concept {
                ("chamber angle (deg)", 1.0)
            } else {
                ("control flow (l/min)", 1.0 / LPM)
            };
            println!("{name} vortex valve: engine flow against demand");
            println!("{xl:>22} {:>22}", "engine flow (l/min)");
            for (x, q) in &s.characteristic {
                println!("{:>22.4} {:>22.3}", x * xs, q / LPM);
            }
            println!("figure: {}", path.display());
            println!(
                "data: {}, {}",
                data["csv"].as_str().unwrap_or(""),
                data["hdf5"].as_str().unwrap_or("")
            );
        }
        Action::Calibrate { common } => {
            let p = common.params()?;
            let t = Targets::default();
            let c = calibrate(&p.vortex, &p.rotary_vortex, t)?;
            let v = VortexValve::new(&c, &p.rotary_vortex)?;
            let s = conventional(&v, 41)?;
            let fragment = format!(
                "# The vortex valve's uncertain coefficients calibrated by phsv vortex calibrate to the paper's CFD numbers (300 l/min, shut-off at 33 l/min, 1 bar outlet limit)\n[vortex]\nexit_discharge_coefficient = {:e}\nmomentum_efficiency = {:e}\nvortex_exponent = {:e}\npickoff_recovery = {:e}\n",
                c.exit_discharge_coefficient,
                c.momentum_efficiency,
                c.vortex_exponent,
                c.pickoff_recovery
            );
            let toml_path = common.out.join("vortex-calibrated.toml");
            write_atomic(&toml_path, fragment.as_bytes())?;
            let path = common.out.join("vortex-calibrated.svg");
            let data =
                characteristic_files(common, &p, "calibrated conventional", false, &s, &path)?;
            let out = json!({
                "calibrated": {"exit_discharge_coefficient": c.exit_discharge_coefficient, "momentum_efficiency": c.momentum_efficiency, "vortex_exponent": c.vortex_exponent, "pickoff_recovery": c.pickoff_recovery},
                "targets": {"max_flow_m3_s": t.max_flow, "shutoff_control_flow_m3_s": t.shutoff_control_flow, "outlet_pressure_limit_pa": t.outlet_limit},
                "reproduced": {"max_flow_m3_s": s.max_flow_m3_s, "shutoff_control_flow_m3_s": s.shutoff_control_flow_m3_s, "outlet_pressure_limit_pa": s.outlet_pressure_limit_pa},
                "predicted": {"control_pressure_ratio": s.control_pressure_ratio, "paper_control_pressure_ratio": held_back::CONTROL_PRESSURE_RATIO, "flow_gain": s.flow_gain, "paper_flow_gain": held_back::FLOW_GAIN, "water_flow_ratio": s.water_flow_ratio},
                "parameter_fragment": toml_path,
                "figure": path,
                "data": data,
            });
            if common.json {
                return print_json(&out);
            }
            println!("calibrated to the paper's CFD numbers (Appendix A):");
            println!("{:<36} {:>12} {:>12}", "", "target", "reproduced");
            println!(
                "{:<36} {:>12.2} {:>12.2}",
                "maximum flow (l/min)",
                t.max_flow / LPM,
                s.max_flow_m3_s / LPM
            );
            println!(
                "{:<36} {:>12.2} {:>12.2}",
                "shut-off control flow (l/min)",
                t.shutoff_control_flow / LPM,
                s.shutoff_control_flow_m3_s.unwrap_or(f64::NAN) / LPM
            );
            println!(
                "{:<36} {:>12.3} {:>12.3}",
                "outlet-difference limit (bar)",
                t.outlet_limit / BAR,
                s.outlet_pressure_limit_pa / BAR
            );
            println!("held back (predicted, not fitted):");
            println!("{:<36} {:>12} {:>12}", "", "paper", "model");
            println!(
                "{:<36} {:>12.3} {:>12.3}",
                "control pressure / supply",
                held_back::CONTROL_PRESSURE_RATIO,
                s.control_pressure_ratio
            );
            println!(
                "{:<36} {:>12.3} {:>12.3}",
                "flow gain (l/min per l/min)",
                held_back::FLOW_GAIN,
                s.flow_gain.unwrap_or(f64::NAN)
            );
            println!("{fragment}");
            println!("parameter fragment: {}", toml_path.display());
            println!("figure: {}", path.display());
        }
    }
    Ok(())
}
