//! The property checks of one closed-loop case, each reported under its obligation ID with a
//! margin, so that a test asserts them and a campaign collects the worst margins.

use super::closed_loop::{ClosedLoop, UnforcedDownstream};
use super::envelope::{CascadeStart, Envelope, InertiaRange, Tolerances};
use super::judge::{Inside, Since, Tracker, convergence};
use crate::cascade::Downstream;
use crate::controller::UnitingController;
use crate::global::Global;
use crate::lyapunov::{lemma4_window_floor, upstream_report};
use crate::model::RobotModel;
use crate::params::UnitingGains;
use crate::sim::Trajectory;
use differential_equations::prelude::*;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// DOP853 at the options' tolerances (fewer steps than dopri5 at these tolerances).
macro_rules! dopri {
    ($options:expr) => {
        ExplicitRungeKutta::dop853()
            .rtol($options.rtol)
            .atol($options.atol)
            .max_steps(10_000_000)
            .h_max($options.max_step)
            // An explicit first step: the solver's own guess scales with |y|, and at a chunk
            // restart on states of 1e-189 (a converged error) it was so small that the solver
            // stopped with "step size too small" (campaign seed 2026, case 13624).
            .h0($options.max_step * 1e-3)
    };
}

/// An initial condition of the closed loop, one value per joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialCondition {
    /// Tracking error ξ̃(0) = ξ(0) − ξ_d(0) (rad or m).
    pub error: Vec<f64>,
    /// Joint velocity ξ̇(0) (rad/s or m/s).
    pub velocity: Vec<f64>,
    /// Downstream window state σ(0) ≥ 0.
    pub sigma: Vec<f64>,
    /// Upstream window state ρ(0) ≥ 0.
    pub rho: Vec<f64>,
}

/// How a case is integrated and judged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CheckOptions {
    /// The ball that "converged" means.
    pub tolerances: Tolerances,
    /// The integrator's (DOP853) relative tolerance.
    pub rtol: f64,
    /// The integrator's absolute tolerance.
    pub atol: f64,
    /// The largest step of the integrator (s). The checks run at every accepted step, where
    /// the solution has the solver's accuracy (its interpolant between steps has less).
    pub max_step: f64,
    /// Once inside the ball, the run goes on for max(`dwell`, a quarter of the time it took)
    /// to show that it stays (and stops at the derived horizon at the latest) (s).
    pub dwell: f64,
    /// The simulation budget (s): a case not converged by then, with a derived horizon beyond
    /// it, is reported as not converged.
    pub max_time: f64,
    /// A bound `value ≤ bound` holds if value ≤ bound + `abs_slack` + `rel_slack`·(bound +
    /// `abs_slack`): the integrator's error.
    pub rel_slack: f64,
    /// See `rel_slack`.
    pub abs_slack: f64,
}

impl Default for CheckOptions {
    fn default() -> Self {
        Self {
            tolerances: Tolerances::default(),
            rtol: 1e-10,
            atol: 1e-13,
            max_step: 0.1,
            dwell: 1.0,
            max_time: 100.0,
            rel_slack: 1e-6,
            abs_slack: 1e-8,
        }
    }
}

/// The result of one obligation on one case.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Outcome {
    /// The obligation ID (`proofs/register.toml`).
    pub id: &'static str,
    /// Whether it held at every sample (a convergence not yet seen when the simulation budget
    /// ran out before the derived horizon counts as held, and `inconclusive`).
    pub holds: bool,
    /// A convergence neither seen nor refuted: the budget ended before the derived horizon.
    pub inconclusive: bool,
    /// The smallest relative margin seen: (bound − value + abs)/(bound + abs) for a bound, the
    /// relative slack of the horizon for a convergence; ≥ −rel_slack where it holds.
    pub margin: f64,
    /// Time of the smallest margin (s).
    pub at: f64,
    /// What the smallest margin was about.
    pub detail: String,
}

