//! The cost of the law's transcendental functions: libm's `f64::exp` and `f64::tanh`, the
//! crate's current `stable_tanh` (through `TanhSaturation`, as the control step calls it), and
//! the certified kernels of `ava_control::kernels`, one joint at a time and batched, for
//! n = 6, 7 and 9 joints.
//!
//! - `exp/{libm,kernel,slice}/n`: e^x for n arguments in [−30, 0] (the window values
//!   E = exp(−V) and the contracting updates): `f64::exp` per joint, `kernels::exp` per joint
//!   (each input through `black_box`, so the loop stays scalar), `kernels::exp_slice`.
//! - `tanh/{libm,stable,kernel,slice}/n`: tanh for n arguments in [−4, 4]: `f64::tanh`,
//!   `TanhSaturation::value` (today's `stable_tanh`, times −b), `kernels::tanh`, `tanh_slice`.
//! - `tanh_slope/{stable,kernel,slice}/n`: value and slope (the downstream global controller
//!   of the control step): `TanhSaturation::value_and_slope`, `kernels::tanh_sech2`,
//!   `tanh_sech2_slice`.
//!
//! - `law/{today,kernels}/n`: the transcendental part of one control step (per joint: the
//!   windows E_σ = exp(−V_σ) and E_ρ = exp(−V_ρ), v_g1 with its slope, v_g2, and the two
//!   frozen-window updates w·exp((c₃ − c₂E)dt)): today through the crate's per-joint calls
//!   (`AdaptiveWindow::value`, `TanhSaturation`, `f64::exp`), with the kernels batched over
//!   the joints (`examples/kernels_callgrind.rs` counts the same workload's instructions).
//!
//! Inputs: a seeded pool of 64 argument vectors, cycled; outputs preallocated and passed
//! through `black_box`. Run: `cargo bench --bench kernels` (about 50 s of timing).

use ava_control::global::{GlobalController, GlobalRole, TanhSaturation};
use ava_control::kernels;
use ava_control::window::{AdaptiveWindow, WindowRole};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;

const DOFS: [usize; 3] = [6, 7, 9];
const POOL: usize = 64;

/// Knuth's MMIX linear congruential generator: the same inputs on every run.
fn pool(n: usize, lo: f64, hi: f64, seed: u64) -> Vec<Vec<f64>> {
    let mut s = seed;
    (0..POOL)
        .map(|_| {
            (0..n)
                .map(|_| {
                    s = s
                        .wrapping_mul(6_364_136_223_846_793_005)
                        .wrapping_add(1_442_695_040_888_963_407);
                    lo + (hi - lo) * ((s >> 11) as f64 / (1u64 << 53) as f64)
                })
                .collect()
        })
        .collect()
}

fn bench_exp(c: &mut Criterion) {
    let mut g = c.benchmark_group("exp");
    for n in DOFS {
        let inputs = pool(n, -30.0, 0.0, 7);
        let mut out = vec![0.0; n];
        let mut k = 0;
        g.bench_with_input(BenchmarkId::new("libm", n), &n, |b, _| {
            b.iter(|| {
                let x = &inputs[k % POOL];
                k += 1;
                for i in 0..n {
                    out[i] = black_box(x[i]).exp();
                }
                black_box(&mut out);
            })
        });
        g.bench_with_input(BenchmarkId::new("kernel", n), &n, |b, _| {
            b.iter(|| {
                let x = &inputs[k % POOL];
                k += 1;
                for i in 0..n {
                    out[i] = kernels::exp(black_box(x[i]));
                }
                black_box(&mut out);
            })
        });
        g.bench_with_input(BenchmarkId::new("slice", n), &n, |b, _| {
            b.iter(|| {
                let x = &inputs[k % POOL];
                k += 1;
                kernels::exp_slice(black_box(x), &mut out);
                black_box(&mut out);
            })
        });
    }
    g.finish();
}

fn bench_tanh(c: &mut Criterion) {
    let mut g = c.benchmark_group("tanh");
    for n in DOFS {
        let inputs = pool(n, -4.0, 4.0, 11);
        let sat = TanhSaturation::new(GlobalRole::Upstream, n, &1.0.into(), &1.0.into()).unwrap();
        let mut out = vec![0.0; n];
        let mut k = 0;
        g.bench_with_input(BenchmarkId::new("libm", n), &n, |b, _| {
            b.iter(|| {
                let x = &inputs[k % POOL];
                k += 1;
                for i in 0..n {
                    out[i] = black_box(x[i]).tanh();
                }
                black_box(&mut out);
            })
        });
        g.bench_with_input(BenchmarkId::new("stable", n), &n, |b, _| {
            b.iter(|| {
                let x = &inputs[k % POOL];
                k += 1;
                for i in 0..n {
                    out[i] = sat.value(i, black_box(x[i]));
                }
                black_box(&mut out);
            })
        });
        g.bench_with_input(BenchmarkId::new("kernel", n), &n, |b, _| {
            b.iter(|| {
                let x = &inputs[k % POOL];
                k += 1;
                for i in 0..n {
                    out[i] = kernels::tanh(black_box(x[i]));
                }
                black_box(&mut out);
            })
        });
        g.bench_with_input(BenchmarkId::new("slice", n), &n, |b, _| {
            b.iter(|| {
                let x = &inputs[k % POOL];
                k += 1;
                kernels::tanh_slice(black_box(x), &mut out);
                black_box(&mut out);
            })
        });
    }
    g.finish();
}

