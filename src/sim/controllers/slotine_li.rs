//! Slotine–Li, the uniting controller's local action alone.

use super::interface::{Controller, LyapunovSample, Telemetry};
use crate::controller::{ControlError, ControlOutput};
use crate::desired::Desired;
use crate::error::{DofMismatch, Input, check_vector};
use crate::lyapunov::{POINTWISE_REL_TOL, upstream_report};
use crate::model::RobotModel;
use nalgebra::DMatrix;

/// Slotine–Li: u = M ξ̈_r + C ξ̇_r + g − K_D s with s = ξ̃̇ + Λ ξ̃, ξ̇_r = ξ̇_d − Λ ξ̃,
/// ξ̈_r = ξ̈_d − Λ ξ̃̇.
///
/// This is the uniting controller with both windows held open (E_σ ≡ E_ρ ≡ 1: Λ = K1,
/// K_D = H1, no adaptation, no global controller), i.e. its local controller alone; it is
/// built here by composing the model's passivity torque with the local gains, without the
/// window machinery. Its storage U = ½ sᵀ M s obeys U̇ = −sᵀ K_D s on the nominal model,
/// monitored like the uniting controller's.
pub struct SlotineLi<R: RobotModel> {
    name: String,
    model: R,
    ws: R::Workspace,
    lambda: Vec<f64>,
    damping: Vec<f64>,
    out: ControlOutput,
    mass: DMatrix<f64>,
    ones: Vec<f64>,
}

impl<R: RobotModel> SlotineLi<R> {
    /// Slotine–Li with gains Λ = `lambda` (1/s) and K_D = `damping` (N·m·s/rad), one positive
    /// value per joint.
    ///
    /// # Errors
    /// [`ControlError::DofMismatch`] for lists of another length than the model's joints.
    pub fn new(
        name: impl Into<String>,
        model: R,
        lambda: Vec<f64>,
        damping: Vec<f64>,
    ) -> Result<Self, ControlError> {
        let n = model.dof();
        for (what, l) in [("lambda", &lambda), ("damping", &damping)] {
            if l.len() != n {
                return Err(ControlError::DofMismatch(DofMismatch {
                    what,
                    expected: n,
                    found: l.len(),
                }));
            }
        }
        // The windows held open: E_σ = E_ρ = 1.
        let out = ControlOutput {
            e_sigma: vec![1.0; n],
            e_rho: vec![1.0; n],
            ..ControlOutput::zeros(n)
        };
        Ok(Self {
            name: name.into(),
            ws: model.workspace(),
            mass: DMatrix::zeros(n, n),
            model,
            lambda,
            damping,
            out,
            ones: vec![1.0; n],
        })
    }

    /// The output of the last evaluation (E_σ = E_ρ = 1, no global terms, no adaptation).
    pub fn output(&self) -> &ControlOutput {
        &self.out
    }

    fn compute(&mut self, q: &[f64], v: &[f64], d: &Desired<'_>) -> Result<(), ControlError> {
        let n = self.model.dof();
        check_inputs(n, q, v, d)?;
        let o = &mut self.out;
        for j in 0..n {
            let e = q[j] - d.position[j];
            let de = v[j] - d.velocity[j];
            o.xi_tilde[j] = e;
            o.s[j] = de + self.lambda[j] * e;
            o.v_r[j] = d.velocity[j] - self.lambda[j] * e;
            o.a_r[j] = d.acceleration[j] - self.lambda[j] * de;
            o.feedback[j] = -self.damping[j] * o.s[j];
        }
        self.model
            .passivity_torque(&mut self.ws, q, v, &o.v_r, &o.a_r, &mut o.model_torque)
            .map_err(ControlError::State)?;
        for j in 0..n {
            o.torque[j] = o.model_torque[j] + o.feedback[j];
        }
        Ok(())
    }
}

impl<R: RobotModel> Controller for SlotineLi<R> {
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
        self.compute(q, v, &desired)?;
        torque.copy_from_slice(&self.out.torque);
        Ok(())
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
        self.compute(q, v, &desired)?;
        torque.copy_from_slice(&self.out.torque);
        Ok(())
    }
    fn telemetry(&self) -> Telemetry<'_> {
        Telemetry {
            sigma: None,
            rho: None,
            e_sigma: Some(&self.ones),
            e_rho: Some(&self.ones),
            s: Some(&self.out.s),
        }
    }
    fn lyapunov(&mut self, q: &[f64], _dt: f64) -> Option<LyapunovSample> {
        self.model
            .mass_matrix(&mut self.ws, q, &mut self.mass)
            .ok()?;
        let up = upstream_report(&self.mass, &self.out, &self.damping, POINTWISE_REL_TOL).ok()?;
        Some(LyapunovSample {
            upstream: up,
            downstream_margin: f64::INFINITY,
            downstream_holds: true,
            window_hold: 0.0,
        })
    }
}

/// The state and desired sample every baseline checks at its door: one finite entry per joint,
/// reported like the uniting controller's ([`ControlError::State`] naming the input and joint).
pub(super) fn check_inputs(
    n: usize,
    q: &[f64],
    v: &[f64],
    d: &Desired<'_>,
) -> Result<(), ControlError> {
    check_vector(Input::Position, q, n)?;
    check_vector(Input::Velocity, v, n)?;
    check_vector(Input::DesiredPosition, d.position, n)?;
    check_vector(Input::DesiredVelocity, d.velocity, n)?;
    check_vector(Input::DesiredAcceleration, d.acceleration, n)?;
    Ok(())
}
