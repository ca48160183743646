//! Gains for a robot the user has not tuned for: the gain design of [`crate::design`] (the
//! scenario runner's default when a scenario gives no gains, and `ava bench`'s), and the
//! `[controller]` table and the report that `ava gains` writes.
//!
//! This replaces the former `default_gains` (H1ᵢ = 20·Mᵢᵢ(q = 0), v_g2 bounded by the effort
//! limits), which gave a joint whose inertia at q = 0 is far below its inertia elsewhere a much
//! slower upstream than intended (`tests/design.rs` shows it on such an arm).

use crate::app::scenario::ControllerSpec;
use crate::design::{DesignError, DesignTargets, GainDesign, HORIZON_TOLERANCE, design_gains};
use crate::dynamics::TreeModel;
use serde::Serialize;
use std::fmt::Write as _;

/// The design with [`DesignTargets::default`] (3 Hz, the URDF effort limits, 1 kHz): the gains
/// a scenario without gains runs with.
///
/// # Errors
/// As [`design_gains`].
pub fn default_design(model: &TreeModel) -> Result<GainDesign, DesignError> {
    design_gains(model, &DesignTargets::default())
}

/// The design's controller as a scenario's `[controller]` table.
pub fn controller_spec(design: &GainDesign) -> ControllerSpec {
    ControllerSpec::Ava {
        gains: Some(design.gains.clone()),
        downstream_global: Some(design.downstream_global.clone()),
        upstream_global: Some(design.upstream_global.clone()),
        sigma0: None,
        rho0: None,
    }
}

/// The `[controller]` table of the design, preceded by comments with its provenance and its
/// derived figures: a scenario file can include it as it is.
pub fn controller_toml(design: &GainDesign) -> String {
    #[derive(Serialize)]
    struct Table {
        controller: ControllerSpec,
    }
    let f = &design.figures;
    let mut text = String::new();
    let _ = writeln!(
        text,
        "# Gains for `{}` from the {}.",
        design.robot,
        design.provenance()
    );
    let _ = writeln!(
        text,
        "# Upstream rate floor {:.3}/s (target {:.3}/s); fastest upstream rate {:.1}/s, {:.3} per control period.",
        f.upstream_rate_floor, design.omega, f.fastest_rate.value, f.fastest_rate_per_period
    );
    let _ = writeln!(
        text,
        "# Workspace: lambda_m {:.6e}, lambda_M {:.6e} (estimates from {} evaluations, not certificates).",
        design.bounds.lambda_min.value, design.bounds.lambda_max.value, design.bounds.evaluations
    );
    text.push_str(
        &toml::to_string(&Table {
            controller: controller_spec(design),
        })
        .expect("a controller table serializes"),
    );
    text
}

