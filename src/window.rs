//! The adaptive Gaussian window of AVA, one type for both subsystems.
//!
//! For an error x (ξ̃ downstream, s upstream) and the window state w (σ or ρ) with base width
//! w̄ (σ̄ or ρ̄), equations (3) and (5) (with ρ̄ squared: erratum E1, `proofs/errata.md`) define
//!
//! ```text
//! V(x, w) = x² / (2 (w̄² + w²)),    E(x, w) = exp(−V) ∈ (0, 1],
//! ```
//!
//! and (2b), (10b), (10d) adapt the state at the rate
//!
//! ```text
//! ẇ = (c₃ − c₂ E) w      with c₂ > c₃ > 0 (K2 > K3 or H2 > H3).
//! ```
//!
//! The window may open (ẇ·w > 0) only where E < c₃/c₂, i.e. V > ln(c₂/c₃): for a given error
//! this is |w| < w*(x) with w*(x)² = x²/(2 ln(c₂/c₃)) − w̄² (the [`AdaptiveWindow::ceiling`]).
//! Hence |w(t)| ≤ max(|w(0)|, sup w*(x(t))) (obligation `L1.sigma-ceiling`, `L3.rho-ceiling`).
//! w = 0 is an equilibrium: a window whose state starts at 0 never opens.

use crate::error::{ParamError, Parameter};
use num_dual::DualNum;

/// Which subsystem a window belongs to; it fixes the parameter names in errors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WindowRole {
    /// The σ window of the downstream subsystem (ξ̃, σ): σ̄, K2, K3.
    Downstream,
    /// The ρ window of the upstream subsystem (s, ρ): ρ̄, H2, H3.
    Upstream,
}

impl WindowRole {
    /// The parameters [width, contraction rate, expansion rate] of this role.
    pub fn parameters(self) -> [Parameter; 3] {
        match self {
            WindowRole::Downstream => [
                Parameter::DownstreamWidth,
                Parameter::DownstreamContraction,
                Parameter::DownstreamExpansion,
            ],
            WindowRole::Upstream => [
                Parameter::UpstreamWidth,
                Parameter::UpstreamContraction,
                Parameter::UpstreamExpansion,
            ],
        }
    }
}

/// One joint's adaptive window: base width w̄ > 0, contraction rate c₂ > expansion rate c₃ > 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveWindow {
    width: f64,
    contraction: f64,
    expansion: f64,
    /// ln(c₂/c₃) > 0, the level of V above which the window may open.
    growth_threshold: f64,
}

/// V, E and the partial derivatives of E at one point, as the closed-form ξ̈_r needs them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowValue {
    /// V(x, w), (3) or (5).
    pub energy: f64,
    /// E = exp(−V).
    pub value: f64,
    /// ∂E/∂x = −E·x/(w̄² + w²).
    pub d_error: f64,
    /// ∂E/∂w = E·x²·w/(w̄² + w²)².
    pub d_state: f64,
}

impl AdaptiveWindow {
    /// A window for `joint` of the subsystem `role`.
    ///
    /// # Errors
    /// [`ParamError`] naming the parameter (σ̄/K2/K3 or ρ̄/H2/H3 after `role`) and the joint if
    /// a value is not finite, `width > 0`, `expansion > 0` or `contraction > expansion` fails
    /// (obligations `T1.gains`, `T2.gains`).
    // obligation: T1.gains
    // obligation: T2.widths
    // obligation: E6.implicit-hypotheses
    pub fn new(
        role: WindowRole,
        joint: usize,
        width: f64,
        contraction: f64,
        expansion: f64,
    ) -> Result<Self, ParamError> {
        let w = Self::positive(role, joint, width, contraction, expansion)?;
        // The ratio, not the difference: ln(c₂/c₃) must be a positive number for the ceiling.
        if contraction <= expansion || w.growth_threshold <= 0.0 {
            let [_, pc, pe] = role.parameters();
            return Err(ParamError::NotGreater {
                larger: pc,
                smaller: pe,
                joint,
                larger_value: contraction,
                smaller_value: expansion,
            });
        }
        Ok(w)
    }

