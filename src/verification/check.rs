//! The property checks of one closed-loop case, each reported under its obligation ID with a
//! margin, so that a test asserts them and a campaign collects the worst margins.

use super::closed_loop::{ClosedLoop, Law, UnforcedDownstream, UnforcedLaw};
use super::dop853::{Dop853, Settings};
use super::envelope::{CascadeStart, Confinement, Envelope, InertiaRange, sector_slope};
use super::faults::Fault;
use super::judge::{Inside, Since, Tracker, Trackers, convergence};
use super::memo::MatrixMemo;
use super::report::{CaseReport, CheckError, CheckOptions, InitialCondition, Outcome};
use super::sampling;
use crate::cascade::Downstream;
use crate::controller::{ControlOutput, UnitingController};
use crate::desired::Trajectory;
use crate::error::{Input, check_vector};
use crate::global::{Global, NoGlobal};
use crate::lyapunov::{lemma4_window_floor, storage, upstream_report};
use crate::model::RobotModel;
use crate::obligation::{
    C_FEEDBACK_SECTOR, L1_ERROR_BOUND, L1_ERROR_ENVELOPE, L1_SIGMA_CEILING, L2_ZERO_GAS,
    L3_CONVERGING_INPUT, L3_RHO_CEILING, L4_DECREASE, L4_UNIFORM_C, ObligationId, T2_HORIZON,
    T2_RATE_BOUND, T2_UGAS, T2_UGB, T2_UPSTREAM_UGAS, T3_CASCADE,
};
use crate::params::UnitingGains;
use differential_equations::ode::ODE;
use nalgebra::DMatrix;

/// DOP853 at the options' tolerances (fewer steps than dopri5 at these tolerances), with the
/// step control of `differential-equations` 0.7 ([`Dop853`]).
fn dop853(n: usize, options: &CheckOptions) -> Dop853 {
    Dop853::new(
        n,
        Settings {
            rtol: options.rtol,
            atol: options.atol,
            h_max: options.max_step,
            // An explicit first step: the solver's own guess scales with |y|, and at a chunk
            // restart on states of 1e-189 (a converged error) it was so small that the solver
            // stopped with "step size too small" (campaign seed 2026, case 13624).
            h0: options.max_step * 1e-3,
            max_steps: 10_000_000,
        },
    )
}

/// The integration chunk (s): the solver restarts at its end, the stop rules are tested there.
const CHUNK: f64 = 1.0;

/// A margin below this (a value a million times its derived bound) stops the run: the case has
/// failed beyond doubt, and a diverging wrong loop would otherwise be integrated to the budget.
const DIVERGED: f64 = -1e6;

/// The state the integrator restarts from at the end of a chunk: `y` with entries below 1e-100
/// in magnitude set to 0. A converged state decays towards the origin's subnormal range, where
/// DOP853's error norm degenerates (from ξ̃ = 1.8e-160 it rejected every step: campaign seed
/// 2026, case 37593); 0 is the equilibrium, and 1e-100 is ninety orders below the checks'
/// slack, so no check can tell the difference. Since [`Flushed`], that case passes without
/// this restart too (the rates there are below 1e-100 as well): a second guard, kept because
/// the campaign of record ran with it.
fn restart_state(y: &mut [f64]) {
    for v in y {
        if v.abs() < 1e-100 {
            *v = 0.0;
        }
    }
}

/// Below this magnitude a derivative is integrated as 0 ([`Flushed`]).
const NEGLIGIBLE_RATE: f64 = 1e-100;

/// `system` with every derivative below [`NEGLIGIBLE_RATE`] in magnitude set to 0. When every
/// derivative is that small, DOP853's error norm degenerates: the stages' rounding is ~1e-16 of
/// them, its square over the tolerance scale is subnormal, the norm divides by it, and the
/// estimate comes out infinite, so every step is rejected until the step limit (campaign seed
/// 2026, cases 876 and 1790: a `Global::None` downstream at ξ̃ = −9.76 with σ = 0, where
/// E_σK1ξ̃ = 5.4e-151 and σ̇ = 0). Over a run of T seconds such a rate moves the state by less
/// than 1e-100·T (1e-96 over a campaign's largest budget, 10⁴ s), ninety orders below the
/// checks' slack, so no check can tell.
struct Flushed<'a, S>(&'a S);

impl<S: ODE<f64, Vec<f64>>> ODE<f64, Vec<f64>> for Flushed<'_, S> {
    fn diff(&self, t: f64, y: &Vec<f64>, dydt: &mut Vec<f64>) {
        self.0.diff(t, y, dydt);
        for d in dydt.iter_mut() {
            if d.abs() < NEGLIGIBLE_RATE {
                *d = 0.0;
            }
        }
    }
}

/// How a chunked integration ended: the time reached (the end of the last whole chunk), and the
/// failure that stopped it, if one did (its time and what happened).
struct Integrated {
    reached: f64,
    failure: Option<(f64, String)>,
}

/// Integrates `system` from y(0) = `y` by DOP853 in chunks of [`CHUNK`] (at least one maximal
/// step), negligible rates flushed to 0 ([`Flushed`]), calling `visit(t, y)` at every accepted step after the first; before each chunk,
/// `stop_at(t)` gives the time to integrate to, or `None` to stop. A `visit` error or a solver
/// failure stops the integration and is returned with its time.
fn integrate_in_chunks<S: ODE<f64, Vec<f64>>>(
    system: &S,
    mut y: Vec<f64>,
    options: &CheckOptions,
    mut stop_at: impl FnMut(f64) -> Option<f64>,
    mut visit: impl FnMut(f64, &[f64]) -> Result<(), String>,
) -> Integrated {
    let mut t = 0.0;
    let mut solver = dop853(y.len(), options);
    while let Some(stop) = stop_at(t) {
        let end = (t + CHUNK).min(stop).max(t + options.max_step);
        // The whole chunk first, then its steps: a solver failure within the chunk is reported
        // at the chunk's start, before any of its steps is judged.
        if let Err(e) = solver.solve(&Flushed(system), t, end, &y) {
            let failure = format!("the integrator failed after t = {t} s: {e:?}");
            return Integrated {
                reached: t,
                failure: Some((t, failure)),
            };
        }
        for (tk, yk) in solver.accepted() {
            if let Err(what) = visit(tk, yk) {
                return Integrated {
                    reached: t,
                    failure: Some((tk, what)),
                };
            }
        }
        t = end;
        if let Some(last) = solver.last() {
            y.copy_from_slice(last);
        }
        restart_state(&mut y);
    }
    Integrated {
        reached: t,
        failure: None,
    }
}

