//! The downstream subsystem z₂ = (ξ̃, σ) of the cascade (12b), equations (10c)–(10d), driven
//! by the sliding variable s of the upstream subsystem.

use super::blend::blend;
use super::sliding::SlidingVariable;
use crate::error::{DofMismatch, Input, StateError, check_dof, check_length, check_vector};
use crate::global::GlobalController;
use crate::params::UnitingGains;
use crate::window::{AdaptiveWindow, WindowValue, rate_with};
use num_dual::DualNum;

/// The downstream law: local gain K1, the σ windows (σ̄, K2, K3) and the global controller
/// v_g1, per joint. It defines the sliding variable (6), the reference velocity (7) and its
/// derivative, and the vector field (10c)–(10d).
#[derive(Clone, Debug, PartialEq)]
pub struct Downstream<G1> {
    local_gain: Vec<f64>,
    windows: Vec<AdaptiveWindow>,
    global: G1,
}

/// The downstream state z₂ = (ξ̃, σ).
#[derive(Clone, Debug, PartialEq)]
pub struct DownstreamState {
    /// Tracking error ξ̃ = ξ − ξ_d.
    pub xi_tilde: Vec<f64>,
    /// Window state σ.
    pub sigma: Vec<f64>,
}

impl DownstreamState {
    /// A zero state for `dof` joints (also a buffer for derivatives).
    pub fn zeros(dof: usize) -> Self {
        Self {
            xi_tilde: vec![0.0; dof],
            sigma: vec![0.0; dof],
        }
    }
}

/// What the control law needs from the downstream subsystem at one joint and instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DownstreamTerms {
    /// E_σ̄(ξ̃, σ).
    pub window: f64,
    /// v_g1(ξ̃).
    pub global: f64,
    /// s, equation (6).
    pub sliding: f64,
    /// ξ̇_r = ξ̇ − s, equation (7) as corrected (errata `E3`).
    pub reference_velocity: f64,
    /// ξ̈_r in closed form (errata `E4`).
    pub reference_acceleration: f64,
    /// σ̇, equation (10d).
    pub sigma_rate: f64,
}

/// ∂w/∂σ = −∂E/∂σ · (K1 ξ̃ + v_g1), from ∂E/∂σ: the one place of this partial.
#[inline(always)]
fn drift_sigma_slope(d_window_d_sigma: f64, k1: f64, error: f64, global: f64) -> f64 {
    -d_window_d_sigma * (k1 * error + global)
}

/// [`Downstream::terms_with`] with the joint's gains [K1, K2, K3] given: the one place of
/// (6), (7), ξ̈_r and (10d) on the control path, shared with the control step's lane passes
/// (`controller::lanes`). Branch-free, so that a loop over joints vectorizes.
#[inline(always)]
pub(crate) fn terms_at(
    [k1, contraction, expansion]: [f64; 3],
    inputs: [f64; 5],
    ev: WindowValue,
    global: f64,
    global_slope: f64,
) -> DownstreamTerms {
    let [
        error,
        error_rate,
        sigma,
        desired_velocity,
        desired_acceleration,
    ] = inputs;
    let drift = blend(ev.value, k1, error, global);
    let sigma_rate = rate_with(ev.value, contraction, expansion, sigma);
    let d_drift_d_error = -k1 * (ev.value + error * ev.d_error) - ev.d_error * global
        + (1.0 - ev.value) * global_slope;
    let d_drift_d_sigma = drift_sigma_slope(ev.d_state, k1, error, global);
    DownstreamTerms {
        window: ev.value,
        global,
        sliding: error_rate - drift,
        reference_velocity: desired_velocity + drift,
        reference_acceleration: desired_acceleration
            + d_drift_d_error * error_rate
            + d_drift_d_sigma * sigma_rate,
        sigma_rate,
    }
}

