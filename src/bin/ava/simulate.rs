//! `ava simulate SCENARIO.toml [--out DIR]`: runs one scenario file and writes its outputs
//! (trajectory.csv, summary.json, SVG figures); prints the summary.

use crate::error::CliError;
use ava_control::app::{Replaced, Scenario, ScenarioError};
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
    /// Output folder (default: the scenario's `output`, else `out/<name>`). A folder of an
    /// earlier run is replaced as a whole; one holding other files is refused without --force.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace the output folder as a whole even if it holds files no ava run wrote.
    #[arg(long)]
    pub force: bool,
}

/// What to say on stderr after the outputs are in place.
pub fn wrote(dir: &std::path::Path, replaced: Replaced) -> String {
    match replaced {
        Replaced::Created => format!("wrote {}", dir.display()),
        Replaced::EarlierRun => format!(
            "wrote {} (replacing the earlier run's outputs there as a whole)",
            dir.display()
        ),
        Replaced::Forced => format!(
            "wrote {} (replacing the folder and everything in it, --force)",
            dir.display()
        ),
    }
}

/// Scenario-file errors are the user's input (exit 2), and so is an output folder the contract
/// refuses (a file, a symbolic link, a foreign folder without --force); a failed run or a write
/// that failed is a computation (exit 1).
pub fn cli_error(e: ScenarioError) -> CliError {
    match e {
        ScenarioError::Output(ref o) if is_refusal(o.kind) => CliError::Input(e.to_string()),
        ScenarioError::Run(_) | ScenarioError::Output(_) => CliError::Computation(e.to_string()),
        ScenarioError::Io { .. } | ScenarioError::Parse(_) | ScenarioError::Invalid { .. } => {
            CliError::Input(e.to_string())
        }
    }
}

/// Whether an output error is the contract refusing the folder the user named (exit 2), not
/// a failed write.
pub fn is_refusal(kind: std::io::ErrorKind) -> bool {
    use std::io::ErrorKind as K;
    matches!(
        kind,
        K::AlreadyExists | K::InvalidInput | K::NotADirectory | K::IsADirectory
    )
}

/// Runs the scenario, writes its folder and prints the summary as JSON.
///
/// # Errors
/// [`CliError::Input`] for an unreadable or invalid scenario file (naming the key),
/// [`CliError::Computation`] if the simulation or writing its outputs failed.
pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), CliError> {
    let scenario = Scenario::load(&args.scenario).map_err(cli_error)?;
    let dir = scenario
        .output_dir(args.out.as_deref())
        .map_err(cli_error)?;
    if let Some(warnings) = scenario_warnings(&scenario) {
        for w in warnings {
            eprintln!("warning: {w}");
        }
    }
    let (result, replaced) = scenario
        .run_with(Some(&dir), args.force)
        .map_err(cli_error)?;
    let json = serde_json::to_string_pretty(&result.summary).expect("a summary serializes");
    writeln!(out, "{json}")?;
    if let Some(r) = replaced {
        eprintln!("{}", wrote(&dir, r));
    }
    Ok(())
}

/// The URDF reader's warnings (ignored `<mimic>` tags) for a scenario's robot file.
fn scenario_warnings(scenario: &Scenario) -> Option<Vec<ava_control::dynamics::UrdfWarning>> {
    let urdf = scenario.robot.urdf.as_ref()?;
    ava_control::dynamics::TreeModel::from_urdf_file_with_warnings(scenario.base_dir.join(urdf))
        .ok()
        .map(|(_, w)| w)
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
            force: false,
        };
        let err = run(&args, &mut Vec::new()).unwrap_err();
        assert_eq!(err.exit_code(), 2, "{err}");
        let missing = Args {
            scenario: dir.join("missing.toml"),
            out: None,
            force: false,
        };
        assert_eq!(run(&missing, &mut Vec::new()).unwrap_err().exit_code(), 2);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
