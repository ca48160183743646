//! The uniting controller of Theorem 2 on measured robot states: the torque (8)–(9) with the
//! sliding variable (6), the reference velocity (7) and its derivative in closed form, and the
//! adaptation of σ (10d) and ρ (10b).
//!
//! One [`UnitingController::step`] checks its inputs, evaluates the law and advances σ and ρ
//! over dt with the windows' exact update; it allocates nothing (obligation `C.no-alloc`, see
//! `tests/controller_alloc.rs`). A failed call leaves σ and ρ exactly as they were.
//!
//! σ and ρ are held as their logarithms (the values are reported beside them), so that a long
//! rest, which contracts them far below the smallest f64, does not kill the adaptation
//! (obligation `W.update`, [`crate::window::WindowState`]).

use crate::cascade::{Downstream, Upstream};
pub use crate::desired::Desired;
use crate::error::{
    DofMismatch, Input, StateError, check_dof, check_limit, check_time_step, check_vector,
};
use crate::error::{ParamError, Parameter};
use crate::global::{Global, GlobalController};
use crate::kernels;
use crate::kernels::chunks::{BASELINE, by_chunk_width, zip_chunks};
use crate::model::RobotModel;
use crate::params::{UnitingGains, check_window_state};
use crate::window::{LN_MAX_STATE, state_ln, state_value};
use std::fmt;

mod lanes;
use lanes::{DownstreamInputs, DownstreamOutputs, LaneGains, all_finite_together};

/// The longest control period [`UnitingController::step`] accepts (s).
///
/// The update over a period treats the error as frozen at the sample for all of it. A
/// period of more than a second is a pause, not a period: taken as one, it would adapt σ and ρ
/// as if the sampled error had been held throughout (at rest, a pause of 100 s contracts σ by
/// e^{−100(K2 − K3)}, which then takes 100(K2 − K3)/K3 s of held error to undo). `step` refuses
/// it with [`StateError::ExceedsLimit`]. To resume after a pause, call `step` with the loop's
/// period as usual: σ and ρ are then as they were when the loop stopped (the adaptation
/// pauses with the loop).
pub const MAX_TIME_STEP: f64 = 1.0;

/// Everything one evaluation of the law computes, per joint; overwritten by each call.
///
/// `clone_from` reuses the buffers of its target: copying an output into one of the same
/// number of joints allocates nothing.
#[derive(Debug, Default, PartialEq)]
pub struct ControlOutput {
    /// ξ̃ = ξ − ξ_d.
    pub xi_tilde: Vec<f64>,
    /// E_σ̄(ξ̃, σ), the downstream window.
    pub e_sigma: Vec<f64>,
    /// E_ρ̄(s, ρ), the upstream window.
    pub e_rho: Vec<f64>,
    /// v_g1(ξ̃).
    pub v_g1: Vec<f64>,
    /// v_g2(s).
    pub v_g2: Vec<f64>,
    /// Sliding variable s, (6).
    pub s: Vec<f64>,
    /// Reference velocity ξ̇_r = ξ̇ − s, (7).
    pub v_r: Vec<f64>,
    /// Reference acceleration ξ̈_r, closed form.
    pub a_r: Vec<f64>,
    /// M ξ̈_r + C ξ̇_r + g, the model part of (8).
    pub model_torque: Vec<f64>,
    /// v = −E_ρ H1 s + (I − E_ρ) v_g2(s), (9).
    pub feedback: Vec<f64>,
    /// u, (8).
    pub torque: Vec<f64>,
    /// σ̇, (10d).
    pub sigma_dot: Vec<f64>,
    /// ρ̇, (10b).
    pub rho_dot: Vec<f64>,
}

