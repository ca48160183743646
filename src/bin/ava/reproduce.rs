//! `ava reproduce [--out DIR]`: the paper's two experiments on the UR5 (Section V), each run's
//! folder written under DIR, and the table of the paper's claims checked on them.

use crate::error::CliError;
use ava_control::app::{ReproduceError, reproduce_with};
use std::io::Write;
use std::path::PathBuf;

/// The long help of `ava reproduce`.
pub const LONG_ABOUT: &str = "Re-runs the paper's two experiments in simulation on the UR5 arm \
(its URDF effort limits as torque limits, the controller at 1 kHz): experiment 1, a step of the \
desired position on four of six joints, with AVA and with the local controller alone; experiment \
2, an unmodeled payload in the hand under a saturated PD, then AVA with sigma_bar and rho_bar \
lowered tenfold. Writes experiment1/, experiment1_local/ and experiment2/ (trajectory.csv, \
summary.json, SVG figures) and claims.md, claims.json under DIR, and prints the table of the \
paper's claims, each held or not with the measured figure (docs/claims.md explains it).\n\nExit \
codes: 0 every claim held; 1 a claim did not hold (after the table) or a run failed.";

/// Arguments of `ava reproduce`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output folder. Its experiment folders are replaced as a whole (a folder holding files
    /// no ava run wrote only with --force); claims.md and claims.json are replaced.
    #[arg(long, default_value = "out", value_name = "DIR")]
    pub out: PathBuf,
    /// Replace the experiment folders even if they hold files no ava run wrote.
    #[arg(long)]
    pub force: bool,
}

/// Runs both experiments, writes their folders and the claims under `--out`, and prints the
/// claims table.
///
/// # Errors
/// [`CliError::Computation`] if a run or writing failed, or a claim did not hold (after the
/// table is printed).
pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), CliError> {
    let report = reproduce_with(Some(&args.out), args.force).map_err(|e| match &e {
        ReproduceError::Output(o) if crate::simulate::is_refusal(o.kind) => {
            CliError::Input(e.to_string())
        }
        _ => CliError::Computation(e.to_string()),
    })?;
    write!(out, "{}", report.table())?;
    eprintln!("wrote {}", args.out.display());
    if report.all_held() {
        return Ok(());
    }
    let failed: Vec<&str> = report
        .claims
        .iter()
        .filter(|c| !c.held)
        .map(|c| c.claim.as_str())
        .collect();
    Err(CliError::Computation(format!(
        "claims that did not hold: {}",
        failed.join("; ")
    )))
}
