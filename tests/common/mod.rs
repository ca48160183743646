//! Shared test support: seeded proptest configuration, random gains and inertia matrices,
//! desired trajectories, and the continuous closed loop robot + controller.
#![allow(dead_code)]

use ava_control::global::{GlobalRole, GlobalSpec};
use ava_control::{
    ConstantInertia, Desired, GainSpec, Global, PerJoint, RobotModel, UnitingController,
    UnitingGains,
};
use nalgebra::DMatrix;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

/// A fixed-seed configuration with `cases` cases, or `PROPTEST_CASES` if set (longer campaigns
/// are opt-in: `PROPTEST_CASES=10000 cargo test --release`).
pub fn config(cases: u32, seed: u64) -> Config {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(cases);
    Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    }
}

/// Per-joint values log-uniform in [lo, hi].
pub fn log_uniform(n: usize, lo: f64, hi: f64) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec((lo.ln())..(hi.ln()), n)
        .prop_map(|v| v.into_iter().map(f64::exp).collect())
}

/// A fixed spec satisfying Theorem 2's inequalities, the same value at every joint.
pub fn example_spec() -> GainSpec {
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
}

/// Random gains satisfying Theorem 2's inequalities, as a spec.
pub fn gain_spec(n: usize) -> impl Strategy<Value = GainSpec> {
    (
        log_uniform(n, 0.5, 50.0),
        log_uniform(n, 0.5, 20.0),
        prop::collection::vec(1.05f64..20.0, n),
        log_uniform(n, 0.5, 50.0),
        log_uniform(n, 0.5, 20.0),
        prop::collection::vec(1.05f64..20.0, n),
        log_uniform(n, 0.01, 1.0),
        log_uniform(n, 0.05, 5.0),
    )
        .prop_map(|(k1, k3, k_ratio, h1, h3, h_ratio, sigma_bar, rho_bar)| {
            let k2: Vec<f64> = k3.iter().zip(&k_ratio).map(|(a, r)| a * r).collect();
            let h2: Vec<f64> = h3.iter().zip(&h_ratio).map(|(a, r)| a * r).collect();
            GainSpec {
                k1: k1.into(),
                k2: k2.into(),
                k3: k3.into(),
                h1: h1.into(),
                h2: h2.into(),
                h3: h3.into(),
                sigma_bar: sigma_bar.into(),
                rho_bar: rho_bar.into(),
            }
        })
}

/// A random global controller spec: tanh (bounds and slopes over three decades) or linear.
pub fn global_spec(n: usize) -> impl Strategy<Value = GlobalSpec> {
    prop_oneof![
        (log_uniform(n, 0.1, 100.0), log_uniform(n, 0.1, 100.0)).prop_map(|(b, k)| {
            GlobalSpec::Tanh {
                bound: b.into(),
                gain: k.into(),
            }
        }),
        log_uniform(n, 0.01, 10.0).prop_map(|k| GlobalSpec::Linear { gain: k.into() }),
    ]
}

/// A random symmetric positive definite matrix with condition number up to `max_cond`:
/// Q diag(λ) Qᵀ with Q from the QR of a random matrix.
pub fn spd_matrix(n: usize, max_cond: f64) -> impl Strategy<Value = DMatrix<f64>> {
    (
        prop::collection::vec(-1.0f64..1.0, n * n),
        prop::collection::vec(0.0f64..1.0, n),
        0.1f64..10.0,
    )
        .prop_map(move |(entries, spread, scale)| {
            let a = DMatrix::from_column_slice(n, n, &entries) + DMatrix::identity(n, n) * 1e-3;
            let q = a.qr().q();
            let lambdas: Vec<f64> = spread.iter().map(|u| scale * max_cond.powf(*u)).collect();
            let d = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(lambdas));
            let m = &q * d * q.transpose();
            (&m + m.transpose()) * 0.5
        })
}

/// A constant-inertia model from a random SPD matrix and gravity.
pub fn constant_inertia(n: usize, max_cond: f64) -> impl Strategy<Value = ConstantInertia> {
    (
        spd_matrix(n, max_cond),
        prop::collection::vec(-10.0f64..10.0, n),
    )
        .prop_map(|(m, g)| ConstantInertia::new(m, g).expect("SPD by construction"))
}

/// A smooth desired trajectory per joint: q_d(t) = c + a sin(ω t + φ).
#[derive(Clone, Debug)]
pub struct Sinusoid {
    pub center: Vec<f64>,
    pub amplitude: Vec<f64>,
    pub omega: Vec<f64>,
    pub phase: Vec<f64>,
}

impl Sinusoid {
    pub fn hold(center: Vec<f64>) -> Self {
        let n = center.len();
        Self {
            center,
            amplitude: vec![0.0; n],
            omega: vec![0.0; n],
            phase: vec![0.0; n],
        }
    }

    /// (q_d, v_d, a_d) at t into the buffers.
    pub fn sample(&self, t: f64, q: &mut [f64], v: &mut [f64], a: &mut [f64]) {
        for j in 0..self.center.len() {
            let (c, amp, w, p) = (
                self.center[j],
                self.amplitude[j],
                self.omega[j],
                self.phase[j],
            );
            let arg = w * t + p;
            q[j] = c + amp * arg.sin();
            v[j] = amp * w * arg.cos();
            a[j] = -amp * w * w * arg.sin();
        }
    }
}

