//! The uniting control law against independent reference values
//! (`tests/data/controller/*.json`, format in `tests/data/README.md`): every file in the folder
//! is checked, so that a file dropped there is checked with no code change.
//!
//! Obligations: `C.law` (the torque (8)–(9) with (6), (7)), `C.reference-acceleration` (the
//! closed form of ξ̈_r, against complex-step values), `W.window` (E_σ, E_ρ), `W.rate` (σ̇, ρ̇),
//! and the errata the files were computed with: `E1.rho-bar-squared` (ρ̄ ≠ 1 and E_ρ away from
//! 0 and 1 in every file), `E3.reference-velocity` and `E4.reference-acceleration` (ξ̇_d, ξ̈_d ≠ 0
//! in every file): the printed (5) or (7) would miss the reference values by far more than 1e-9.

use ava_control::dynamics::TreeModel;
use ava_control::global::{GlobalRole, GlobalSpec};
use ava_control::{ConstantInertia, Desired, GainSpec, RobotModel, UnitingController};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// |got − expected| ≤ TOL · max(1, |expected|), the tolerance the reference files state.
const TOL: f64 = 1e-9;

#[derive(Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
enum RobotSpec {
    ConstantInertia {
        mass_matrix: Vec<Vec<f64>>,
        gravity: Vec<f64>,
    },
    Urdf {
        urdf: String,
    },
}

#[derive(Deserialize)]
struct ControllerSpec {
    #[serde(flatten)]
    gains: GainSpec,
    downstream_global: GlobalSpec,
    upstream_global: GlobalSpec,
}

#[derive(Deserialize)]
struct Expected {
    e_sigma: Vec<f64>,
    e_rho: Vec<f64>,
    s: Vec<f64>,
    v_r: Vec<f64>,
    a_r: Vec<f64>,
    torque: Vec<f64>,
    sigma_dot: Vec<f64>,
    rho_dot: Vec<f64>,
}

#[derive(Deserialize)]
struct Sample {
    q: Vec<f64>,
    v: Vec<f64>,
    q_d: Vec<f64>,
    v_d: Vec<f64>,
    a_d: Vec<f64>,
    sigma: Vec<f64>,
    rho: Vec<f64>,
    expected: Expected,
}

#[derive(Deserialize)]
struct ReferenceFile {
    robot: RobotSpec,
    controller: ControllerSpec,
    samples: Vec<Sample>,
}

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/controller")
}

fn close(what: &str, got: &[f64], expected: &[f64], context: &str) -> Result<(), String> {
    if got.len() != expected.len() {
        return Err(format!(
            "{context}: {what} has {} entries, expected {}",
            got.len(),
            expected.len()
        ));
    }
    for (j, (g, e)) in got.iter().zip(expected).enumerate() {
        // Written so that a NaN fails.
        let within = (g - e).abs() <= TOL * e.abs().max(1.0);
        if !within {
            return Err(format!(
                "{context}: {what}[{j}] = {g:e}, expected {e:e} (diff {:e})",
                g - e
            ));
        }
    }
    Ok(())
}

fn check_samples<R: RobotModel>(
    model: R,
    file: &ReferenceFile,
    name: &str,
) -> Result<usize, String> {
    let n = model.dof();
    let c = &file.controller;
    let gains = c.gains.validate(n).map_err(|e| format!("{name}: {e}"))?;
    let g1 = c
        .downstream_global
        .build(GlobalRole::Downstream, n)
        .map_err(|e| format!("{name}: {e}"))?;
    let g2 = c
        .upstream_global
        .build(GlobalRole::Upstream, n)
        .map_err(|e| format!("{name}: {e}"))?;
    let mut ctrl =
        UnitingController::new(model, &gains, g1, g2).map_err(|e| format!("{name}: {e}"))?;
    for (k, smp) in file.samples.iter().enumerate() {
        let context = format!("{name} sample {k}");
        ctrl.set_state(&smp.sigma, &smp.rho)
            .map_err(|e| format!("{context}: {e}"))?;
        let out = ctrl
            .evaluate(&smp.q, &smp.v, Desired::new(&smp.q_d, &smp.v_d, &smp.a_d))
            .map_err(|e| format!("{context}: {e}"))?;
        let x = &smp.expected;
        close("e_sigma", &out.e_sigma, &x.e_sigma, &context)?;
        close("e_rho", &out.e_rho, &x.e_rho, &context)?;
        close("s", &out.s, &x.s, &context)?;
        close("v_r", &out.v_r, &x.v_r, &context)?;
        close("a_r", &out.a_r, &x.a_r, &context)?;
        close("torque", &out.torque, &x.torque, &context)?;
        close("sigma_dot", &out.sigma_dot, &x.sigma_dot, &context)?;
        close("rho_dot", &out.rho_dot, &x.rho_dot, &context)?;
    }
    Ok(file.samples.len())
}

/// Checks one file; returns the number of samples checked. No file is skipped: a URDF robot is
/// loaded with the tree dynamics (the URDF it names lies beside it).
fn check_file(path: &Path) -> Result<usize, String> {
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    let text = std::fs::read_to_string(path).map_err(|e| format!("{name}: {e}"))?;
    let file: ReferenceFile = serde_json::from_str(&text).map_err(|e| format!("{name}: {e}"))?;
    match &file.robot {
        RobotSpec::ConstantInertia {
            mass_matrix,
            gravity,
        } => {
            let model = ConstantInertia::from_rows(mass_matrix, gravity.clone())
                .map_err(|e| format!("{name}: {e}"))?;
            check_samples(model, &file, &name)
        }
        RobotSpec::Urdf { urdf } => {
            let model = TreeModel::from_urdf_file(path.with_file_name(urdf))
                .map_err(|e| format!("{name}: the URDF {urdf} it names: {e}"))?;
            check_samples(model, &file, &name)
        }
    }
}

/// Every reference file: `C.law` (the torque), `C.reference-acceleration` (ξ̈_r), `W.rate`
/// (σ̇, ρ̇), and the errata the files were computed with, `E1.rho-bar-squared`,
/// `E3.reference-velocity`, `E4.reference-acceleration` (see the top of this file).
#[test]
fn every_reference_file_matches() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(data_dir())
        .expect("tests/data/controller exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    assert!(
        !files.is_empty(),
        "no reference files in tests/data/controller"
    );
    let mut failures = Vec::new();
    let mut checked = 0;
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        match check_file(path) {
            Ok(0) => failures.push(format!("{name} has no samples")),
            Ok(samples) => {
                checked += samples;
                println!("{name}: {samples} samples match");
            }
            Err(e) => failures.push(e),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(checked > 0, "no sample was checked");
}
