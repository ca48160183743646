//! `ava simulate SCENARIO.toml [--out DIR]`: runs one scenario file and writes its outputs
//! (trajectory.csv, summary.json, SVG figures); prints the summary.

use crate::error::CliError;
use ava_control::app::{Scenario, ScenarioError};
use std::io::Write;
use std::path::PathBuf;

/// The long help of `ava simulate`.
pub const LONG_ABOUT: &str = "Runs one scenario file (TOML: robot, payload, friction, \
controller and gains, global controllers, torque limits, desired trajectory, duration, mode and \
rate; every key in docs/simulation.md) and writes trajectory.csv, summary.json and SVG figures \
(positions against desired, sigma and rho, E_sigma and E_rho, torques, U) into the output \
folder, then prints summary.json.\n\nExit codes: 0 success; 2 the scenario file is unreadable or \
invalid (the message names the key); 1 the simulation or writing the outputs failed.";

/// Arguments of `ava simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scenario file (TOML; format in docs/simulation.md). Shipped: scenarios/*.toml.
    pub scenario: PathBuf,
    /// Output folder (default: the scenario's `output`, else `out/<name>`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// Scenario-file errors are the user's input (exit 2); a failed run or output is a computation
/// (exit 1).
pub fn cli_error(e: ScenarioError) -> CliError {
    match e {
        ScenarioError::Run(_) | ScenarioError::Output(_) => CliError::Computation(e.to_string()),
        ScenarioError::Io { .. } | ScenarioError::Parse(_) | ScenarioError::Invalid { .. } => {
            CliError::Input(e.to_string())
        }
    }
}

/// Runs the scenario, writes its folder and prints the summary as JSON.
///
/// # Errors
/// [`CliError::Input`] for an unreadable or invalid scenario file (naming the key),
/// [`CliError::Computation`] if the simulation or writing its outputs failed.
pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), CliError> {
    let scenario = Scenario::load(&args.scenario).map_err(cli_error)?;
    let dir = scenario.output_dir(args.out.as_deref());
    let result = scenario.run(Some(&dir)).map_err(cli_error)?;
    let json = serde_json::to_string_pretty(&result.summary).expect("a summary serializes");
    writeln!(out, "{json}")?;
    eprintln!("wrote {}", dir.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_invalid_scenario_exits_with_2() {
        let dir = std::env::temp_dir().join(format!("ava-simulate-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("bad.toml");
        std::fs::write(&file, "robot = \"ur5\"\nunknown_key = 1\n").unwrap();
        let args = Args {
            scenario: file,
            out: Some(dir.clone()),
        };
        let err = run(&args, &mut Vec::new()).unwrap_err();
        assert_eq!(err.exit_code(), 2, "{err}");
        let missing = Args {
            scenario: dir.join("missing.toml"),
            out: None,
        };
        assert_eq!(run(&missing, &mut Vec::new()).unwrap_err().exit_code(), 2);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
