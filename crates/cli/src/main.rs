//! `phsv`: solvers for piezo-driven deflector-jet servovalves and vortex valves.
//!
//! Every command takes `--preset NAME` or a TOML file, `--set key=value` overrides and
//! `--json`; figures (SVG) go to `--out DIR`.

mod cmd;
mod common;

use clap::{Parser, Subcommand};

/// Solvers for piezo-driven deflector-jet servovalves and vortex valves.
#[derive(Debug, Parser)]
#[command(name = "phsv", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Also flush every output file to disk before it replaces the old one, so that a
    /// power cut, not only a kill, leaves the old file or the new one (0.2-0.4 ms a file).
    #[arg(long, global = true)]
    fsync: bool,
}

/// Each command's arguments are built only when that command runs (`defer`): building all
/// eighteen took about 0.3 ms of every run (issue 18). Commands with signed numeric
/// options take negative numbers as values (`--demand -10`, `--trim-start -1`).
#[derive(Debug, Subcommand)]
#[command(defer = true)]
enum Command {
    /// The main job: every fidelity level of one valve as an HTML report, HDF5 and JSON.
    Report(cmd::report::Args),
    /// Print the resolved, validated parameter set with derived quantities.
    Params(cmd::params::Args),
    /// Stiffness constants: analytic (Eqs 32-59) vs finite elements vs the thesis's FEA.
    Stiffness(cmd::stiffness::Args),
    /// Deflector flow force (linear or table) and flow recovery; convert or generate tables.
    Jet(cmd::jet::Args),
    /// Simulate the nonlinear valve (time series to CSV and HDF5, figure).
    #[command(allow_negative_numbers = true)]
    Simulate(cmd::valve::SimulateArgs),
    /// Step response of the nonlinear valve.
    #[command(allow_negative_numbers = true)]
    Step(cmd::valve::StepArgs),
    /// Frequency response (Bode) of the nonlinear valve at one or several pressures.
    #[command(allow_negative_numbers = true)]
    Bode(cmd::valve::BodeArgs),
    /// Hysteresis loop: spool displacement against demand at low frequency.
    #[command(allow_negative_numbers = true)]
    Loop(cmd::valve::LoopArgs),
    /// Linearised (Eq 130) and reduced (Eq 137) models, compared with the nonlinear one.
    #[command(allow_negative_numbers = true)]
    Linear(cmd::linear::Args),
    /// Design trade-off of chapter 5: one design, or a (shardable, resumable) grid.
    #[command(allow_negative_numbers = true)]
    Tradeoff(cmd::tradeoff::Args),
    /// Design search: largest bandwidth at a required stroke, and the Pareto front.
    #[command(allow_negative_numbers = true)]
    Optimize(cmd::optimize::Args),
    /// Fit Bouc–Wen hysteresis to a measured loop (CSV or HDF5).
    #[command(allow_negative_numbers = true)]
    Fit(Box<cmd::fit::Args>),
    /// Fit the valve model to a prototype's measurements and predict the rest.
    #[command(allow_negative_numbers = true)]
    Calibrate(Box<cmd::calibrate::Args>),
    /// Tolerance study: which manufacturing and assembly tolerance explains a prototype
    /// (scrambled-Sobol Monte Carlo on the nonlinear model).
    #[command(allow_negative_numbers = true)]
    Tolerance(Box<cmd::tolerance::Args>),
    /// Lumped vortex valves (Appendix A): compare, characteristic, calibrate.
    Vortex(cmd::vortex::Args),
    /// Merge the shard files of a sharded trade-off grid into one file.
    Merge(cmd::merge::Args),
    /// Virtual ISO 10770-1 test bench: flow, pressure gain, leakage, step and frequency
    /// response of the nonlinear valve as a one-page datasheet.
    #[command(allow_negative_numbers = true)]
    Datasheet(cmd::datasheet::Args),
    /// The valve as an FMI 2.0 Co-Simulation FMU (Simulink, Amesim, Dymola, OpenModelica).
    Fmu(cmd::fmu::Args),
    /// OpenFOAM flow-force maps of the first stage: case, run, sweep, mesh-study, collect.
    Cfd(cmd::cfd::Args),
}

/// A reader that stops early (`phsv params | head`) closes the pipe: `println!` then
/// panics on the broken pipe. That is not an error of the command: exit quietly with
/// 141, a shell's status of a writer stopped by SIGPIPE, like other command-line tools.
fn quiet_on_closed_stdout() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let msg = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("");
        if msg.starts_with("failed printing to stdout") && msg.contains("Broken pipe") {
            std::process::exit(141);
        }
        default(info);
    }));
}

fn main() -> std::process::ExitCode {
    quiet_on_closed_stdout();
    let cli = Cli::parse();
    phsv_io::atomic::set_flush_to_disk(cli.fsync);
    let result = match cli.command {
        Command::Report(a) => cmd::report::run(&a),
        Command::Params(a) => cmd::params::run(&a),
        Command::Stiffness(a) => cmd::stiffness::run(&a),
        Command::Jet(a) => cmd::jet::run(&a),
        Command::Simulate(a) => cmd::valve::run_simulate(&a),
        Command::Step(a) => cmd::valve::run_step(&a),
        Command::Bode(a) => cmd::valve::run_bode(&a),
        Command::Loop(a) => cmd::valve::run_loop(&a),
        Command::Linear(a) => cmd::linear::run(&a),
        Command::Tradeoff(a) => cmd::tradeoff::run(&a),
        Command::Optimize(a) => cmd::optimize::run(&a),
        Command::Merge(a) => cmd::merge::run(&a),
        Command::Fit(a) => cmd::fit::run(&a),
        Command::Calibrate(a) => cmd::calibrate::run(&a),
        Command::Tolerance(a) => cmd::tolerance::run_tolerance(&a),
        Command::Vortex(a) => cmd::vortex::run(&a),
        Command::Datasheet(a) => cmd::datasheet::run(&a),
        Command::Fmu(a) => cmd::fmu::run(&a),
        Command::Cfd(a) => cmd::cfd::run(&a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    /// clap's own consistency checks of every command, deferred arguments included (a
    /// deferred command is only built when it runs, so nothing else would check it).
    #[test]
    fn every_command_line_is_consistent() {
        use clap::CommandFactory;
        super::Cli::command().debug_assert();
    }

    /// `--fsync` is read wherever it stands: before the command, after it, after a
    /// subcommand of it; without it nothing is flushed.
    #[test]
    fn fsync_is_taken_anywhere_on_the_line() {
        use clap::Parser;
        let parse = |args: &[&str]| super::Cli::try_parse_from(args).map(|c| c.fsync);
        for args in [
            &["phsv", "--fsync", "simulate"][..],
            &["phsv", "simulate", "--fsync"],
            &["phsv", "simulate", "--duration", "1", "--fsync", "--json"],
            &["phsv", "vortex", "compare", "--fsync"],
        ] {
            assert!(matches!(parse(args), Ok(true)), "{args:?}");
        }
        assert!(matches!(parse(&["phsv", "simulate"]), Ok(false)));
        assert!(parse(&["phsv", "simulate", "--fsync=maybe"]).is_err());
    }
}
