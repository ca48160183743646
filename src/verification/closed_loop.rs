//! The continuous closed loop robot + uniting controller, state y = [ξ, ξ̇, σ, ρ, ∫|s|], as an
//! ODE for Dormand–Prince: the setting of Theorem 2 (the plant is the controller's model, the
//! controller's σ and ρ follow (10d) and (10b) exactly). The last n states integrate |s_i|,
//! the input of Lemma 1's bounds, to the solver's accuracy.

use crate::cascade::{Downstream, DownstreamState};
use crate::controller::{ControlError, ControlOutput, UnitingController};
use crate::desired::Desired;
use crate::desired::Trajectory;
use crate::global::GlobalController;
use crate::model::RobotModel;
use differential_equations::ode::ODE;
use nalgebra::{DMatrix, DVectorViewMut};
use std::cell::RefCell;

/// The scratch of one evaluation: M, C, g and the desired trajectory's sample.
struct Scratch<W> {
    workspace: W,
    mass: DMatrix<f64>,
    coriolis: DMatrix<f64>,
    gravity: Vec<f64>,
    desired: [Vec<f64>; 3],
    /// σ, ρ clamped at 0.
    window_state: Vec<f64>,
}

/// The closed loop of Theorem 2 on `R`.
pub struct ClosedLoop<R: RobotModel, G1, G2> {
    controller: RefCell<UnitingController<R, G1, G2>>,
    scratch: RefCell<Scratch<R::Workspace>>,
    trajectory: Trajectory,
}

impl<R: RobotModel, G1: GlobalController, G2: GlobalController> ClosedLoop<R, G1, G2> {
    /// The loop of `controller` on its own model, along `trajectory` (which must have the
    /// controller's degrees of freedom).
    pub fn new(controller: UnitingController<R, G1, G2>, trajectory: Trajectory) -> Self {
        let n = controller.dof();
        let scratch = Scratch {
            workspace: controller.model().workspace(),
            mass: DMatrix::zeros(n, n),
            coriolis: DMatrix::zeros(n, n),
            gravity: vec![0.0; n],
            desired: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            window_state: vec![0.0; 2 * n],
        };
        Self {
            controller: RefCell::new(controller),
            scratch: RefCell::new(scratch),
            trajectory,
        }
    }

    /// Degrees of freedom.
    pub fn dof(&self) -> usize {
        self.controller.borrow().dof()
    }

    /// The controller (its σ, ρ are those of the last evaluation).
    pub fn controller(&self) -> std::cell::Ref<'_, UnitingController<R, G1, G2>> {
        self.controller.borrow()
    }

    /// The desired trajectory.
    pub fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }

    /// The controller's output at (t, y), σ and ρ clamped at 0 against the integrator's
    /// rounding (both are ≥ 0 along the exact flow); `None` if the controller refuses the
    /// state (a non-finite entry).
    pub fn evaluate(&self, t: f64, y: &[f64]) -> Option<ControlOutput> {
        self.try_evaluate(t, y).ok()
    }

    /// As [`ClosedLoop::evaluate`], with the controller's reason for a refusal.
    ///
    /// # Errors
    /// The [`ControlError`] of the controller's `set_state` or `evaluate`.
    pub fn try_evaluate(&self, t: f64, y: &[f64]) -> Result<ControlOutput, ControlError> {
        self.with_output(t, y, |out| out.clone())
    }

    /// Runs `f` on the controller's output at (t, y) without copying it (see
    /// [`ClosedLoop::evaluate`]).
    fn with_output<T>(
        &self,
        t: f64,
        y: &[f64],
        f: impl FnOnce(&ControlOutput) -> T,
    ) -> Result<T, ControlError> {
        let n = self.dof();
        let mut scratch = self.scratch.borrow_mut();
        let Scratch {
            desired: [qd, vd, ad],
            window_state,
            ..
        } = &mut *scratch;
        self.trajectory.sample(t, qd, vd, ad);
        for (w, x) in window_state.iter_mut().zip(&y[2 * n..4 * n]) {
            *w = x.max(0.0);
        }
        let mut c = self.controller.borrow_mut();
        c.set_state(&window_state[..n], &window_state[n..])?;
        c.evaluate(&y[..n], &y[n..2 * n], Desired::new(qd, vd, ad))
            .map(f)
    }

    /// M(ξ) at the position of y.
    pub fn mass(&self, y: &[f64], out: &mut DMatrix<f64>) {
        let c = self.controller.borrow();
        let mut scratch = self.scratch.borrow_mut();
        c.model()
            .do_mass_matrix(&mut scratch.workspace, &y[..c.dof()], out);
    }
}

