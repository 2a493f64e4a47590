//! `phsv params`: the resolved parameter set and its derived quantities.

use crate::common::{Common, print_json};
use anyhow::Result;
use phsv_beam::Derived;

/// Arguments of `phsv params`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub common: Common,
}

/// Run the command.
pub fn run(a: &Args) -> Result<()> {
    let p = a.common.params()?;
    let d = Derived::of(&p);
    // K_ff as the model uses it (Eq 62 for the linear law, the table's slope for a table).
    let kff = crate::common::model(&p)?.flow_force_stiffness()?;
    if a.common.json {
        let mut derived = serde_json::to_value(d)?;
        if let Some(m) = derived.as_object_mut() {
            m.insert("flow_force_stiffness".into(), kff.into());
        }
        return print_json(&serde_json::json!({
            "source": a.common.source_name(),
            "parameters": p,
            "derived": derived,
        }));
    }
    // Valid TOML that `phsv params FILE` reads back to the same set: the derived
    // quantities are comments.
    println!("# parameters: {}", a.common.source_name());
    print!("{}", toml::to_string_pretty(&p)?);
    println!();
    println!("# derived (not parameters; computed from the above)");
    println!(
        "# I_b   = {:.4e} m^4   (Eq 5, 2 b h^3 / 3)",
        d.bimorph_second_moment
    );
    println!(
        "# x0    = {:.4e} m     (Eq 68, (J_w - S_w)/2)",
        d.initial_width
    );
    println!("# L_r   = {:.4}        (Eq 146, L_b / L_f)", d.length_ratio);
    println!(
        "# k_r   = {:.4}        (Eq 147, E_b I_b / E_f I_f)",
        d.stiffness_ratio
    );
    println!("# L_dr  = {:.4}        (Eq 148, L_d / L_f)", d.guide_ratio);
    println!("# M(30 V) = {:.4} N mm (Eq 4)", d.piezo_moment_30v * 1e3);
    println!(
        "# free bimorph tip deflection at 30 V = {:.4} mm (Eq 13)",
        d.free_tip_deflection_30v * 1e3
    );
    println!("# K_ff  = {kff:.1} N/m at P_s (Eq 62)");
    Ok(())
}