fn per_joint(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.4}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The text `ava gains` prints: the workspace bounds with where each is attained, the rules'
/// numbers per joint, the gains, and the derived figures.
pub fn report(design: &GainDesign) -> String {
    let b = &design.bounds;
    let f = &design.figures;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "robot `{}`: {} joints",
        design.robot,
        design.joints.len()
    );
    let _ = writeln!(
        s,
        "\nworkspace bounds (estimates, not certificates: a seeded Latin-hypercube sample of {} \
         points, seed {}, refined by compass searches; {} evaluations of M(q)):",
        b.options.samples, b.options.seed, b.evaluations
    );
    let _ = writeln!(
        s,
        "  lambda_m = {:.6e}  at q = [{}]",
        b.lambda_min.value,
        per_joint(&b.lambda_min.at)
    );
    let _ = writeln!(
        s,
        "  lambda_M = {:.6e}  at q = [{}]",
        b.lambda_max.value,
        per_joint(&b.lambda_max.at)
    );
    let _ = writeln!(
        s,
        "  lambda_M/lambda_m = {:.2}; largest condition number of one M(q) = {:.2}  at q = [{}]",
        b.eigenvalue_ratio(),
        b.condition.value,
        per_joint(&b.condition.at)
    );
    let _ = writeln!(
        s,
        "\n  {:<22} {:>24} {:>12} {:>12} {:>10}",
        "joint", "range searched", "min M_ii", "max M_ii", "max |g_i|"
    );
    for (j, d) in design.joints.iter().zip(&b.diagonal) {
        let (lo, hi) = j.range.interval();
        let range = match j.range {
            crate::design::JointRange::Irrelevant => "held at 0 (M, g do not depend on it)".into(),
            crate::design::JointRange::FullTurn { .. } => format!("[{lo:.3}, {hi:.3}] full turn"),
            crate::design::JointRange::Limits { .. } => format!("[{lo:.4}, {hi:.4}]"),
        };
        let _ = writeln!(
            s,
            "  {:<22} {:>24} {:>12.5e} {:>12.5e} {:>10.4}",
            j.name, range, d.min.value, d.max.value, j.gravity_max
        );
    }
    let _ = writeln!(
        s,
        "\ndesign: bandwidth {} Hz, omega = 2 pi f = {:.4}/s; {}; control rate {} Hz",
        design.targets.bandwidth,
        design.omega,
        design.targets.limits_source(),
        design.targets.control_rate
    );
    if design.upstream_omega < design.omega {
        let _ = writeln!(
            s,
            "  the upstream omega is capped at {:.4}/s: with H1 = omega * max M_ii the damped \
             upstream would reach {:.1}/s where the arm is lightest (q = [{}]), {:.2} per control \
             period; the cap keeps it at {} per period",
            design.upstream_omega,
            design.omega * design.stiffness.value,
            per_joint(&design.stiffness.at),
            design.omega * design.stiffness.value / design.targets.control_rate,
            crate::design::MAX_RATE_PER_PERIOD
        );
    }
    let _ = writeln!(
        s,
        "  {:<22} {:>7} {:>10} {:>15} {:>9} {:>8} {:>8} {:>9} {:>9}",
        "joint", "step", "H1", "H1/M_ii range", "tau_max", "b1", "sigma_b", "b2", "rho_b"
    );
    for j in &design.joints {
        let tau = j
            .torque_limit
            .map_or_else(|| "none".to_owned(), |t| format!("{t:.2}"));
        let _ = writeln!(
            s,
            "  {:<22} {:>7.4} {:>10.4} {:>7.2}-{:<7.1} {:>9} {:>8.4} {:>8.4} {:>9.4} {:>9.4}",
            j.name,
            j.step,
            j.damping,
            j.rate_min,
            j.rate_max,
            tau,
            j.speed,
            j.sigma_bar,
            j.feedback_bound,
            j.rho_bar
        );
    }
    let g = &design.gains;
    let scalar = |p: &crate::params::PerJoint| match p {
        crate::params::PerJoint::All(x) => format!("{x:.4}"),
        crate::params::PerJoint::Each(v) => format!("[{}]", per_joint(v)),
    };
    let _ = writeln!(
        s,
        "  K1 = {}, K2 = {}, K3 = {}, H2 = {}, H3 = {} (1/s); v_g1 slope {}, v_g2 slope H1",
        scalar(&g.k1),
        scalar(&g.k2),
        scalar(&g.k3),
        scalar(&g.h2),
        scalar(&g.h3),
        match &design.downstream_global {
            crate::global::GlobalSpec::Tanh { gain, .. } => scalar(gain),
            _ => "-".into(),
        }
    );
    let r = &f.reference;
    let _ = writeln!(s, "\nderived figures:");
    let _ = writeln!(
        s,
        "  upstream rate floor min_i H1_i / max_q M_ii(q) = {:.4}/s (where E_rho = 1)",
        f.upstream_rate_floor
    );
    let _ = writeln!(
        s,
        "  fastest upstream rate max_q lambda_max(M^-1 H1) = {:.2}/s at q = [{}]: {:.3} per control period",
        f.fastest_rate.value,
        per_joint(&f.fastest_rate.at),
        f.fastest_rate_per_period
    );
    let _ = writeln!(
        s,
        "  rate of |s| guaranteed by (16)-(17) where E_rho = 1: min_i H1_i / lambda_M = {:.4}/s",
        f.lyapunov_rate
    );
    let _ = writeln!(
        s,
        "  reference step d = [{}] on every joint from rest: s(0) = [{}]",
        per_joint(&r.step),
        per_joint(&r.sliding0)
    );
    let _ = writeln!(
        s,
        "    c of (18) = {:.3e}; h = {:.4e}, mu = h/lambda_M = {:.4e}/s, A = {:.4}",
        r.window_floor, r.damping, r.sliding_rate, r.sliding_radius
    );
    let _ = writeln!(
        s,
        "    guaranteed horizons (proofs/verification.md, tolerance {HORIZON_TOLERANCE:e}): |s| by {:.4e} s, \
         |xi~| by {:.4e} s, sigma by {:.4e} s, rho by {:.4e} s (worst cases over the workspace; \
         the simulated step converges far sooner)",
        r.horizon_sliding, r.horizon_error, r.horizon_sigma, r.horizon_rho
    );
    s
}
