//! `phsv`: solvers for piezo-driven deflector-jet servovalves and vortex valves.
//!
//! Every command takes `--preset NAME` or a TOML file, `--set key=value` overrides and
//! `--json`; figures (SVG) go to `--out DIR`.

mod cmd;
mod common;
mod plot;

use clap::{Parser, Subcommand};

/// Solvers for piezo-driven deflector-jet servovalves and vortex valves.
#[derive(Debug, Parser)]
#[command(name = "phsv", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Print the resolved, validated parameter set with derived quantities.
    Params(cmd::params::Args),
    /// Stiffness constants: analytic (Eqs 32-59) vs finite elements vs the thesis's FEA.
    Stiffness(cmd::stiffness::Args),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Params(a) => cmd::params::run(&a),
        Command::Stiffness(a) => cmd::stiffness::run(&a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