impl<G1: GlobalController> Downstream<G1> {
    /// The downstream law of validated `gains` with the global controller `global`.
    ///
    /// # Errors
    /// [`DofMismatch`] if `global` was made for another number of joints than `gains`.
    pub fn new(gains: &UnitingGains, global: G1) -> Result<Self, DofMismatch> {
        check_dof("downstream global controller", gains.dof(), global.dof())?;
        Ok(Self {
            local_gain: gains.local_gain().to_vec(),
            windows: gains.downstream_windows().to_vec(),
            global,
        })
    }

    /// From parts, for the scalar AVA of Theorem 1; lengths must agree.
    pub(crate) fn from_parts(
        local_gain: Vec<f64>,
        windows: Vec<AdaptiveWindow>,
        global: G1,
    ) -> Self {
        debug_assert_eq!(local_gain.len(), windows.len());
        Self {
            local_gain,
            windows,
            global,
        }
    }

    /// Degrees of freedom.
    pub fn dof(&self) -> usize {
        self.local_gain.len()
    }

    /// K1 per joint.
    pub fn local_gain(&self) -> &[f64] {
        &self.local_gain
    }

    /// The σ windows per joint.
    pub fn windows(&self) -> &[AdaptiveWindow] {
        &self.windows
    }

    /// The global controller v_g1.
    pub fn global(&self) -> &G1 {
        &self.global
    }

    /// The drift −E_σ K1 ξ̃ + (I − E_σ) v_g1(ξ̃) at one joint: (10c) without its input s, the
    /// control (2a) of Theorem 1 when v_g1 ≡ 0, and minus the offset of (6).
    ///
    /// The per-joint methods index by `joint` and panic if `joint ≥ dof`, like slice indexing.
    pub fn drift<D: DualNum<Primitive = f64> + Copy>(&self, joint: usize, error: D, sigma: D) -> D {
        let window = self.windows[joint].value(error, sigma);
        blend(
            window,
            self.local_gain[joint],
            error,
            self.global.value(joint, error),
        )
    }

    /// s = ξ̃̇ + E_σ K1 ξ̃ − (I − E_σ) v_g1(ξ̃) at one joint, equation (6).
    pub fn sliding<D: DualNum<Primitive = f64> + Copy>(
        &self,
        joint: usize,
        error: D,
        error_rate: D,
        sigma: D,
    ) -> D {
        error_rate - self.drift(joint, error, sigma)
    }

    /// σ̇ = (K3 − K2 E_σ) σ at one joint, equation (10d).
    pub fn sigma_rate(&self, joint: usize, error: f64, sigma: f64) -> f64 {
        let w = &self.windows[joint];
        w.rate(w.value(error, sigma), sigma)
    }

    /// Everything the control law needs at one joint: E_σ, v_g1, s (6), ξ̇_r (7), ξ̈_r and σ̇.
    ///
    /// With the drift w(ξ̃, σ) = −E K1 ξ̃ + (1 − E) v_g1(ξ̃), ξ̇_r = ξ̇_d + w and
    /// ξ̈_r = ξ̈_d + ∂w/∂ξ̃ · ξ̃̇ + ∂w/∂σ · σ̇ with
    /// ∂w/∂ξ̃ = −K1 (E + ξ̃ ∂E/∂ξ̃) − ∂E/∂ξ̃ · v_g1 + (1 − E) v_g1′ and
    /// ∂w/∂σ = −∂E/∂σ · (K1 ξ̃ + v_g1): the exact derivative along the closed loop, with the
    /// measured ξ̃̇ and no finite differences (obligation `C.reference-acceleration`).
    #[allow(clippy::too_many_arguments)]
    // obligation: C.reference-acceleration
    // obligation: E3.reference-velocity
    // obligation: E4.reference-acceleration
    pub fn terms(
        &self,
        joint: usize,
        error: f64,
        error_rate: f64,
        sigma: f64,
        desired_velocity: f64,
        desired_acceleration: f64,
    ) -> DownstreamTerms {
        let ev = self.windows[joint].evaluate(error, sigma);
        let (global, global_slope) = self.global.value_and_slope(joint, error);
        self.terms_with(
            joint,
            [
                error,
                error_rate,
                sigma,
                desired_velocity,
                desired_acceleration,
            ],
            ev,
            global,
            global_slope,
        )
    }

