//! The cost of the uniting controller's hot path, measured with criterion.
//!
//! - `step/{tanh,linear}/n`: one [`UnitingController::step`] (checks, the law (6)–(9) with
//!   ξ̈_r in closed form, the passivity torque M ξ̈_r + g, and the exact window update of σ and
//!   ρ) on a [`ConstantInertia`] model with a dense random M, for n = 3, 6, 7, 9 joints, with
//!   tanh saturations or linear low gains as the global controllers v_g1, v_g2.
//! - `evaluate/{tanh,linear}/n`: the same without the window update ([`UnitingController::evaluate`]).
//! - `step_urdf/{ur5,panda}`: one step on the shipped URDF arms (tree dynamics), with
//!   `ava bench`'s gains and kinds of states: `cargo bench --bench controller -- step_urdf`.
//! - `window/advance`: one [`AdaptiveWindow::advance`] of one joint's window.
//!
//! Inputs are drawn once from a seeded linear congruential generator, so that every run times the
//! same numbers: a pool of 64 samples per benchmark, cycled through, with tracking errors from
//! 0.1·σ̄ to 30·σ̄ so that both the local regime (E ≈ 1) and the global one (E ≈ 0) are timed.
//! The controller and its workspace are built before timing; nothing is allocated inside. `step`
//! resets (σ, ρ) to their initial values once per pass through the pool (one `set_state` per 64
//! steps, included in the time) so that the window states stay in the range a real loop sees.
//!
//! Run: `cargo bench --bench controller`: about 50 s of timing, plus criterion's HTML reports in
//! `target/criterion/` (add `-- --noplot` to skip them).

use ava_control::dynamics::TreeModel;
use ava_control::global::{GlobalRole, GlobalSpec};
use ava_control::window::{AdaptiveWindow, WindowRole};
use ava_control::{ConstantInertia, Desired, GainSpec, Global, UnitingController};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

/// Degrees of freedom timed: a small arm, the usual 6- and 7-dof arms, and a 9-dof one.
const DOFS: [usize; 4] = [3, 6, 7, 9];
/// Samples per input pool.
const POOL: usize = 64;
/// Control period (1 kHz).
const DT: f64 = 1e-3;

/// Knuth's MMIX linear congruential generator: deterministic inputs without a dependency.
struct Lcg(u64);

impl Lcg {
    fn next_u64(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        self.0
    }

    /// Uniform in [lo, hi), from the top 53 bits.
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }

    fn vec(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(lo, hi)).collect()
    }

    /// ±w̄·10^u with u uniform in [−1, 1.5): errors from a tenth of the window's base width to
    /// thirty times it.
    fn error(&mut self, width: f64) -> f64 {
        let sign = if self.next_u64() >> 63 == 0 {
            1.0
        } else {
            -1.0
        };
        sign * width * 10f64.powf(self.uniform(-1.0, 1.5))
    }
}

/// A dense SPD inertia M = A Aᵀ / n + I (A uniform in [−1, 1]) and gravity uniform in [−10, 10].
fn model(n: usize, rng: &mut Lcg) -> ConstantInertia {
    let a = DMatrix::from_vec(n, n, rng.vec(n * n, -1.0, 1.0));
    let m = &a * a.transpose() / n as f64 + DMatrix::identity(n, n);
    let m = (&m + m.transpose()) * 0.5;
    ConstantInertia::new(m, rng.vec(n, -10.0, 10.0)).expect("SPD by construction")
}

/// Gains satisfying Theorem 2's inequalities, different at every joint.
fn gains(n: usize, rng: &mut Lcg) -> GainSpec {
    let k3 = rng.vec(n, 1.0, 5.0);
    let k2 = k3
        .iter()
        .map(|k| k * rng.uniform(2.0, 5.0))
        .collect::<Vec<_>>();
    let h3 = rng.vec(n, 0.5, 3.0);
    let h2 = h3
        .iter()
        .map(|h| h * rng.uniform(2.0, 5.0))
        .collect::<Vec<_>>();
    GainSpec {
        k1: rng.vec(n, 5.0, 20.0).into(),
        k2: k2.into(),
        k3: k3.into(),
        h1: rng.vec(n, 10.0, 50.0).into(),
        h2: h2.into(),
        h3: h3.into(),
        sigma_bar: rng.vec(n, 0.05, 0.3).into(),
        rho_bar: rng.vec(n, 0.2, 1.0).into(),
    }
}