/// `value ≤ level` up to the options' slack.
fn within(options: &CheckOptions) -> impl Fn(f64, f64) -> bool + Copy {
    let (rel, abs) = (options.rel_slack, options.abs_slack);
    move |x: f64, level: f64| x <= level * (1.0 + rel) + abs
}

/// Checks Lemma 2 (`L2.zero-gas`) on the downstream (12b) with s ≡ 0 from (ξ̃(0), σ(0)): it
/// stays below the derived envelope (A = 0) and enters the tolerances by the derived horizon,
/// for good (inside the ball with s ≡ 0 is inside for good: |ξ̃| does not grow, and σ grows only
/// below σ*(|ξ̃|), which is 0 in the ball).
///
/// Returns the outcome and the time from which it stayed inside.
///
/// # Errors
/// [`CheckError::Dof`] if the global controller was made for another number of joints than the
/// gains.
// obligation: L2.zero-gas
pub fn check_unforced_downstream(
    gains: &UnitingGains,
    g1: &Global,
    xi_tilde: &[f64],
    sigma: &[f64],
    options: &CheckOptions,
) -> Result<(Outcome, Option<f64>), CheckError> {
    let down = Downstream::new(gains, g1.clone()).map_err(CheckError::Dof)?;
    Ok(unforced(
        &UnforcedDownstream::new(&down),
        gains,
        g1,
        xi_tilde,
        sigma,
        options,
    ))
}

/// Lemma 2's check on the unforced field `system` (the claimed downstream's, or a wrong
/// law's), judged against the claimed gains' envelope.
fn unforced<S: ODE<f64, Vec<f64>>>(
    system: &S,
    gains: &UnitingGains,
    g1: &Global,
    xi_tilde: &[f64],
    sigma: &[f64],
    options: &CheckOptions,
) -> (Outcome, Option<f64>) {
    let n = gains.dof();
    let start = CascadeStart {
        s: vec![0.0; n],
        rho: vec![0.0; n],
        xi_tilde: xi_tilde.to_vec(),
        sigma: sigma.to_vec(),
        storage: 0.0,
    };
    // With s ≡ 0 the upstream plays no part; any inertia range gives the same bounds.
    let unit = InertiaRange { min: 1.0, max: 1.0 };
    let env = Envelope::new(gains, g1, &Global::None(NoGlobal), unit, &start);
    let horizon = env.horizons(&options.tolerances, gains).all();
    let mut tracker = Tracker::new(L2_ZERO_GAS, options);
    let y: Vec<f64> = xi_tilde.iter().chain(sigma).copied().collect();
    let tol = options.tolerances;
    let within = within(options);
    let down = gains.downstream_windows();
    // Inside, and confined there by the bounds from this state (A = 0): |ξ̃_i| ≤ tol and
    // max(σ_i, σ*(|ξ̃_i|)) ≤ tol·σ̄_i.
    let inside = |y: &[f64]| {
        (0..n).all(|i| {
            let level = tol.window * down[i].width();
            within(y[i].abs(), tol.error)
                && within(y[n + i].max(down[i].ceiling(y[i].abs())), level)
        })
    };
    let mut since = Since::default();
    since.update(0.0, inside(&y));
    let since = std::cell::RefCell::new(since);
    let end = horizon.min(options.max_time);
    let run = integrate_in_chunks(
        system,
        y,
        options,
        |t| (t < end && since.borrow().0.is_none()).then_some(end),
        |tk, yk| {
            for i in 0..n {
                let (e, s) = (yk[i], yk[n + i]);
                if !(e.is_finite() && s.is_finite()) {
                    tracker.fail(tk, format!("non-finite state at joint {i}"));
                }
                tracker.bound(tk, e.abs(), env.error(i, tk), || {
                    format!("|xi_tilde[{i}]| against its envelope")
                });
                tracker.bound(tk, s, env.sigma(i, tk), || {
                    format!("sigma[{i}] against its envelope")
                });
            }
            since.borrow_mut().update(tk, inside(yk));
            Ok(())
        },
    );
    if let Some((t, what)) = run.failure {
        tracker.fail(t, what);
    }
    let since = since.into_inner();
    // Inside the ball is inside for good here (see above).
    let certified = since.0.is_some();
    convergence(
        &mut tracker,
        &since,
        horizon,
        run.reached,
        certified,
        "the unforced downstream",
    );
    (tracker.finish(), since.0)
}

