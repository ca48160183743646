//! Fixtures shared by the unit tests of the verification modules (compiled for tests only).

use crate::global::{Global, GlobalRole, GlobalSpec};
use crate::model::ConstantInertia;
use crate::params::{GainSpec, UnitingGains};
use nalgebra::DMatrix;

/// A two-joint constant inertia with gravity (M = [[2, 0.3], [0.3, 1]], g = (1, −2)), gains
/// with per-joint widths (σ̄ = (0.1, 0.2), ρ̄ = (0.5, 4)), and tanh saturations of bound 1 and
/// slope 2 downstream, bound 20 and slope 5 upstream: the plant and controller of the faults'
/// and the integrator's unit tests.
pub(crate) fn two_joint_parts() -> (ConstantInertia, UnitingGains, Global, Global) {
    let m = DMatrix::from_row_slice(2, 2, &[2.0, 0.3, 0.3, 1.0]);
    let model = ConstantInertia::new(m, vec![1.0, -2.0]).unwrap();
    let gains = GainSpec {
        k1: 10.0.into(),
        k2: 20.0.into(),
        k3: 5.0.into(),
        h1: 30.0.into(),
        h2: 10.0.into(),
        h3: 2.0.into(),
        sigma_bar: [0.1, 0.2].into(),
        rho_bar: [0.5, 4.0].into(),
    }
    .validate(2)
    .unwrap();
    let g = |role, b: f64, k: f64| {
        GlobalSpec::Tanh {
            bound: b.into(),
            gain: k.into(),
        }
        .build(role, 2)
        .unwrap()
    };
    (
        model,
        gains,
        g(GlobalRole::Downstream, 1.0, 2.0),
        g(GlobalRole::Upstream, 20.0, 5.0),
    )
}