/// The kinds of global controller timed.
#[derive(Clone, Copy)]
enum Kind {
    Tanh,
    Linear,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Tanh => "tanh",
            Kind::Linear => "linear",
        }
    }

    fn build(self, role: GlobalRole, n: usize, rng: &mut Lcg) -> Global {
        let spec = match self {
            Kind::Tanh => GlobalSpec::Tanh {
                bound: rng.vec(n, 0.5, 20.0).into(),
                gain: rng.vec(n, 0.5, 5.0).into(),
            },
            Kind::Linear => GlobalSpec::Linear {
                gain: rng.vec(n, 0.1, 2.0).into(),
            },
        };
        spec.build(role, n).expect("valid global controller")
    }
}

/// A controller and a pool of inputs, all built before timing.
struct Setup {
    n: usize,
    controller: UnitingController<ConstantInertia, Global, Global>,
    sigma0: Vec<f64>,
    rho0: Vec<f64>,
    /// POOL samples of (q, v, q_d, v_d, a_d), each `POOL * n` long.
    q: Vec<f64>,
    v: Vec<f64>,
    q_d: Vec<f64>,
    v_d: Vec<f64>,
    a_d: Vec<f64>,
}

impl Setup {
    fn new(n: usize, kind: Kind, seed: u64) -> Self {
        let mut rng = Lcg(seed);
        let spec = gains(n, &mut rng);
        let validated = spec.validate(n).expect("gains satisfy Theorem 2");
        let g1 = kind.build(GlobalRole::Downstream, n, &mut rng);
        let g2 = kind.build(GlobalRole::Upstream, n, &mut rng);
        let controller = UnitingController::new(model(n, &mut rng), &validated, g1, g2)
            .expect("dimensions agree");
        let widths: Vec<f64> = validated
            .downstream_windows()
            .iter()
            .map(|w| w.width())
            .collect();
        let q_d = rng.vec(POOL * n, -2.0, 2.0);
        let q = q_d
            .iter()
            .enumerate()
            .map(|(k, qd)| qd + rng.error(widths[k % n]))
            .collect();
        Self {
            n,
            sigma0: controller.sigma().to_vec(),
            rho0: controller.rho().to_vec(),
            controller,
            q,
            v: rng.vec(POOL * n, -1.0, 1.0),
            q_d,
            v_d: rng.vec(POOL * n, -1.0, 1.0),
            a_d: rng.vec(POOL * n, -2.0, 2.0),
        }
    }
}

fn config() -> Criterion {
    Criterion::default()
        .measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(500))
        .sample_size(30)
}

fn bench_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    for kind in [Kind::Tanh, Kind::Linear] {
        for n in DOFS {
            let mut s = Setup::new(n, kind, 0xA7A0 + n as u64);
            group.bench_function(BenchmarkId::new(kind.name(), n), |b| {
                let mut k = 0;
                b.iter(|| {
                    if k == 0 {
                        s.controller
                            .set_state(&s.sigma0, &s.rho0)
                            .expect("valid state");
                    }
                    let r = k * s.n..(k + 1) * s.n;
                    let desired = Desired::new(
                        black_box(&s.q_d[r.clone()]),
                        black_box(&s.v_d[r.clone()]),
                        black_box(&s.a_d[r.clone()]),
                    );
                    let out = s
                        .controller
                        .step(
                            black_box(&s.q[r.clone()]),
                            black_box(&s.v[r]),
                            desired,
                            black_box(DT),
                        )
                        .expect("valid inputs");
                    black_box(out);
                    k = (k + 1) % POOL;
                });
            });
        }
    }
    group.finish();
}

