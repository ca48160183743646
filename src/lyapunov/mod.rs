//! Lyapunov functions of the cascade (10) and the run-time monitors of their inequalities,
//! each returning a typed [`MonitorReport`] (value, rate, bound, margin, tolerance) rather than a
//! boolean. Every Lyapunov check of the crate lives here; the simulator and the verification
//! harness call these.
//!
//! - [`storage`] (Lemma 4): U(t, s) = ½ sᵀ M(ξ(t)) s, (16).
//! - `upstream` (Lemma 4): the pointwise inequality (17), U̇ = sᵀ v ≤ −sᵀ E_ρ H1 s, on a
//!   controller's output ([`upstream_report`], [`UpstreamMonitor`]); the margin
//!   −sᵀ(I − E_ρ) v_g2(s) is ≥ 0 exactly when v_g2 satisfies the sector condition, so a negative
//!   margin at run time reports a global controller that breaks Theorem 2's hypothesis
//!   (obligations `L4.decrease`, `T2.sector-g2`); and the constant c of (18)
//!   ([`lemma4_window_floor`], `L4.uniform-c`).
//! - `sampled`: the same decrease measured along a sampled trajectory of the *plant*,
//!   U(t_k) − U(t_{k−1}) ≤ ∫ −sᵀ E_ρ H1 s dt ([`SampledDecrease`]): where the plant differs from
//!   the controller's model (payload, friction) or the torque saturates, this is the check
//!   that fails.
//! - `downstream` (Lemma 1, derived in `proofs/lemma-1.md`): from (10c) and the sector
//!   condition, d|ξ̃_i|/dt ≤ |s_i|, so |ξ̃_i(t)| ≤ |ξ̃_i(0)| + ∫₀ᵗ |s_i| (obligation
//!   `L1.error-bound`); σ_i may grow only where V_σ > ln(K2/K3), i.e. below the ceiling σ*(ξ̃_i),
//!   so |σ_i(t)| ≤ max(|σ_i(0)|, σ*(|ξ̃_i(0)| + ∫₀ᵗ |s_i|)) (obligation `L1.sigma-ceiling`)
//!   ([`DownstreamMonitor`]).
//!
//! The tolerances the crate's own runs use are the constants below.

mod downstream;
mod report;
mod sampled;
mod storage;
mod upstream;

pub use downstream::{DownstreamJointReport, DownstreamMonitor};
pub use report::{DOWNSTREAM_TOL, MonitorReport, POINTWISE_REL_TOL};
pub use sampled::{RESOLVED, SampledDecrease};
pub use storage::storage;
pub use upstream::{UpstreamMonitor, lemma4_window_floor, upstream_report};
