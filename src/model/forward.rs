//! Forward dynamics: what a model needs for a simulation to run it as a plant.

use super::robot_model::RobotModel;

/// A model whose forward dynamics can be simulated: the acceleration `a` with
/// M(q) a + C(q, v) v + g(q) = τ.
pub trait ForwardDynamics: RobotModel {
    /// Kernel: writes the acceleration into `a`; inputs of length [`RobotModel::dof`], finite.
    ///
    /// # Panics
    /// May panic on wrongly sized slices or a workspace made for another model.
    fn do_forward_dynamics(
        &self,
        ws: &mut Self::Workspace,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        a: &mut [f64],
    );
}
