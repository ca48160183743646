//! `ava bench`: what the uniting controller costs on a robot of one's own.

use crate::error::CliError;
use ava_control::app::cost::{CostOptions, CostReport, measure};
use ava_control::dynamics::TreeModel;
use std::io::Write;
use std::path::PathBuf;

/// The long help of `ava bench`.
pub const LONG_ABOUT: &str = "Times, on seeded random states of the robot described by a URDF, \
the fused passivity torque M(q)a_r + C(q,v)v_r + g(q) of the control law (8), RNEA, CRBA (the \
mass matrix), ABA (forward dynamics) and one full step of the uniting controller with fixed \
gains (a step performs the same operations whatever their values), and prints the median nanoseconds per call, \
and the law's own cost per joint: the step minus the fused torque, divided by the degrees of \
freedom (the two timed in alternated batches, the median over the pairs).\n\nMeasure on a quiet machine; compare \
figures taken in the same minute on the same machine, as ratios. Mesh files named in the URDF \
are not opened.";

/// Arguments of `ava bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The robot's URDF file (fixed base; revolute, continuous, prismatic and fixed joints).
    #[arg(long, value_name = "PATH")]
    pub urdf: PathBuf,
    /// Print one JSON object with the keys dof, passivity_torque_ns, rnea_ns, crba_ns, aba_ns,
    /// control_step_ns, law_ns_per_joint instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Calls per batch (the median is taken over 41 batches).
    #[arg(long, default_value_t = 2000, value_name = "N")]
    pub calls: usize,
    /// Seed of the random states.
    #[arg(long, default_value_t = 0x5EED)]
    pub seed: u64,
}

/// Runs `ava bench`.
///
/// # Errors
/// [`CliError::Input`] if the URDF cannot be read or is not a supported robot,
/// [`CliError::Argument`] for `--calls 0`, [`CliError::Computation`] if a control step failed.
pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), CliError> {
    if args.calls == 0 {
        return Err(CliError::Argument {
            flag: "--calls",
            value: 0.0,
            condition: "calls > 0",
        });
    }
    let model = TreeModel::from_urdf_file(&args.urdf)
        .map_err(|e| CliError::Input(format!("{}: {e}", args.urdf.display())))?;
    let options = CostOptions {
        calls: args.calls,
        seed: args.seed,
        ..CostOptions::default()
    };
    let report = measure(&model, &options).map_err(|e| CliError::Computation(e.to_string()))?;
    if args.json {
        writeln!(
            out,
            "{}",
            serde_json::to_string(&report).expect("a report serializes")
        )?;
    } else {
        write_table(out, &model, &report)?;
    }
    Ok(())
}

fn write_table(out: &mut dyn Write, model: &TreeModel, r: &CostReport) -> Result<(), CliError> {
    writeln!(
        out,
        "{} ({} degrees of freedom), median ns per call",
        model.name(),
        r.dof
    )?;
    for (what, ns) in [
        (
            "passivity torque M a_r + C v_r + g (fused)",
            r.passivity_torque_ns,
        ),
        ("RNEA", r.rnea_ns),
        ("CRBA (mass matrix)", r.crba_ns),
        ("ABA (forward dynamics)", r.aba_ns),
        ("uniting controller, one step", r.control_step_ns),
    ] {
        writeln!(out, "  {what:<44} {ns:>9.0}")?;
    }
    writeln!(
        out,
        "  {:<44} {:>9.1}",
        "the law per joint (step - fused torque) / dof", r.law_ns_per_joint
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ur5() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/reference/ur5_robot.urdf")
    }

    #[test]
    fn json_has_the_documented_keys() {
        let args = Args {
            urdf: ur5(),
            json: true,
            calls: 5,
            seed: 1,
        };
        let mut buf = Vec::new();
        run(&args, &mut buf).unwrap();
        let v: serde_json::Value = serde_json::from_slice(&buf).unwrap();
        assert_eq!(v["dof"], 6);
        for key in [
            "passivity_torque_ns",
            "rnea_ns",
            "crba_ns",
            "aba_ns",
            "control_step_ns",
        ] {
            assert!(v[key].as_f64().is_some_and(|x| x > 0.0), "{key}: {v}");
        }
        // A difference of medians: finite, of either sign under noise.
        assert!(
            v["law_ns_per_joint"].as_f64().is_some_and(f64::is_finite),
            "{v}"
        );
    }

    #[test]
    fn a_missing_urdf_is_an_input_error() {
        let args = Args {
            urdf: PathBuf::from("/nonexistent.urdf"),
            json: false,
            calls: 5,
            seed: 1,
        };
        let err = run(&args, &mut Vec::new()).unwrap_err();
        assert_eq!(err.exit_code(), 2);
        assert!(err.to_string().contains("/nonexistent.urdf"), "{err}");
    }
}