/// The obligations [`check_closed_loop`] reports, in its order.
pub const CLOSED_LOOP_OBLIGATIONS: [ObligationId; 15] = [
    T2_UGAS,
    T2_UPSTREAM_UGAS,
    T2_UGB,
    T2_RATE_BOUND,
    T2_HORIZON,
    L1_ERROR_ENVELOPE,
    L1_ERROR_BOUND,
    L1_SIGMA_CEILING,
    L2_ZERO_GAS,
    L3_RHO_CEILING,
    L3_CONVERGING_INPUT,
    L4_DECREASE,
    L4_UNIFORM_C,
    T3_CASCADE,
    C_FEEDBACK_SECTOR,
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
/// - `L3.rho-ceiling`: ρ_i ≤ max(ρ_i(0), ρ*(sup|s_i|)), the sup over the continuous path
///   bounded from the samples by a derived sampling term;
/// - `L4.decrease`: along the integrated state, U(t_k) − U(t_{k−1}) ≤ −∫ sᵀE_ρH1 s (the
///   integral integrated with the state): (17) on the plant; `L4.uniform-c`: E_ρ ≥ c of (18);
/// - `T2.ugas`, `T2.upstream-ugas`, `L3.converging-input`: inside the tolerances by the derived
///   horizon, and for good (certified by the bounds derived from the state at the end, or the
///   horizon reached); no non-finite value;
/// - `L2.zero-gas`: [`check_unforced_downstream`] from the same (ξ̃(0), σ(0));
/// - `T3.cascade`: the three hypotheses of Theorem 3 on this case (`T2.upstream-ugas`,
///   `L2.zero-gas`, `T2.ugb`);
/// - `C.feedback-sector`: the pointwise (17) on the law's own output, sᵀv ≤ −sᵀE_ρH1 s: a check
///   of the code (the sector condition of v_g2 through (9)), not of the plant.
///
/// M's eigenvalue range is taken along the samples and widened by the sampling term of
/// `proofs/verification.md` (for a constant M, exact from the start).
///
/// # Errors
/// [`CheckError`] if the initial condition or the trajectory does not fit the model, the
/// controller refuses the model, gains, globals or initial state, or M(q0) is not positive
/// definite.
// obligation: T2.rate-bound
// obligation: L1.error-envelope
// obligation: T2.horizon
pub fn check_closed_loop<R: RobotModel>(
    model: R,
    gains: &UnitingGains,
    g1: &Global,
    g2: &Global,
    initial: &InitialCondition,
    trajectory: &Trajectory,
    options: &CheckOptions,
) -> Result<CaseReport, CheckError> {
    check_law(model, None, gains, g1, g2, initial, trajectory, options)
}

/// [`check_closed_loop`] on a wrong closed loop of the catalogue: the plant `model` driven by
/// `fault`'s law, judged as the claimed `gains`, `g1`, `g2` (the checks that flag it are the
/// discrimination table of `docs/verification.md`).
///
/// # Errors
/// As [`check_closed_loop`], and [`CheckError::Fault`] for a fault without a continuous-time
/// law ([`Fault::LateTorque`]) or whose law cannot be built.
#[allow(clippy::too_many_arguments)]
pub fn check_fault<R: RobotModel + Clone + 'static>(
    fault: Fault,
    model: R,
    gains: &UnitingGains,
    g1: &Global,
    g2: &Global,
    initial: &InitialCondition,
    trajectory: &Trajectory,
    options: &CheckOptions,
) -> Result<CaseReport, CheckError> {
    let law = fault
        .law(&model, gains, g1, g2)
        .map_err(|e| CheckError::Fault(e.to_string()))?
        .ok_or_else(|| CheckError::Fault(format!("{} has no continuous-time law", fault.name())))?;
    check_law(
        model,
        Some(law),
        gains,
        g1,
        g2,
        initial,
        trajectory,
        options,
    )
}

