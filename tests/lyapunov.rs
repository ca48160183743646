//! The Lyapunov monitors along closed-loop trajectories integrated by Dormand–Prince.
//!
//! Obligations: `L4.decrease` (U̇ ≤ −sᵀE_ρH1 s at every sample and U nonincreasing),
//! `L4.uniform-c` (E_ρ ≥ c of (18) along the trajectory), `L1.error-bound` and
//! `L1.sigma-ceiling` (the downstream bounds), `L3.rho-ceiling` and `L3.converging-input`
//! (ρ below its input gain, back to 0 as s → 0), `T2.sector-g2` (a controller breaking the sector
//! condition is reported), `T2.ugas` (the sampled closed loop converges), `T2.upstream-ugas`
//! (s, ρ → 0), `T2.ugb` (the explicit bounds), `T2.inertia-bounds` (c computed from the
//! extreme eigenvalues of M), `L4.ugb` (U never above U(0)), `L4.exponential` and
//! `L4.integrable` (the UGAS estimate of s and its integral), `E7.explicit-bounds` and
//! `E9.explicit-c` (the bounds that replace the paper's end set and its implicit c hold along
//! the motion).

mod common;

use ava_control::desired::Trajectory;
use ava_control::global::{GlobalRole, GlobalSpec};
use ava_control::lyapunov::{
    DownstreamJointReport, DownstreamMonitor, SampledDecrease, UpstreamMonitor,
    lemma4_window_floor, storage,
};
use ava_control::verification::ClosedLoop;
use ava_control::{ConstantInertia, Desired, GainSpec, GlobalController, UnitingController};
use common::*;
use differential_equations::prelude::*;
use nalgebra::DMatrix;
use num_dual::DualNum;

const ODE_TOL: f64 = 1e-10;

/// The closed loop from `y0` over [0, horizon] by Dormand–Prince at `ODE_TOL`, sampled every `dt`.
fn solve<R: ava_control::RobotModel, G1: GlobalController, G2: GlobalController>(
    closed: &ClosedLoop<R, G1, G2>,
    y0: Vec<f64>,
    horizon: f64,
    dt: f64,
) -> Solution<f64, Vec<f64>> {
    IVP::ode(closed, 0.0, horizon, y0)
        .method(
            ExplicitRungeKutta::dopri5()
                .rtol(ODE_TOL)
                .atol(ODE_TOL)
                .max_steps(10_000_000),
        )
        .even(dt)
        .solve()
        .unwrap()
}

fn plant() -> ConstantInertia {
    let m = DMatrix::from_row_slice(3, 3, &[2.0, 0.3, 0.1, 0.3, 1.5, -0.2, 0.1, -0.2, 0.8]);
    ConstantInertia::new(m, vec![0.5, -1.2, 3.0]).unwrap()
}

fn spec() -> GainSpec {
    GainSpec {
        k1: [8.0, 10.0, 12.0].into(),
        k2: [20.0, 20.0, 30.0].into(),
        k3: [5.0, 2.0, 10.0].into(),
        h1: [30.0, 20.0, 10.0].into(),
        h2: [10.0, 12.0, 8.0].into(),
        h3: [2.0, 3.0, 1.0].into(),
        sigma_bar: [0.1, 0.2, 0.05].into(),
        rho_bar: [0.5, 1.0, 0.3].into(),
    }
}