    /// A window whose rates are only checked to be finite and positive, not c₂ > c₃: the
    /// dynamics without the hypothesis of Theorems 1 and 2, for tests that show the hypothesis
    /// matters (obligations `T1.necessity`, `L3.necessity`). No controller type accepts it:
    /// [`crate::params::UnitingGains`] is made only by validation.
    ///
    /// With c₃ ≥ c₂ the growth threshold ln(c₂/c₃) is ≤ 0, the window may grow at every error and
    /// [`AdaptiveWindow::ceiling`] is `f64::MAX`.
    ///
    /// # Errors
    /// [`ParamError`] if a value is not finite or not > 0.
    // obligation: T1.necessity
    // obligation: L3.necessity
    pub fn with_unchecked_rates(
        role: WindowRole,
        joint: usize,
        width: f64,
        contraction: f64,
        expansion: f64,
    ) -> Result<Self, ParamError> {
        Self::positive(role, joint, width, contraction, expansion)
    }

    /// The window, with every value checked finite and > 0 (not yet c₂ > c₃).
    fn positive(
        role: WindowRole,
        joint: usize,
        width: f64,
        contraction: f64,
        expansion: f64,
    ) -> Result<Self, ParamError> {
        let values = role
            .parameters()
            .into_iter()
            .zip([width, contraction, expansion]);
        for (parameter, value) in values.clone() {
            if !value.is_finite() {
                return Err(ParamError::NotFinite {
                    parameter,
                    joint,
                    value,
                });
            }
        }
        for (parameter, value) in values {
            if value <= 0.0 {
                return Err(ParamError::NotPositive {
                    parameter,
                    joint,
                    value,
                });
            }
        }
        Ok(Self {
            width,
            contraction,
            expansion,
            growth_threshold: (contraction / expansion).ln(),
        })
    }

    /// Base width w̄ (σ̄ or ρ̄).
    #[doc(alias = "sigma_bar")]
    #[doc(alias = "rho_bar")]
    pub fn width(&self) -> f64 {
        self.width
    }

    /// Contraction rate c₂ (K2 or H2).
    #[doc(alias = "K2")]
    #[doc(alias = "H2")]
    pub fn contraction_rate(&self) -> f64 {
        self.contraction
    }

    /// Expansion rate c₃ (K3 or H3).
    #[doc(alias = "K3")]
    #[doc(alias = "H3")]
    pub fn expansion_rate(&self) -> f64 {
        self.expansion
    }

    /// ln(c₂/c₃): the window state may grow only where V exceeds it.
    pub fn growth_threshold(&self) -> f64 {
        self.growth_threshold
    }

    /// V(x, w) = x² / (2(w̄² + w²)), equation (3) downstream and (5) upstream (with w̄ squared).
    ///
    /// Generic so that dual numbers flow through (exact derivatives in verification). For
    /// |w| or w̄ beyond about 1e154 (or w̄ below 1e-154), where w̄² + w² is not a normal number,
    /// the quotient is formed on scaled numbers; V is +∞ only when the true value exceeds the
    /// largest f64.
    // obligation: W.window
    // obligation: E1.rho-bar-squared
    // obligation: F.window-energy
    pub fn energy<D: DualNum<Primitive = f64> + Copy>(&self, error: D, state: D) -> D {
        let spread = state * state + self.width * self.width;
        if spread.re().is_normal() {
            error * error / (spread * 2.0)
        } else {
            let scale = state.re().abs().max(self.width);
            let (x, w) = (error / scale, state / scale);
            let wbar = self.width / scale;
            x * x / ((w * w + wbar * wbar) * 2.0)
        }
    }

    /// E(x, w) = exp(−V(x, w)), the window; in (0, 1] (it underflows to 0 only for V > 745).
    // obligation: W.window
    pub fn value<D: DualNum<Primitive = f64> + Copy>(&self, error: D, state: D) -> D {
        (-self.energy(error, state)).exp()
    }

    /// The adaptation law (c₃ − c₂E)·w: (2b) for σ, (10d) for σ, (10b) for ρ.
    // obligation: L3.converging-input
    // obligation: W.rate
    // obligation: L3.asymptotic-gain
    pub fn rate<D: DualNum<Primitive = f64> + Copy>(&self, value: D, state: D) -> D {
        (-value * self.contraction + self.expansion) * state
    }