/// Everything checked on one case.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaseReport {
    /// One per obligation, in a fixed order.
    pub outcomes: Vec<Outcome>,
    /// The time from which the state stayed inside the tolerances, if it did (s).
    pub convergence_time: Option<f64>,
    /// The derived horizon by which it must be inside (s).
    pub horizon: f64,
    /// The derived horizon of the upstream (s, ρ) (s).
    pub upstream_horizon: f64,
    /// Simulated time (s).
    pub simulated: f64,
    /// Samples checked.
    pub samples: usize,
    /// The range of M's eigenvalues along the motion.
    pub inertia: (f64, f64),
}

impl CaseReport {
    /// Whether every obligation held.
    pub fn holds(&self) -> bool {
        self.outcomes.iter().all(|o| o.holds)
    }

    /// Whether every convergence was seen (none left open by the simulation budget).
    pub fn conclusive(&self) -> bool {
        self.outcomes.iter().all(|o| !o.inconclusive)
    }

    /// The outcome of `id`, if checked.
    pub fn outcome(&self, id: &str) -> Option<&Outcome> {
        self.outcomes.iter().find(|o| o.id == id)
    }
}

/// Why a case could not be checked at all.
#[derive(Clone, Debug, PartialEq)]
pub enum CheckError {
    /// The controller refused the setup (sizes, gains, initial state).
    Setup(String),
}

impl std::fmt::Display for CheckError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CheckError::Setup(m) => write!(f, "case setup: {m}"),
        }
    }
}

impl std::error::Error for CheckError {}

/// Checks Lemma 2 (`L2.zero-gas`) on the downstream (12b) with s ≡ 0 from (ξ̃(0), σ(0)): it
/// stays below the derived envelope (A = 0) and enters the tolerances by the derived horizon.
///
/// Returns the outcome and the time from which it stayed inside.
///
/// # Errors
/// [`CheckError::Setup`] if the global controller does not fit the gains.
pub fn check_unforced_downstream(
    gains: &UnitingGains,
    g1: &Global,
    xi_tilde: &[f64],
    sigma: &[f64],
    options: &CheckOptions,
) -> Result<(Outcome, Option<f64>), CheckError> {
    let n = gains.dof();
    let down = Downstream::new(gains, g1.clone()).map_err(|e| CheckError::Setup(e.to_string()))?;
    let start = CascadeStart {
        s: vec![0.0; n],
        rho: vec![0.0; n],
        xi_tilde: xi_tilde.to_vec(),
        sigma: sigma.to_vec(),
        storage: 0.0,
    };
    // With s ≡ 0 the upstream plays no part; any inertia range gives the same bounds.
    let unit = InertiaRange { min: 1.0, max: 1.0 };
    let env = Envelope::new(gains, g1, &Global::None(crate::NoGlobal), unit, &start);
    let horizons = env.horizons(&options.tolerances, gains);
    let horizon = horizons.all();
    let mut tracker = Tracker::new("L2.zero-gas", options);
    let system = UnforcedDownstream::new(&down);
    let mut y: Vec<f64> = xi_tilde.iter().chain(sigma).copied().collect();
    let mut t = 0.0;
    let mut since = Since::default();
    let tol = options.tolerances;
    let within = |x: f64, level: f64| x <= level * (1.0 + options.rel_slack) + options.abs_slack;
    let inside = |y: &[f64]| {
        (0..n).all(|i| {
            within(y[i].abs(), tol.error)
                && within(y[n + i], tol.window * gains.downstream_windows()[i].width())
        })
    };
    since.update(0.0, inside(&y));
    while t < horizon.min(options.max_time) {
        let end = (t + CHUNK)
            .min(horizon.min(options.max_time))
            .max(t + options.max_step);
        let sol = match IVP::ode(&system, t, end, y.clone())
            .method(dopri!(options))
            .solve()
        {
            Ok(sol) => sol,
            Err(e) => {
                tracker.fail(t, format!("the integrator failed after t = {t} s: {e:?}"));
                break;
            }
        };
        for (tk, yk) in sol.t.iter().zip(&sol.y).skip(1) {
            for i in 0..n {
                let (e, s) = (yk[i], yk[n + i]);
                if !(e.is_finite() && s.is_finite()) {
                    tracker.fail(*tk, format!("non-finite state at joint {i}"));
                }
                tracker.bound(*tk, e.abs(), env.error(i, *tk), || {
                    format!("|xi_tilde[{i}]| against its envelope")
                });
                tracker.bound(*tk, s, env.sigma(i, *tk), || {
                    format!("sigma[{i}] against its envelope")
                });
            }
            since.update(*tk, inside(yk));
        }
        t = end;
        y = restart_state(sol.y.last().cloned().unwrap_or(y));
        if let Some(s) = since.0
            && t >= s + options.dwell.max(0.25 * s)
        {
            break;
        }
    }
    convergence(&mut tracker, &since, horizon, t, "the unforced downstream");
    Ok((tracker.finish(), since.0))
}

