//! Shared test support: seeded proptest configuration, a fixed gain spec, a controller
//! builder, and forward dynamics by the matrices (the closed loop itself is
//! `ava_control::verification::ClosedLoop`). The random gains, global controllers, inertia matrices and
//! trajectories are the public strategies of `ava_control::verification::strategies`, re-exported here.
#![allow(dead_code)]

use ava_control::global::{GlobalRole, GlobalSpec};
// Each test binary uses some of them.
#[allow(unused_imports)]
pub use ava_control::verification::strategies::{
    constant_inertia, gain_spec, global_spec, log_uniform, sinusoid, spd_matrix,
};
use ava_control::{GainSpec, Global, RobotModel, UnitingController, UnitingGains};
use nalgebra::DMatrix;
use proptest::test_runner::{Config, RngSeed};

/// A fixed-seed configuration with `cases` cases, or `PROPTEST_CASES` if set (longer campaigns
/// are opt-in: `PROPTEST_CASES=10000 cargo test --release`).
pub fn config(cases: u32, seed: u64) -> Config {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(cases);
    Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    }
}

/// A fixed spec satisfying Theorem 2's inequalities, the same value at every joint.
pub fn example_spec() -> GainSpec {
    GainSpec {
        k1: 10.0.into(),
        k2: 20.0.into(),
        k3: 5.0.into(),
        h1: 30.0.into(),
        h2: 10.0.into(),
        h3: 2.0.into(),
        sigma_bar: 0.1.into(),
        rho_bar: 0.5.into(),
    }
}

/// Builds the controller of a spec on `model`.
pub fn controller<R: RobotModel>(
    model: R,
    gains: &UnitingGains,
    g1: &GlobalSpec,
    g2: &GlobalSpec,
) -> UnitingController<R, Global, Global> {
    let n = model.dof();
    let g1 = g1.build(GlobalRole::Downstream, n).unwrap();
    let g2 = g2.build(GlobalRole::Upstream, n).unwrap();
    UnitingController::new(model, gains, g1, g2).unwrap()
}

/// Forward dynamics by the matrices: v̇ = M⁻¹(u − C v − g).
pub fn forward_dynamics<R: RobotModel>(
    model: &R,
    ws: &mut R::Workspace,
    q: &[f64],
    v: &[f64],
    u: &[f64],
) -> Vec<f64> {
    let n = model.dof();
    let mut m = DMatrix::zeros(n, n);
    let mut c = DMatrix::zeros(n, n);
    let mut g = vec![0.0; n];
    model.mass_matrix(ws, q, &mut m).unwrap();
    model.coriolis_matrix(ws, q, v, &mut c).unwrap();
    model.gravity(ws, q, &mut g).unwrap();
    let vv = nalgebra::DVector::from_column_slice(v);
    let rhs = nalgebra::DVector::from_column_slice(u)
        - &c * vv
        - nalgebra::DVector::from_column_slice(&g);
    m.cholesky()
        .expect("M is SPD")
        .solve(&rhs)
        .as_slice()
        .to_vec()
}
