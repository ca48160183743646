//! Gains for a first run on a robot the user has not tuned for: the scenario runner's default
//! when a scenario gives none, and `ava bench`'s.

use crate::dynamics::TreeModel;
use crate::error::ParamError;
use crate::global::{GlobalRole, GlobalSpec};
use crate::model::RobotModel;
use crate::params::GainSpec;
use nalgebra::DMatrix;

/// Gains for a first run on an unknown robot, scaled to it: K1 = 10/s, K2 = 20/s, K3 = 5/s,
/// σ̄ = 0.1 rad; H1ᵢ = 20·Mᵢᵢ(0) (damping proportional to the inertia each joint sees at
/// q = 0), H2 = 10/s, H3 = 2/s, ρ̄ = 0.5 rad/s; v_g1 = −1·tanh(2ξ̃/1) (at most 1 rad/s);
/// v_g2 = −bᵢ·tanh(H1ᵢ s/bᵢ) with bᵢ the joint's effort limit, or 10·H1ᵢ without one.
///
/// # Errors
/// [`ParamError`] if the scaled values violate a hypothesis (a joint with no inertia at q = 0
/// gives H1 = 0).
pub fn default_gains(model: &TreeModel) -> Result<(GainSpec, GlobalSpec, GlobalSpec), ParamError> {
    let n = model.dof();
    let mut ws = model.workspace();
    let mut mass = DMatrix::zeros(n, n);
    model.do_mass_matrix(&mut ws, &vec![0.0; n], &mut mass);
    let h1: Vec<f64> = (0..n).map(|i| 20.0 * mass[(i, i)]).collect();
    let bound: Vec<f64> = model
        .joints()
        .iter()
        .zip(&h1)
        .map(|(j, h)| j.limits().effort.unwrap_or(10.0 * h))
        .collect();
    let spec = GainSpec {
        k1: 10.0.into(),
        k2: 20.0.into(),
        k3: 5.0.into(),
        h1: h1.clone().into(),
        h2: 10.0.into(),
        h3: 2.0.into(),
        sigma_bar: 0.1.into(),
        rho_bar: 0.5.into(),
    };
    spec.validate(n)?;
    let g1 = GlobalSpec::Tanh {
        bound: 1.0.into(),
        gain: 2.0.into(),
    };
    let g2 = GlobalSpec::Tanh {
        bound: bound.into(),
        gain: h1.into(),
    };
    g1.build(GlobalRole::Downstream, n)?;
    g2.build(GlobalRole::Upstream, n)?;
    Ok((spec, g1, g2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_gains_use_the_effort_limits() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/reference/ur5_robot.urdf");
        let model = TreeModel::from_urdf_file(path).unwrap();
        let (_, _, g2) = default_gains(&model).unwrap();
        let GlobalSpec::Tanh { bound, .. } = g2 else {
            panic!("tanh expected")
        };
        let effort: Vec<f64> = model
            .joints()
            .iter()
            .map(|j| j.limits().effort.unwrap())
            .collect();
        assert_eq!(bound, effort.into());
    }
}