/// The state the integrator restarts from at the end of a chunk: `y` with entries below 1e-100
/// in magnitude set to 0. A converged state decays towards the origin's subnormal range, where
/// DOP853's error norm degenerates (from ξ̃ = 1.8e-160 it rejected every step: campaign seed
/// 2026, case 37593); 0 is the equilibrium, and 1e-100 is ninety orders below the checks'
/// slack, so no check can tell the difference.
fn restart_state(mut y: Vec<f64>) -> Vec<f64> {
    for v in &mut y {
        if v.abs() < 1e-100 {
            *v = 0.0;
        }
    }
    y
}

/// The integration chunk (s): the solver restarts at its end, the stop rules are tested there.
const CHUNK: f64 = 1.0;

/// The obligations [`check_closed_loop`] reports, in its order.
pub const CLOSED_LOOP_OBLIGATIONS: [&str; 14] = [
    "T2.ugas",
    "T2.upstream-ugas",
    "T2.ugb",
    "T2.rate-bound",
    "T2.horizon",
    "L1.error-envelope",
    "L1.error-bound",
    "L1.sigma-ceiling",
    "L2.zero-gas",
    "L3.rho-ceiling",
    "L3.converging-input",
    "L4.decrease",
    "L4.uniform-c",
    "T3.cascade",
];

