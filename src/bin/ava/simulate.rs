//! `ava simulate SCENARIO.toml [--out DIR]`: runs one scenario file and writes its outputs
//! (trajectory.csv, summary.json, SVG figures); prints the summary.

use ava_control::sim::Scenario;
use std::path::PathBuf;

/// Arguments of `ava simulate`.
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// The scenario file (TOML; format in docs/simulation.md).
    pub scenario: PathBuf,
    /// Output folder (default: the scenario's `output`, else out/<name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs the scenario, writes its folder and prints the summary as JSON.
///
/// # Errors
/// The scenario's error (naming the key for invalid files), or a simulation or I/O failure.
pub fn run(args: &SimulateArgs) -> Result<(), String> {
    let scenario = Scenario::load(&args.scenario).map_err(|e| e.to_string())?;
    let dir = scenario.output_dir(args.out.as_deref());
    let result = scenario.run(Some(&dir)).map_err(|e| e.to_string())?;
    let json = serde_json::to_string_pretty(&result.summary).map_err(|e| e.to_string())?;
    println!("{json}");
    eprintln!("wrote {}", dir.display());
    Ok(())
}
