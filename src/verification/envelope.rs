//! The derived bounds of a closed-loop trajectory: numbers computed from the gains, the global
//! controllers, the range of M's eigenvalues and the initial condition alone, which every
//! solution must respect (`proofs/verification.md` derives each one).
//!
//! - U(t) ≤ U(0) e^{−2ht/λ_M} and |s(t)| ≤ A e^{−μt}, A = √(2U(0)/λ_m), μ = h/λ_M
//!   (obligation `T2.rate-bound`);
//! - |ξ̃_i(t)| ≤ |ξ̃_i(0)| e^{−λ_i t} + A ∫₀ᵗ e^{−λ_i(t−τ)} e^{−μτ} dτ
//!   (obligation `L1.error-envelope`);
//! - the UGB bounds of `proofs/theorem-2.md` step 3 with L = A/μ (obligation `T2.ugb`);
//! - σ_i and ρ_i decay at the derived rates once the error (resp. s) is inside the ball where
//!   the window contracts, and the horizons by which every quantity is below a tolerance
//!   (obligation `T2.horizon`).

use crate::global::Global;
use crate::params::UnitingGains;
use crate::window::AdaptiveWindow;

/// The sector floor β(r) of a built-in global controller: the largest β with |v(x)| ≥ β|x| for
/// every |x| ≤ r (0 ≤ r). −b·tanh(kx/b): b·tanh(kr/b)/r (tanh is concave on x ≥ 0, so |v(x)|/|x|
/// decreases in |x|), k at r = 0; −kx: k; none: 0.
// obligation: T2.rate-bound
pub fn sector_floor(global: &Global, joint: usize, radius: f64) -> f64 {
    match global {
        Global::Tanh(g) => {
            let (b, k) = (g.bound()[joint], g.gain()[joint]);
            if radius == 0.0 {
                k
            } else {
                // b·tanh(kr/b)/r = k·tanh(x)/x, x = kr/b: finite and accurate for tiny r too.
                let x = k * radius / b;
                k * (x.tanh() / x)
            }
        }
        Global::Linear(g) => g.gain()[joint],
        Global::None(_) => 0.0,
    }
}

/// The sector slope of a built-in global controller: the smallest κ with |v(x)| ≤ κ|x| for
/// every x (its slope at 0 for the tanh saturation and the linear gain; 0 for none). It bounds
/// |ṡ| between two samples (the sampling term of `proofs/verification.md`).
pub fn sector_slope(global: &Global, joint: usize) -> f64 {
    match global {
        Global::Tanh(g) => g.gain()[joint],
        Global::Linear(g) => g.gain()[joint],
        Global::None(_) => 0.0,
    }
}

/// The smallest value of E·a + (1 − E)·β over E ∈ [floor, 1]: the guaranteed decay coefficient
/// of a joint whose window value is at least `floor`, with local gain `a` and sector floor `β`.
fn blended_rate(a: f64, beta: f64, floor: f64) -> f64 {
    a.min(floor * a + (1.0 - floor) * beta)
}

/// ∫₀ᵗ e^{−λ(t−τ)} e^{−μτ} dτ for λ, μ > 0, t ≥ 0, without overflow or cancellation:
/// e^{−at}(1 − e^{−(b−a)t})/(b − a) with a = min, b = max; t e^{−at} when they are equal.
fn convolution(lambda: f64, mu: f64, t: f64) -> f64 {
    let (a, b) = (lambda.min(mu), lambda.max(mu));
    let d = b - a;
    let tail = (-a * t).exp();
    if d * t < 1e-12 {
        t * tail
    } else {
        tail * (-(-d * t).exp_m1()) / d
    }
}

/// The range [λ_m, λ_M] of M's eigenvalues along the motion (a constant M: its extreme
/// eigenvalues).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InertiaRange {
    /// λ_m > 0.
    pub min: f64,
    /// λ_M ≥ λ_m.
    pub max: f64,
}

impl InertiaRange {
    /// The range of the symmetric matrix `m`'s eigenvalues.
    pub fn of(m: &nalgebra::DMatrix<f64>) -> Self {
        let e = m.symmetric_eigenvalues();
        Self {
            min: e.min(),
            max: e.max(),
        }
    }

