//! The continuous closed loop robot + uniting controller, state y = [ξ, ξ̇, σ, ρ, ∫|s|] or
//! [ξ, ξ̇, σ, ρ, ∫|s|, D], as an ODE for Dormand–Prince: the setting of Theorem 2 (the plant is
//! the controller's model, the controller's σ and ρ follow (10d) and (10b) exactly). The n
//! states after ρ integrate |s_i|, the input of Lemma 1's bounds, and the last one, when the
//! state has room for it, the dissipation D(t) = ∫₀ᵗ sᵀE_ρH1 s of (17), both to the solver's
//! accuracy.
//!
//! The loop may run another law than the claimed controller ([`ClosedLoop::with_law`]): a
//! wrong controller of the catalogue of `super::faults`, whose torque and window rates drive the
//! plant, while s, E_ρ and U are still the claimed law's, evaluated on the integrated state. That
//! is what the checks judge: a plant-level claim about the claimed quantities, which a wrong
//! loop can fail.

use super::memo::same_bits;
use crate::cascade::{Downstream, DownstreamState};
use crate::controller::{ControlError, ControlOutput, UnitingController};
use crate::desired::Desired;
use crate::desired::Trajectory;
use crate::global::GlobalController;
use crate::model::RobotModel;
use differential_equations::ode::ODE;
use nalgebra::{Cholesky, DMatrix, DVectorViewMut, Dyn};
use std::cell::RefCell;

/// The scratch of one evaluation: M, C, g and the desired trajectory's sample.
struct Scratch<W> {
    workspace: W,
    mass: DMatrix<f64>,
    /// The Cholesky factor of the last M factored, and that M: a model whose M is constant (or
    /// did not move) is factored once, with the same factor, hence the same bits.
    factor: Option<Cholesky<f64, Dyn>>,
    factored: DMatrix<f64>,
    coriolis: DMatrix<f64>,
    gravity: Vec<f64>,
    desired: [Vec<f64>; 3],
    /// σ, ρ clamped at 0.
    window_state: Vec<f64>,
}

impl<W> Scratch<W> {
    /// The Cholesky factor of `self.mass`: the cached one when M is the last factored M bit for
    /// bit, else a new one, factored in the old factor's storage (no allocation); `None` if M
    /// is not positive definite.
    fn factor_of_mass(&mut self) -> Option<&Cholesky<f64, Dyn>> {
        if self.factor.is_none() || !same_bits(&self.mass, &self.factored) {
            let mut storage = match self.factor.take() {
                Some(old) => old.unpack(),
                None => self.mass.clone(),
            };
            storage.copy_from(&self.mass);
            self.factored.copy_from(&self.mass);
            self.factor = storage.cholesky();
        }
        self.factor.as_ref()
    }
}

/// The controller a closed loop runs, evaluated on the integrated state: the claimed
/// [`UnitingController`], or a wrong law of the catalogue (`super::faults`).
pub trait Law {
    /// Degrees of freedom.
    fn dof(&self) -> usize;

    /// The law's output at (q, v) with the window state (σ, ρ) ≥ 0 and the desired sample: its
    /// `torque` drives the plant, its `sigma_dot`, `rho_dot` the window states; `s`, `e_rho`
    /// and `feedback` are what the law itself computes (the pointwise (17) is checked on them).
    ///
    /// # Errors
    /// The law's [`ControlError`] (a refused state).
    fn output(
        &mut self,
        q: &[f64],
        v: &[f64],
        sigma: &[f64],
        rho: &[f64],
        desired: Desired<'_>,
    ) -> Result<&ControlOutput, ControlError>;
}

impl<R: RobotModel, G1: GlobalController, G2: GlobalController> Law
    for UnitingController<R, G1, G2>
{
    fn dof(&self) -> usize {
        UnitingController::dof(self)
    }

    fn output(
        &mut self,
        q: &[f64],
        v: &[f64],
        sigma: &[f64],
        rho: &[f64],
        desired: Desired<'_>,
    ) -> Result<&ControlOutput, ControlError> {
        self.evaluate_at(sigma, rho, q, v, desired)
    }
}

