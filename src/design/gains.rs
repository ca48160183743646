//! The gain design: gains of Theorem 2 computed from the robot's workspace bounds, its torque
//! limits and a target bandwidth, each rule with its reason (`docs/guide.md`, "Choosing gains").
//!
//! With ω = 2π·f_b the target bandwidth (rad/s), per joint i:
//!
//! | gain | rule | why |
//! |---|---|---|
//! | H1ᵢ | ω_u · max_q Mᵢᵢ(q) | near s = 0, (10a) gives joint i the decay rate H1ᵢE_ρ/Mᵢᵢ(q): ≥ ω_u at every q of the workspace where E_ρ ≈ 1 (H1 = 20·Mᵢᵢ(0) gave a rate far below 20/s where the arm reaches out) |
//! | ω_u | min(ω, 0.5·f_c/κ_u) | κ_u = max_q λ_max(M⁻¹D)/1, D = diag(max Mᵢᵢ): the damped upstream's fastest rate is ω_u·κ_u, where the arm is lightest; at most [`MAX_RATE_PER_PERIOD`] per control period 1/f_c |
//! | K1 | ω/2 | the error decays at K1 (10c) once s has: half the upstream rate keeps the cascade's upstream the faster loop |
//! | K2, K3 | ω, ω/4 | σ opens at up to K3 far away and closes at up to K2 − K3 near the goal; K2/K3 = 4: the window grows where \|ξ̃\| > 1.67√(σ̄² + σ²) |
//! | H2, H3 | ω/2, ω/10 | the same for ρ, slower than the upstream it blends |
//! | dᵢ | min(1, half the joint's range) (rad or m) | the reference step: 1 rad, or what the range allows (a 4 cm finger) |
//! | v_g1 bound b1ᵢ | min(K1·dᵢ/10, v_maxᵢ/2) | the speed at which a distant goal is approached: the reference step in about 10/K1 s, at most half the URDF velocity limit |
//! | v_g1 slope | K1/4 | below K1 (Section IV-A's 0 < K_g ≪ K1), and saturated at the reference step (tanh(2.5) = 0.99 of b1) |
//! | σ̄ᵢ | b1ᵢ/K1 | where the local command K1ξ̃ equals the global speed b1: the two agree at the window's edge, and the reference step is 10σ̄ away, where E_σ ≈ 0 |
//! | v_g2 bound b2ᵢ | (τᵢ − max_q \|gᵢ(q)\|)/2 | half the torque left after gravity compensation goes to feedback, half stays for the reference motion's M ξ̈_r + C ξ̇_r; without a torque limit 2·H1ᵢ·b1ᵢ |
//! | v_g2 slope | H1ᵢ | for small s, v_g2 ≈ −H1 s: the upstream damps at H1 whatever E_ρ is |
//! | ρ̄ᵢ | b2ᵢ/(2·H1ᵢ) | the local damping E_ρH1s peaks at H1ρ̄e^{−1/2} < b2: where H1\|s\| would exceed b2 the window hands over to v_g2 |
//!
//! The torque u = M ξ̈_r + C ξ̇_r + g + v is bounded by none of these (the README, "What the
//! crate does not do"): the rules leave room for the model part, and `tests/design.rs` checks on
//! the shipped robots and on random trees that the reference step stays within the limits.

use super::bounds::{
    Extreme, JointRange, SearchOptions, WorkspaceBounds, largest_damped_rate, workspace_bounds,
};
use super::error::DesignError;
use super::figures::{DerivedFigures, derived_figures};
use crate::dynamics::TreeModel;
use crate::global::{GlobalRole, GlobalSpec};
use crate::params::GainSpec;
use serde::Serialize;
use std::f64::consts::PI;

/// The largest rate of the damped upstream, times the control period, that the design allows:
/// with the torque held over a period, ṡ = −a s becomes s ← (1 − a·dt)s, which is monotone
/// for a·dt < 1 and unstable beyond 2; 0.5 leaves room for the windows, the Coriolis terms and
/// the integration of the plant.
pub const MAX_RATE_PER_PERIOD: f64 = 0.5;

/// What the design aims at.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DesignTargets {
    /// f_b (Hz), finite and > 0: every joint's upstream rate is at least ω = 2π·f_b over the
    /// workspace. Default 3 Hz (ω = 18.8/s).
    pub bandwidth: f64,
    /// Torque limits (N·m or N), one per joint, finite and > 0; `None`: the URDF effort limits
    /// (a joint without one is unlimited).
    pub torque_limit: Option<Vec<f64>>,
    /// The rate (Hz) of the control loop the gains are for, finite and > 0 (default 1000):
    /// the fastest upstream rate is reported per period at this rate.
    pub control_rate: f64,
    /// How the workspace is searched.
    pub search: SearchOptions,
}

impl DesignTargets {
    /// Where the torque limits come from, in words.
    pub fn limits_source(&self) -> &'static str {
        if self.torque_limit.is_some() {
            "the torque limits given"
        } else {
            "the URDF effort limits"
        }
    }
}