    /// The smallest range containing both.
    pub fn union(self, other: Self) -> Self {
        Self {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }
}

/// The initial condition in the cascade's coordinates: z₁(0) = (s, ρ), z₂(0) = (ξ̃, σ), and
/// U(0) = ½ s(0)ᵀ M(ξ(0)) s(0).
#[derive(Clone, Debug, PartialEq)]
pub struct CascadeStart {
    /// s(0).
    pub s: Vec<f64>,
    /// ρ(0) ≥ 0.
    pub rho: Vec<f64>,
    /// ξ̃(0).
    pub xi_tilde: Vec<f64>,
    /// σ(0) ≥ 0.
    pub sigma: Vec<f64>,
    /// U(0).
    pub storage: f64,
}

/// Tolerances of convergence: the ball that "converged" means.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// |ξ̃_i| (rad or m).
    pub error: f64,
    /// |s|₂ (rad/s or m/s).
    pub sliding: f64,
    /// σ_i / σ̄_i and ρ_i / ρ̄_i.
    pub window: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Self {
            error: 1e-6,
            sliding: 1e-6,
            window: 1e-6,
        }
    }
}

/// When each quantity is guaranteed inside its tolerance, from then on (s).
#[derive(Clone, Debug, PartialEq)]
pub struct Horizons {
    /// |s|₂ ≤ tolerance.
    pub sliding: f64,
    /// |ξ̃_i| ≤ tolerance, per joint.
    pub error: Vec<f64>,
    /// σ_i ≤ tolerance·σ̄_i, per joint.
    pub sigma: Vec<f64>,
    /// ρ_i ≤ tolerance·ρ̄_i, per joint.
    pub rho: Vec<f64>,
}

impl Horizons {
    /// The largest: by then everything has converged.
    pub fn all(&self) -> f64 {
        self.error
            .iter()
            .chain(&self.sigma)
            .chain(&self.rho)
            .fold(self.sliding, |m, x| m.max(*x))
    }

    /// The largest of the upstream's (s and ρ).
    pub fn upstream(&self) -> f64 {
        self.rho.iter().fold(self.sliding, |m, x| m.max(*x))
    }
}

/// Per joint: what the window needs to contract, and how fast it then does.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Contraction {
    /// The error (or |s|) below which E ≥ √(c₃/c₂): w̄·√(ln(c₂/c₃)).
    radius: f64,
    /// The rate of decay of the state there: √(c₂c₃) − c₃ > 0.
    rate: f64,
}

fn contraction(w: &AdaptiveWindow) -> Contraction {
    let (c2, c3) = (w.contraction_rate(), w.expansion_rate());
    Contraction {
        radius: w.width() * w.growth_threshold().sqrt(),
        rate: (c2 * c3).sqrt() - c3,
    }
}

/// The derived bounds of one closed-loop trajectory (see the module documentation).
#[derive(Clone, Debug, PartialEq)]
// obligation: T2.rate-bound
// obligation: L1.error-envelope
// obligation: T2.horizon
pub struct Envelope {
    /// U(0).
    pub storage0: f64,
    /// h: U̇ ≤ −h|s|² along the motion.
    pub damping: f64,
    /// λ_M.
    pub lambda_max: f64,
    /// A = √(2U(0)/λ_m): |s(t)|₂ ≤ A for all t.
    pub sliding_radius: f64,
    /// μ = h/λ_M: the decay rate of |s|.
    pub sliding_rate: f64,
    /// L = A/μ ≥ ∫₀^∞ |s|₂.
    pub sliding_integral: f64,
    /// |ξ̃_i(0)|.
    pub error0: Vec<f64>,
    /// X_i = |ξ̃_i(0)| + L ≥ sup |ξ̃_i| (Lemma 1).
    pub error_radius: Vec<f64>,
    /// λ_i: d|ξ̃_i|/dt ≤ −λ_i|ξ̃_i| + |s_i|.
    pub error_rate: Vec<f64>,
    /// max(σ_i(0), σ*(X_i)) ≥ sup σ_i.
    pub sigma_bound: Vec<f64>,
    /// max(ρ_i(0), ρ*(A)) ≥ sup ρ_i (Lemma 3's gain).
    pub rho_bound: Vec<f64>,
    sigma_contraction: Vec<Contraction>,
    rho_contraction: Vec<Contraction>,
    /// When the error bound enters σ's contraction radius, per joint.
    sigma_onset: Vec<f64>,
    /// When the bound on |s| enters ρ's contraction radius, per joint.
    rho_onset: Vec<f64>,
}