/// The closed loop of Theorem 2 on `R`.
pub struct ClosedLoop<R: RobotModel, G1, G2> {
    /// The claimed controller on the plant's own model: the plant, and the observer of the
    /// claimed quantities.
    controller: RefCell<UnitingController<R, G1, G2>>,
    /// The law that drives the plant, when it is not the claimed controller.
    law: Option<RefCell<Box<dyn Law>>>,
    /// The claimed H1, for the dissipation sᵀE_ρH1 s.
    damping: Vec<f64>,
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
            factor: None,
            factored: DMatrix::zeros(n, n),
            coriolis: DMatrix::zeros(n, n),
            gravity: vec![0.0; n],
            desired: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            window_state: vec![0.0; 2 * n],
        };
        Self {
            damping: controller.upstream().damping().to_vec(),
            controller: RefCell::new(controller),
            law: None,
            scratch: RefCell::new(scratch),
            trajectory,
        }
    }

    /// The loop of `law` on the model of `claimed` (the plant), along `trajectory`: `law`'s
    /// torque and window rates drive the plant; [`ClosedLoop::evaluate`] reports the claimed
    /// controller's output on the integrated state, [`ClosedLoop::law_output`] the law's.
    /// `law` must have the controller's degrees of freedom.
    pub fn with_law(
        claimed: UnitingController<R, G1, G2>,
        law: Box<dyn Law>,
        trajectory: Trajectory,
    ) -> Self {
        let mut closed = Self::new(claimed, trajectory);
        closed.law = Some(RefCell::new(law));
        closed
    }

    /// Whether the plant is driven by another law than the claimed controller.
    pub fn has_law(&self) -> bool {
        self.law.is_some()
    }

    /// Degrees of freedom.
    pub fn dof(&self) -> usize {
        self.controller.borrow().dof()
    }

    /// The claimed controller: its output is the last evaluation's; its own σ, ρ are the ones
    /// it was built with (each evaluation is at the integrated state's σ, ρ,
    /// [`UnitingController::evaluate_at`]).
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

    /// As [`ClosedLoop::try_evaluate`], into `out` (its buffers reused: no allocation when it
    /// has the loop's degrees of freedom).
    ///
    /// # Errors
    /// As [`ClosedLoop::try_evaluate`]; `out` is then unchanged.
    pub fn evaluate_into(
        &self,
        t: f64,
        y: &[f64],
        out: &mut ControlOutput,
    ) -> Result<(), ControlError> {
        self.with_output(t, y, |o| out.clone_from(o))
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
        c.evaluate_at(
            &window_state[..n],
            &window_state[n..],
            &y[..n],
            &y[n..2 * n],
            Desired::new(qd, vd, ad),
        )
        .map(f)
    }

    /// The output of the law that drives the plant at (t, y) (the claimed controller's, as
    /// [`ClosedLoop::try_evaluate`], when no other law was given).
    ///
    /// # Errors
    /// The law's [`ControlError`].
    pub fn law_output(&self, t: f64, y: &[f64]) -> Result<ControlOutput, ControlError> {
        match &self.law {
            None => self.try_evaluate(t, y),
            Some(law) => self.with_law_output(law, t, y, |out| out.clone()),
        }
    }

    /// As [`ClosedLoop::law_output`], into `out` (its buffers reused).
    ///
    /// # Errors
    /// As [`ClosedLoop::law_output`]; `out` is then unchanged.
    pub fn law_output_into(
        &self,
        t: f64,
        y: &[f64],
        out: &mut ControlOutput,
    ) -> Result<(), ControlError> {
        match &self.law {
            None => self.evaluate_into(t, y, out),
            Some(law) => self.with_law_output(law, t, y, |o| out.clone_from(o)),
        }
    }

    /// Runs `f` on `law`'s output at (t, y), σ and ρ clamped at 0.
    fn with_law_output<T>(
        &self,
        law: &RefCell<Box<dyn Law>>,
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
        let mut law = law.borrow_mut();
        law.output(
            &y[..n],
            &y[n..2 * n],
            &window_state[..n],
            &window_state[n..],
            Desired::new(qd, vd, ad),
        )
        .map(f)
    }

    /// M(ξ) at the position of y.
    pub fn mass(&self, y: &[f64], out: &mut DMatrix<f64>) {
        let c = self.controller.borrow();
        let mut scratch = self.scratch.borrow_mut();
        c.model()
            .do_mass_matrix(&mut scratch.workspace, &y[..c.dof()], out);
    }

    /// C(ξ, ξ̇) at the position and velocity of y.
    pub fn coriolis(&self, y: &[f64], out: &mut DMatrix<f64>) {
        let c = self.controller.borrow();
        let n = c.dof();
        let mut scratch = self.scratch.borrow_mut();
        c.model()
            .do_coriolis_matrix(&mut scratch.workspace, &y[..n], &y[n..2 * n], out);
    }

    /// The unforced downstream of the law that drives the plant, if it is not the claimed
    /// controller: what Lemma 2 is about for that law ([`UnforcedLaw`]).
    pub fn unforced_law(&self) -> Option<UnforcedLaw<'_>> {
        self.law.as_ref().map(|law| UnforcedLaw {
            law,
            scratch: RefCell::new([vec![0.0; self.dof()], vec![0.0; self.dof()]]),
        })
    }
}