pub fn sinusoid(n: usize) -> impl Strategy<Value = Sinusoid> {
    (
        prop::collection::vec(-2.0f64..2.0, n),
        prop::collection::vec(0.0f64..1.0, n),
        prop::collection::vec(0.0f64..5.0, n),
        prop::collection::vec(0.0f64..6.3, n),
    )
        .prop_map(|(center, amplitude, omega, phase)| Sinusoid {
            center,
            amplitude,
            omega,
            phase,
        })
}

/// Builds the controller of a spec on `model`.
pub fn controller<R: RobotModel>(
    model: R,
    gains: &UnitingGains,
    g1: &GlobalSpec,
    g2: &GlobalSpec,
) -> UnitingController<R, Global, Global> {
    let n = model.dof();
    let g1 = g1.build(GlobalRole::Downstream, n).unwrap();
    let g2 = g2.build(GlobalRole::Upstream, n).unwrap();
    UnitingController::new(model, gains, g1, g2).unwrap()
}

/// Forward dynamics by the matrices: v̇ = M⁻¹(u − C v − g).
pub fn forward_dynamics<R: RobotModel>(
    model: &R,
    ws: &mut R::Workspace,
    q: &[f64],
    v: &[f64],
    u: &[f64],
) -> Vec<f64> {
    let n = model.dof();
    let mut m = DMatrix::zeros(n, n);
    let mut c = DMatrix::zeros(n, n);
    let mut g = vec![0.0; n];
    model.mass_matrix(ws, q, &mut m).unwrap();
    model.coriolis_matrix(ws, q, v, &mut c).unwrap();
    model.gravity(ws, q, &mut g).unwrap();
    let vv = nalgebra::DVector::from_column_slice(v);
    let rhs = nalgebra::DVector::from_column_slice(u)
        - &c * vv
        - nalgebra::DVector::from_column_slice(&g);
    m.cholesky()
        .expect("M is SPD")
        .solve(&rhs)
        .as_slice()
        .to_vec()
}

/// The uniform value of a per-joint spec entry, for messages.
pub fn first(p: &PerJoint) -> f64 {
    match p {
        PerJoint::All(v) => *v,
        PerJoint::Each(v) => v[0],
    }
}

pub fn desired<'a>(q: &'a [f64], v: &'a [f64], a: &'a [f64]) -> Desired<'a> {
    Desired::new(q, v, a)
}

/// The continuous closed loop robot + controller, state [q, v, σ, ρ], for an ODE solver.
pub struct ClosedLoop<R: RobotModel, G1, G2> {
    pub controller: std::cell::RefCell<UnitingController<R, G1, G2>>,
    pub workspace: std::cell::RefCell<R::Workspace>,
    pub trajectory: Sinusoid,
}

impl<R: RobotModel, G1: ava_control::GlobalController, G2: ava_control::GlobalController>
    ClosedLoop<R, G1, G2>
{
    pub fn new(controller: UnitingController<R, G1, G2>, trajectory: Sinusoid) -> Self {
        let ws = controller.model().workspace();
        Self {
            controller: std::cell::RefCell::new(controller),
            workspace: std::cell::RefCell::new(ws),
            trajectory,
        }
    }

    pub fn dof(&self) -> usize {
        self.controller.borrow().dof()
    }

    /// Evaluates the controller at (t, y) (σ, ρ clamped at 0 against rounding) and returns the
    /// output; leaves the controller's state at y's σ, ρ.
    pub fn evaluate(&self, t: f64, y: &[f64]) -> ava_control::ControlOutput {
        let n = self.dof();
        let (q, rest) = y.split_at(n);
        let (v, rest) = rest.split_at(n);
        let (sigma, rho) = rest.split_at(n);
        let clamp = |x: &[f64]| x.iter().map(|v| v.max(0.0)).collect::<Vec<_>>();
        let (mut qd, mut vd, mut ad) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        self.trajectory.sample(t, &mut qd, &mut vd, &mut ad);
        let mut c = self.controller.borrow_mut();
        c.set_state(&clamp(sigma), &clamp(rho)).unwrap();
        c.evaluate(q, v, Desired::new(&qd, &vd, &ad))
            .unwrap()
            .clone()
    }
}

impl<R: RobotModel, G1: ava_control::GlobalController, G2: ava_control::GlobalController>
    differential_equations::ode::ODE<f64, Vec<f64>> for ClosedLoop<R, G1, G2>
{
    fn diff(&self, t: f64, y: &Vec<f64>, dydt: &mut Vec<f64>) {
        let n = self.dof();
        let out = self.evaluate(t, y);
        let c = self.controller.borrow();
        let mut ws = self.workspace.borrow_mut();
        let a = forward_dynamics(c.model(), &mut ws, &y[..n], &y[n..2 * n], &out.torque);
        dydt[..n].copy_from_slice(&y[n..2 * n]);
        dydt[n..2 * n].copy_from_slice(&a);
        dydt[2 * n..3 * n].copy_from_slice(&out.sigma_dot);
        dydt[3 * n..].copy_from_slice(&out.rho_dot);
    }
}