impl Envelope {
    /// The bounds of the trajectory of the closed loop with `gains`, global controllers
    /// `g1` (v_g1) and `g2` (v_g2), M's eigenvalues in `inertia`, from `start`.
    ///
    /// Assumes what Theorem 2 does: validated gains, sector-abiding globals (the built-ins
    /// are), 0 < λ_m ≤ λ_M, ρ(0), σ(0) ≥ 0, and a passive model.
    pub fn new(
        gains: &UnitingGains,
        g1: &Global,
        g2: &Global,
        inertia: InertiaRange,
        start: &CascadeStart,
    ) -> Self {
        let n = gains.dof();
        let up = gains.upstream_windows();
        let down = gains.downstream_windows();
        let radius = (2.0 * start.storage / inertia.min).sqrt();
        // U̇ ≤ −Σ (E_ρ,i H1_i + (1 − E_ρ,i) β2_i) s_i² with E_ρ,i ≥ exp(−A²/(2ρ̄_i²)).
        let damping = (0..n)
            .map(|i| {
                let floor = (-radius * radius / (2.0 * up[i].width().powi(2))).exp();
                blended_rate(gains.damping()[i], sector_floor(g2, i, radius), floor)
            })
            .fold(f64::INFINITY, f64::min);
        let rate = damping / inertia.max;
        let integral = if radius == 0.0 { 0.0 } else { radius / rate };
        let error0: Vec<f64> = start.xi_tilde.iter().map(|x| x.abs()).collect();
        let error_radius: Vec<f64> = error0.iter().map(|x| x + integral).collect();
        let error_rate = (0..n)
            .map(|i| {
                let x = error_radius[i];
                let floor = (-x * x / (2.0 * down[i].width().powi(2))).exp();
                blended_rate(gains.local_gain()[i], sector_floor(g1, i, x), floor)
            })
            .collect();
        let sigma_bound = (0..n)
            .map(|i| start.sigma[i].max(down[i].ceiling(error_radius[i])))
            .collect();
        let rho_bound = (0..n)
            .map(|i| start.rho[i].max(up[i].ceiling(radius)))
            .collect();
        let mut env = Self {
            storage0: start.storage,
            damping,
            lambda_max: inertia.max,
            sliding_radius: radius,
            sliding_rate: rate,
            sliding_integral: integral,
            error0,
            error_radius,
            error_rate,
            sigma_bound,
            rho_bound,
            sigma_contraction: down.iter().map(contraction).collect(),
            rho_contraction: up.iter().map(contraction).collect(),
            sigma_onset: Vec::new(),
            rho_onset: Vec::new(),
        };
        env.sigma_onset = (0..n)
            .map(|i| env.error_time(i, env.sigma_contraction[i].radius))
            .collect();
        env.rho_onset = (0..n)
            .map(|i| env.sliding_time(env.rho_contraction[i].radius))
            .collect();
        env
    }

    /// U(0) e^{−2ht/λ_M} ≥ U(t).
    pub fn storage(&self, t: f64) -> f64 {
        self.storage0 * (-2.0 * self.sliding_rate * t).exp()
    }

    /// A e^{−μt} ≥ |s(t)|₂.
    pub fn sliding(&self, t: f64) -> f64 {
        self.sliding_radius * (-self.sliding_rate * t).exp()
    }

    /// The bound on |ξ̃_i(t)|: |ξ̃_i(0)| e^{−λ_i t} + A ∫₀ᵗ e^{−λ_i(t−τ)} e^{−μτ} dτ, and never
    /// above X_i.
    pub fn error(&self, joint: usize, t: f64) -> f64 {
        let lambda = self.error_rate[joint];
        let forced = if self.sliding_radius == 0.0 {
            0.0
        } else {
            self.sliding_radius * convolution(lambda, self.sliding_rate, t)
        };
        (self.error0[joint] * (-lambda * t).exp() + forced).min(self.error_radius[joint])
    }

    /// A bound on |ξ̃_i(τ)| for every τ ≥ t, nonincreasing in t: (|ξ̃_i(0)| + A t) e^{−a t},
    /// a = min(λ_i, μ), past its maximum (it dominates [`Envelope::error`]). With a = 0 (a rate
    /// that underflowed: e or c below the smallest f64 with a zero sector floor) there is no
    /// decay to bound by: the tail is |ξ̃_i(0)| if A = 0 and +∞ otherwise, never NaN.
    ///
    /// A rate so small that the tail's peak 1/a − |ξ̃_i(0)|/A overflows (a subnormal a), or a
    /// product ∞·0 at a huge t, gives +∞: a bound that holds, never NaN (campaign seed 2026,
    /// cases 3418 and 3876: with a subnormal a the peak was +∞, the tail NaN, and the onset of
    /// σ's decay came out as 0 s, so a correct controller was reported failing `T2.horizon`).
    fn error_tail(&self, joint: usize, t: f64) -> f64 {
        let a = self.error_rate[joint].min(self.sliding_rate);
        let (x0, amp) = (self.error0[joint], self.sliding_radius);
        if a <= 0.0 {
            return if amp > 0.0 { f64::INFINITY } else { x0 };
        }
        let peak = if amp > 0.0 {
            (1.0 / a - x0 / amp).max(0.0)
        } else {
            0.0
        };
        if !peak.is_finite() {
            return f64::INFINITY;
        }
        let t = t.max(peak);
        let tail = (x0 + amp * t) * (-a * t).exp();
        if tail.is_nan() { f64::INFINITY } else { tail }
    }

