//! The figures a gain design is judged by, derived from its gains and the workspace bounds:
//! the upstream rate floor, the fastest upstream rate against the control period, the constant
//! c of (18) and the guaranteed horizons of `proofs/verification.md` for the design's reference
//! step (a step of dᵢ on every joint, from rest).

use super::bounds::{Extreme, WorkspaceBounds};
use crate::global::{Global, GlobalController};
use crate::lyapunov::lemma4_window_floor;
use crate::params::UnitingGains;
use crate::verification::{CascadeStart, Envelope, InertiaRange, Tolerances};
use serde::Serialize;

/// The convergence tolerance of the reference step's horizons: 1e-3 (rad or m for ξ̃, rad/s
/// for |s|, and of σ̄, ρ̄ for the windows).
pub const HORIZON_TOLERANCE: f64 = 1e-3;

/// What the bounds of `proofs/verification.md` guarantee for the reference step.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReferenceStep {
    /// dᵢ per joint: ξ̃(0) = −dᵢ, ξ̃̇(0) = 0, σ(0) = σ̄, ρ(0) = ρ̄.
    pub step: Vec<f64>,
    /// s(0) = −w(ξ̃(0), σ(0)) (6).
    pub sliding0: Vec<f64>,
    /// c of (18): E_ρ ≥ c along the motion (`lyapunov::lemma4_window_floor` with the workspace's
    /// λ_m, λ_M), usually astronomically small: the global v_g2 carries the decay where the
    /// window is closed, which `damping` accounts for.
    pub window_floor: f64,
    /// h: U̇ ≤ −h|s|² (`T2.rate-bound`, from c and the sector floor of v_g2).
    pub damping: f64,
    /// μ = h/λ_M: |s(t)| ≤ A e^{−μt}.
    pub sliding_rate: f64,
    /// A = √(λ_M/λ_m)|s(0)|.
    pub sliding_radius: f64,
    /// By when |s| ≤ 1e-3 (s).
    pub horizon_sliding: f64,
    /// By when every |ξ̃ᵢ| ≤ 1e-3 (s).
    pub horizon_error: f64,
    /// By when every σᵢ ≤ 1e-3·σ̄ᵢ (s).
    pub horizon_sigma: f64,
    /// By when every ρᵢ ≤ 1e-3·ρ̄ᵢ (s).
    pub horizon_rho: f64,
}

/// The figures of a design.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DerivedFigures {
    /// minᵢ H1ᵢ / max_q Mᵢᵢ(q): the slowest per-joint decay rate of s over the workspace where
    /// E_ρ = 1 (1/s); the target ω by construction.
    pub upstream_rate_floor: f64,
    /// minᵢ H1ᵢ / λ_M: the rate of |s| that (16)–(17) guarantee where E_ρ = 1 (1/s), whatever
    /// the coupling.
    pub lyapunov_rate: f64,
    /// max_q λ_max(M(q)⁻¹H1): the fastest rate of the damped upstream, where the arm is
    /// lightest (1/s), and where.
    pub fastest_rate: Extreme,
    /// fastest_rate / control rate: what one control period must resolve (the zero-order hold
    /// of ṡ = −a s is monotone for a·dt < 1 and unstable beyond 2).
    pub fastest_rate_per_period: f64,
    /// The guaranteed bounds for the reference step.
    pub reference: ReferenceStep,
}

/// Computes the figures (see the module documentation); `fastest_rate` is the damped
/// upstream's largest rate, found by [`largest_damped_rate`](super::largest_damped_rate).
pub(crate) fn derived_figures(
    bounds: &WorkspaceBounds,
    gains: &UnitingGains,
    g1: &Global,
    g2: &Global,
    steps: &[f64],
    fastest_rate: Extreme,
    control_rate: f64,
) -> DerivedFigures {
    let n = gains.dof();
    let h1 = gains.damping();
    let upstream_rate_floor = (0..n)
        .map(|i| h1[i] / bounds.diagonal[i].max.value)
        .fold(f64::INFINITY, f64::min);
    let lambda_m = bounds.lambda_min.value;
    let lambda_max = bounds.lambda_max.value;
    let lyapunov_rate = h1.iter().fold(f64::INFINITY, |a, h| a.min(*h)) / lambda_max;
    let fastest_rate_per_period = fastest_rate.value / control_rate;

    let down = gains.downstream_windows();
    let up = gains.upstream_windows();
    let k1 = gains.local_gain();
    let xi_tilde: Vec<f64> = steps.iter().map(|d| -d).collect();
    let sigma: Vec<f64> = down.iter().map(|w| w.width()).collect();
    let rho: Vec<f64> = up.iter().map(|w| w.width()).collect();
    let sliding0: Vec<f64> = (0..n)
        .map(|i| {
            let e: f64 = down[i].value(xi_tilde[i], sigma[i]);
            let v: f64 = g1.value(i, xi_tilde[i]);
            // s = ξ̃̇ − w with ξ̃̇ = 0, w = −E K1 ξ̃ + (1 − E) v_g1(ξ̃).
            e * k1[i] * xi_tilde[i] - (1.0 - e) * v
        })
        .collect();
    let s_sq: f64 = sliding0.iter().map(|s| s * s).sum();
    let window_floor = lemma4_window_floor(up, &sliding0, lambda_m, lambda_max);
    let start = CascadeStart {
        s: sliding0.clone(),
        rho,
        xi_tilde,
        sigma,
        // U(0) = ½ s(0)ᵀ M s(0) ≤ ½ λ_M |s(0)|², at the worst starting configuration.
        storage: 0.5 * lambda_max * s_sq,
    };
    let inertia = InertiaRange {
        min: lambda_m,
        max: lambda_max,
    };
    let env = Envelope::new(gains, g1, g2, inertia, &start);
    let tol = Tolerances {
        error: HORIZON_TOLERANCE,
        sliding: HORIZON_TOLERANCE,
        window: HORIZON_TOLERANCE,
    };
    let h = env.horizons(&tol, gains);
    let max = |v: &[f64]| v.iter().fold(0.0f64, |a, x| a.max(*x));
    DerivedFigures {
        upstream_rate_floor,
        lyapunov_rate,
        fastest_rate,
        fastest_rate_per_period,
        reference: ReferenceStep {
            step: steps.to_vec(),
            sliding0,
            window_floor,
            damping: env.damping,
            sliding_rate: env.sliding_rate,
            sliding_radius: env.sliding_radius,
            horizon_sliding: h.sliding,
            horizon_error: max(&h.error),
            horizon_sigma: max(&h.sigma),
            horizon_rho: max(&h.rho),
        },
    }
}