/// Runs the closed loop from q0 with v0 = 0 and checks every monitor at every sample.
fn run(q0: [f64; 3], trajectory: Trajectory, horizon: f64) {
    let gains = spec().validate(3).unwrap();
    let g1 = GlobalSpec::Tanh {
        bound: [1.0, 0.8, 1.5].into(),
        gain: [2.0, 1.5, 3.0].into(),
    };
    let g2 = GlobalSpec::Tanh {
        bound: [20.0, 15.0, 10.0].into(),
        gain: [5.0, 4.0, 3.0].into(),
    };
    let ctrl = controller(plant(), &gains, &g1, &g2);
    let (sigma0, rho0) = (ctrl.sigma().to_vec(), ctrl.rho().to_vec());
    let closed = ClosedLoop::new(ctrl, trajectory);
    let mut y0 = q0.to_vec();
    y0.extend([0.0; 3]);
    y0.extend(&sigma0);
    y0.extend(&rho0);
    y0.extend([0.0; 3]); // ∫|s|
    let dt = 1e-3;
    let sol = solve(&closed, y0.clone(), horizon, dt);

    let out0 = closed.evaluate(0.0, &y0).unwrap();
    let mass = plant().mass().clone();
    let eig = mass.clone().symmetric_eigenvalues();
    let (lmin, lmax) = (eig.min(), eig.max());
    let c = lemma4_window_floor(gains.upstream_windows(), &out0.s, lmin, lmax);
    assert!(c > 0.0);
    let mut up = UpstreamMonitor::new(&plant(), 1e-12);
    let mut down = DownstreamMonitor::new(
        gains.downstream_windows(),
        &out0.xi_tilde,
        &sigma0,
        &out0.s,
        1e-6,
    )
    .unwrap();
    let mut reports = vec![DownstreamJointReport::default(); 3];
    // The decrease of U along the motion, as the simulator checks the samples of a continuous
    // loop (no torque held; the plant is the model here, so no increment may exceed what (17)
    // allows).
    let mut decrease = SampledDecrease::continuous(3, 0.05);
    let mut previous_u: Option<f64> = None;
    let u0 = storage(&mass, &out0.s).unwrap();
    let mut sigma_opened = false;
    let mut sup_s = [0.0f64; 3];
    for (k, (t, y)) in sol.t.iter().zip(&sol.y).enumerate() {
        let out = closed.evaluate(*t, y).unwrap();
        let report = up.check(&closed.controller(), &y[..3]).unwrap();
        assert!(report.holds(), "t = {t}: (17) fails: {report:?}");
        // U nonincreasing up to the integrator's error, and never above U(0).
        if let Some(u) = previous_u {
            let d = report.value - u;
            assert!(d <= 1e-8 * u0.max(1.0), "t = {t}: U increased by {d}");
        }
        previous_u = Some(report.value);
        assert!(report.value <= u0 * (1.0 + 1e-8) + 1e-12);
        // Judged while |s| is resolved by the solver: the states' global error (atol =
        // ODE_TOL per step; measured ~2e-9 in ξ̇ here) makes U noisy by ~1e-3 relative at
        // |s| ~ 5e-6, which is ±5 % of U's increment over a 1 ms sample (measured at t = 1.33 s
        // from the large step), beyond the check's 5 % (it does not model the plant's
        // integrator). Above |s| = 1e6·ODE_TOL = 1e-4 that noise is below 0.3 % of the increment.
        let s_norm = out.s.iter().map(|x| x * x).sum::<f64>().sqrt();
        if s_norm < 1e6 * ODE_TOL {
            decrease.restart();
        } else {
            let step = decrease
                .check(&report, &out.s, &out.torque, &[false; 3], dt)
                .unwrap();
            assert!(step.is_none_or(|r| r.holds()), "t = {t}: {step:?}");
        }
        for j in 0..3 {
            assert!(
                out.e_rho[j] >= c * (1.0 - 1e-9),
                "t = {t}: E_rho {} below c = {c}",
                out.e_rho[j]
            );
            // `L3.rho-ceiling` with the input seen so far.
            sup_s[j] = sup_s[j].max(out.s[j].abs());
            let rho_bound = rho0[j].max(gains.upstream_windows()[j].ceiling(sup_s[j]));
            assert!(
                y[9 + j] <= rho_bound * (1.0 + 1e-8) + 1e-9,
                "t = {t}: rho {} > {rho_bound}",
                y[9 + j]
            );
        }
        if k > 0 {
            down.update(dt, &out, &y[6..9], &mut reports).unwrap();
            for (j, r) in reports.iter().enumerate() {
                assert!(r.error.holds(), "t = {t}, joint {j}: {:?}", r.error);
                assert!(r.sigma.holds(), "t = {t}, joint {j}: {:?}", r.sigma);
                sigma_opened |= r.may_grow;
            }
        }
    }
    assert_eq!((up.violations, down.violations), (0, 0));
    assert_eq!(decrease.violations, 0);
    assert!(
        decrease.checked > 100,
        "the decrease was checked along the run"
    );
    assert!(
        sigma_opened,
        "the window never had a reason to open: the test is too easy"
    );
    // `T2.ugas`: converged by the horizon.
    let out = closed.evaluate(horizon, sol.y.last().unwrap()).unwrap();
    let err = out
        .xi_tilde
        .iter()
        .chain(&out.s)
        .fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(err < 1e-6, "not converged: max |xi_tilde|, |s| = {err}");
    // `L3.converging-input` and the contraction of σ: both windows back to (nearly) closed.
    let last = sol.y.last().unwrap();
    assert!(
        last[6..12].iter().all(|w| *w < 1e-6),
        "windows still open: {:?}",
        &last[6..12]
    );
}

