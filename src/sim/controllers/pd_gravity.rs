//! PD with gravity compensation, optionally with the stiffness torque saturated per joint.

use super::interface::Controller;
use super::slotine_li::check_inputs;
use crate::controller::ControlError;
use crate::desired::Desired;
use crate::error::{DofMismatch, Input, check_length};
use crate::model::RobotModel;

/// PD with gravity compensation, u = g(q) + sat(−K_P ξ̃) − K_D ξ̃̇, with the stiffness torque
/// optionally saturated per joint, sat_i(x) = clamp(x, ±τ_s,i): the baseline of the paper's
/// second experiment (kinesthetic teaching on TORO). Without saturation it is the classical
/// PD + gravity law. g is the controller's model's (an unmodeled payload is not compensated).
pub struct PdGravity<R: RobotModel> {
    name: String,
    model: R,
    ws: R::Workspace,
    kp: Vec<f64>,
    kd: Vec<f64>,
    stiffness_limit: Option<Vec<f64>>,
    gravity: Vec<f64>,
}

impl<R: RobotModel> PdGravity<R> {
    /// PD + gravity with stiffness `kp` (N·m/rad), damping `kd` (N·m·s/rad) and, if given, the
    /// stiffness torque bound τ_s (N·m), one value per joint.
    ///
    /// # Errors
    /// [`ControlError::DofMismatch`] for lists of another length than the model's joints.
    pub fn new(
        name: impl Into<String>,
        model: R,
        kp: Vec<f64>,
        kd: Vec<f64>,
        stiffness_limit: Option<Vec<f64>>,
    ) -> Result<Self, ControlError> {
        let n = model.dof();
        let lists = [
            ("kp", Some(&kp)),
            ("kd", Some(&kd)),
            ("stiffness_limit", stiffness_limit.as_ref()),
        ];
        for (what, l) in lists {
            if let Some(l) = l
                && l.len() != n
            {
                return Err(ControlError::DofMismatch(DofMismatch {
                    what,
                    expected: n,
                    found: l.len(),
                }));
            }
        }
        Ok(Self {
            name: name.into(),
            ws: model.workspace(),
            gravity: vec![0.0; n],
            model,
            kp,
            kd,
            stiffness_limit,
        })
    }

    fn compute(
        &mut self,
        q: &[f64],
        v: &[f64],
        d: &Desired<'_>,
        torque: &mut [f64],
    ) -> Result<(), ControlError> {
        let n = self.gravity.len();
        check_inputs(n, q, v, d)?;
        check_length(Input::Torque, torque.len(), n)?;
        self.model
            .gravity(&mut self.ws, q, &mut self.gravity)
            .map_err(ControlError::State)?;
        for j in 0..n {
            let mut stiffness = -self.kp[j] * (q[j] - d.position[j]);
            if let Some(l) = &self.stiffness_limit {
                // max/min, not clamp: no panic for a limit a caller got wrong.
                stiffness = stiffness.max(-l[j]).min(l[j]);
            }
            torque[j] = self.gravity[j] + stiffness - self.kd[j] * (v[j] - d.velocity[j]);
        }
        if let Some(joint) = torque.iter().position(|x| !x.is_finite()) {
            return Err(ControlError::NonFiniteOutput {
                quantity: Input::Torque,
                joint,
            });
        }
        Ok(())
    }
}

impl<R: RobotModel> Controller for PdGravity<R> {
    fn name(&self) -> &str {
        &self.name
    }
    fn dof(&self) -> usize {
        self.model.dof()
    }
    fn evaluate(
        &mut self,
        _t: f64,
        q: &[f64],
        v: &[f64],
        desired: Desired<'_>,
        torque: &mut [f64],
        _state_rate: &mut [f64],
    ) -> Result<(), ControlError> {
        self.compute(q, v, &desired, torque)
    }
    fn step(
        &mut self,
        _t: f64,
        q: &[f64],
        v: &[f64],
        desired: Desired<'_>,
        _dt: f64,
        torque: &mut [f64],
    ) -> Result<(), ControlError> {
        self.compute(q, v, &desired, torque)
    }
}