impl Clone for ControlOutput {
    fn clone(&self) -> Self {
        Self {
            xi_tilde: self.xi_tilde.clone(),
            e_sigma: self.e_sigma.clone(),
            e_rho: self.e_rho.clone(),
            v_g1: self.v_g1.clone(),
            v_g2: self.v_g2.clone(),
            s: self.s.clone(),
            v_r: self.v_r.clone(),
            a_r: self.a_r.clone(),
            model_torque: self.model_torque.clone(),
            feedback: self.feedback.clone(),
            torque: self.torque.clone(),
            sigma_dot: self.sigma_dot.clone(),
            rho_dot: self.rho_dot.clone(),
        }
    }

    fn clone_from(&mut self, source: &Self) {
        // Destructured, so that a field added to the struct cannot be forgotten here.
        let Self {
            xi_tilde,
            e_sigma,
            e_rho,
            v_g1,
            v_g2,
            s,
            v_r,
            a_r,
            model_torque,
            feedback,
            torque,
            sigma_dot,
            rho_dot,
        } = self;
        xi_tilde.clone_from(&source.xi_tilde);
        e_sigma.clone_from(&source.e_sigma);
        e_rho.clone_from(&source.e_rho);
        v_g1.clone_from(&source.v_g1);
        v_g2.clone_from(&source.v_g2);
        s.clone_from(&source.s);
        v_r.clone_from(&source.v_r);
        a_r.clone_from(&source.a_r);
        model_torque.clone_from(&source.model_torque);
        feedback.clone_from(&source.feedback);
        torque.clone_from(&source.torque);
        sigma_dot.clone_from(&source.sigma_dot);
        rho_dot.clone_from(&source.rho_dot);
    }
}

impl ControlOutput {
    /// Buffers for `n` joints, all zero (allocates; for controllers and tests that fill them).
    pub fn zeros(n: usize) -> Self {
        let z = || vec![0.0; n];
        Self {
            xi_tilde: z(),
            e_sigma: z(),
            e_rho: z(),
            v_g1: z(),
            v_g2: z(),
            s: z(),
            v_r: z(),
            a_r: z(),
            model_torque: z(),
            feedback: z(),
            torque: z(),
            sigma_dot: z(),
            rho_dot: z(),
        }
    }
}

/// Why the controller refused a configuration or a call.
#[derive(Clone, Debug, PartialEq)]
pub enum ControlError {
    /// A parameter violates a hypothesis of Theorem 2.
    Param(ParamError),
    /// Gains, global controllers and model disagree on the degrees of freedom (`what` names
    /// the part that disagrees with the model: `"gains"`, `"downstream global controller"`).
    DofMismatch(DofMismatch),
    /// A measured state, desired trajectory or time step is unusable.
    State(StateError),
    /// The law produced a non-finite number from finite inputs (an overflow, e.g. from
    /// astronomically large errors). σ and ρ were not changed; the buffers of
    /// [`UnitingController::output`] may be partly overwritten.
    NonFiniteOutput {
        /// Which quantity.
        quantity: Input,
        /// The joint: its index in the coordinates q.
        joint: usize,
    },
}

impl fmt::Display for ControlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ControlError::Param(e) => e.fmt(f),
            ControlError::DofMismatch(e) => e.fmt(f),
            ControlError::State(e) => e.fmt(f),
            ControlError::NonFiniteOutput { quantity, joint } => write!(
                f,
                "{} at joint {joint} overflowed to a non-finite value",
                quantity.symbol()
            ),
        }
    }
}

impl std::error::Error for ControlError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ControlError::Param(e) => Some(e),
            ControlError::DofMismatch(e) => Some(e),
            ControlError::State(e) => Some(e),
            ControlError::NonFiniteOutput { .. } => None,
        }
    }
}

impl From<ParamError> for ControlError {
    fn from(e: ParamError) -> Self {
        ControlError::Param(e)
    }
}

impl From<DofMismatch> for ControlError {
    fn from(e: DofMismatch) -> Self {
        ControlError::DofMismatch(e)
    }
}

impl From<StateError> for ControlError {
    fn from(e: StateError) -> Self {
        ControlError::State(e)
    }
}