    /// [`Downstream::terms`] from the window's value and partials `ev` at (ξ̃, σ) and
    /// (v_g1(ξ̃), v_g1′(ξ̃)) evaluated beforehand (the control step evaluates them for all
    /// joints in batched passes); `inputs` = [ξ̃, ξ̃̇, σ, ξ̇_d, ξ̈_d]. With `ev` from
    /// [`AdaptiveWindow::evaluate`] and the pair from `value_and_slope`, exactly `terms`.
    // obligation: C.reference-acceleration
    pub fn terms_with(
        &self,
        joint: usize,
        inputs: [f64; 5],
        ev: WindowValue,
        global: f64,
        global_slope: f64,
    ) -> DownstreamTerms {
        let window = &self.windows[joint];
        terms_at(
            [
                self.local_gain[joint],
                window.contraction_rate(),
                window.expansion_rate(),
            ],
            inputs,
            ev,
            global,
            global_slope,
        )
    }

    /// ∂w/∂σ = −∂E/∂σ · (K1 ξ̃ + v_g1) at one joint, the coefficient of σ̇ in ξ̈_r (as
    /// [`Downstream::terms`] uses it): what a frozen σ̇ over a sampled period costs the
    /// reference acceleration (`lyapunov::SampledDecrease`).
    pub fn drift_sigma_slope(&self, joint: usize, error: f64, sigma: f64) -> f64 {
        let ev = self.windows[joint].evaluate(error, sigma);
        let global = self.global.value(joint, error);
        drift_sigma_slope(ev.d_state, self.local_gain[joint], error, global)
    }

    /// The vector field (10c)–(10d): ξ̃̇ = −E_σ K1 ξ̃ + (I − E_σ) v_g1(ξ̃) + s, σ̇ = (K3 − K2 E_σ)σ.
    ///
    /// The input is a [`SlidingVariable`], which only an [`super::UpstreamState`] hands out:
    /// the downstream cannot be driven by anything but the upstream's s.
    ///
    /// # Errors
    /// [`StateError`] naming ξ̃, σ, s or the output if a slice does not have
    /// [`Downstream::dof`] entries or an input entry is not finite; `out` is then unchanged.
    pub fn derivative(
        &self,
        state: &DownstreamState,
        input: SlidingVariable<'_>,
        out: &mut DownstreamState,
    ) -> Result<(), StateError> {
        self.check(state, out)?;
        check_vector(Input::Sliding, input.0, self.dof())?;
        for j in 0..self.dof() {
            let (e, sigma) = (state.xi_tilde[j], state.sigma[j]);
            out.xi_tilde[j] = self.drift(j, e, sigma) + input.0[j];
            out.sigma[j] = self.sigma_rate(j, e, sigma);
        }
        Ok(())
    }

    /// The unforced vector field (s ≡ 0) of Lemma 2 and, for one joint without global
    /// controller, of Theorem 1.
    ///
    /// # Errors
    /// As [`Downstream::derivative`].
    // obligation: L2.zero-gas
    // obligation: E8.autonomous-ugas
    pub fn unforced_derivative(
        &self,
        state: &DownstreamState,
        out: &mut DownstreamState,
    ) -> Result<(), StateError> {
        self.check(state, out)?;
        for j in 0..self.dof() {
            let (e, sigma) = (state.xi_tilde[j], state.sigma[j]);
            out.xi_tilde[j] = self.drift(j, e, sigma);
            out.sigma[j] = self.sigma_rate(j, e, sigma);
        }
        Ok(())
    }

    fn check(&self, state: &DownstreamState, out: &DownstreamState) -> Result<(), StateError> {
        let n = self.dof();
        check_vector(Input::TrackingError, &state.xi_tilde, n)?;
        check_vector(Input::Sigma, &state.sigma, n)?;
        check_length(Input::Output, out.xi_tilde.len(), n)?;
        check_length(Input::Output, out.sigma.len(), n)
    }
}