/// The checks of [`check_closed_loop`] on the plant `model` driven by `law` (the claimed
/// controller if `None`).
#[allow(clippy::too_many_arguments)]
fn check_law<R: RobotModel>(
    model: R,
    law: Option<Box<dyn Law>>,
    gains: &UnitingGains,
    g1: &Global,
    g2: &Global,
    initial: &InitialCondition,
    trajectory: &Trajectory,
    options: &CheckOptions,
) -> Result<CaseReport, CheckError> {
    let n = model.dof();
    for (input, x) in [
        (Input::TrackingError, &initial.error),
        (Input::Velocity, &initial.velocity),
        (Input::Sigma, &initial.sigma),
        (Input::Rho, &initial.rho),
    ] {
        check_vector(input, x, n).map_err(CheckError::InitialCondition)?;
    }
    trajectory.validate(n).map_err(CheckError::Trajectory)?;
    let mut controller = UnitingController::new(model, gains, g1.clone(), g2.clone())
        .map_err(CheckError::Control)?;
    controller
        .set_state(&initial.sigma, &initial.rho)
        .map_err(CheckError::Control)?;
    let closed = match law {
        None => ClosedLoop::new(controller, trajectory.clone()),
        Some(law) => {
            if law.dof() != n {
                return Err(CheckError::Fault(format!(
                    "the law has {} joints, the model {n}",
                    law.dof()
                )));
            }
            ClosedLoop::with_law(controller, law, trajectory.clone())
        }
    };
    let (mut qd, mut vd, mut ad) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    trajectory.sample(0.0, &mut qd, &mut vd, &mut ad);
    let y: Vec<f64> = (0..n)
        .map(|i| qd[i] + initial.error[i])
        .chain(initial.velocity.iter().copied())
        .chain(initial.sigma.iter().copied())
        .chain(initial.rho.iter().copied())
        .chain(std::iter::repeat_n(0.0, n + 1))
        .collect();
    let out0 = closed.try_evaluate(0.0, &y).map_err(CheckError::Control)?;
    let mut mass = DMatrix::zeros(n, n);
    closed.mass(&y, &mut mass);
    let range = InertiaRange::of(&mass);
    if !(range.min > 0.0 && range.max.is_finite()) {
        return Err(CheckError::NotPositiveDefinite {
            min: range.min,
            max: range.max,
        });
    }
    let storage0 = storage(&mass, &out0.s).map_err(CheckError::InitialCondition)?;
    let start = CascadeStart {
        s: out0.s.clone(),
        rho: initial.rho.clone(),
        xi_tilde: out0.xi_tilde.clone(),
        sigma: initial.sigma.clone(),
        storage: storage0,
    };
    let mut sampler = SampleChecks {
        n,
        gains,
        g1,
        g2,
        initial,
        options,
        start: &start,
        env: Envelope::new(gains, g1, g2, range, &start),
        range,
        mass,
        coriolis: DMatrix::zeros(n, n),
        mdot: DMatrix::zeros(n, n),
        range_memo: MatrixMemo::new(n),
        mdot_memo: MatrixMemo::new(n),
        out: ControlOutput::zeros(n),
        law: ControlOutput::zeros(n),
        trackers: Trackers::new(&CLOSED_LOOP_OBLIGATIONS, options),
        sup_s: vec![0.0; n],
        since: [Since::default(), Since::default(), Since::default()],
        previous: None,
        last: None,
        confined: Confinement::default(),
        samples: 0,
    };
    let tol = options.tolerances;
    let run = match sampler.check(&closed, 0.0, &y) {
        Err(what) => Integrated {
            reached: 0.0,
            failure: Some((0.0, what)),
        },
        Ok(()) => {
            let sampler = std::cell::RefCell::new(&mut sampler);
            integrate_in_chunks(
                &closed,
                y,
                options,
                |t| {
                    let mut s = sampler.borrow_mut();
                    let stop = s.env.horizons(&tol, gains).all().min(options.max_time);
                    s.confine();
                    let diverged = s.trackers.worst_margin() < DIVERGED;
                    (t < stop && !s.confined.all && !diverged).then_some(stop)
                },
                |tk, yk| sampler.borrow_mut().check(&closed, tk, yk),
            )
        }
    };
    sampler.confine();
    let horizons = sampler.env.horizons(&tol, gains);
    let (horizon, upstream_horizon) = (horizons.all(), horizons.upstream());
    let rho_horizon = horizons.rho.iter().copied().fold(0.0, f64::max);
    let confined = sampler.confined;
    let diverged = sampler.trackers.worst_margin() < DIVERGED;
    let trackers = &mut sampler.trackers;
    let [all_in, up_in, rho_in] = &sampler.since;
    if let Some((at, what)) = run.failure {
        for id in [T2_UGAS, T2_UPSTREAM_UGAS, L3_CONVERGING_INPUT] {
            trackers.get(id).fail(at, what.clone());
        }
    } else if diverged {
        // Not UGB, so not UGAS: the state left a derived bound by a factor of a million.
        trackers.get(T2_UGAS).fail(
            run.reached,
            format!(
                "diverged: a quantity a million times beyond its derived bound by t = {} s",
                run.reached
            ),
        );
    } else {
        let t = run.reached;
        convergence(
            trackers.get(T2_UGAS),
            all_in,
            horizon,
            t,
            confined.all,
            "the closed loop",
        );
        convergence(
            trackers.get(T2_UPSTREAM_UGAS),
            up_in,
            upstream_horizon,
            t,
            confined.upstream,
            "the upstream (s, rho)",
        );
        convergence(
            trackers.get(L3_CONVERGING_INPUT),
            rho_in,
            rho_horizon,
            t,
            confined.rho,
            "rho",
        );
    }
    let (zero_gas, _) = match closed.unforced_law() {
        None => check_unforced_downstream(gains, g1, &start.xi_tilde, &initial.sigma, options)?,
        Some(field) => {
            unforced::<UnforcedLaw<'_>>(&field, gains, g1, &start.xi_tilde, &initial.sigma, options)
        }
    };
    let mut outcomes = std::mem::replace(trackers, Trackers::new(&[], options)).finish();
    let find = |outcomes: &[Outcome], id: ObligationId| {
        outcomes
            .iter()
            .position(|o| o.id == id)
            .expect("a closed-loop obligation")
    };
    let at = find(&outcomes, L2_ZERO_GAS);
    outcomes[at] = zero_gas;
    let cascade = cascade_outcome([
        &outcomes[find(&outcomes, T2_UPSTREAM_UGAS)],
        &outcomes[find(&outcomes, L2_ZERO_GAS)],
        &outcomes[find(&outcomes, T2_UGB)],
    ]);
    let at = find(&outcomes, T3_CASCADE);
    outcomes[at] = cascade;
    Ok(CaseReport {
        outcomes,
        convergence_time: all_in.0,
        horizon,
        upstream_horizon,
        simulated: run.reached,
        samples: sampler.samples,
        inertia: (sampler.range.min, sampler.range.max),
    })
}

/// `T3.cascade` on one case: Theorem 3's three hypotheses (upstream UGAS, downstream 0-GAS,
/// UGB) all held; its margin is the weakest one's.
// obligation: T3.cascade
fn cascade_outcome(parts: [&Outcome; 3]) -> Outcome {
    let worst = parts
        .iter()
        .min_by(|a, b| a.margin.total_cmp(&b.margin))
        .expect("three parts");
    Outcome {
        id: T3_CASCADE,
        holds: parts.iter().all(|p| p.holds),
        inconclusive: parts.iter().any(|p| p.inconclusive),
        margin: worst.margin,
        at: worst.at,
        detail: format!("weakest hypothesis {}: {}", worst.id, worst.detail),
    }
}

/// What a sample leaves for the next: its time, U, the dissipation integral D, s, |Ṁ| =
/// |C + Cᵀ|₂ and |C|_F at it, and M's eigenvalue range there.
#[derive(Clone, Debug)]
struct Previous {
    t: f64,
    storage: f64,
    dissipation: f64,
    s: Vec<f64>,
    mdot: f64,
    coriolis: f64,
    range: InertiaRange,
}