/// The uniting controller (6)–(9) with its internal state (σ, ρ), over a [`RobotModel`].
///
/// The initial state is σ = σ̄ and ρ = ρ̄ (windows able to open); set another with
/// [`UnitingController::set_state`] (values) or [`UnitingController::set_ln_state`]
/// (logarithms). σ = 0 or ρ = 0 is an equilibrium of the adaptation: a window whose state is 0
/// never opens, which is valid but not adaptive.
// obligation: T2.ugas
pub struct UnitingController<R: RobotModel, G1 = Global, G2 = Global> {
    model: R,
    downstream: Downstream<G1>,
    upstream: Upstream<G2>,
    /// σ and ρ as values (what the law uses; 0 where they underflow).
    sigma: Vec<f64>,
    rho: Vec<f64>,
    /// ln σ and ln ρ: the state itself (−∞ for 0).
    sigma_ln: Vec<f64>,
    rho_ln: Vec<f64>,
    workspace: R::Workspace,
    out: ControlOutput,
    /// Where [`UnitingController::evaluate_at`] holds σ and ρ while it evaluates at others.
    held_sigma: Vec<f64>,
    held_rho: Vec<f64>,
    /// Per-joint scratch of the batched passes, sized in `new`: V_σ and v_g1′.
    energy: Vec<f64>,
    slope: Vec<f64>,
    /// ln σ and ln ρ after the period, before they replace `sigma_ln` and `rho_ln` (swapped in,
    /// so that a state is never half advanced).
    next_sigma_ln: Vec<f64>,
    next_rho_ln: Vec<f64>,
    /// The gains of `downstream` and `upstream` in flat arrays over the joints, for the lane
    /// passes.
    lanes: LaneGains,
}

impl<R: RobotModel, G1: GlobalController, G2: GlobalController> UnitingController<R, G1, G2> {
    /// A controller for `model` with validated `gains` and the global controllers v_g1
    /// (downstream, `g1`) and v_g2 (upstream, `g2`).
    ///
    /// # Errors
    /// [`ControlError::DofMismatch`] if the gains or a global controller were made for another
    /// number of joints than the model has.
    pub fn new(model: R, gains: &UnitingGains, g1: G1, g2: G2) -> Result<Self, ControlError> {
        let n = model.dof();
        check_dof("gains", n, Some(gains.dof()))?;
        let downstream = Downstream::new(gains, g1)?;
        let upstream = Upstream::new(gains, g2)?;
        let sigma: Vec<f64> = gains
            .downstream_windows()
            .iter()
            .map(|w| w.width())
            .collect();
        let rho: Vec<f64> = gains.upstream_windows().iter().map(|w| w.width()).collect();
        let workspace = model.workspace();
        let lanes = LaneGains::new(
            downstream.local_gain(),
            downstream.windows(),
            upstream.damping(),
            upstream.windows(),
        );
        Ok(Self {
            lanes,
            downstream,
            upstream,
            sigma_ln: sigma.iter().map(|x| state_ln(*x)).collect(),
            rho_ln: rho.iter().map(|x| state_ln(*x)).collect(),
            sigma,
            rho,
            workspace,
            out: ControlOutput::zeros(n),
            held_sigma: vec![0.0; n],
            held_rho: vec![0.0; n],
            energy: vec![0.0; n],
            slope: vec![0.0; n],
            next_sigma_ln: vec![0.0; n],
            next_rho_ln: vec![0.0; n],
            model,
        })
    }

    /// Degrees of freedom.
    pub fn dof(&self) -> usize {
        self.sigma.len()
    }

    /// The robot model.
    pub fn model(&self) -> &R {
        &self.model
    }

    /// The downstream law (K1, σ windows, v_g1).
    pub fn downstream(&self) -> &Downstream<G1> {
        &self.downstream
    }

    /// The upstream law (H1, ρ windows, v_g2).
    pub fn upstream(&self) -> &Upstream<G2> {
        &self.upstream
    }

    /// The window state σ as values: exp(ln σ), 0 where that underflows (after a long rest;
    /// [`UnitingController::sigma_ln`] is the state itself).
    pub fn sigma(&self) -> &[f64] {
        &self.sigma
    }

