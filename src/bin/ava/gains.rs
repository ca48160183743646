//! `ava gains --urdf PATH [--bandwidth HZ] [--torque-limit ...] [--out FILE]`: the inertia and
//! gravity bounds of a robot over its workspace, the gain design from them, and the
//! `[controller]` table of a scenario file.

use crate::error::CliError;
use ava_control::app::gains::{controller_toml, report};
use ava_control::app::shipped_robot;
use ava_control::design::{DesignError, DesignTargets, SearchOptions, design_gains};
use ava_control::dynamics::TreeModel;
use std::io::Write;
use std::path::PathBuf;

/// The long help of `ava gains`.
pub const LONG_ABOUT: &str = "Searches the workspace of a robot (the box of its URDF joint \
limits; continuous joints over a full turn) for the range of every M_ii(q), the extreme \
eigenvalues lambda_m, lambda_M of M(q), the largest condition number and the largest gravity \
torque, each with where it is attained (a seeded Latin-hypercube sample refined by compass \
searches: estimates, not certificates). From them, the torque limits and a target bandwidth it \
designs the gains of Theorem 2 (every joint's upstream rate H1_i/M_ii(q) at least 2 pi f over \
the workspace, v_g2 bounded by half the torque left after gravity, K1 and the window widths \
from the bandwidth and the joint ranges; docs/guide.md, \"Choosing gains\"), prints the bounds, \
the rules' numbers per joint, the gains and the derived figures (upstream rate floor, fastest \
upstream rate per control period, the c of (18), the guaranteed horizons of \
proofs/verification.md), then the [controller] table of a scenario file, which --out writes to \
a file that a scenario can include as it is.\n\nExit codes: 0 success; 2 the URDF is unreadable \
or invalid, an option is out of range, or the robot admits no design (a prismatic joint \
without limits that M depends on, gravity beyond a torque limit; the message names the joint).";

/// Arguments of `ava gains`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The robot's URDF file.
    #[arg(
        long,
        value_name = "PATH",
        required_unless_present = "robot",
        conflicts_with = "robot"
    )]
    pub urdf: Option<PathBuf>,
    /// A shipped robot instead of a URDF: ur5, panda, double_pendulum.
    #[arg(long, value_name = "NAME")]
    pub robot: Option<String>,
    /// Target bandwidth f (Hz): every joint's upstream rate is at least 2 pi f.
    #[arg(long, default_value_t = 3.0, value_name = "HZ")]
    pub bandwidth: f64,
    /// Torque limits (N m or N): one number for every joint or a comma-separated list, one per
    /// joint. Default: the URDF effort limits (a joint without one is unlimited).
    #[arg(long, value_delimiter = ',', num_args = 1.., value_name = "TAU")]
    pub torque_limit: Option<Vec<f64>>,
    /// The rate of the control loop (Hz) the gains are for.
    #[arg(long, default_value_t = 1000.0, value_name = "HZ")]
    pub rate: f64,
    /// Latin-hypercube samples of the workspace.
    #[arg(long, default_value_t = SearchOptions::default().samples, value_name = "N")]
    pub samples: usize,
    /// Seed of the sample.
    #[arg(long, default_value_t = SearchOptions::default().seed)]
    pub seed: u64,
    /// Write the `[controller]` table (with the design's figures as comments) to this file.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Print the whole design (bounds, rules, gains, figures) as one JSON object instead.
    #[arg(long)]
    pub json: bool,
}

/// An invalid option (exit 2) names its flag.
fn design_error(e: DesignError) -> CliError {
    match e {
        DesignError::Option {
            option,
            value,
            condition,
        } => CliError::Argument {
            flag: match option {
                "bandwidth" => "--bandwidth",
                "control_rate" => "--rate",
                "samples" => "--samples",
                _ => "an option",
            },
            value,
            condition,
        },
        other => CliError::Input(other.to_string()),
    }
}

/// Runs `ava gains`.
///
/// # Errors
/// [`CliError::Input`] for an unreadable or invalid URDF, a robot without a design or bad
/// torque limits (naming the joint); [`CliError::Argument`] for an option out of range;
/// [`CliError::Output`] if `--out` cannot be written.
pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), CliError> {
    let model = match (&args.urdf, &args.robot) {
        (Some(path), _) => TreeModel::from_urdf_file(path)
            .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?,
        (None, Some(name)) => shipped_robot(name).map_err(|e| CliError::Input(e.to_string()))?,
        (None, None) => return Err(CliError::Input("give --urdf PATH or --robot NAME".into())),
    };
    let torque_limit = match args.torque_limit.as_deref() {
        None => None,
        Some([one]) => Some(vec![*one; model.dof()]),
        Some(list) => Some(list.to_vec()),
    };
    let targets = DesignTargets {
        bandwidth: args.bandwidth,
        torque_limit,
        control_rate: args.rate,
        search: SearchOptions {
            samples: args.samples,
            seed: args.seed,
            ..SearchOptions::default()
        },
    };
    let design = design_gains(&model, &targets).map_err(design_error)?;
    let table = controller_toml(&design);
    if args.json {
        let json = serde_json::to_string_pretty(&design).expect("a design serializes");
        writeln!(out, "{json}")?;
    } else {
        write!(out, "{}", report(&design))?;
        writeln!(out, "\n{table}")?;
    }
    if let Some(path) = &args.out {
        std::fs::write(path, &table).map_err(CliError::Output)?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}