/// Integrates the closed loop of Theorem 2 (robot `model` with the uniting controller of
/// `gains`, `g1`, `g2` on its own model) along `trajectory` from `initial`, and checks every
/// obligation of [`CLOSED_LOOP_OBLIGATIONS`] at every sample against the numbers derived in
/// `proofs/verification.md`:
///
/// - `T2.ugb`: U ≤ U(0), |s| ≤ A, |ξ̃_i| ≤ X_i, σ_i ≤ max(σ_i(0), σ*(X_i)), ρ_i ≤ max(ρ_i(0), ρ*(A));
/// - `T2.rate-bound`: U(t) ≤ U(0)e^{−2ht/λ_M}, |s(t)| ≤ A e^{−μt};
/// - `L1.error-envelope`, `T2.horizon`: ξ̃, σ, ρ below their decaying envelopes;
/// - `L1.error-bound`, `L1.sigma-ceiling`: the bounds with the ∫|s| of the trajectory;
/// - `L3.rho-ceiling`: ρ_i ≤ max(ρ_i(0), ρ*(sup|s_i| so far));
/// - `L4.decrease`: (17) at every sample; `L4.uniform-c`: E_ρ ≥ c of (18);
/// - `T2.ugas`, `T2.upstream-ugas`, `L3.converging-input`: inside the tolerances by the derived
///   horizon, and staying there; no non-finite value;
/// - `L2.zero-gas`: [`check_unforced_downstream`] from the same (ξ̃(0), σ(0));
/// - `T3.cascade`: the three hypotheses of Theorem 3 on this case (`T2.upstream-ugas`,
///   `L2.zero-gas`, `T2.ugb`).
///
/// M's eigenvalue range is taken along the samples (for a constant M, exact from the start).
///
/// # Errors
/// [`CheckError::Setup`] if the controller refuses the model, gains, globals or initial state,
/// or the sizes disagree.
#[allow(clippy::too_many_lines)]
pub fn check_closed_loop<R: RobotModel>(
    model: R,
    gains: &UnitingGains,
    g1: &Global,
    g2: &Global,
    initial: &InitialCondition,
    trajectory: &Trajectory,
    options: &CheckOptions,
) -> Result<CaseReport, CheckError> {
    let n = model.dof();
    let setup = |m: String| CheckError::Setup(m);
    for (what, x) in [
        ("error", &initial.error),
        ("velocity", &initial.velocity),
        ("sigma", &initial.sigma),
        ("rho", &initial.rho),
    ] {
        if x.len() != n || !x.iter().all(|v| v.is_finite()) {
            return Err(setup(format!("initial {what} needs {n} finite values")));
        }
    }
    trajectory.validate(n).map_err(setup)?;
    let mut controller = UnitingController::new(model, gains, g1.clone(), g2.clone())
        .map_err(|e| setup(e.to_string()))?;
    controller
        .set_state(&initial.sigma, &initial.rho)
        .map_err(|e| setup(e.to_string()))?;
    let closed = ClosedLoop::new(controller, trajectory.clone());
    let (mut qd, mut vd, mut ad) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    trajectory.sample(0.0, &mut qd, &mut vd, &mut ad);
    let mut y: Vec<f64> = (0..n)
        .map(|i| qd[i] + initial.error[i])
        .chain(initial.velocity.iter().copied())
        .chain(initial.sigma.iter().copied())
        .chain(initial.rho.iter().copied())
        .chain(std::iter::repeat_n(0.0, n))
        .collect();
    let out0 = closed
        .evaluate(0.0, &y)
        .ok_or_else(|| setup("the controller refuses the initial state".into()))?;
    let mut mass = DMatrix::zeros(n, n);
    closed.mass(&y, &mut mass);
    let mut range = InertiaRange::of(&mass);
    if !(range.min > 0.0 && range.max.is_finite()) {
        return Err(setup(format!(
            "M(q0) is not positive definite: eigenvalues in [{}, {}]",
            range.min, range.max
        )));
    }
    let storage0 = crate::lyapunov::storage(&mass, &out0.s).map_err(|e| setup(e.to_string()))?;
    let start = CascadeStart {
        s: out0.s.clone(),
        rho: initial.rho.clone(),
        xi_tilde: out0.xi_tilde.clone(),
        sigma: initial.sigma.clone(),
        storage: storage0,
    };
    let mut env = Envelope::new(gains, g1, g2, range, &start);
    let tol = options.tolerances;
    let up = gains.upstream_windows();
    let down = gains.downstream_windows();

    let mut t_ugas = Tracker::new("T2.ugas", options);
    let mut t_up = Tracker::new("T2.upstream-ugas", options);
    let mut t_ugb = Tracker::new("T2.ugb", options);
    let mut t_rate = Tracker::new("T2.rate-bound", options);
    let mut t_horizon = Tracker::new("T2.horizon", options);
    let mut t_env = Tracker::new("L1.error-envelope", options);
    let mut t_l1e = Tracker::new("L1.error-bound", options);
    let mut t_l1s = Tracker::new("L1.sigma-ceiling", options);
    let mut t_l3g = Tracker::new("L3.rho-ceiling", options);
    let mut t_l3c = Tracker::new("L3.converging-input", options);
    let mut t_l4 = Tracker::new("L4.decrease", options);
    let mut t_c = Tracker::new("L4.uniform-c", options);

    let mut sup_s = vec![0.0f64; n];
    let (mut all_in, mut up_in, mut rho_in) =
        (Since::default(), Since::default(), Since::default());
    let mut samples = 0usize;
    let mut t = 0.0;

    // The checks of one sample.
    let mut check = |tk: f64,
                     yk: &[f64],
                     env: &mut Envelope,
                     range: &mut InertiaRange,
                     mass: &mut DMatrix<f64>|
     -> Result<Inside, String> {
        if !yk.iter().all(|v| v.is_finite()) {
            return Err("non-finite state".into());
        }
        let Some(out) = closed.evaluate(tk, yk) else {
            return Err("the controller refused the state".into());
        };
        if !out.torque.iter().all(|v| v.is_finite()) {
            return Err("non-finite torque".into());
        }
        closed.mass(yk, mass);
        let here = InertiaRange::of(mass);
        if here.min < range.min || here.max > range.max {
            *range = range.union(here);
            *env = Envelope::new(gains, g1, g2, *range, &start);
        }
        let (sigma, rho, integral) = (&yk[2 * n..3 * n], &yk[3 * n..4 * n], &yk[4 * n..]);
        let u = crate::lyapunov::storage(mass, &out.s).unwrap_or(f64::NAN);
        let s_norm = out.s.iter().map(|x| x * x).sum::<f64>().sqrt();
        // T2.ugb: the explicit bounds of proofs/theorem-2.md step 3.
        t_ugb.bound(tk, u, env.storage0, || "U against U(0)".into());
        t_ugb.bound(tk, s_norm, env.sliding_radius, || "|s| against A".into());
        // T2.rate-bound.
        t_rate.bound(tk, u, env.storage(tk), || {
            "U against U(0)exp(-2ht/lambda_M)".into()
        });
        t_rate.bound(tk, s_norm, env.sliding(tk), || {
            "|s| against A exp(-mu t)".into()
        });
        for i in 0..n {
            let e = out.xi_tilde[i].abs();
            t_ugb.bound(tk, e, env.error_radius[i], || {
                format!("|xi_tilde[{i}]| against X")
            });
            t_ugb.bound(tk, sigma[i], env.sigma_bound[i], || {
                format!("sigma[{i}] against its bound")
            });
            t_ugb.bound(tk, rho[i], env.rho_bound[i], || {
                format!("rho[{i}] against its bound")
            });
            t_env.bound(tk, e, env.error(i, tk), || {
                format!("|xi_tilde[{i}]| against its envelope")
            });
            t_horizon.bound(tk, sigma[i], env.sigma(i, tk), || {
                format!("sigma[{i}] against its envelope")
            });
            t_horizon.bound(tk, rho[i], env.rho(i, tk), || {
                format!("rho[{i}] against its envelope")
            });
            sup_s[i] = sup_s[i].max(out.s[i].abs());
            let gain = initial.rho[i].max(up[i].ceiling(sup_s[i]));
            t_l3g.bound(tk, rho[i], gain, || {
                format!("rho[{i}] against max(rho0, rho*(sup|s|))")
            });
        }
        // L4.decrease: (17) on this sample, U̇ ≤ −sᵀE_ρH1 s within the monitor's rounding
        // tolerance, and with (18)'s c, U̇ ≤ −c sᵀH1 s.
        if let Ok(r) = upstream_report(mass, &out, gains.damping(), options.rel_slack) {
            let scale = r.bound.abs() + r.rate.abs() + options.abs_slack;
            t_l4.record(tk, (r.margin + r.tolerance) / scale, || {
                "(17): dU/dt against -s'E_rho H1 s".into()
            });
            let c = lemma4_window_floor(up, &start.s, range.min, range.max);
            let damped: f64 = (0..n)
                .map(|i| gains.damping()[i] * out.s[i] * out.s[i])
                .sum();
            t_l4.bound(tk, r.rate, -c * damped, || {
                "(18): dU/dt against -c s'H1 s".into()
            });
        }
        // L4.uniform-c: E_ρ ≥ c of (18), c from s(0) and the eigenvalue range.
        let c = lemma4_window_floor(up, &start.s, range.min, range.max);
        for i in 0..n {
            t_c.bound(tk, c, out.e_rho[i], || {
                format!("c of (18) against E_rho[{i}]")
            });
        }
        // L1 with the trajectory's own ∫|s_i| (integrated with the state).
        for i in 0..n {
            let reach = start.xi_tilde[i].abs() + integral[i];
            t_l1e.bound(tk, out.xi_tilde[i].abs(), reach, || {
                format!("|xi_tilde[{i}]| against |xi_tilde(0)| + int|s|")
            });
            let ceiling = initial.sigma[i].max(down[i].ceiling(reach));
            t_l1s.bound(tk, sigma[i], ceiling, || {
                format!("sigma[{i}] against its ceiling")
            });
        }
        let within =
            |x: f64, level: f64| x <= level * (1.0 + options.rel_slack) + options.abs_slack;
        let rho_inside = (0..n).all(|i| within(rho[i], tol.window * up[i].width()));
        let up_inside = within(s_norm, tol.sliding) && rho_inside;
        let inside = up_inside
            && (0..n).all(|i| {
                within(out.xi_tilde[i].abs(), tol.error)
                    && within(sigma[i], tol.window * down[i].width())
            });
        samples += 1;
        Ok(Inside {
            all: inside,
            upstream: up_inside,
            rho: rho_inside,
        })
    };
    let update =
        |all_in: &mut Since, up_in: &mut Since, rho_in: &mut Since, tk: f64, inside: Inside| {
            all_in.update(tk, inside.all);
            up_in.update(tk, inside.upstream);
            rho_in.update(tk, inside.rho);
        };

    let mut failure: Option<(f64, String)> = None;
    match check(0.0, &y, &mut env, &mut range, &mut mass) {
        Ok(inside) => update(&mut all_in, &mut up_in, &mut rho_in, 0.0, inside),
        Err(e) => failure = Some((0.0, e)),
    }
    let horizon_now = |env: &Envelope| env.horizons(&tol, gains).all();
    while failure.is_none() {
        let horizon = horizon_now(&env);
        let stop = horizon.min(options.max_time);
        if t >= stop {
            break;
        }
        if let Some(s) = all_in.0
            && t >= s + options.dwell.max(0.25 * s)
        {
            break;
        }
        let end = (t + CHUNK).min(stop).max(t + options.max_step);
        let sol = match IVP::ode(&closed, t, end, y.clone())
            .method(dopri!(options))
            .solve()
        {
            Ok(sol) => sol,
            Err(e) => {
                failure = Some((t, format!("the integrator failed after t = {t} s: {e:?}")));
                break;
            }
        };
        for (tk, yk) in sol.t.iter().zip(&sol.y).skip(1) {
            match check(*tk, yk, &mut env, &mut range, &mut mass) {
                Ok(inside) => update(&mut all_in, &mut up_in, &mut rho_in, *tk, inside),
                Err(e) => {
                    failure = Some((*tk, e));
                    break;
                }
            }
        }
        if failure.is_some() {
            break;
        }
        t = end;
        y = restart_state(sol.y.last().cloned().unwrap_or(y));
    }
    let horizons = env.horizons(&tol, gains);
    let (horizon, upstream_horizon) = (horizons.all(), horizons.upstream());
    let rho_horizon = horizons.rho.iter().copied().fold(0.0, f64::max);
    if let Some((at, what)) = failure {
        t_ugas.fail(at, what.clone());
        t_up.fail(at, what.clone());
        t_l3c.fail(at, what);
    } else {
        convergence(&mut t_ugas, &all_in, horizon, t, "the closed loop");
        convergence(
            &mut t_up,
            &up_in,
            upstream_horizon,
            t,
            "the upstream (s, rho)",
        );
        convergence(&mut t_l3c, &rho_in, rho_horizon, t, "rho");
    }
    let (zero_gas, _) =
        check_unforced_downstream(gains, g1, &start.xi_tilde, &initial.sigma, options)?;
    let ugb = t_ugb.finish();
    let upstream = t_up.finish();
    let cascade = {
        let parts = [&upstream, &zero_gas, &ugb];
        let worst = parts
            .iter()
            .min_by(|a, b| a.margin.total_cmp(&b.margin))
            .expect("three parts");
        Outcome {
            id: "T3.cascade",
            holds: parts.iter().all(|p| p.holds),
            inconclusive: parts.iter().any(|p| p.inconclusive),
            margin: worst.margin,
            at: worst.at,
            detail: format!("weakest hypothesis {}: {}", worst.id, worst.detail),
        }
    };
    let outcomes = vec![
        t_ugas.finish(),
        upstream,
        ugb,
        t_rate.finish(),
        t_horizon.finish(),
        t_env.finish(),
        t_l1e.finish(),
        t_l1s.finish(),
        zero_gas,
        t_l3g.finish(),
        t_l3c.finish(),
        t_l4.finish(),
        t_c.finish(),
        cascade,
    ];
    debug_assert!(outcomes.iter().map(|o| o.id).eq(CLOSED_LOOP_OBLIGATIONS));
    Ok(CaseReport {
        outcomes,
        convergence_time: all_in.0,
        horizon,
        upstream_horizon,
        simulated: t,
        samples,
        inertia: (range.min, range.max),
    })
}