    /// The time from which [`Envelope::error_tail`] ≤ `level` (bisection on the decreasing
    /// part); +∞ where the tail does not decay (a = 0: no finite horizon).
    fn error_time(&self, joint: usize, level: f64) -> f64 {
        if self.error_tail(joint, 0.0) <= level {
            return 0.0;
        }
        if self.error_rate[joint].min(self.sliding_rate) <= 0.0 {
            return f64::INFINITY;
        }
        let mut hi = 1.0;
        while self.error_tail(joint, hi) > level {
            hi *= 2.0;
            if !hi.is_finite() {
                return f64::INFINITY;
            }
        }
        let mut lo = 0.0;
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.error_tail(joint, mid) > level {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo <= 1e-12 * hi {
                break;
            }
        }
        hi
    }

    /// The time from which A e^{−μt} ≤ `level`.
    fn sliding_time(&self, level: f64) -> f64 {
        if self.sliding_radius <= level {
            0.0
        } else {
            (self.sliding_radius / level).ln() / self.sliding_rate
        }
    }

    /// The bound on σ_i(t): σ_i's UGB bound until the error bound enters the contraction
    /// radius at t_c, then the bound times e^{−r(t − t_c)}.
    pub fn sigma(&self, joint: usize, t: f64) -> f64 {
        let c = self.sigma_contraction[joint];
        decayed(self.sigma_bound[joint], c.rate, t - self.sigma_onset[joint])
    }

    /// The bound on ρ_i(t): as [`Envelope::sigma`] with s's bound and ρ's window.
    pub fn rho(&self, joint: usize, t: f64) -> f64 {
        let c = self.rho_contraction[joint];
        decayed(self.rho_bound[joint], c.rate, t - self.rho_onset[joint])
    }

    /// The horizons by which each quantity is inside `tol` for good.
    pub fn horizons(&self, tol: &Tolerances, gains: &UnitingGains) -> Horizons {
        let n = self.error0.len();
        let window_time = |bound: f64, width: f64, c: Contraction, onset: f64| {
            let level = tol.window * width;
            if bound <= level {
                0.0
            } else {
                onset + (bound / level).ln() / c.rate
            }
        };
        let down = gains.downstream_windows();
        let up = gains.upstream_windows();
        Horizons {
            sliding: self.sliding_time(tol.sliding),
            error: (0..n).map(|i| self.error_time(i, tol.error)).collect(),
            sigma: (0..n)
                .map(|i| {
                    let c = self.sigma_contraction[i];
                    window_time(self.sigma_bound[i], down[i].width(), c, self.sigma_onset[i])
                })
                .collect(),
            rho: (0..n)
                .map(|i| {
                    let c = self.rho_contraction[i];
                    window_time(self.rho_bound[i], up[i].width(), c, self.rho_onset[i])
                })
                .collect(),
        }
    }
}

/// Which tolerance balls a state is confined to for good, by the bounds derived from it
/// ([`Envelope::confines`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Confinement {
    /// Every quantity: |s|, |ξ̃_i|, σ_i, ρ_i.
    pub all: bool,
    /// The upstream: |s| and ρ_i.
    pub upstream: bool,
    /// ρ_i alone.
    pub rho: bool,
}

impl Envelope {
    /// Whether the bounds of this envelope, made from the state at some time t, keep the state
    /// inside the tolerance balls for every time after t: A ≤ tol (|s| ≤ A for good),
    /// X_i ≤ tol (|ξ̃_i| ≤ X_i), max(σ_i(t), σ*(X_i)) and max(ρ_i(t), ρ*(A)) below theirs, each
    /// judged by `within(value, level)`. The bounds are uniform in the initial time, so an
    /// envelope made from the state at t bounds the motion from t on (`proofs/verification.md`,
    /// "Inside for good").
    pub fn confines(
        &self,
        tol: &Tolerances,
        gains: &UnitingGains,
        within: impl Fn(f64, f64) -> bool,
    ) -> Confinement {
        let n = self.error0.len();
        let rho = (0..n).all(|i| {
            within(
                self.rho_bound[i],
                tol.window * gains.upstream_windows()[i].width(),
            )
        });
        let upstream = rho && within(self.sliding_radius, tol.sliding);
        let all = upstream
            && (0..n).all(|i| {
                within(self.error_radius[i], tol.error)
                    && within(
                        self.sigma_bound[i],
                        tol.window * gains.downstream_windows()[i].width(),
                    )
            });
        Confinement { all, upstream, rho }
    }
}