impl GainDesign {
    /// The design in one line: what made it and what it aimed at.
    pub fn provenance(&self) -> String {
        let t = &self.targets;
        format!(
            "gain design (ava_control::design, as `ava gains`): bandwidth {} Hz, {}, control \
             rate {} Hz",
            t.bandwidth,
            t.limits_source(),
            t.control_rate
        )
    }
}

impl Default for DesignTargets {
    fn default() -> Self {
        Self {
            bandwidth: 3.0,
            torque_limit: None,
            control_rate: 1000.0,
            search: SearchOptions::default(),
        }
    }
}

/// One joint's design: the numbers each rule used and what it gave.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointDesign {
    /// The joint.
    pub name: String,
    /// The range searched.
    pub range: JointRange,
    /// dᵢ: the reference step (rad or m).
    pub step: f64,
    /// min_q Mᵢᵢ(q).
    pub inertia_min: f64,
    /// max_q Mᵢᵢ(q).
    pub inertia_max: f64,
    /// The torque limit τᵢ, `None` if unlimited.
    pub torque_limit: Option<f64>,
    /// max_q |gᵢ(q)|.
    pub gravity_max: f64,
    /// H1ᵢ.
    pub damping: f64,
    /// H1ᵢ / max_q Mᵢᵢ: the slowest upstream rate of the joint over the workspace (= ω).
    pub rate_min: f64,
    /// H1ᵢ / min_q Mᵢᵢ: its fastest.
    pub rate_max: f64,
    /// b1ᵢ, the bound of v_g1 (rad/s or m/s).
    pub speed: f64,
    /// σ̄ᵢ.
    pub sigma_bar: f64,
    /// b2ᵢ, the bound of v_g2 (N·m or N).
    pub feedback_bound: f64,
    /// ρ̄ᵢ.
    pub rho_bar: f64,
}

/// The designed gains, the reasoning per joint, the bounds they come from and the figures
/// derived from them.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GainDesign {
    /// The robot's name.
    pub robot: String,
    /// What the design aimed at.
    pub targets: DesignTargets,
    /// ω = 2π·f_b (1/s): K1 = ω/2, K2, K3, H2, H3 and the speeds follow it.
    pub omega: f64,
    /// The upstream's ω: min(ω, [`MAX_RATE_PER_PERIOD`]·control rate / stiffness), H1 = this
    /// times max Mᵢᵢ; below ω where the control rate cannot resolve the upstream where the arm
    /// is lightest.
    pub upstream_omega: f64,
    /// max_q λ_max(M⁻¹D)/1 with D = diag(max_q Mᵢᵢ): the ratio of the damped upstream's
    /// fastest rate to its floor (≥ 1), and where.
    pub stiffness: Extreme,
    /// The workspace bounds used.
    pub bounds: WorkspaceBounds,
    /// Per joint.
    pub joints: Vec<JointDesign>,
    /// K1 … ρ̄.
    pub gains: GainSpec,
    /// v_g1.
    pub downstream_global: GlobalSpec,
    /// v_g2.
    pub upstream_global: GlobalSpec,
    /// The upstream rate floor, the c of (18), the horizons of `proofs/verification.md`.
    pub figures: DerivedFigures,
}

fn check_targets(model: &TreeModel, t: &DesignTargets) -> Result<Vec<Option<f64>>, DesignError> {
    for (option, value) in [("bandwidth", t.bandwidth), ("control_rate", t.control_rate)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(DesignError::Option {
                option,
                value,
                condition: "finite and > 0",
            });
        }
    }
    t.search.check()?;
    match &t.torque_limit {
        None => Ok(model.joints().iter().map(|j| j.limits().effort).collect()),
        Some(v) if v.len() != model.dof() => Err(DesignError::TorqueLimitLength {
            expected: model.dof(),
            found: v.len(),
        }),
        Some(v) => v
            .iter()
            .zip(model.joints())
            .map(|(&x, j)| {
                if x.is_finite() && x > 0.0 {
                    Ok(Some(x))
                } else {
                    Err(DesignError::TorqueLimit {
                        joint: j.name().to_owned(),
                        value: x,
                    })
                }
            })
            .collect(),
    }
}

/// Designs the gains for `model` (see the module documentation): searches the workspace
/// ([`workspace_bounds`]), then applies the rules.
///
/// # Errors
/// [`DesignError::Option`] for a bandwidth, control rate or search option out of range;
/// [`DesignError::TorqueLimitLength`], [`DesignError::TorqueLimit`] for bad torque limits;
/// as [`workspace_bounds`]; [`DesignError::GravityExceedsLimit`] if gravity alone reaches a
/// joint's limit; [`DesignError::Param`] if a rule gives a gain that violates Theorem 2's
/// hypotheses (a joint whose inertia is 0 everywhere).
pub fn design_gains(model: &TreeModel, targets: &DesignTargets) -> Result<GainDesign, DesignError> {
    check_targets(model, targets)?;
    let bounds = workspace_bounds(model, &targets.search)?;
    design_from_bounds(model, bounds, targets)
}