/// The checks of [`check_closed_loop`] at one sample, with what they carry from sample to
/// sample: the envelope (re-derived when the eigenvalue range of M grows), sup|s_i|, since when
/// each ball holds, the previous sample, and the trackers.
struct SampleChecks<'a> {
    n: usize,
    gains: &'a UnitingGains,
    g1: &'a Global,
    g2: &'a Global,
    initial: &'a InitialCondition,
    options: &'a CheckOptions,
    start: &'a CascadeStart,
    env: Envelope,
    range: InertiaRange,
    mass: DMatrix<f64>,
    coriolis: DMatrix<f64>,
    /// C + Cᵀ = Ṁ.
    mdot: DMatrix<f64>,
    /// M's eigenvalue range and |Ṁ|'s largest eigenvalue, kept while M (C) does not change.
    range_memo: MatrixMemo<InertiaRange>,
    mdot_memo: MatrixMemo<f64>,
    /// The claimed controller's and the driving law's output at the sample.
    out: ControlOutput,
    law: ControlOutput,
    trackers: Trackers,
    /// sup |s_i| over the continuous path so far (the samples and the sampling term).
    sup_s: Vec<f64>,
    /// Since when the whole state, the upstream (s, ρ), and ρ alone are inside their balls.
    since: [Since; 3],
    previous: Option<Previous>,
    /// The cascade state at the last sample, for the bounds derived from it.
    last: Option<CascadeStart>,
    /// Which balls the bounds from the last sample confine the state to for good.
    confined: Confinement,
    samples: usize,
}