/// `bound` until `elapsed` ≥ 0, then `bound`·e^{−rate·elapsed}.
fn decayed(bound: f64, rate: f64, elapsed: f64) -> f64 {
    if elapsed <= 0.0 {
        bound
    } else {
        bound * (-rate * elapsed).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::global::{GlobalRole, GlobalSpec};
    use crate::params::GainSpec;

    /// The gains of these tests (K2 = 10, K3 = 2, H1 = 3, H2 = 8, H3 = 2, ρ̄ = 0.5) with K1 and σ̄
    /// given, on `n` joints.
    fn gains(k1: f64, sigma_bar: f64, n: usize) -> UnitingGains {
        GainSpec {
            k1: k1.into(),
            k2: 10.0.into(),
            k3: 2.0.into(),
            h1: 3.0.into(),
            h2: 8.0.into(),
            h3: 2.0.into(),
            sigma_bar: sigma_bar.into(),
            rho_bar: 0.5.into(),
        }
        .validate(n)
        .unwrap()
    }

    /// `L1.error-envelope`: the convolution integral of the envelope against its closed forms.
    #[test]
    fn convolution_matches_its_closed_forms() {
        let exact = |l: f64, m: f64, t: f64| ((-m * t).exp() - (-l * t).exp()) / (l - m);
        for (l, m, t) in [
            (2.0, 0.5, 3.0),
            (0.5, 2.0, 3.0),
            (1.0, 1.0 + 1e-9, 2.0),
            // Equal rates: t e^{-λt}.
            (1.0, 1.0, 2.0),
            (4.0, 4.0, 0.5),
        ] {
            let c = convolution(l, m, t);
            let e = if (l - m).abs() < 1e-6 {
                t * (-l * t).exp()
            } else {
                exact(l, m, t)
            };
            assert!((c - e).abs() <= 1e-9 * e, "{l} {m} {t}: {c} vs {e}");
        }
        // No overflow far out.
        assert!(convolution(50.0, 1e-3, 1e6).is_finite());
    }

    /// `T2.rate-bound`: the sector floor β2 of the rate h bounds the built-ins from below, and
    /// is the largest such floor.
    #[test]
    fn sector_floor_bounds_the_built_ins_from_below() {
        let tanh = GlobalSpec::Tanh {
            bound: 2.0.into(),
            gain: 5.0.into(),
        }
        .build(GlobalRole::Upstream, 1)
        .unwrap();
        for r in [0.0, 1e-12, 0.1, 1.0, 10.0, 1e6] {
            let beta = sector_floor(&tanh, 0, r);
            for k in 0..=100 {
                let x = r * k as f64 / 100.0;
                let v: f64 = crate::global::GlobalController::value(&tanh, 0, x);
                assert!(v.abs() >= beta * x * (1.0 - 1e-12), "r {r} x {x}");
            }
            // And it is attained at |x| = r (the largest such β).
            if r > 0.0 {
                let v: f64 = crate::global::GlobalController::value(&tanh, 0, r);
                assert!((v.abs() - beta * r).abs() <= 1e-12 * v.abs().max(1e-300));
            }
        }
    }

    /// The sector slope bounds |v(x)| ≤ κ|x| for every x and is the smallest such κ (v's slope
    /// at 0) for the tanh saturation and the linear gain, per joint; 0 without a global
    /// controller. It bounds |ṡ| between samples.
    #[test]
    fn the_sector_slope_is_the_smallest_upper_slope() {
        let tanh = GlobalSpec::Tanh {
            bound: vec![2.0, 0.5].into(),
            gain: vec![5.0, 3.0].into(),
        }
        .build(GlobalRole::Upstream, 2)
        .unwrap();
        let linear = GlobalSpec::Linear {
            gain: vec![4.0, 0.25].into(),
        }
        .build(GlobalRole::Upstream, 2)
        .unwrap();
        for (g, slopes) in [(&tanh, [5.0, 3.0]), (&linear, [4.0, 0.25])] {
            for (joint, slope) in slopes.into_iter().enumerate() {
                assert_eq!(sector_slope(g, joint), slope);
                for x in [1e-9, 0.01, 0.3, 1.0, 7.0, 1e6] {
                    let v: f64 = crate::global::GlobalController::value(g, joint, x);
                    assert!(
                        v.abs() <= slope * x * (1.0 + 4.0 * f64::EPSILON),
                        "joint {joint} x {x}"
                    );
                }
                // The smallest: near 0 the ratio comes within 1e-6 of it.
                let v: f64 = crate::global::GlobalController::value(g, joint, 1e-7);
                assert!(v.abs() >= slope * 1e-7 * (1.0 - 1e-6), "joint {joint}");
            }
        }
        assert_eq!(sector_slope(&Global::None(crate::global::NoGlobal), 1), 0.0);
    }

    /// The guaranteed decay coefficient min over E ∈ [floor, 1] of E·a + (1 − E)·β: at E = 1
    /// (a) or at E = floor, whichever is smaller.
    #[test]
    fn the_blended_rate_is_the_worst_window_value() {
        assert_eq!(blended_rate(2.0, 0.5, 0.25), 0.25 * 2.0 + 0.75 * 0.5);
        assert_eq!(blended_rate(2.0, 3.0, 0.25), 2.0);
        assert_eq!(blended_rate(2.0, 0.5, 1.0), 2.0);
        assert_eq!(blended_rate(3.0, 0.0, 0.0), 0.0);
    }

    /// `T2.ugas` (inside for good): a state deep inside the balls is confined there by the
    /// bounds derived from it; a state inside the balls whose derived bounds are not (|ξ̃| just
    /// below its tolerance, while the s still to come can push it out by up to L = A/μ) is not
    /// certified, though the upstream is; and an |s| above its tolerance confines nothing.
    #[test]
    fn confinement_needs_the_derived_bounds_inside_the_balls() {
        let gains = gains(2.0, 0.1, 1);
        let none = Global::None(crate::global::NoGlobal);
        let tol = Tolerances::default();
        let within = |x: f64, level: f64| x <= level;
        let confines_windows = |s: f64, xi: f64, sigma: f64, rho: f64| {
            let start = CascadeStart {
                s: vec![s],
                rho: vec![rho],
                xi_tilde: vec![xi],
                sigma: vec![sigma],
                storage: 0.5 * s * s,
            };
            Envelope::new(
                &gains,
                &none,
                &none,
                InertiaRange { min: 1.0, max: 1.0 },
                &start,
            )
            .confines(&tol, &gains, within)
        };
        let confines = |s: f64, xi: f64| confines_windows(s, xi, 0.0, 0.0);
        let deep = confines(0.0, 1e-9);
        assert!(deep.all && deep.upstream && deep.rho, "{deep:?}");
        // A = 1e-7, L = A/μ ≥ 1e-7/3: X = 0.99e-6 + L > 1e-6.
        let edge = confines(1e-7, 0.99e-6);
        assert!(!edge.all && edge.upstream && edge.rho, "{edge:?}");
        let out = confines(2e-6, 0.0);
        assert!(!out.all && !out.upstream, "{out:?}");
        // The windows' levels are the tolerance times each window's width: ρ̄ = 0.5 gives
        // 5e-7, σ̄ = 0.1 gives 1e-7 (a level of tol/width or tol + width would let these in).
        let rho_in = confines_windows(0.0, 1e-9, 0.0, 4e-7);
        assert!(rho_in.all && rho_in.rho, "{rho_in:?}");
        let rho_out = confines_windows(0.0, 1e-9, 0.0, 1e-6);
        assert!(
            !rho_out.rho && !rho_out.upstream && !rho_out.all,
            "{rho_out:?}"
        );
        let sigma_in = confines_windows(0.0, 1e-9, 0.9e-7, 0.0);
        assert!(sigma_in.all, "{sigma_in:?}");
        let sigma_out = confines_windows(0.0, 1e-9, 1e-6, 0.0);
        assert!(sigma_out.upstream && !sigma_out.all, "{sigma_out:?}");
    }

    /// `T2.horizon`: with no global controller (β = 0) and a window whose floor e underflows
    /// (|ξ̃(0)| = 10, σ̄ = 0.01: e = exp(−5·10⁵) = 0), the error rate λ is 0: no finite horizon.
    /// Before, the tail (x₀ + A·∞)·exp(−0·∞) was NaN and the bisection returned 6e-61 s, so a
    /// correct controller was reported failing its horizon. Now the horizon is +∞, every bound
    /// is finite, and none is NaN.
    #[test]
    fn no_decay_means_no_finite_horizon_not_nan() {
        let gains = gains(2.0, 0.01, 1);
        let none = Global::None(crate::global::NoGlobal);
        for s in [0.0, 1.0] {
            let start = CascadeStart {
                s: vec![s],
                rho: vec![0.0],
                xi_tilde: vec![10.0],
                sigma: vec![0.0],
                storage: 0.5 * s * s,
            };
            let env = Envelope::new(
                &gains,
                &none,
                &none,
                InertiaRange { min: 1.0, max: 1.0 },
                &start,
            );
            assert_eq!(env.error_rate[0], 0.0);
            let h = env.horizons(&Tolerances::default(), &gains);
            assert_eq!(h.error[0], f64::INFINITY, "{h:?}");
            assert_eq!(h.all(), f64::INFINITY);
            for t in [0.0, 1.0, 1e3, 1e300] {
                let e = env.error(0, t);
                assert!(e.is_finite() && e >= 10.0 * (1.0 - 1e-15), "{t}: {e}");
                assert!(!env.sigma(0, t).is_nan() && !env.rho(0, t).is_nan());
            }
        }
    }

    /// `T2.horizon`: a subnormal error rate (e K1 with e = 1e-310) and s(0) ≠ 0: the tail's
    /// peak 1/a overflows; the tail is +∞ and σ's decay never starts (its envelope stays at
    /// its bound), where it used to start at t = 0 (NaN tail, bisection to 0).
    #[test]
    fn a_subnormal_error_rate_never_starts_the_window_decay() {
        let gains = gains(1.0, 0.1, 1);
        let none = Global::None(crate::global::NoGlobal);
        let start = CascadeStart {
            s: vec![1e-3],
            rho: vec![0.0],
            xi_tilde: vec![2.0],
            sigma: vec![0.05],
            storage: 0.5e-6,
        };
        let mut env = Envelope::new(
            &gains,
            &none,
            &none,
            InertiaRange { min: 1.0, max: 1.0 },
            &start,
        );
        env.error_rate[0] = 1e-310;
        env.sigma_onset[0] = env.error_time(0, env.sigma_contraction[0].radius);
        assert_eq!(env.error_tail(0, 0.0), f64::INFINITY);
        assert_eq!(env.sigma_onset[0], f64::INFINITY);
        for t in [0.0, 1.0, 1e6] {
            assert_eq!(env.sigma(0, t), env.sigma_bound[0], "{t}");
        }
    }

    /// `T2.horizon`: at the horizons every bound is below its tolerance.
    #[test]
    fn horizons_put_every_bound_below_its_tolerance() {
        let gains = gains(2.0, 0.1, 2);
        let g = |role| {
            GlobalSpec::Tanh {
                bound: 1.0.into(),
                gain: 2.0.into(),
            }
            .build(role, 2)
            .unwrap()
        };
        let start = CascadeStart {
            s: vec![1.0, -2.0],
            rho: vec![0.5, 0.0],
            xi_tilde: vec![3.0, -0.01],
            sigma: vec![0.2, 1.0],
            storage: 0.5 * (1.0 + 4.0 * 2.0),
        };
        let env = Envelope::new(
            &gains,
            &g(GlobalRole::Downstream),
            &g(GlobalRole::Upstream),
            InertiaRange { min: 1.0, max: 2.0 },
            &start,
        );
        let tol = Tolerances::default();
        let h = env.horizons(&tol, &gains);
        assert!(h.all().is_finite() && h.all() > 0.0);
        for i in 0..2 {
            for k in 0..50 {
                let t = h.error[i] * (1.0 + k as f64 / 10.0);
                assert!(
                    env.error(i, t) <= tol.error * (1.0 + 1e-9),
                    "error {i} at {t}"
                );
            }
            let t = h.sigma[i];
            assert!(env.sigma(i, t) <= tol.window * 0.1 * (1.0 + 1e-9));
            let t = h.rho[i];
            assert!(env.rho(i, t) <= tol.window * 0.5 * (1.0 + 1e-9));
        }
        assert!(env.sliding(h.sliding) <= tol.sliding * (1.0 + 1e-12));
        // The bounds start at the initial values or above.
        assert!(env.sliding(0.0) >= (1.0f64 + 4.0).sqrt());
        assert!((env.error(0, 0.0) - 3.0).abs() < 1e-15);
        assert!(env.sigma(1, 0.0) >= 1.0 && env.rho(0, 0.0) >= 0.5);
    }

    /// What the derived quantities claim, each against an independent computation (the
    /// mutation run of issue 11 found them pinned only by the closed-loop suites):
    /// - `T2.rate-bound`: U's envelope squares to s's: U(0)e^{−2μt} = λ_m·(A e^{−μt})²/2,
    ///   A = √(2U(0)/λ_m);
    /// - `L1.error-envelope`: the tail is sup over τ ≥ t of (|ξ̃(0)| + Aτ)e^{−aτ}, a = min(λ, μ)
    ///   (sampled densely), and dominates the error envelope;
    /// - `T2.horizon`: the tail's time (the onset of σ's decay) is the first time the tail is ≤
    ///   the level (0 where it starts below); at the contraction radius the frozen window's
    ///   rate c₂E − c₃ is the contraction rate: E = √(c₃/c₂) at state 0, where
    ///   E(x, w) = exp(−x²/(2(w² + w̄²))) is smallest, and larger at any other state.
    #[test]
    fn the_derived_quantities_are_what_they_claim() {
        let gains = GainSpec {
            k1: [2.0, 0.7].into(),
            k2: [10.0, 6.0].into(),
            k3: [2.0, 1.5].into(),
            h1: 3.0.into(),
            h2: 8.0.into(),
            h3: 2.0.into(),
            sigma_bar: [0.1, 0.4].into(),
            rho_bar: 0.5.into(),
        }
        .validate(2)
        .unwrap();
        let g = |role| {
            GlobalSpec::Tanh {
                bound: 1.0.into(),
                gain: 2.0.into(),
            }
            .build(role, 2)
            .unwrap()
        };
        let start = CascadeStart {
            s: vec![1.0, -2.0],
            rho: vec![0.5, 0.0],
            xi_tilde: vec![3.0, -0.01],
            sigma: vec![0.2, 1.0],
            storage: 0.5 * (1.0 + 4.0 * 2.0),
        };
        let range = InertiaRange { min: 1.5, max: 2.0 };
        let env = Envelope::new(
            &gains,
            &g(GlobalRole::Downstream),
            &g(GlobalRole::Upstream),
            range,
            &start,
        );
        let close = |a: f64, b: f64, rel: f64| (a - b).abs() <= rel * b.abs();
        for t in [0.0, 0.3, 2.0, 11.0] {
            let s = env.sliding(t);
            assert!(
                close(env.storage(t), range.min * s * s / 2.0, 1e-12),
                "U at {t}"
            );
        }
        assert!(env.storage(1.0) < env.storage(0.0));
        for joint in 0..2 {
            let a = env.error_rate[joint].min(env.sliding_rate);
            let (x0, amp) = (env.error0[joint], env.sliding_radius);
            let sup_from = |t: f64| {
                (0..=20_000)
                    .map(|k| t + k as f64 * (40.0 / a) / 20_000.0)
                    .map(|tau| (x0 + amp * tau) * (-a * tau).exp())
                    .fold(0.0, f64::max)
            };
            for t in [0.0, 0.5 / a, 1.0 / a, 3.0 / a] {
                let tail = env.error_tail(joint, t);
                assert!(
                    close(tail, sup_from(t), 1e-6),
                    "tail {joint} at {t}: {tail}"
                );
                assert!(
                    tail >= env.error(joint, t) * (1.0 - 1e-12),
                    "tail under the envelope"
                );
            }
            for level in [0.5 * x0, 1e-3, 1e-6] {
                let t = env.error_time(joint, level);
                assert!(t > 0.0 && t.is_finite(), "time {joint} {level}: {t}");
                assert!(env.error_tail(joint, t) <= level * (1.0 + 1e-9));
                assert!(
                    env.error_tail(joint, t * (1.0 - 1e-6)) > level,
                    "not the first time"
                );
            }
            assert_eq!(env.error_time(joint, 2.0 * env.error_tail(joint, 0.0)), 0.0);
        }
        // No decay to bound by (a = 0): the tail is +∞ under a forcing A > 0, |ξ̃(0)| without.
        let mut frozen = env.clone();
        frozen.error_rate[0] = 0.0;
        assert_eq!(frozen.error_tail(0, 1.0), f64::INFINITY);
        assert_eq!(frozen.error_time(0, 1e-3), f64::INFINITY);
        frozen.sliding_radius = 0.0;
        assert_eq!(frozen.error_tail(0, 1.0), env.error0[0]);
        for w in gains
            .downstream_windows()
            .iter()
            .chain(gains.upstream_windows())
        {
            let c = contraction(w);
            let (c2, c3) = (w.contraction_rate(), w.expansion_rate());
            let e: f64 = w.value(c.radius, 0.0);
            assert!(close(e, (c3 / c2).sqrt(), 1e-12), "E at the radius: {e}");
            assert!(close(c.rate, c2 * e - c3, 1e-12), "the rate {}", c.rate);
            assert!(w.value(c.radius, 0.5 * w.width()) > e);
        }
    }
}