/// The design from bounds already computed for `model` (by [`workspace_bounds`] with
/// `targets.search`).
///
/// # Errors
/// As [`design_gains`], and [`DesignError::Option`] (`bounds`) if the bounds are for another
/// number of joints.
pub fn design_from_bounds(
    model: &TreeModel,
    bounds: WorkspaceBounds,
    targets: &DesignTargets,
) -> Result<GainDesign, DesignError> {
    let limits = check_targets(model, targets)?;
    let n = model.dof();
    if bounds.diagonal.len() != n {
        return Err(DesignError::Option {
            option: "bounds",
            value: bounds.diagonal.len() as f64,
            condition: "one entry per joint of the model",
        });
    }
    let omega = 2.0 * PI * targets.bandwidth;
    let k1 = omega / 2.0;
    // The damped upstream ṡ = −M⁻¹H1 s with H1 = ω·diag(max Mᵢᵢ) has rates between ω and
    // ω·stiffness, the largest where the arm is lightest: cap ω there so that one control
    // period resolves it.
    let inertia_max: Vec<f64> = bounds.diagonal.iter().map(|d| d.max.value).collect();
    let stiffness = largest_damped_rate(model, &bounds.ranges, &inertia_max, &targets.search)?;
    let upstream_omega = omega.min(MAX_RATE_PER_PERIOD * targets.control_rate / stiffness.value);
    let mut joints = Vec::with_capacity(n);
    for (i, joint) in model.joints().iter().enumerate() {
        let range = bounds.ranges[i];
        let span = match range {
            JointRange::Irrelevant => f64::INFINITY,
            r => r.span(),
        };
        let step = (0.5 * span).min(1.0);
        let (m_min, m_max) = (bounds.diagonal[i].min.value, bounds.diagonal[i].max.value);
        let h1 = upstream_omega * m_max;
        let mut speed = k1 * step / 10.0;
        if let Some(v) = joint.limits().velocity {
            speed = speed.min(0.5 * v);
        }
        let gravity = &bounds.gravity[i];
        let feedback_bound = match limits[i] {
            Some(tau) => {
                if gravity.value >= tau {
                    return Err(DesignError::GravityExceedsLimit {
                        joint: joint.name().to_owned(),
                        gravity: gravity.value,
                        limit: tau,
                        at: gravity.at.clone(),
                    });
                }
                0.5 * (tau - gravity.value)
            }
            None => 2.0 * h1 * speed,
        };
        joints.push(JointDesign {
            name: joint.name().to_owned(),
            range,
            step,
            inertia_min: m_min,
            inertia_max: m_max,
            torque_limit: limits[i],
            gravity_max: gravity.value,
            damping: h1,
            rate_min: h1 / m_max,
            rate_max: h1 / m_min,
            speed,
            sigma_bar: speed / k1,
            feedback_bound,
            rho_bar: feedback_bound / (2.0 * h1),
        });
    }
    let each = |f: fn(&JointDesign) -> f64| joints.iter().map(f).collect::<Vec<f64>>();
    let gains = GainSpec {
        k1: k1.into(),
        k2: omega.into(),
        k3: (omega / 4.0).into(),
        h1: each(|j| j.damping).into(),
        h2: (omega / 2.0).into(),
        h3: (omega / 10.0).into(),
        sigma_bar: each(|j| j.sigma_bar).into(),
        rho_bar: each(|j| j.rho_bar).into(),
    };
    let downstream_global = GlobalSpec::Tanh {
        bound: each(|j| j.speed).into(),
        gain: (k1 / 4.0).into(),
    };
    let upstream_global = GlobalSpec::Tanh {
        bound: each(|j| j.feedback_bound).into(),
        gain: each(|j| j.damping).into(),
    };
    let validated = gains.validate(n)?;
    let g1 = downstream_global.build(GlobalRole::Downstream, n)?;
    let g2 = upstream_global.build(GlobalRole::Upstream, n)?;
    let steps = each(|j| j.step);
    let (fastest_ratio, fastest_at) = (stiffness.value, stiffness.at);
    let fastest = Extreme {
        value: upstream_omega * fastest_ratio,
        at: fastest_at.clone(),
    };
    let figures = derived_figures(
        &bounds,
        &validated,
        &g1,
        &g2,
        &steps,
        fastest,
        targets.control_rate,
    );
    Ok(GainDesign {
        robot: model.name().to_owned(),
        targets: targets.clone(),
        omega,
        upstream_omega,
        stiffness: Extreme {
            value: fastest_ratio,
            at: fastest_at,
        },
        bounds,
        joints,
        gains,
        downstream_global,
        upstream_global,
        figures,
    })
}
