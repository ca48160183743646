//! `ava reproduce [--out DIR]`: the paper's two experiments on the UR5 (Section V), each run's
//! folder written under DIR, and the table of the paper's claims checked on them.

use ava_control::sim::reproduce;
use std::path::PathBuf;

/// Arguments of `ava reproduce`.
#[derive(Debug, clap::Args)]
pub struct ReproduceArgs {
    /// Output folder (default: out).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

/// Runs both experiments, writes `experiment1/`, `experiment1_local/`, `experiment2/`,
/// `claims.md` and `claims.json` under the folder, and prints the claims table.
///
/// # Errors
/// A simulation or I/O failure, or a claim that did not hold (after printing the table).
pub fn run(args: &ReproduceArgs) -> Result<(), String> {
    let report = reproduce(Some(&args.out)).map_err(|e| e.to_string())?;
    print!("{}", report.table());
    eprintln!("wrote {}", args.out.display());
    if report.all_held() {
        Ok(())
    } else {
        let failed: Vec<&str> = report
            .claims
            .iter()
            .filter(|c| !c.held)
            .map(|c| c.claim.as_str())
            .collect();
        Err(format!("claims that did not hold: {}", failed.join("; ")))
    }
}
