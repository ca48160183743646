//! The upstream subsystem z₁ = (s, ρ) of the cascade (12a), equations (10a)–(10b).

use super::blend::blend;
use super::error::CascadeError;
use super::sliding::SlidingVariable;
use crate::error::{
    DofMismatch, Input, check_dof, check_length, check_square_matrix, check_vector,
};
use crate::global::GlobalController;
use crate::params::UnitingGains;
use crate::window::{AdaptiveWindow, rate_with};
use nalgebra::{DMatrix, DVector};

/// The upstream law: damping H1, the ρ windows (ρ̄, H2, H3) and the global controller v_g2,
/// per joint. It defines the feedback v of (9) and the vector field (10a)–(10b).
#[derive(Clone, Debug, PartialEq)]
pub struct Upstream<G2> {
    damping: Vec<f64>,
    windows: Vec<AdaptiveWindow>,
    global: G2,
}

/// The upstream state z₁ = (s, ρ).
#[derive(Clone, Debug, PartialEq)]
pub struct UpstreamState {
    /// Sliding variable s.
    pub s: Vec<f64>,
    /// Window state ρ.
    pub rho: Vec<f64>,
}

impl UpstreamState {
    /// A zero state for `dof` joints (also a buffer for derivatives).
    pub fn zeros(dof: usize) -> Self {
        Self {
            s: vec![0.0; dof],
            rho: vec![0.0; dof],
        }
    }

    /// The input this state feeds into the downstream subsystem: the matrix G of (12b)
    /// selecting s out of z₁.
    // obligation: T3.cascade
    pub fn sliding(&self) -> SlidingVariable<'_> {
        SlidingVariable(&self.s)
    }
}

/// What the control law needs from the upstream subsystem at one joint and instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UpstreamTerms {
    /// E_ρ̄(s, ρ).
    pub window: f64,
    /// v_g2(s).
    pub global: f64,
    /// v = −E_ρ H1 s + (I − E_ρ) v_g2(s), equation (9).
    pub feedback: f64,
    /// ρ̇ = (H3 − H2 E_ρ) ρ, equation (10b).
    pub rho_rate: f64,
}

/// [`Upstream::terms_with`] with the joint's gains [H1, H2, H3] given: the one place of (9)
/// and (10b) on the control path, shared with the control step's lane passes
/// (`controller::lanes`). Branch-free.
#[inline(always)]
pub(crate) fn terms_at(
    [h1, contraction, expansion]: [f64; 3],
    s: f64,
    rho: f64,
    value: f64,
    global: f64,
) -> UpstreamTerms {
    UpstreamTerms {
        window: value,
        global,
        feedback: blend(value, h1, s, global),
        rho_rate: rate_with(value, contraction, expansion, rho),
    }
}

impl<G2: GlobalController> Upstream<G2> {
    /// The upstream law of validated `gains` with the global controller `global`.
    ///
    /// # Errors
    /// [`DofMismatch`] if `global` was made for another number of joints than `gains`.
    pub fn new(gains: &UnitingGains, global: G2) -> Result<Self, DofMismatch> {
        check_dof("upstream global controller", gains.dof(), global.dof())?;
        Ok(Self {
            damping: gains.damping().to_vec(),
            windows: gains.upstream_windows().to_vec(),
            global,
        })
    }

    /// Degrees of freedom.
    pub fn dof(&self) -> usize {
        self.damping.len()
    }

    /// H1 per joint.
    pub fn damping(&self) -> &[f64] {
        &self.damping
    }

    /// The ρ windows per joint.
    pub fn windows(&self) -> &[AdaptiveWindow] {
        &self.windows
    }

    /// The global controller v_g2.
    pub fn global(&self) -> &G2 {
        &self.global
    }

    /// E_ρ, v_g2, the feedback (9) and ρ̇ (10b) at one joint.
    ///
    /// # Panics
    /// If `joint ≥ dof`, like slice indexing.
    pub fn terms(&self, joint: usize, s: f64, rho: f64) -> UpstreamTerms {
        let value = self.windows[joint].value(s, rho);
        self.terms_with(joint, s, rho, value, self.global.value(joint, s))
    }

    /// [`Upstream::terms`] from E_ρ(s, ρ) = `value` and v_g2(s) = `global` evaluated beforehand
    /// (the control step evaluates them for all joints in batched passes): with the window's
    /// `value` and the controller's `value`, exactly `terms`.
    ///
    /// # Panics
    /// If `joint ≥ dof`, like slice indexing.
    pub fn terms_with(
        &self,
        joint: usize,
        s: f64,
        rho: f64,
        value: f64,
        global: f64,
    ) -> UpstreamTerms {
        let window = &self.windows[joint];
        terms_at(
            [
                self.damping[joint],
                window.contraction_rate(),
                window.expansion_rate(),
            ],
            s,
            rho,
            value,
            global,
        )
    }

    /// The vector field (10a)–(10b): M ṡ = −(C + E_ρ H1) s + (I − E_ρ) v_g2(s),
    /// ρ̇ = (H3 − E_ρ H2) ρ, with M = M(ξ(t)) and C = C(ξ(t), ξ̇(t)) along the robot's motion
    /// (the time dependence of f₁ in (12a)).
    ///
    /// Solves with a Cholesky factorization of M and allocates: it is for verification and
    /// simulation in cascade coordinates, not for the control step.
    ///
    /// # Errors
    /// [`CascadeError::State`] naming M, C, s, ρ or the output if a size is wrong or an input
    /// entry is not finite; [`CascadeError::NotPositiveDefinite`] if the factorization of
    /// `mass` fails. `out` is then unchanged.
    // obligation: T2.upstream-ugas
    pub fn derivative(
        &self,
        mass: &DMatrix<f64>,
        coriolis: &DMatrix<f64>,
        state: &UpstreamState,
        out: &mut UpstreamState,
    ) -> Result<(), CascadeError> {
        let n = self.dof();
        check_square_matrix(Input::MassMatrix, mass, n)?;
        check_square_matrix(Input::CoriolisMatrix, coriolis, n)?;
        check_vector(Input::Sliding, &state.s, n)?;
        check_vector(Input::Rho, &state.rho, n)?;
        check_length(Input::Output, out.s.len(), n)?;
        check_length(Input::Output, out.rho.len(), n)?;
        let chol = mass
            .clone()
            .cholesky()
            .ok_or(CascadeError::NotPositiveDefinite)?;
        let s = DVector::from_column_slice(&state.s);
        let mut rhs = -(coriolis * &s);
        for j in 0..n {
            let t = self.terms(j, state.s[j], state.rho[j]);
            rhs[j] += t.feedback;
            out.rho[j] = t.rho_rate;
        }
        let s_dot = chol.solve(&rhs);
        out.s.copy_from_slice(s_dot.as_slice());
        Ok(())
    }
}