/// The downstream of a [`Law`] with s ≡ 0, state y = [ξ̃, σ]: with ξ_d = 0 and ξ̇ = ξ̇_d = 0 the
/// law's s is −w(ξ̃, σ), its drift, so ξ̃̇ = −s and σ̇ is the law's (ρ = 0). For the claimed
/// controller this is [`UnforcedDownstream`]'s field; for a wrong law it is the wrong law's own
/// downstream, which Lemma 2 is then checked on.
pub struct UnforcedLaw<'a> {
    law: &'a RefCell<Box<dyn Law>>,
    scratch: RefCell<[Vec<f64>; 2]>,
}

impl ODE<f64, Vec<f64>> for UnforcedLaw<'_> {
    fn diff(&self, _t: f64, y: &Vec<f64>, dydt: &mut Vec<f64>) {
        let n = y.len() / 2;
        let mut guard = self.scratch.borrow_mut();
        let [zero, sigma] = &mut *guard;
        for (s, v) in sigma.iter_mut().zip(&y[n..]) {
            *s = v.max(0.0);
        }
        let mut law = self.law.borrow_mut();
        match law.output(&y[..n], zero, sigma, zero, Desired::new(zero, zero, zero)) {
            Ok(out) if out.s.iter().all(|x| x.is_finite()) => {
                for i in 0..n {
                    dydt[i] = -out.s[i];
                    dydt[n + i] = out.sigma_dot[i];
                }
            }
            _ => dydt.iter_mut().for_each(|d| *d = f64::NAN),
        }
    }
}

impl<R: RobotModel, G1: GlobalController, G2: GlobalController> ODE<f64, Vec<f64>>
    for ClosedLoop<R, G1, G2>
{
    fn diff(&self, t: f64, y: &Vec<f64>, dydt: &mut Vec<f64>) {
        let n = self.dof();
        let dissipation = y.len() > 5 * n;
        let h1 = &self.damping;
        let damping = |out: &ControlOutput| -> f64 {
            (0..n)
                .map(|i| out.e_rho[i] * h1[i] * out.s[i] * out.s[i])
                .sum()
        };
        // The claimed quantities: ∫|s| and, with room for it, D (17).
        let claimed = self.with_output(t, y, |out| {
            for (d, s) in dydt[4 * n..5 * n].iter_mut().zip(&out.s) {
                *d = s.abs();
            }
            if dissipation {
                dydt[5 * n] = damping(out);
            }
            if self.law.is_none() {
                dydt[n..2 * n].copy_from_slice(&out.torque);
                dydt[2 * n..3 * n].copy_from_slice(&out.sigma_dot);
                dydt[3 * n..4 * n].copy_from_slice(&out.rho_dot);
            }
        });
        // u into ξ̈'s slot for now, σ̇ and ρ̇ into theirs: the law's.
        let copied = match (&self.law, claimed) {
            (_, Err(e)) => Err(e),
            (None, Ok(())) => Ok(()),
            (Some(law), Ok(())) => self.with_law_output(law, t, y, |out| {
                dydt[n..2 * n].copy_from_slice(&out.torque);
                dydt[2 * n..3 * n].copy_from_slice(&out.sigma_dot);
                dydt[3 * n..4 * n].copy_from_slice(&out.rho_dot);
            }),
        };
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
        // ξ̈ = M⁻¹(u − C ξ̇ − g), the robot (4), by nalgebra's Cholesky (M is SPD).
        for i in 0..n {
            let cv: f64 = (0..n).map(|j| s.coriolis[(i, j)] * v[j]).sum();
            dydt[n + i] -= s.gravity[i] + cv;
        }
        match s.factor_of_mass() {
            Some(llt) => llt.solve_mut(&mut DVectorViewMut::from_slice(&mut dydt[n..2 * n], n)),
            // M is not positive definite: no acceleration to report (a refused state).
            None => dydt[n..2 * n].iter_mut().for_each(|d| *d = f64::NAN),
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