/// From a large step to a held target, [`run`] checks at every sample: (17) and U nonincreasing
/// (`L4.decrease`), U ≤ U(0) (`L4.ugb`), E_ρ ≥ c with c computed from the extreme eigenvalues
/// of M (`L4.uniform-c`, `E9.explicit-c`, `T2.inertia-bounds`), the downstream bounds
/// (`L1.error-bound`, `L1.sigma-ceiling`, `E7.explicit-bounds`), ρ below its input gain
/// (`L3.rho-ceiling`), all of them together the explicit bound (`T2.ugb`); and at the end s and
/// ρ back to 0 (`T2.upstream-ugas`, `L3.converging-input`) and the whole state converged
/// (`T2.ugas`).
#[test]
fn monitors_hold_from_a_large_step() {
    run(
        [2.0, -1.5, 1.0],
        Trajectory::Hold {
            position: vec![0.0, 0.5, -0.3],
        },
        20.0,
    );
}

/// The checks of [`run`] along a moving (sinusoidal) target: `L4.decrease`, `L4.ugb`,
/// `L4.uniform-c`, `E9.explicit-c`, `T2.inertia-bounds`, `L1.error-bound`, `L1.sigma-ceiling`,
/// `E7.explicit-bounds`, `L3.rho-ceiling`, `T2.ugb`, `T2.upstream-ugas`,
/// `L3.converging-input`, `T2.ugas` (as in [`monitors_hold_from_a_large_step`]).
#[test]
fn monitors_hold_along_a_moving_target() {
    // Angular frequencies 1, 2 and 0.5 rad/s.
    let omega = [1.0, 2.0, 0.5];
    let traj = Trajectory::Sinusoid {
        center: vec![0.2, -0.1, 0.0],
        amplitude: vec![0.5, 0.3, 0.2],
        frequency: omega
            .iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect(),
        phase: Some(vec![0.0, 1.0, 2.0]),
    };
    run([1.5, 1.0, -1.0], traj, 20.0);
}

/// `T2.sector-g2`: a user's v_g2 that pushes s away from 0 breaks (17), and the monitor says so.
#[test]
fn monitor_reports_a_sector_violation() {
    struct Pushing;
    impl GlobalController for Pushing {
        fn value<D: DualNum<Primitive = f64> + Copy>(&self, _: usize, x: D) -> D {
            x * 5.0
        }
        fn slope(&self, _: usize, _: f64) -> f64 {
            5.0
        }
        fn dof(&self) -> Option<usize> {
            None
        }
    }
    let gains = spec().validate(3).unwrap();
    let g1 = GlobalSpec::Linear { gain: 1.0.into() }
        .build(GlobalRole::Downstream, 3)
        .unwrap();
    let mut ctrl = UnitingController::new(plant(), &gains, g1, Pushing).unwrap();
    let q = [0.0, 0.0, 0.0];
    ctrl.evaluate(
        &q,
        &[3.0, 0.0, 0.0],
        Desired::new(&[0.0; 3], &[0.0; 3], &[0.0; 3]),
    )
    .unwrap();
    let mut mon = UpstreamMonitor::new(&plant(), 1e-12);
    let report = mon.check(&ctrl, &q).unwrap();
    assert!(!report.holds() && report.margin < 0.0, "{report:?}");
    assert_eq!((mon.samples, mon.violations), (1, 1));
    // The same state with a sector-abiding v_g2 holds.
    let g2 = GlobalSpec::Linear { gain: 5.0.into() }
        .build(GlobalRole::Upstream, 3)
        .unwrap();
    let g1 = GlobalSpec::Linear { gain: 1.0.into() }
        .build(GlobalRole::Downstream, 3)
        .unwrap();
    let mut ok = UnitingController::new(plant(), &gains, g1, g2).unwrap();
    ok.evaluate(
        &q,
        &[3.0, 0.0, 0.0],
        Desired::new(&[0.0; 3], &[0.0; 3], &[0.0; 3]),
    )
    .unwrap();
    assert!(
        UpstreamMonitor::new(&plant(), 1e-12)
            .check(&ok, &q)
            .unwrap()
            .holds()
    );
}

