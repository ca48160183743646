//! What every monitor returns ([`MonitorReport`]), and the tolerances the crate's own runs use.

/// The allowance beyond rounding of the pointwise check of (17) in the simulator's monitors:
/// none. Its rounding is bounded by the derived τ of
/// [`upstream_margin`](crate::kernels::tolerance::upstream_margin), which every report carries
/// (obligation `F.monitor-rounding`), so that a reported violation is one in exact arithmetic
/// on the controller's own values. (Until 0.2 this was a fixed relative 1e-9.)
pub const POINTWISE_REL_TOL: f64 = 0.0;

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