    /// V, E and ∂E/∂x, ∂E/∂w at (x, w), for the closed form of ξ̈_r.
    ///
    /// Where E underflows to 0 the derivatives are returned as 0, their exact limit (E times a
    /// polynomial in x), so that no 0·∞ appears.
    // obligation: W.partials
    pub fn evaluate(&self, error: f64, state: f64) -> WindowValue {
        let energy = self.energy(error, state);
        let value = (-energy).exp();
        if value == 0.0 {
            return WindowValue {
                energy,
                value,
                d_error: 0.0,
                d_state: 0.0,
            };
        }
        // E > 0 means V < 746, so 2V = x²/(w̄² + w²) and x/(w̄² + w²) are finite here; the
        // quotients are built from 2V to avoid squaring w̄² + w² (which may overflow).
        let spread = self.width * self.width + state * state;
        let (d_error, d_state) = if spread.is_normal() {
            let inverse = spread.recip();
            (
                -value * error * inverse,
                value * (2.0 * energy) * (state * inverse),
            )
        } else {
            let scale = state.abs().max(self.width);
            let s = (self.width / scale).powi(2) + (state / scale).powi(2);
            (
                -value * (error / scale) / s / scale,
                value * (2.0 * energy) * (state / scale) / s / scale,
            )
        };
        WindowValue {
            energy,
            value,
            d_error,
            d_state,
        }
    }

    /// w*(x): the largest |w| at which the state may still grow for the error x, i.e. the
    /// root of V(x, w) = ln(c₂/c₃): w*² = x²/(2 ln(c₂/c₃)) − w̄², or 0 if that is negative (then
    /// the window contracts for every w). Beyond it E > c₃/c₂ and |w| decreases.
    ///
    /// Finite for every finite x (it saturates at `f64::MAX`).
    // obligation: L1.sigma-ceiling
    // obligation: T1.sigma-bound
    // obligation: L3.rho-ceiling
    // obligation: T1.stability
    // obligation: L3.asymptotic-gain
    // obligation: L3.iss
    pub fn ceiling(&self, error: f64) -> f64 {
        if self.growth_threshold <= 0.0 {
            // Only for windows without the hypothesis c₂ > c₃: no ceiling.
            return f64::MAX;
        }
        let a = error.abs() / (2.0 * self.growth_threshold).sqrt();
        if a <= self.width {
            return 0.0;
        }
        // √((a − w̄)(a + w̄)) without forming a², which may overflow.
        let c = (a - self.width).sqrt() * (a + self.width).sqrt();
        if c.is_finite() { c } else { f64::MAX }
    }

    /// Advances the state w over dt > 0 with the window value E frozen, exactly:
    /// w(dt) = w·exp((c₃ − c₂E)·dt); limited to the ceiling w*(x) when the window opens.
    ///
    /// With the error frozen too, the true flow of ẇ = (c₃ − c₂E(x, w))w never crosses w*(x)
    /// (ẇ changes sign there), so the limit only removes an overshoot of the frozen-E
    /// approximation. The result keeps the sign of w (0 stays 0), is finite for every finite
    /// input and dt > 0, and moves monotonically in the direction of the rate
    /// (obligation `W.update`).
    // obligation: W.zero-equilibrium
    // obligation: W.update
    pub fn advance(&self, error: f64, state: f64, dt: f64) -> f64 {
        let value = self.value(error, state);
        self.advance_frozen(error, state, value, dt)
    }

