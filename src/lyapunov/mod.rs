//! Lyapunov functions of the cascade (10) and the run-time monitors of their inequalities,
//! each returning a typed [`MonitorReport`] (value, rate, bound, margin, tolerance) rather than a
//! boolean. Every Lyapunov check of the crate lives here; the simulator and the verification
//! harness call these.
//!
//! - [`storage`] (Lemma 4): U(t, s) = ½ sᵀ M(ξ(t)) s, (16).
//! - [`upstream`] (Lemma 4): the pointwise inequality (17), U̇ = sᵀ v ≤ −sᵀ E_ρ H1 s, on a
//!   controller's output ([`upstream_report`], [`UpstreamMonitor`]); the margin
//!   −sᵀ(I − E_ρ) v_g2(s) is ≥ 0 exactly when v_g2 satisfies the sector condition, so a negative
//!   margin at run time reports a global controller that breaks Theorem 2's hypothesis
//!   (obligations `L4.decrease`, `T2.sector-g2`); and the constant c of (18)
//!   ([`lemma4_window_floor`], `L4.uniform-c`).
//! - [`sampled`]: the same decrease measured along a sampled trajectory of the *plant*,
//!   U(t_k) − U(t_{k−1}) ≤ ∫ −sᵀ E_ρ H1 s dt ([`SampledDecrease`]): where the plant differs from
//!   the controller's model (payload, friction) or the torque saturates, this is the check
//!   that fails.
//! - [`downstream`] (Lemma 1, derived in `proofs/lemma-1.md`): from (10c) and the sector
//!   condition, d|ξ̃_i|/dt ≤ |s_i|, so |ξ̃_i(t)| ≤ |ξ̃_i(0)| + ∫₀ᵗ |s_i| (obligation
//!   `L1.error-bound`); σ_i may grow only where V_σ > ln(K2/K3), i.e. below the ceiling σ*(ξ̃_i),
//!   so |σ_i(t)| ≤ max(|σ_i(0)|, σ*(|ξ̃_i(0)| + ∫₀ᵗ |s_i|)) (obligation `L1.sigma-ceiling`)
//!   ([`DownstreamMonitor`]).
//!
//! The tolerances the crate's own runs use are the constants below.

mod downstream;
mod sampled;
mod storage;
mod upstream;

pub use downstream::{DownstreamJointReport, DownstreamMonitor};
pub use sampled::SampledDecrease;
pub use storage::storage;
pub use upstream::{UpstreamMonitor, lemma4_window_floor, upstream_report};

/// Relative tolerance of the pointwise check of (17) in the simulator's monitors: rounding of
/// the sums sᵀv and sᵀE_ρH1 s, relative to the size of their terms.
pub const POINTWISE_REL_TOL: f64 = 1e-9;

/// Absolute tolerance of the simulator's downstream bounds (rounding, and the trapezoidal rule
/// on ∫|s|).
pub const DOWNSTREAM_TOL: f64 = 1e-9;

/// A checked inequality `rate ≤ bound` or `value ≤ bound`, with its slack.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MonitorReport {
    /// The monitored quantity (U, ΔU, |ξ̃_i| or |σ_i|).
    pub value: f64,
    /// Its rate of change, where the monitor knows it (U̇, σ̇_i), else NaN.
    pub rate: f64,
    /// The bound the theory gives (on the rate for U, on the value otherwise).
    pub bound: f64,
    /// bound − (rate or value): ≥ 0 when the inequality holds.
    pub margin: f64,
    /// The slack allowed for rounding and sampling.
    pub tolerance: f64,
    /// The size of the terms a relative tolerance is taken of (0 for an absolute one).
    pub scale: f64,
}

impl MonitorReport {
    /// Whether the inequality holds: margin ≥ −tolerance.
    pub fn holds(&self) -> bool {
        self.margin >= -self.tolerance
    }
}
