//! The tree algorithms against Pinocchio 4.1: every `tests/data/reference/*.json` (with the URDF
//! it names beside it) is checked, so a dropped-in pair is covered with no code change.
//!
//! Tolerance: |got − expected| ≤ 1e-9 · max(1, |expected|), entry by entry.

use ava_control::dynamics::{TreeModel, algorithms};
use ava_control::model::RobotModel;
use nalgebra::DMatrix;
use serde_json::Value;
use std::path::{Path, PathBuf};

const TOL: f64 = 1e-9;

fn reference_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/reference")
}

fn vector(v: &Value, key: &str) -> Vec<f64> {
    v[key]
        .as_array()
        .unwrap_or_else(|| panic!("`{key}` is not an array"))
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn matrix(v: &Value, key: &str, n: usize) -> DMatrix<f64> {
    let rows = v[key].as_array().expect("matrix rows");
    assert_eq!(rows.len(), n, "`{key}` rows");
    DMatrix::from_fn(n, n, |i, j| rows[i][j].as_f64().expect("number"))
}

/// Collects every violation instead of stopping at the first, so that a failure report shows
/// the whole picture.
fn compare(errors: &mut Vec<String>, what: &str, got: &[f64], expected: &[f64]) {
    assert_eq!(got.len(), expected.len(), "{what}: length");
    for (k, (g, e)) in got.iter().zip(expected).enumerate() {
        let err = (g - e).abs();
        if err.is_nan() || err > TOL * e.abs().max(1.0) {
            errors.push(format!(
                "{what}[{k}]: got {g:.15e}, expected {e:.15e}, error {err:.3e}"
            ));
        }
    }
}

fn reference_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(reference_dir())
        .expect("tests/data/reference exists")
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    files
}

/// Joint names in order, then M, the Coriolis matrix, g, the RNEA and the fused passivity
/// torque on every sample of every reference file. Pinocchio's `computeCoriolisMatrix` is the
/// Christoffel-consistent C with Ṁ = C + Cᵀ, so matching it checks obligations M.christoffel and
/// M.passivity on the reference robots (its `passivity_residual` records Ṁ − C − Cᵀ ≈ 1e-10
/// by central differences).
#[test]
fn every_reference_file_matches_pinocchio() {
    let files = reference_files();
    assert!(
        !files.is_empty(),
        "no reference JSON in {}",
        reference_dir().display()
    );
    let mut errors = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).expect("readable JSON");
        let data: Value = serde_json::from_str(&text).expect("valid JSON");
        let urdf = data["urdf"].as_str().expect("`urdf` names the model file");
        let model = TreeModel::from_urdf_file(reference_dir().join(urdf))
            .unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let n = data["nv"].as_u64().expect("nv") as usize;
        assert_eq!(model.dof(), n, "{}: degrees of freedom", file.display());
        let expected_names: Vec<&str> = data["joints"]
            .as_array()
            .expect("joints")
            .iter()
            .map(|j| j["name"].as_str().expect("joint name"))
            .collect();
        let names: Vec<&str> = model.joint_names().collect();
        assert_eq!(names, expected_names, "{}: joint order", file.display());

        let mut ws = model.workspace();
        let mut m = DMatrix::zeros(n, n);
        let mut cm = DMatrix::zeros(n, n);
        let mut g = vec![0.0; n];
        let mut tau = vec![0.0; n];
        let mut fused = vec![0.0; n];
        let samples = data["samples"].as_array().expect("samples");
        assert!(!samples.is_empty(), "{}: no samples", file.display());
        for (s, sample) in samples.iter().enumerate() {
            let tag = |what: &str| format!("{} sample {s} {what}", file.display());
            let q = vector(sample, "q");
            let v = vector(sample, "v");
            let a = vector(sample, "a");
            let v_r = vector(sample, "v_r");
            let a_r = vector(sample, "a_r");
            model.mass_matrix(&mut ws, &q, &mut m).unwrap();
            model.coriolis_matrix(&mut ws, &q, &v, &mut cm).unwrap();
            model.gravity(&mut ws, &q, &mut g).unwrap();
            model
                .inverse_dynamics(&mut ws, &q, &v, &a, &mut tau)
                .unwrap();
            model
                .passivity_torque(&mut ws, &q, &v, &v_r, &a_r, &mut fused)
                .unwrap();
            let m_ref = matrix(sample, "mass_matrix", n);
            let c_ref = matrix(sample, "coriolis_matrix", n);
            compare(&mut errors, &tag("M"), m.as_slice(), m_ref.as_slice());
            compare(&mut errors, &tag("C"), cm.as_slice(), c_ref.as_slice());
            compare(&mut errors, &tag("g"), &g, &vector(sample, "gravity"));
            compare(&mut errors, &tag("rnea"), &tau, &vector(sample, "rnea"));
            compare(
                &mut errors,
                &tag("passivity_torque"),
                &fused,
                &vector(sample, "passivity_torque"),
            );
            // The generic kernel directly, as a user of `algorithms` calls it.
            algorithms::rnea(&model, &mut ws, &q, &v, &a, &mut tau);
            compare(
                &mut errors,
                &tag("algorithms::rnea"),
                &tau,
                &vector(sample, "rnea"),
            );
        }
    }
    assert!(
        errors.is_empty(),
        "{} mismatches against Pinocchio:\n{}",
        errors.len(),
        errors[..errors.len().min(40)].join("\n")
    );
}