fn bench_evaluate(c: &mut Criterion) {
    let mut group = c.benchmark_group("evaluate");
    for kind in [Kind::Tanh, Kind::Linear] {
        for n in DOFS {
            let mut s = Setup::new(n, kind, 0xA7A0 + n as u64);
            group.bench_function(BenchmarkId::new(kind.name(), n), |b| {
                let mut k = 0;
                b.iter(|| {
                    let r = k * s.n..(k + 1) * s.n;
                    let desired = Desired::new(
                        black_box(&s.q_d[r.clone()]),
                        black_box(&s.v_d[r.clone()]),
                        black_box(&s.a_d[r.clone()]),
                    );
                    let out = s
                        .controller
                        .evaluate(black_box(&s.q[r.clone()]), black_box(&s.v[r]), desired)
                        .expect("valid inputs");
                    black_box(out);
                    k = (k + 1) % POOL;
                });
            });
        }
    }
    group.finish();
}

/// `step_urdf/{ur5,panda}`: one step on the shipped URDF arms (the tree dynamics' fused
/// torque), with `ava bench`'s fixed gains and kinds of states (q uniform in ±π, v in ±2, the
/// desired trajectory in ±1), for the side by side with Pinocchio's rnea
/// (`docs/performance.md`).
fn bench_step_urdf(c: &mut Criterion) {
    let mut group = c.benchmark_group("step_urdf");
    for (name, file) in [("ur5", "ur5_robot.urdf"), ("panda", "panda.urdf")] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/reference")
            .join(file);
        let model = TreeModel::from_urdf_file(path).expect("a shipped URDF");
        let n = model.dof();
        let spec = GainSpec {
            k1: 10.0.into(),
            k2: 20.0.into(),
            k3: 5.0.into(),
            h1: 10.0.into(),
            h2: 10.0.into(),
            h3: 2.0.into(),
            sigma_bar: 0.1.into(),
            rho_bar: 0.5.into(),
        };
        let tanh = |bound: f64, gain: f64, role| {
            GlobalSpec::Tanh {
                bound: bound.into(),
                gain: gain.into(),
            }
            .build(role, n)
            .expect("valid global controller")
        };
        let gains = spec.validate(n).expect("gains satisfy Theorem 2");
        let mut controller = UnitingController::new(
            model,
            &gains,
            tanh(1.0, 2.0, GlobalRole::Downstream),
            tanh(10.0, 10.0, GlobalRole::Upstream),
        )
        .expect("dimensions agree");
        let (sigma0, rho0) = (controller.sigma().to_vec(), controller.rho().to_vec());
        let mut rng = Lcg(0x5EED);
        let pi = std::f64::consts::PI;
        let (q, v) = (rng.vec(POOL * n, -pi, pi), rng.vec(POOL * n, -2.0, 2.0));
        let (q_d, v_d, a_d) = (
            rng.vec(POOL * n, -1.0, 1.0),
            rng.vec(POOL * n, -1.0, 1.0),
            rng.vec(POOL * n, -1.0, 1.0),
        );
        group.bench_function(name, |b| {
            let mut k = 0;
            b.iter(|| {
                if k == 0 {
                    controller.set_state(&sigma0, &rho0).expect("valid state");
                }
                let r = k * n..(k + 1) * n;
                let desired = Desired::new(
                    black_box(&q_d[r.clone()]),
                    black_box(&v_d[r.clone()]),
                    black_box(&a_d[r.clone()]),
                );
                let out = controller
                    .step(
                        black_box(&q[r.clone()]),
                        black_box(&v[r]),
                        desired,
                        black_box(DT),
                    )
                    .expect("valid inputs");
                black_box(out);
                k = (k + 1) % POOL;
            });
        });
    }
    group.finish();
}

fn bench_window(c: &mut Criterion) {
    let mut rng = Lcg(0xA7A1);
    let window = AdaptiveWindow::new(WindowRole::Downstream, 0, 0.1, 20.0, 5.0)
        .expect("K2 > K3 > 0, sigma_bar > 0");
    let errors: Vec<f64> = (0..POOL).map(|_| rng.error(window.width())).collect();
    let states = rng.vec(POOL, 0.0, 1.0);
    let mut group = c.benchmark_group("window");
    group.bench_function("advance", |b| {
        let mut k = 0;
        b.iter(|| {
            let next = window.advance(black_box(errors[k]), black_box(states[k]), black_box(DT));
            black_box(next);
            k = (k + 1) % POOL;
        });
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = config();
    targets = bench_step, bench_evaluate, bench_step_urdf, bench_window
}
criterion_main!(benches);