    /// The window state ρ as values (see [`UnitingController::sigma`]).
    pub fn rho(&self) -> &[f64] {
        &self.rho
    }

    /// ln σ, the state the controller holds and advances (−∞ for σ = 0), always representable.
    pub fn sigma_ln(&self) -> &[f64] {
        &self.sigma_ln
    }

    /// ln ρ (see [`UnitingController::sigma_ln`]).
    pub fn rho_ln(&self) -> &[f64] {
        &self.rho_ln
    }

    /// The output of the last evaluation.
    pub fn output(&self) -> &ControlOutput {
        &self.out
    }

    /// Sets the internal state (σ, ρ).
    ///
    /// # Errors
    /// [`ControlError::Param`] naming `sigma0`/`rho0` and the joint unless both have one finite,
    /// nonnegative value per joint; the state is then unchanged.
    pub fn set_state(&mut self, sigma: &[f64], rho: &[f64]) -> Result<(), ControlError> {
        let n = self.dof();
        check_window_state(Parameter::InitialSigma, sigma, n)?;
        check_window_state(Parameter::InitialRho, rho, n)?;
        self.sigma.copy_from_slice(sigma);
        self.rho.copy_from_slice(rho);
        for (l, x) in self.sigma_ln.iter_mut().zip(sigma) {
            *l = state_ln(*x);
        }
        for (l, x) in self.rho_ln.iter_mut().zip(rho) {
            *l = state_ln(*x);
        }
        Ok(())
    }

    /// Sets the internal state by its logarithms (ln σ, ln ρ; −∞ for 0): a state saved with
    /// [`UnitingController::sigma_ln`] and [`UnitingController::rho_ln`], also one far below the
    /// smallest f64.
    ///
    /// # Errors
    /// [`ControlError::Param`] naming `sigma0`/`rho0` and the joint unless both have one value
    /// per joint, none NaN or above ln(f64::MAX) ([`LN_MAX_STATE`]); the state is then
    /// unchanged.
    pub fn set_ln_state(&mut self, sigma_ln: &[f64], rho_ln: &[f64]) -> Result<(), ControlError> {
        let n = self.dof();
        check_ln_state(Parameter::InitialSigma, sigma_ln, n)?;
        check_ln_state(Parameter::InitialRho, rho_ln, n)?;
        self.sigma_ln.copy_from_slice(sigma_ln);
        self.rho_ln.copy_from_slice(rho_ln);
        for (x, l) in self.sigma.iter_mut().zip(sigma_ln) {
            *x = state_value(*l);
        }
        for (x, l) in self.rho.iter_mut().zip(rho_ln) {
            *x = state_value(*l);
        }
        Ok(())
    }

    /// Evaluates the law at the measured state (q, v) and the desired trajectory, without
    /// changing σ and ρ: E_σ, E_ρ, s (6), ξ̇_r (7), ξ̈_r, the torque u (8)–(9), σ̇ (10d), ρ̇ (10b).
    ///
    /// # Errors
    /// [`ControlError::State`] naming the input and joint if a slice has the wrong length or a
    /// non-finite entry; [`ControlError::NonFiniteOutput`] if the torque overflowed.
    // obligation: C.law
    // obligation: T3.origin-equilibrium
    pub fn evaluate(
        &mut self,
        q: &[f64],
        v: &[f64],
        desired: Desired<'_>,
    ) -> Result<&ControlOutput, ControlError> {
        self.checked_law(q, v, &desired)?;
        Ok(&self.out)
    }