impl<R: RobotModel, G1: GlobalController, G2: GlobalController> ODE<f64, Vec<f64>>
    for ClosedLoop<R, G1, G2>
{
    fn diff(&self, t: f64, y: &Vec<f64>, dydt: &mut Vec<f64>) {
        let n = self.dof();
        // u into ξ̈'s slot for now, σ̇ and ρ̇ into theirs.
        let copied = self.with_output(t, y, |out| {
            dydt[n..2 * n].copy_from_slice(&out.torque);
            dydt[2 * n..3 * n].copy_from_slice(&out.sigma_dot);
            dydt[3 * n..4 * n].copy_from_slice(&out.rho_dot);
            for (d, s) in dydt[4 * n..].iter_mut().zip(&out.s) {
                *d = s.abs();
            }
        });
        if copied.is_err() {
            // A refused state is non-finite: propagate NaN so that the caller sees it.
            dydt.iter_mut().for_each(|d| *d = f64::NAN);
            return;
        }
        let c = self.controller.borrow();
        let mut guard = self.scratch.borrow_mut();
        let s = &mut *guard;
        let (q, v) = (&y[..n], &y[n..2 * n]);
        let model = c.model();
        model.do_mass_matrix(&mut s.workspace, q, &mut s.mass);
        model.do_coriolis_matrix(&mut s.workspace, q, v, &mut s.coriolis);
        model.do_gravity(&mut s.workspace, q, &mut s.gravity);
        // ξ̈ = M⁻¹(u − C ξ̇ − g), the robot (4), by nalgebra's Cholesky (M is SPD), factored
        // in the scratch matrix itself (taken and given back: no allocation).
        for i in 0..n {
            let cv: f64 = (0..n).map(|j| s.coriolis[(i, j)] * v[j]).sum();
            dydt[n + i] -= s.gravity[i] + cv;
        }
        match std::mem::take(&mut s.mass).cholesky() {
            Some(llt) => {
                llt.solve_mut(&mut DVectorViewMut::from_slice(&mut dydt[n..2 * n], n));
                s.mass = llt.unpack();
            }
            None => {
                // M is not positive definite: no acceleration to report (a refused state).
                s.mass = DMatrix::zeros(n, n);
                dydt[n..2 * n].iter_mut().for_each(|d| *d = f64::NAN);
            }
        }
        dydt[..n].copy_from_slice(v);
    }
}

/// The downstream (12b) with s ≡ 0 (Lemma 2), state y = [ξ̃, σ], as an ODE: what
/// [`super::check_unforced_downstream`] integrates. σ is clamped at 0 against the integrator's
/// rounding; a state the cascade refuses (non-finite) gives NaN rates.
pub struct UnforcedDownstream<'a, G1> {
    down: &'a Downstream<G1>,
    scratch: RefCell<(DownstreamState, DownstreamState)>,
}

impl<'a, G1: GlobalController> UnforcedDownstream<'a, G1> {
    /// The unforced vector field of `down`.
    pub fn new(down: &'a Downstream<G1>) -> Self {
        let n = down.dof();
        Self {
            down,
            scratch: RefCell::new((DownstreamState::zeros(n), DownstreamState::zeros(n))),
        }
    }
}

impl<G1: GlobalController> ODE<f64, Vec<f64>> for UnforcedDownstream<'_, G1> {
    fn diff(&self, _t: f64, y: &Vec<f64>, dydt: &mut Vec<f64>) {
        let n = self.down.dof();
        let mut guard = self.scratch.borrow_mut();
        let (state, out) = &mut *guard;
        state.xi_tilde.copy_from_slice(&y[..n]);
        for (s, v) in state.sigma.iter_mut().zip(&y[n..]) {
            *s = v.max(0.0);
        }
        if self.down.unforced_derivative(state, out).is_err() {
            dydt.iter_mut().for_each(|d| *d = f64::NAN);
            return;
        }
        dydt[..n].copy_from_slice(&out.xi_tilde);
        dydt[n..].copy_from_slice(&out.sigma);
    }
}
