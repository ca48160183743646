//! The `ava` command line: a thin layer over the `ava_control` library.
//!
//! Each subcommand lives in a module beside this file with an `Args` struct (clap derive) and a
//! `run(&Args, &mut dyn Write) -> Result<(), CliError>`; `main` parses, dispatches and turns a
//! [`CliError`] into a message on stderr and an exit code. Adding a subcommand is a module, a
//! variant of [`Command`] and an arm in [`dispatch`].

mod bench;
mod campaign;
mod error;
mod gains;
mod obligations;
mod reproduce;
mod simulate;
mod theorem1;

use clap::{Parser, Subcommand};
use error::CliError;
use std::io::Write;
use std::process::ExitCode;

/// The Adaptive Variance Algorithm (AVA) and its smooth uniting controller for robot arms.
#[derive(Debug, Parser)]
#[command(
    name = "ava",
    version,
    about,
    long_about = "The Adaptive Variance Algorithm (AVA) and its smooth uniting controller for \
                  robot arms (paper: \"A Smooth Uniting Controller for Robotic Manipulators\").\n\n\
                  Exit codes: 0 success; 1 a computation failed; 2 invalid arguments or a \
                  parameter that violates a hypothesis of the theorems (the message names the \
                  parameter, the joint and the inequality)."
)]
pub struct Cli {
    /// What to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Re-run the paper's two experiments on the UR5 in simulation: figures, and the table of
    /// the paper's claims, each held or not with the measured figure.
    #[command(long_about = reproduce::LONG_ABOUT)]
    Reproduce(reproduce::Args),
    /// Simulate a scenario file (TOML) and write trajectory.csv, summary.json and SVG figures.
    #[command(long_about = simulate::LONG_ABOUT)]
    Simulate(simulate::Args),
    /// Simulate the scalar AVA of Theorem 1 on the integrator ξ̇ = v and summarize the
    /// trajectory.
    #[command(long_about = theorem1::LONG_ABOUT)]
    Theorem1(theorem1::Args),
    /// Time the dynamics recursions and one control step on a URDF robot (median ns per call).
    #[command(long_about = bench::LONG_ABOUT)]
    Bench(bench::Args),
    /// Check Theorem 2 and its lemmas on many random closed loops, in parallel, and report the
    /// worst margins per obligation, the failures with reproducing files, and a histogram.
    #[command(long_about = campaign::LONG_ABOUT)]
    Campaign(campaign::Args),
    /// The inertia bounds of a robot over its workspace and the gains designed from them, with
    /// their derived figures; writes the `[controller]` table of a scenario file.
    #[command(long_about = gains::LONG_ABOUT)]
    Gains(gains::Args),
    /// The proof-obligation register as a table: ID, statement, tier, evidence and the status of
    /// the evidence in the last saved test log.
    #[command(long_about = obligations::LONG_ABOUT)]
    Obligations(obligations::Args),
}

/// Runs a parsed command, writing its normal output to `out`.
fn dispatch(command: &Command, out: &mut dyn Write) -> Result<(), CliError> {
    match command {
        Command::Reproduce(args) => reproduce::run(args, out),
        Command::Simulate(args) => simulate::run(args, out),
        Command::Theorem1(args) => theorem1::run(args, out),
        Command::Bench(args) => bench::run(args, out),
        Command::Campaign(args) => campaign::run(args, out),
        Command::Gains(args) => gains::run(args, out),
        Command::Obligations(args) => obligations::run(args, out),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    match dispatch(&cli.command, &mut out).and_then(|()| out.flush().map_err(CliError::from)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(CliError::Output(e)) if e.kind() == std::io::ErrorKind::BrokenPipe => {
            // The reader went away (`ava theorem1 | head`): nothing left to say.
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn command_line_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn version_and_help_are_handled_by_clap() {
        let err = Cli::try_parse_from(["ava", "--version"]).unwrap_err();
        assert_eq!(err.kind(), clap::error::ErrorKind::DisplayVersion);
        assert!(err.to_string().contains(env!("CARGO_PKG_VERSION")));
        let err = Cli::try_parse_from(["ava", "theorem1", "--help"]).unwrap_err();
        assert_eq!(err.kind(), clap::error::ErrorKind::DisplayHelp);
        let help = err.to_string();
        for flag in [
            "--k1",
            "--k2",
            "--k3",
            "--sigma-bar",
            "--xi0",
            "--sigma0",
            "--json",
        ] {
            assert!(help.contains(flag), "help lacks {flag}");
        }
    }

    #[test]
    fn a_subcommand_is_required() {
        assert!(Cli::try_parse_from(["ava"]).is_err());
        assert!(Cli::try_parse_from(["ava", "frobnicate"]).is_err());
        assert!(Cli::try_parse_from(["ava", "reproduce"]).is_ok());
    }
}
