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
//! Inputs: a seeded pool of 64 argument vectors, cycled; outputs preallocated and passed
//! through `black_box`. Run: `cargo bench --bench kernels` (about 40 s of timing).

use ava_control::global::{GlobalController, GlobalRole, TanhSaturation};
use ava_control::kernels;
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

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(1000))
        .sample_size(30)
}

criterion_group! {
    name = benches;
    config = config();
    targets = bench_exp, bench_tanh, bench_tanh_slope
}
criterion_main!(benches);