impl SampleChecks<'_> {
    /// Checks the sample (tk, yk) of the closed loop; an error is a state no check can judge
    /// (non-finite, or refused by the controller).
    fn check<R: RobotModel>(
        &mut self,
        closed: &ClosedLoop<R, Global, Global>,
        tk: f64,
        yk: &[f64],
    ) -> Result<(), String> {
        let inside = self.bounds(closed, tk, yk)?;
        self.samples += 1;
        let [all, upstream, rho] = &mut self.since;
        all.update(tk, inside.all);
        upstream.update(tk, inside.upstream);
        rho.update(tk, inside.rho);
        Ok(())
    }

    /// Whether the bounds derived from the last sample's state confine it to the tolerance
    /// balls for good (only tried where it is inside them).
    fn confine(&mut self) {
        let Some(last) = &self.last else { return };
        if self.since[1].0.is_none() && self.since[2].0.is_none() {
            self.confined = Confinement::default();
            return;
        }
        let env = Envelope::new(self.gains, self.g1, self.g2, self.range, last);
        let c = env.confines(&self.options.tolerances, self.gains, within(self.options));
        self.confined = Confinement {
            all: c.all && self.since[0].0.is_some(),
            upstream: c.upstream && self.since[1].0.is_some(),
            rho: c.rho && self.since[2].0.is_some(),
        };
    }

    // obligation: L4.decrease
    // obligation: C.feedback-sector
    // obligation: L3.rho-ceiling
    fn bounds<R: RobotModel>(
        &mut self,
        closed: &ClosedLoop<R, Global, Global>,
        tk: f64,
        yk: &[f64],
    ) -> Result<Inside, String> {
        let (n, gains, options) = (self.n, self.gains, self.options);
        if !yk.iter().all(|v| v.is_finite()) {
            return Err("non-finite state".into());
        }
        // The outputs into the sampler's buffers (taken for the call, given back at its end).
        let mut out = std::mem::take(&mut self.out);
        let mut law_out = std::mem::take(&mut self.law);
        if closed.evaluate_into(tk, yk, &mut out).is_err() {
            return Err("the controller refused the state".into());
        }
        let law = if closed.has_law() {
            closed
                .law_output_into(tk, yk, &mut law_out)
                .map_err(|e| format!("the law refused the state: {e}"))?;
            &law_out
        } else {
            &out
        };
        if !law.torque.iter().all(|v| v.is_finite()) {
            return Err("non-finite torque".into());
        }
        closed.mass(yk, &mut self.mass);
        closed.coriolis(yk, &mut self.coriolis);
        let here = self.range_memo.get(&self.mass, InertiaRange::of);
        let mdot = {
            let (c, sym) = (&self.coriolis, &mut self.mdot);
            self.mdot_memo.get(c, |c| {
                for j in 0..n {
                    for i in 0..n {
                        sym[(i, j)] = c[(i, j)] + c[(j, i)];
                    }
                }
                sym.symmetric_eigenvalues().amax()
            })
        };
        // The range over the continuous path since the previous sample: |dλ/dt| ≤ |Ṁ| =
        // |C + Cᵀ| (Weyl), so over a step of length τ the eigenvalues stay within
        // ½τ·max|Ṁ| of the mean of their end values (the sampling term; |Ṁ| at the ends).
        let path = match &self.previous {
            None => here,
            Some(p) => sampling::path_range(here, p.range, tk - p.t, mdot.max(p.mdot)),
        };
        if let Some(range) = sampling::widened(self.range, path) {
            self.range = range;
            self.env = Envelope::new(gains, self.g1, self.g2, self.range, self.start);
        }
        let (env, t) = (&self.env, &mut self.trackers);
        let up = gains.upstream_windows();
        let down = gains.downstream_windows();
        let (sigma, rho) = (&yk[2 * n..3 * n], &yk[3 * n..4 * n]);
        let (integral, dissipation) = (&yk[4 * n..5 * n], yk[5 * n]);
        let u = storage(&self.mass, &out.s).unwrap_or(f64::NAN);
        let s_norm = out.s.iter().map(|x| x * x).sum::<f64>().sqrt();
        // T2.ugb: the explicit bounds of proofs/theorem-2.md step 3.
        t.get(T2_UGB)
            .bound(tk, u, env.storage0, || "U against U(0)".into());
        t.get(T2_UGB)
            .bound(tk, s_norm, env.sliding_radius, || "|s| against A".into());
        t.get(T2_RATE_BOUND).bound(tk, u, env.storage(tk), || {
            "U against U(0)exp(-2ht/lambda_M)".into()
        });
        t.get(T2_RATE_BOUND).bound(tk, s_norm, env.sliding(tk), || {
            "|s| against A exp(-mu t)".into()
        });
        // L4.decrease on the plant: U(t_k) + (D(t_k) − D(t_{k−1})) ≤ U(t_{k−1}), D = ∫sᵀE_ρH1 s.
        // sup|s_i| over the step: |ṡ| ≤ (|C| + max_i max(H1_i, κ2_i))|s|/λ_m by (10a), and
        // |s| ≤ √(2U(t_{k−1})/λ_m) on the step (U does not grow), so |s_i| exceeds the mean of
        // its end values by at most half the step times that (the sampling term).
        let slope = (0..n)
            .map(|i| gains.damping()[i].max(sector_slope(self.g2, i)))
            .fold(0.0, f64::max);
        if let Some(p) = &self.previous {
            t.get(L4_DECREASE)
                .bound(tk, u + (dissipation - p.dissipation), p.storage, || {
                    "U + the dissipation of the step against U at the step's start".into()
                });
            let coriolis = self.coriolis.norm().max(p.coriolis);
            let (reach, rate) = sampling::sliding_reach(p.storage, self.range.min, coriolis, slope);
            for i in 0..n {
                let excursion =
                    sampling::step_excursion(out.s[i].abs(), p.s[i].abs(), tk - p.t, rate, reach);
                self.sup_s[i] = self.sup_s[i].max(excursion);
            }
        }
        for i in 0..n {
            self.sup_s[i] = self.sup_s[i].max(out.s[i].abs());
            let e = out.xi_tilde[i].abs();
            t.get(T2_UGB).bound(tk, e, env.error_radius[i], || {
                format!("|xi_tilde[{i}]| against X")
            });
            t.get(T2_UGB).bound(tk, sigma[i], env.sigma_bound[i], || {
                format!("sigma[{i}] against its bound")
            });
            t.get(T2_UGB).bound(tk, rho[i], env.rho_bound[i], || {
                format!("rho[{i}] against its bound")
            });
            t.get(L1_ERROR_ENVELOPE).bound(tk, e, env.error(i, tk), || {
                format!("|xi_tilde[{i}]| against its envelope")
            });
            t.get(T2_HORIZON).bound(tk, sigma[i], env.sigma(i, tk), || {
                format!("sigma[{i}] against its envelope")
            });
            t.get(T2_HORIZON).bound(tk, rho[i], env.rho(i, tk), || {
                format!("rho[{i}] against its envelope")
            });
            let gain = self.initial.rho[i].max(up[i].ceiling(self.sup_s[i]));
            t.get(L3_RHO_CEILING).bound(tk, rho[i], gain, || {
                format!("rho[{i}] against max(rho0, rho*(sup|s|))")
            });
        }
        // C.feedback-sector: (17) pointwise on the law's own output, sᵀv ≤ −sᵀE_ρH1 s within
        // the monitor's rounding tolerance: a check of the code, which any plant passes.
        if let Ok(r) = upstream_report(&self.mass, law, gains.damping(), options.rel_slack) {
            let scale = r.bound.abs() + r.rate.abs() + options.abs_slack;
            t.get(C_FEEDBACK_SECTOR)
                .record(tk, (r.margin + r.tolerance) / scale, || {
                    "(17) on the law's output: s'v against -s'E_rho H1 s".into()
                });
        }
        // L4.uniform-c: E_ρ ≥ c of (18), c from s(0) and the eigenvalue range.
        let c = lemma4_window_floor(up, &self.start.s, self.range.min, self.range.max);
        for i in 0..n {
            t.get(L4_UNIFORM_C).bound(tk, c, out.e_rho[i], || {
                format!("c of (18) against E_rho[{i}]")
            });
        }
        // L1 with the trajectory's own ∫|s_i| (integrated with the state).
        for i in 0..n {
            let reach = self.start.xi_tilde[i].abs() + integral[i];
            t.get(L1_ERROR_BOUND)
                .bound(tk, out.xi_tilde[i].abs(), reach, || {
                    format!("|xi_tilde[{i}]| against |xi_tilde(0)| + int|s|")
                });
            let ceiling = self.initial.sigma[i].max(down[i].ceiling(reach));
            t.get(L1_SIGMA_CEILING).bound(tk, sigma[i], ceiling, || {
                format!("sigma[{i}] against its ceiling")
            });
        }
        let tol = options.tolerances;
        let within = within(options);
        let rho_inside = (0..n).all(|i| within(rho[i], tol.window * up[i].width()));
        let up_inside = within(s_norm, tol.sliding) && rho_inside;
        let inside = up_inside
            && (0..n).all(|i| {
                within(out.xi_tilde[i].abs(), tol.error)
                    && within(sigma[i], tol.window * down[i].width())
            });
        let coriolis = self.coriolis.norm();
        match &mut self.previous {
            // The last sample's buffers reused.
            Some(p) => {
                (p.t, p.storage, p.dissipation) = (tk, u, dissipation);
                p.s.clone_from(&out.s);
                (p.mdot, p.coriolis, p.range) = (mdot, coriolis, here);
            }
            None => {
                self.previous = Some(Previous {
                    t: tk,
                    storage: u,
                    dissipation,
                    s: out.s.clone(),
                    mdot,
                    coriolis,
                    range: here,
                })
            }
        }
        let at_zero = |to: &mut Vec<f64>, from: &[f64]| {
            to.clear();
            to.extend(from.iter().map(|x| x.max(0.0)));
        };
        match &mut self.last {
            Some(l) => {
                l.s.clone_from(&out.s);
                at_zero(&mut l.rho, rho);
                l.xi_tilde.clone_from(&out.xi_tilde);
                at_zero(&mut l.sigma, sigma);
                l.storage = u;
            }
            None => {
                self.last = Some(CascadeStart {
                    s: out.s.clone(),
                    rho: rho.iter().map(|x| x.max(0.0)).collect(),
                    xi_tilde: out.xi_tilde.clone(),
                    sigma: sigma.iter().map(|x| x.max(0.0)).collect(),
                    storage: u,
                })
            }
        }
        (self.out, self.law) = (out, law_out);
        Ok(Inside {
            all: inside,
            upstream: up_inside,
            rho: rho_inside,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::global::{GlobalRole, GlobalSpec};
    use crate::model::ConstantInertia;
    use crate::params::GainSpec;
    use crate::verification::faults::{FaultyModel, ModelFault};

    /// "Within" is x ≤ level·(1 + rel) + abs: the slack's edge is in, the next float is out.
    #[test]
    fn within_is_the_level_up_to_the_relative_and_absolute_slack() {
        let options = CheckOptions::default();
        let within = within(&options);
        for level in [0.0, 1e-9, 2.0, 3e5] {
            let edge = level * (1.0 + options.rel_slack) + options.abs_slack;
            assert!(within(edge, level), "{level}");
            assert!(!within(edge.next_up(), level), "{level}");
        }
    }

    /// States below 1e-100 restart as 0, the rest (1e-100 itself included) as they were; rates
    /// below 1e-100 are integrated as 0, the rest as they are.
    #[test]
    fn negligible_states_and_rates_are_flushed_to_zero_and_nothing_else() {
        let mut y = [1e-101, -1e-101, 1e-100, -1e-100, 5e-324, 0.3, -2.0];
        restart_state(&mut y);
        assert_eq!(y, [0.0, 0.0, 1e-100, -1e-100, 0.0, 0.3, -2.0]);
        struct Rates;
        impl ODE<f64, Vec<f64>> for Rates {
            fn diff(&self, _: f64, _: &Vec<f64>, dydt: &mut Vec<f64>) {
                dydt.copy_from_slice(&[1e-101, -1e-101, 1e-100, -1e-100, 0.3]);
            }
        }
        let mut rates = vec![0.0; 5];
        Flushed(&Rates).diff(0.0, &vec![0.0; 5], &mut rates);
        assert_eq!(rates, [0.0, 0.0, 1e-100, -1e-100, 0.3]);
    }

    /// A chunk is at least one maximal step long: a stop closer than that is passed by the
    /// integration (ẏ = −y here), which reports the end of the step it took.
    #[test]
    fn a_chunk_is_at_least_one_maximal_step() {
        struct Decay;
        impl ODE<f64, Vec<f64>> for Decay {
            fn diff(&self, _: f64, y: &Vec<f64>, dydt: &mut Vec<f64>) {
                dydt[0] = -y[0];
            }
        }
        let options = CheckOptions::default();
        let mut last = 0.0;
        let run = integrate_in_chunks(
            &Decay,
            vec![1.0],
            &options,
            |t| (t == 0.0).then_some(0.25 * options.max_step),
            |t, y| {
                last = t;
                assert!((y[0] - (-t).exp()).abs() < 1e-9, "{t}: {}", y[0]);
                Ok(())
            },
        );
        assert!(run.failure.is_none());
        assert_eq!(run.reached, options.max_step);
        assert_eq!(last, options.max_step);
    }

    /// The closed loop is inside its tolerances once σ is below tol·σ̄ (the window's level),
    /// not before: from ξ̃ = 1e-9 at rest, ρ = 0 and σ(0) = 10·tol·σ̄, s and ξ̃ are inside at
    /// once and σ decays at about K2 − K3 (E ≈ 1 there), entering at ln 10/(K2 − K3).
    #[test]
    fn the_closed_loop_converges_when_sigma_enters_its_level() {
        let m = DMatrix::from_row_slice(1, 1, &[2.0]);
        let model = ConstantInertia::new(m, vec![0.0]).unwrap();
        let options = CheckOptions::default();
        let level = options.tolerances.window * 0.1;
        let initial = InitialCondition {
            error: vec![1e-9],
            velocity: vec![0.0],
            sigma: vec![10.0 * level],
            rho: vec![0.0],
        };
        let report = check_hold(model, &initial, &options).unwrap();
        assert!(report.holds(), "{report:?}");
        let entered = report.convergence_time.unwrap();
        entered_after_the_contraction(entered, options.max_step);
    }

    /// Inside at the end of a budget that ends before the horizon, but not confined there by
    /// the bounds derived from that state, is inconclusive, not held: with M = diag(100, 1)
    /// and s = (5e-7, 0), |s| is inside 1e-6 but A = √(sᵀMs/λ_min) = 5e-6 is not.
    #[test]
    fn inside_at_the_budget_but_not_confined_is_inconclusive() {
        let m = DMatrix::from_row_slice(2, 2, &[100.0, 0.0, 0.0, 1.0]);
        let model = ConstantInertia::new(m, vec![0.0; 2]).unwrap();
        let options = CheckOptions {
            max_time: 0.1,
            ..CheckOptions::default()
        };
        let initial = InitialCondition {
            error: vec![0.0; 2],
            velocity: vec![5e-7, 0.0],
            sigma: vec![0.0; 2],
            rho: vec![0.0; 2],
        };
        let report = check_hold(model, &initial, &options).unwrap();
        let upstream = report.outcome(T2_UPSTREAM_UGAS.as_str()).unwrap();
        assert!(upstream.holds && upstream.inconclusive, "{upstream:?}");
    }

    /// A plant whose M(q(0)) is not positive definite (here zero, or negative definite) is
    /// refused before anything is integrated, with the eigenvalue range that fails. (A NaN in
    /// M makes the law's torque NaN first: `ControlError::NonFiniteOutput`.)
    #[test]
    fn a_mass_matrix_that_is_not_positive_definite_is_refused() {
        let m = DMatrix::from_row_slice(2, 2, &[2.0, 0.3, 0.3, 1.0]);
        let model = ConstantInertia::new(m, vec![0.0; 2]).unwrap();
        let initial = InitialCondition {
            error: vec![0.5, -0.2],
            velocity: vec![0.0; 2],
            sigma: vec![0.0; 2],
            rho: vec![0.0; 2],
        };
        let options = CheckOptions::default();
        let check = |factor: f64| {
            let plant = FaultyModel::new(model.clone(), ModelFault::InertiaScaled(factor));
            check_hold(plant, &initial, &options)
        };
        // The right plant is checked, at least one sample per maximal step.
        let report = check(1.0).unwrap();
        assert!(report.simulated > 0.0);
        assert!(
            report.samples as f64 >= report.simulated / options.max_step,
            "{} samples over {} s",
            report.samples,
            report.simulated
        );
        for factor in [0.0, -1.0] {
            match check(factor) {
                Err(CheckError::NotPositiveDefinite { min, max }) => {
                    assert!(!(min > 0.0 && max.is_finite()), "{factor}: {min}, {max}");
                }
                other => panic!("{factor}: {other:?}"),
            }
        }
    }

    /// σ started at 10·tol·σ̄ falls below tol·σ̄ after ln 10/(K2 − K3) with these gains: the
    /// time "inside" was entered, to one step of `max_step`.
    fn entered_after_the_contraction(entered: f64, max_step: f64) {
        let expected = 10f64.ln() / (20.0 - 5.0);
        assert!(
            entered >= expected && entered <= expected + max_step,
            "entered at {entered} s, expected {expected} s to a step"
        );
    }

    /// The gains of these tests on `n` joints (K2 − K3 = 15, σ̄ = 0.1, ρ̄ = 0.5).
    fn gains(n: usize) -> UnitingGains {
        GainSpec {
            k1: 10.0.into(),
            k2: 20.0.into(),
            k3: 5.0.into(),
            h1: 30.0.into(),
            h2: 10.0.into(),
            h3: 2.0.into(),
            sigma_bar: 0.1.into(),
            rho_bar: 0.5.into(),
        }
        .validate(n)
        .unwrap()
    }

    /// tanh saturations of bound 1 and slope 2, downstream and upstream.
    fn globals(n: usize) -> (Global, Global) {
        let g = |role| {
            GlobalSpec::Tanh {
                bound: 1.0.into(),
                gain: 2.0.into(),
            }
            .build(role, n)
            .unwrap()
        };
        (g(GlobalRole::Downstream), g(GlobalRole::Upstream))
    }

    /// `check_closed_loop` of `plant` with [`gains`] and [`globals`], holding q_d = 0.
    fn check_hold<R: RobotModel>(
        plant: R,
        initial: &InitialCondition,
        options: &CheckOptions,
    ) -> Result<CaseReport, CheckError> {
        let n = plant.dof();
        let (g1, g2) = globals(n);
        let hold = Trajectory::Hold {
            position: vec![0.0; n],
        };
        check_closed_loop(plant, &gains(n), &g1, &g2, initial, &hold, options)
    }

    /// Lemma 2's check enters the ball when σ is below tol·σ̄ (the window's level), not
    /// before: from ξ̃ = 1e-9 and σ(0) = 10·tol·σ̄ the error is inside at once and σ decays at
    /// about K2 − K3 (E ≈ 1 there), so it enters at ln 10/(K2 − K3) = 0.15 s, to a step.
    #[test]
    fn the_unforced_downstream_is_inside_once_sigma_is_below_its_level() {
        let gains = gains(1);
        let (g1, _) = globals(1);
        let options = CheckOptions::default();
        let level = options.tolerances.window * 0.1;
        let (outcome, since) =
            check_unforced_downstream(&gains, &g1, &[1e-9], &[10.0 * level], &options).unwrap();
        assert!(outcome.holds && !outcome.inconclusive, "{outcome:?}");
        let entered = since.unwrap();
        entered_after_the_contraction(entered, options.max_step);
    }

    /// A non-finite state of the unforced field fails Lemma 2's check by name, even where only
    /// one of ξ̃, σ is non-finite. DOP853 rejects a step whose stages are not finite (a NaN
    /// rate fails the check as the integrator's failure), but it accepts a step whose state
    /// overflows from finite rates, its error scale being infinite there: σ̇ = 1e307
    /// reaches σ = +∞ after about 18 s of maximal steps.
    #[test]
    fn a_non_finite_unforced_state_fails_by_name() {
        struct Rate(f64);
        impl ODE<f64, Vec<f64>> for Rate {
            fn diff(&self, _: f64, y: &Vec<f64>, dydt: &mut Vec<f64>) {
                dydt[0] = -y[0];
                dydt[1] = self.0;
            }
        }
        let gains = gains(1);
        let g1 = GlobalSpec::None.build(GlobalRole::Downstream, 1).unwrap();
        let options = CheckOptions::default();
        let (overflow, _) = unforced(&Rate(1e307), &gains, &g1, &[0.5], &[0.01], &options);
        assert!(!overflow.holds, "{overflow:?}");
        assert!(
            overflow.detail.contains("non-finite state at joint 0"),
            "{overflow:?}"
        );
        let (nan, _) = unforced(&Rate(f64::NAN), &gains, &g1, &[0.5], &[0.01], &options);
        assert!(!nan.holds && nan.at == 0.0, "{nan:?}");
        assert!(nan.detail.contains("the integrator failed"), "{nan:?}");
    }
}