/// `L4.exponential` and `L4.integrable` (and the bound |s(t)| ≤ √(λ_M/λ_m)|s(0)| of `L4.ugb`,
/// which the estimate implies): near the target (E_ρ ≥ c > 0.5, so the estimate is not
/// vacuous) the closed loop's s obeys the UGAS estimate of Lemma 4,
/// |s(t)| ≤ √(λ_M/λ_m)|s(0)| exp(−c h t/λ_M) with h = min H1, and ∫₀ᵗ|s| stays below
/// L(|s(0)|) = √(λ_M/λ_m)|s(0)| λ_M/(c h), the integrable input that Lemma 1's bounds use.
#[test]
fn sliding_variable_decays_at_the_rate_of_lemma_4() {
    let gains = spec().validate(3).unwrap();
    let g1 = GlobalSpec::Tanh {
        bound: 1.0.into(),
        gain: 2.0.into(),
    };
    let g2 = GlobalSpec::Tanh {
        bound: 20.0.into(),
        gain: 5.0.into(),
    };
    let ctrl = controller(plant(), &gains, &g1, &g2);
    let (sigma0, rho0) = (ctrl.sigma().to_vec(), ctrl.rho().to_vec());
    let q_d = vec![0.0, 0.5, -0.3];
    let closed = ClosedLoop::new(
        ctrl,
        Trajectory::Hold {
            position: q_d.clone(),
        },
    );
    let mut y0: Vec<f64> = q_d
        .iter()
        .zip([0.002, -0.004, 0.001])
        .map(|(q, e)| q + e)
        .collect();
    y0.extend([0.05, -0.05, 0.03]);
    y0.extend(&sigma0);
    y0.extend(&rho0);
    y0.extend([0.0; 3]); // ∫|s|
    let dt = 1e-3;
    let horizon = 10.0;
    let sol = solve(&closed, y0.clone(), horizon, dt);
    let norm = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>().sqrt();
    let s0 = closed.evaluate(0.0, &y0).unwrap().s;
    let eig = plant().mass().clone().symmetric_eigenvalues();
    let (lmin, lmax) = (eig.min(), eig.max());
    let c = lemma4_window_floor(gains.upstream_windows(), &s0, lmin, lmax);
    assert!(c > 0.5, "c = {c}: the estimate would be vacuous");
    let h = gains
        .damping()
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    let reach = (lmax / lmin).sqrt() * norm(&s0);
    let integral_bound = reach * lmax / (c * h);
    let (mut integral, mut last) = (0.0, norm(&s0));
    for (t, y) in sol.t.iter().zip(&sol.y) {
        let s = norm(&closed.evaluate(*t, y).unwrap().s);
        let bound = reach * (-c * h * t / lmax).exp();
        // Absolute slack: the integrator's tolerance on q and v, amplified by K1 in s.
        assert!(
            s <= bound * (1.0 + 1e-8) + 100.0 * ODE_TOL,
            "t = {t}: |s| = {s} > {bound}"
        );
        if *t > 0.0 {
            integral += 0.5 * dt * (last + s);
        }
        last = s;
        assert!(
            integral <= integral_bound,
            "t = {t}: {integral} > {integral_bound}"
        );
    }
    assert!(last < 1e-6 * norm(&s0), "s did not decay: {last}");
}