fn bench_tanh_slope(c: &mut Criterion) {
    let mut g = c.benchmark_group("tanh_slope");
    for n in DOFS {
        let inputs = pool(n, -4.0, 4.0, 13);
        let sat = TanhSaturation::new(GlobalRole::Downstream, n, &1.0.into(), &1.0.into()).unwrap();
        let (mut v, mut s) = (vec![0.0; n], vec![0.0; n]);
        let mut k = 0;
        g.bench_with_input(BenchmarkId::new("stable", n), &n, |b, _| {
            b.iter(|| {
                let x = &inputs[k % POOL];
                k += 1;
                for i in 0..n {
                    (v[i], s[i]) = sat.value_and_slope(i, black_box(x[i]));
                }
                black_box((&mut v, &mut s));
            })
        });
        g.bench_with_input(BenchmarkId::new("kernel", n), &n, |b, _| {
            b.iter(|| {
                let x = &inputs[k % POOL];
                k += 1;
                for i in 0..n {
                    (v[i], s[i]) = kernels::tanh_sech2(black_box(x[i]));
                }
                black_box((&mut v, &mut s));
            })
        });
        g.bench_with_input(BenchmarkId::new("slice", n), &n, |b, _| {
            b.iter(|| {
                let x = &inputs[k % POOL];
                k += 1;
                kernels::tanh_sech2_slice(black_box(x), &mut v, &mut s);
                black_box((&mut v, &mut s));
            })
        });
    }
    g.finish();
}

/// The law's transcendental functions for n joints (the workload of
/// `examples/kernels_callgrind.rs`).
struct Law {
    down: AdaptiveWindow,
    up: AdaptiveWindow,
    g1: TanhSaturation,
    g2: TanhSaturation,
    dt: f64,
    buf: [Vec<f64>; 8],
}

impl Law {
    fn new(n: usize) -> Self {
        Self {
            down: AdaptiveWindow::new(WindowRole::Downstream, 0, 0.2, 20.0, 5.0).unwrap(),
            up: AdaptiveWindow::new(WindowRole::Upstream, 0, 0.5, 10.0, 2.0).unwrap(),
            g1: TanhSaturation::new(GlobalRole::Downstream, n, &1.0.into(), &2.0.into()).unwrap(),
            g2: TanhSaturation::new(GlobalRole::Upstream, n, &5.0.into(), &8.0.into()).unwrap(),
            dt: 1e-3,
            buf: std::array::from_fn(|_| vec![0.0; n]),
        }
    }

    fn today(&mut self, e: &[f64], s: &[f64], sigma: &mut [f64], rho: &mut [f64]) {
        for j in 0..e.len() {
            let es: f64 = self.down.value(e[j], sigma[j]);
            let (g1, g1s) = self.g1.value_and_slope(j, e[j]);
            let er: f64 = self.up.value(s[j], rho[j]);
            let g2: f64 = self.g2.value(j, s[j]);
            let zs = (self.down.expansion_rate() - self.down.contraction_rate() * es) * self.dt;
            let zr = (self.up.expansion_rate() - self.up.contraction_rate() * er) * self.dt;
            sigma[j] *= zs.exp();
            rho[j] *= zr.exp();
            self.buf[0][j] = es + g1 + g1s + er + g2;
        }
    }

    fn kernels(&mut self, e: &[f64], s: &[f64], sigma: &mut [f64], rho: &mut [f64]) {
        let [vs, vr, es, er, g1, g1s, g2, z] = &mut self.buf;
        for j in 0..e.len() {
            vs[j] = -self.down.energy(e[j], sigma[j]);
            vr[j] = -self.up.energy(s[j], rho[j]);
            g1[j] = 2.0 * e[j];
            g2[j] = 1.6 * s[j];
        }
        kernels::exp_slice(vs, es);
        kernels::exp_slice(vr, er);
        vs.copy_from_slice(g1);
        kernels::tanh_sech2_slice(vs, g1, g1s);
        kernels::tanh_in_place(g2);
        for j in 0..e.len() {
            z[j] = (self.down.expansion_rate() - self.down.contraction_rate() * es[j]) * self.dt;
        }
        kernels::exp_in_place(z);
        for j in 0..e.len() {
            sigma[j] *= z[j];
            z[j] = (self.up.expansion_rate() - self.up.contraction_rate() * er[j]) * self.dt;
        }
        kernels::exp_in_place(z);
        for j in 0..e.len() {
            rho[j] *= z[j];
            es[j] += -g1[j] - 2.0 * g1s[j] + er[j] - 5.0 * g2[j];
        }
    }
}

fn bench_law(c: &mut Criterion) {
    let mut g = c.benchmark_group("law");
    for n in DOFS {
        let errors = pool(n, -1.2, 1.2, 17);
        let slides = pool(n, -1.5, 1.5, 19);
        let mut law = Law::new(n);
        let (mut sigma, mut rho) = (vec![0.2; n], vec![0.5; n]);
        let mut k = 0;
        g.bench_with_input(BenchmarkId::new("today", n), &n, |b, _| {
            b.iter(|| {
                let (e, s) = (&errors[k % POOL], &slides[k % POOL]);
                k += 1;
                sigma.fill(0.2);
                rho.fill(0.5);
                law.today(black_box(e), black_box(s), &mut sigma, &mut rho);
                black_box((&mut sigma, &mut rho, &law.buf));
            })
        });
        g.bench_with_input(BenchmarkId::new("kernels", n), &n, |b, _| {
            b.iter(|| {
                let (e, s) = (&errors[k % POOL], &slides[k % POOL]);
                k += 1;
                sigma.fill(0.2);
                rho.fill(0.5);
                law.kernels(black_box(e), black_box(s), &mut sigma, &mut rho);
                black_box((&mut sigma, &mut rho, &law.buf));
            })
        });
    }
    g.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(1000))
        .sample_size(30)
}

criterion_group! {
    name = benches;
    config = config();
    targets = bench_exp, bench_tanh, bench_tanh_slope, bench_law
}
criterion_main!(benches);