    /// The law at the window state (σ, ρ) instead of the controller's own: the output of
    /// [`UnitingController::set_state`]`(σ, ρ)` followed by [`UnitingController::evaluate`],
    /// bit for bit, but the controller's state is left as it was and no logarithm is taken
    /// (the law reads σ and ρ by value). What an observer of a continuous loop evaluates at
    /// every right-hand side, where the integrator carries σ and ρ. Allocates nothing.
    ///
    /// # Errors
    /// As [`UnitingController::set_state`] and [`UnitingController::evaluate`]; the state is
    /// unchanged either way.
    // obligation: C.no-alloc
    // obligation: C.checked-door
    pub fn evaluate_at(
        &mut self,
        sigma: &[f64],
        rho: &[f64],
        q: &[f64],
        v: &[f64],
        desired: Desired<'_>,
    ) -> Result<&ControlOutput, ControlError> {
        let n = self.dof();
        check_window_state(Parameter::InitialSigma, sigma, n)?;
        check_window_state(Parameter::InitialRho, rho, n)?;
        std::mem::swap(&mut self.sigma, &mut self.held_sigma);
        std::mem::swap(&mut self.rho, &mut self.held_rho);
        self.sigma.copy_from_slice(sigma);
        self.rho.copy_from_slice(rho);
        let evaluated = self.evaluate(q, v, desired).map(|_| ());
        std::mem::swap(&mut self.sigma, &mut self.held_sigma);
        std::mem::swap(&mut self.rho, &mut self.held_rho);
        evaluated.map(|()| &self.out)
    }

    /// One control period: evaluates the law as [`UnitingController::evaluate`], then advances
    /// ln σ and ln ρ over `dt` with E_σ, E_ρ frozen at this sample
    /// ([`crate::window::AdaptiveWindow::advance_ln`], exact for the frozen window), and the
    /// values σ, ρ from them. Returns the output, whose `torque` is the command to hold over
    /// the period.
    ///
    /// # Errors
    /// As [`UnitingController::evaluate`], and [`ControlError::State`] if `dt` is not positive
    /// and finite ([`StateError::OutOfDomain`]) or exceeds [`MAX_TIME_STEP`]
    /// ([`StateError::ExceedsLimit`]: a pause, see there). On error σ and ρ are unchanged.
    // obligation: C.closed-loop
    // obligation: C.no-alloc
    // obligation: C.checked-door
    // obligation: M.joint-space
    // obligation: W.update
    pub fn step(
        &mut self,
        q: &[f64],
        v: &[f64],
        desired: Desired<'_>,
        dt: f64,
    ) -> Result<&ControlOutput, ControlError> {
        check_time_step(dt)?;
        check_limit(Input::TimeStep, dt, MAX_TIME_STEP)?;
        // Two dispatches: one AVX2 function for both took 100 fewer instructions but 4-9 % more
        // time on the ur5 and the panda (docs/performance.md, "Fewer joints than a chunk").
        self.checked_law(q, v, &desired)?;
        self.advance_windows(dt);
        Ok(&self.out)
    }