    /// [`AdaptiveWindow::advance`] with E already evaluated at (error, state).
    pub(crate) fn advance_frozen(&self, error: f64, state: f64, value: f64, dt: f64) -> f64 {
        let exponent = (self.expansion - self.contraction * value) * dt;
        if exponent <= 0.0 {
            // Contraction: a factor in [0, 1].
            return state * exponent.exp();
        }
        let magnitude = state.abs();
        if magnitude == 0.0 {
            return state;
        }
        let ceiling = self.ceiling(error);
        let grown = if exponent < 700.0 {
            // exp cannot overflow here; a product past f64::MAX is +∞, which the ceiling caps.
            (magnitude * exponent.exp()).min(ceiling)
        } else if exponent >= ceiling.ln() - magnitude.ln() {
            // Compared in the log domain: exp alone would overflow.
            ceiling
        } else {
            (exponent + magnitude.ln()).exp()
        };
        // Rounding in the ceiling must not turn a growing window into a shrinking one.
        grown.max(magnitude).copysign(state)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;

    fn window() -> AdaptiveWindow {
        AdaptiveWindow::new(WindowRole::Downstream, 0, 0.2, 20.0, 5.0).unwrap()
    }

    /// `W.window`: V and E at known points, including where w̄² + w² overflows.
    #[test]
    fn energy_and_value() {
        let w = window();
        let v: f64 = w.energy(1.0, 0.3);
        assert!((v - 1.0 / (2.0 * (0.04 + 0.09))).abs() < 1e-15);
        assert_eq!(w.value(0.0, 0.0), 1.0f64);
        assert!(w.value(1e10, 0.0) >= 0.0f64);
        // Scaled branch: w̄² + w² overflows, V still exact.
        let big = 1e200;
        assert!((w.energy(big, big) - 0.5f64).abs() < 1e-15);
        assert_eq!(w.energy(0.0, big), 0.0f64);
    }

    /// `W.window`: in the scaled branch (w̄² + w² overflows or is subnormal) both w̄² and w²
    /// still count: V = x²/(2(w̄² + w²)) with w̄ = w = x gives 1/4 at both ends of the range.
    #[test]
    fn energy_scaled_branch_keeps_both_widths() {
        for scale in [1e200, 1e-160] {
            let w = AdaptiveWindow::new(WindowRole::Upstream, 0, scale, 2.0, 1.0).unwrap();
            let v: f64 = w.energy(scale, scale);
            assert!((v - 0.25).abs() < 1e-15, "V = {v} at scale {scale}");
            let v: f64 = w.energy(scale, 0.5 * scale);
            assert!((v - 0.4).abs() < 1e-15, "V = {v} at scale {scale}");
        }
    }

    /// `W.partials`: the partials of E equal the exact derivatives also where w̄² + w²
    /// overflows or is subnormal (the scaled branch of `evaluate`).
    #[test]
    fn partials_match_dual_numbers_at_extreme_scales() {
        for scale in [1e200, 1e-160] {
            let w = AdaptiveWindow::new(WindowRole::Upstream, 0, scale, 2.0, 1.0).unwrap();
            for &(x, s) in &[(1.0, 1.0), (2.0, 0.5), (-0.7, 3.0), (0.3, -0.2)] {
                let (x, s) = (x * scale, s * scale);
                let ev = w.evaluate(x, s);
                let dx = w.value(Dual64::new(x, 1.0), Dual64::new(s, 0.0)).eps;
                let ds = w.value(Dual64::new(x, 0.0), Dual64::new(s, 1.0)).eps;
                assert!(dx != 0.0 && ds != 0.0);
                assert!(
                    (ev.d_error - dx).abs() <= 1e-14 * dx.abs(),
                    "{ev:?} vs {dx}"
                );
                assert!(
                    (ev.d_state - ds).abs() <= 1e-14 * ds.abs(),
                    "{ev:?} vs {ds}"
                );
            }
        }
    }

    /// `L1.sigma-ceiling`: the growth threshold is ln(c₂/c₃), the level of V at which the rate
    /// (c₃ − c₂E)·w changes sign: the window grows just above it and contracts just below.
    #[test]
    fn growth_threshold_is_where_the_rate_changes_sign() {
        let w = window();
        assert!((w.growth_threshold() - 4.0f64.ln()).abs() < 1e-15);
        let state = 0.5;
        // x with V(x, state) = threshold·(1 ± 1e-3).
        let at = |factor: f64| (2.0 * (0.04 + 0.25) * w.growth_threshold() * factor).sqrt();
        for (factor, grows) in [(1.001, true), (0.999, false)] {
            let x = at(factor);
            let rate: f64 = w.rate(w.value(x, state), state);
            assert_eq!(w.energy(x, state) > w.growth_threshold(), grows);
            assert_eq!(rate > 0.0, grows, "rate {rate} at V/threshold = {factor}");
        }
    }

    /// `W.partials`: the closed-form partials of E equal the exact derivatives.
    #[test]
    fn partials_match_dual_numbers() {
        let w = window();
        for &(x, s) in &[(0.3, 0.1), (-1.0, 0.0), (0.05, 2.0), (2.0, 0.5)] {
            let ev = w.evaluate(x, s);
            let dx = w.value(Dual64::new(x, 1.0), Dual64::new(s, 0.0)).eps;
            let ds = w.value(Dual64::new(x, 0.0), Dual64::new(s, 1.0)).eps;
            assert!((ev.d_error - dx).abs() <= 1e-15 * dx.abs().max(1.0));
            assert!((ev.d_state - ds).abs() <= 1e-15 * ds.abs().max(1.0));
        }
    }

    /// `L1.sigma-ceiling`: E at the ceiling is exactly c₃/c₂.
    #[test]
    fn ceiling_is_the_growth_boundary() {
        let w = window();
        let x = 3.0;
        let c = w.ceiling(x);
        assert!(c > 0.0);
        let e = w.value(x, c);
        assert!((e - 5.0 / 20.0).abs() < 1e-14, "E at the ceiling is c3/c2");
        assert_eq!(w.ceiling(0.1), 0.0);
        assert!(w.ceiling(f64::MAX).is_finite());
    }

    /// `W.update` and `W.zero-equilibrium`.
    #[test]
    fn advance_is_exact_for_frozen_window_and_bounded() {
        let w = window();
        // Contracting: exactly w·exp((c3 − c2 E) dt).
        let (x, s, dt) = (0.01, 0.5, 1e-3);
        let e = w.value(x, s);
        let expected = s * ((5.0 - 20.0 * e) * dt).exp();
        assert!((w.advance(x, s, dt) - expected).abs() < 1e-16);
        // Growing: stops at the ceiling, even for an enormous step.
        let (x, s) = (5.0, 0.01);
        assert_eq!(w.advance(x, s, 1e300), w.ceiling(x));
        assert!(w.advance(x, s, 1e-3) > s);
        assert_eq!(w.advance(x, 0.0, 1.0), 0.0);
        assert!(w.advance(x, -0.01, 1.0) < 0.0);
    }

    /// `W.update`: a growth factor beyond f64 (rate·dt ≥ 700) from a tiny state is still
    /// exactly w·exp(rate·dt) while that is below the ceiling (formed in the log domain).
    #[test]
    fn advance_is_exact_when_the_growth_factor_overflows() {
        let w = window();
        let (x, s, dt) = (1e20, 1e-300, 144.0);
        // E = 0 at this error, so the rate is c₃ = 5 and rate·dt = 720.
        assert_eq!(w.value(x, s), 0.0);
        let expected = (720.0 + s.ln()).exp();
        assert!(expected < w.ceiling(x));
        let new = w.advance(x, s, dt);
        assert!(
            (new - expected).abs() <= 1e-12 * expected,
            "{new} vs {expected}"
        );
        assert_eq!(w.advance(x, -s, dt), -new);
    }

    /// `T1.gains`, `T2.widths`: widths and rates must be finite and positive, c₂ > c₃.
    #[test]
    fn rejects_violated_hypotheses() {
        let e = AdaptiveWindow::new(WindowRole::Upstream, 2, 0.5, 1.0, 1.0).unwrap_err();
        assert!(matches!(
            e,
            ParamError::NotGreater {
                larger: Parameter::UpstreamContraction,
                joint: 2,
                ..
            }
        ));
        assert!(AdaptiveWindow::new(WindowRole::Upstream, 0, 0.0, 2.0, 1.0).is_err());
        assert!(AdaptiveWindow::new(WindowRole::Upstream, 0, 1.0, 2.0, 0.0).is_err());
        assert!(AdaptiveWindow::new(WindowRole::Upstream, 0, 1.0, f64::INFINITY, 1.0).is_err());
    }
}