    /// The inputs checked and the law evaluated into `self.out`, in AVX2 where the CPU has it
    /// (four joints to an instruction rather than two, the same bits: no FMA is formed and no
    /// operation reordered; [`kernels::forms`]).
    #[inline]
    fn checked_law(&mut self, q: &[f64], v: &[f64], d: &Desired<'_>) -> Result<(), ControlError> {
        #[cfg(target_arch = "x86_64")]
        if kernels::forms::runs_avx2() {
            // SAFETY: the function's one requirement is a CPU with AVX2, detected here.
            return unsafe { self.checked_law_avx2(q, v, d) };
        }
        if self.dof() < BASELINE {
            return self.checked_law_inlined::<1>(self.dof(), q, v, d);
        }
        self.checked_law_inlined::<BASELINE>(self.dof(), q, v, d)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn checked_law_avx2(
        &mut self,
        q: &[f64],
        v: &[f64],
        d: &Desired<'_>,
    ) -> Result<(), ControlError> {
        // Fewer joints than a chunk of four: the same passes in one chunk of all of them, the
        // joint count a constant.
        by_chunk_width!(self.dof(), W, n => self.checked_law_inlined::<W>(n, q, v, d))
    }

    /// The body of both forms of [`UnitingController::checked_law`], in chunks of W joints;
    /// `n` is [`UnitingController::dof`], a constant below a chunk of four in the AVX2 form (one
    /// chunk, no loop: 290 fewer instructions a step on one joint, `docs/performance.md`).
    #[inline(always)]
    fn checked_law_inlined<const W: usize>(
        &mut self,
        n: usize,
        q: &[f64],
        v: &[f64],
        d: &Desired<'_>,
    ) -> Result<(), ControlError> {
        debug_assert_eq!(n, self.dof());
        self.check_inputs::<W>(n, q, v, d)?;
        self.compute::<W>(n, q, v, d)
    }

    /// ln σ, ln ρ over `dt` and σ, ρ from them, after the law; in AVX2 where the CPU has it, as
    /// [`UnitingController::checked_law`].
    #[inline]
    fn advance_windows(&mut self, dt: f64) {
        #[cfg(target_arch = "x86_64")]
        if kernels::forms::runs_avx2() {
            // SAFETY: the function's one requirement is a CPU with AVX2, detected here.
            unsafe { self.advance_windows_avx2(dt) };
            return;
        }
        if self.dof() < BASELINE {
            return self.advance_windows_inlined::<1>(self.dof(), dt);
        }
        self.advance_windows_inlined::<BASELINE>(self.dof(), dt);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn advance_windows_avx2(&mut self, dt: f64) {
        by_chunk_width!(self.dof(), W, n => self.advance_windows_inlined::<W>(n, dt))
    }

    /// The body of both forms of [`UnitingController::advance_windows`], in chunks of W joints,
    /// over `n` = [`UnitingController::dof`] joints (as [`UnitingController::checked_law_inlined`]).
    #[inline(always)]
    fn advance_windows_inlined<const W: usize>(&mut self, n: usize, dt: f64) {
        debug_assert_eq!(n, self.dof());
        let o = &self.out;
        let (xi_tilde, e_sigma, s, e_rho) =
            (&o.xi_tilde[..n], &o.e_sigma[..n], &o.s[..n], &o.e_rho[..n]);
        // Per window AdaptiveWindow::advance_ln, in one branch-free pass per subsystem.
        lanes::advance_windows::<W>(
            &self.lanes.sigma_windows,
            [xi_tilde, &self.sigma_ln, e_sigma],
            dt,
            &mut self.next_sigma_ln[..n],
        );
        lanes::advance_windows::<W>(
            &self.lanes.rho_windows,
            [s, &self.rho_ln, e_rho],
            dt,
            &mut self.next_rho_ln[..n],
        );
        std::mem::swap(&mut self.sigma_ln, &mut self.next_sigma_ln);
        std::mem::swap(&mut self.rho_ln, &mut self.next_rho_ln);
        // σ = exp(ln σ), ρ = exp(ln ρ): two batched passes of the certified exp, the bits of
        // `state_value` per joint.
        kernels::exp_chunks::<W>(&self.sigma_ln, &mut self.sigma);
        kernels::exp_chunks::<W>(&self.rho_ln, &mut self.rho);
    }

    #[inline(always)]
    fn check_inputs<const W: usize>(
        &self,
        n: usize,
        q: &[f64],
        v: &[f64],
        d: &Desired<'_>,
    ) -> Result<(), StateError> {
        // One pass over all five; the first failure named in this order only if there is one.
        if all_finite_together::<5, W>([q, v, d.position, d.velocity, d.acceleration], n) {
            return Ok(());
        }
        check_vector(Input::Position, q, n)?;
        check_vector(Input::Velocity, v, n)?;
        check_vector(Input::DesiredPosition, d.position, n)?;
        check_vector(Input::DesiredVelocity, d.velocity, n)?;
        check_vector(Input::DesiredAcceleration, d.acceleration, n)
    }

    /// The law on checked inputs; writes `self.out` (and the scratch) only.
    ///
    /// The law in lane passes over the joint arrays (the certified kernels of
    /// [`crate::kernels`] and the algebra between them, each a loop that vectorizes), or joint
    /// by joint where a window's spread is not a normal number; then the fused model torque and
    /// the output checks. Either way bit for bit the per-joint [`Downstream::terms`] and
    /// [`Upstream::terms`] (`tests/controller_batched.rs`, `tests/cascade_identity.rs`).
    // obligation: F.exp
    // obligation: F.tanh
    #[inline(always)]
    fn compute<const W: usize>(
        &mut self,
        n: usize,
        q: &[f64],
        v: &[f64],
        d: &Desired<'_>,
    ) -> Result<(), ControlError> {
        if !self.law_in_lanes::<W>(n, q, v, d) {
            self.law_per_joint(q, v, d);
        }
        let (q, v) = (&q[..n], &v[..n]);
        let out = &mut self.out;
        // Overflow in the law would reach the model as a non-finite reference. Each group in
        // one pass; named, in this order, only where it fails.
        if !all_finite_together::<2, W>([&out.v_r, &out.a_r], n) {
            check_output(Input::ReferenceVelocity, &out.v_r)?;
            check_output(Input::ReferenceAcceleration, &out.a_r)?;
        }
        self.model.do_passivity_torque(
            &mut self.workspace,
            q,
            v,
            &out.v_r,
            &out.a_r,
            &mut out.model_torque,
        );
        // (8): u = M ξ̈_r + C ξ̇_r + g + v.
        zip_chunks::<W>(
            &out.model_torque[..n],
            &out.feedback[..n],
            &mut out.torque[..n],
            |model, feedback| model + feedback,
        );
        if !all_finite_together::<3, W>([&out.torque, &out.sigma_dot, &out.rho_dot], n) {
            check_output(Input::Torque, &out.torque)?;
            check_output(Input::Sigma, &out.sigma_dot)?;
            check_output(Input::Rho, &out.rho_dot)?;
        }
        Ok(())
    }

    /// The law (6)–(10) in five lane passes ([`lanes`]): ξ̃, V_σ and E_σ = exp(−V_σ); (v_g1,
    /// v_g1′); the downstream terms, V_ρ and E_ρ = exp(−V_ρ); v_g2; the feedback (9) and ρ̇.
    /// (Each exp in the pass of its V: a pass of its own cost 35–43 instructions a step more.)
    /// False, with the outputs partly written, where a window spread is not a normal number, and
    /// at once for fewer joints than a chunk of the lanes.
    #[inline(always)]
    fn law_in_lanes<const W: usize>(
        &mut self,
        n: usize,
        q: &[f64],
        v: &[f64],
        d: &Desired<'_>,
    ) -> bool {
        if n < W {
            return false;
        }
        let (sigma, rho) = (&self.sigma[..n], &self.rho[..n]);
        let out = &mut self.out;
        if !self.lanes.downstream_energies::<W>(
            [q, d.position, sigma],
            [
                &mut out.xi_tilde[..n],
                &mut self.energy[..n],
                &mut out.e_sigma[..n],
            ],
        ) {
            return false;
        }
        self.downstream.global().values_and_slopes(
            &out.xi_tilde[..n],
            &mut out.v_g1[..n],
            &mut self.slope[..n],
        );
        let input = DownstreamInputs {
            v,
            desired_velocity: d.velocity,
            desired_acceleration: d.acceleration,
            sigma,
            rho,
            xi_tilde: &out.xi_tilde,
            energy: &self.energy,
            e_sigma: &out.e_sigma,
            v_g1: &out.v_g1,
            slope: &self.slope,
        };
        let mut output = DownstreamOutputs {
            s: &mut out.s[..n],
            v_r: &mut out.v_r[..n],
            a_r: &mut out.a_r[..n],
            sigma_dot: &mut out.sigma_dot[..n],
            e_rho: &mut out.e_rho[..n],
        };
        if !self.lanes.downstream_terms::<W>(&input, &mut output) {
            return false;
        }
        self.upstream
            .global()
            .values(&out.s[..n], &mut out.v_g2[..n]);
        self.lanes.upstream_terms::<W>(
            [&out.s, rho, &out.e_rho, &out.v_g2],
            &mut out.feedback[..n],
            &mut out.rho_dot[..n],
        );
        true
    }

    /// The law (6)–(10) joint by joint, through the windows' full `energy` and `partials`
    /// (with their rescaled branch): the path for a spread w̄² + w² that is not normal, which
    /// the lanes leave out.
    fn law_per_joint(&mut self, q: &[f64], v: &[f64], d: &Desired<'_>) {
        let n = self.sigma.len();
        // Every array re-sliced to n: the loops below then index without bounds checks.
        let (q, v) = (&q[..n], &v[..n]);
        let (qd, vd, ad) = (&d.position[..n], &d.velocity[..n], &d.acceleration[..n]);
        let (sigma, rho) = (&self.sigma[..n], &self.rho[..n]);
        let (energy, slope) = (&mut self.energy[..n], &mut self.slope[..n]);
        let down_windows = &self.downstream.windows()[..n];
        let up_windows = &self.upstream.windows()[..n];
        let out = &mut self.out;
        let xi_tilde = &mut out.xi_tilde[..n];
        let e_sigma = &mut out.e_sigma[..n];
        for j in 0..n {
            let error = q[j] - qd[j];
            let v_sigma = down_windows[j].energy(error, sigma[j]);
            xi_tilde[j] = error;
            energy[j] = v_sigma;
            e_sigma[j] = -v_sigma;
        }
        kernels::exp_in_place(e_sigma);
        let v_g1 = &mut out.v_g1[..n];
        self.downstream
            .global()
            .values_and_slopes(xi_tilde, v_g1, slope);
        let (s, v_r, a_r) = (&mut out.s[..n], &mut out.v_r[..n], &mut out.a_r[..n]);
        let (sigma_dot, e_rho) = (&mut out.sigma_dot[..n], &mut out.e_rho[..n]);
        for j in 0..n {
            let error = xi_tilde[j];
            let ev = down_windows[j].partials(error, sigma[j], energy[j], e_sigma[j]);
            let down = self.downstream.terms_with(
                j,
                [error, v[j] - vd[j], sigma[j], vd[j], ad[j]],
                ev,
                v_g1[j],
                slope[j],
            );
            s[j] = down.sliding;
            v_r[j] = down.reference_velocity;
            a_r[j] = down.reference_acceleration;
            sigma_dot[j] = down.sigma_rate;
            e_rho[j] = -up_windows[j].energy(down.sliding, rho[j]);
        }
        kernels::exp_in_place(e_rho);
        let v_g2 = &mut out.v_g2[..n];
        self.upstream.global().values(s, v_g2);
        let (feedback, rho_dot) = (&mut out.feedback[..n], &mut out.rho_dot[..n]);
        for j in 0..n {
            let up = self.upstream.terms_with(j, s[j], rho[j], e_rho[j], v_g2[j]);
            feedback[j] = up.feedback;
            rho_dot[j] = up.rho_rate;
        }
    }
}

/// Checks ln-states: one per joint, none NaN or above [`LN_MAX_STATE`] (−∞ is the state 0).
fn check_ln_state(parameter: Parameter, values: &[f64], dof: usize) -> Result<(), ParamError> {
    if values.len() != dof {
        return Err(ParamError::WrongLength {
            parameter,
            expected: dof,
            found: values.len(),
        });
    }
    // NaN, or a value exp(ℓ) that is not a finite number.
    match values.iter().position(|l| l.is_nan() || *l > LN_MAX_STATE) {
        Some(joint) => Err(ParamError::NotFinite {
            parameter,
            joint,
            value: state_value(values[joint]),
        }),
        None => Ok(()),
    }
}

fn check_output(quantity: Input, values: &[f64]) -> Result<(), ControlError> {
    // One branch-free pass (it vectorizes); the position only on failure.
    if crate::error::all_finite(values) {
        return Ok(());
    }
    match values.iter().position(|x| !x.is_finite()) {
        Some(joint) => Err(ControlError::NonFiniteOutput { quantity, joint }),
        None => Ok(()),
    }
}
