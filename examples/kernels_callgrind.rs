//! A fixed workload for instruction counts of the law's transcendental functions, today's
//! (libm's `f64::exp`, `stable_tanh` through `TanhSaturation`) against the certified kernels,
//! under `valgrind --tool=callgrind` (counts do not depend on the machine's load):
//!
//! ```text
//! cargo build --release --example kernels_callgrind
//! for mode in base libm-exp kernel-exp slice-exp libm-tanh stable-tanh kernel-tanh \
//!             slice-tanh stable-slope kernel-slope slice-slope; do
//!   valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!     target/release/examples/kernels_callgrind $mode 2>&1 | grep 'Collected'
//! done
//! ```
//!
//! Each mode evaluates its function on 9 joints, `ROUNDS` times, over a seeded pool of inputs
//! (exp on [−30, 0], tanh on [−4, 4]); `base` does the same loop and bookkeeping without the
//! function. Instructions per call = (Collected(mode) − Collected(base)) / (9·ROUNDS).
//! `AVA_ROUNDS=5000000` runs more rounds, for timing with `time` (user CPU time).
//! With `--hash` after the mode it prints a hash of every output of every round instead, to
//! compare builds (e.g. `RUSTFLAGS="-C target-cpu=x86-64-v3"`: the kernels use no FMA, so the
//! bits are the same).
//!
//! `law-today` and `law-kernels` are the transcendental part of one control step for 9 joints
//! (per joint: the two windows E_σ = exp(−V_σ), E_ρ = exp(−V_ρ), the saturations v_g1 with
//! its slope and v_g2, and the two frozen-window updates w·exp((c₃ − c₂E)dt)): today through
//! the crate's per-joint calls (`AdaptiveWindow::value`, `TanhSaturation`, `f64::exp`), with
//! the kernels batched over the joints; `law-base` is the same loop without any of it. The
//! `-near` variants scale the errors by 0.01, as near the desired trajectory, where every
//! saturation argument is below tanh's branch point.

use ava_control::global::{GlobalController, GlobalRole, TanhSaturation};
use ava_control::kernels;
use ava_control::window::{AdaptiveWindow, WindowRole};
use std::hint::black_box;

const N: usize = 9;
const ROUNDS: usize = 100_000;
const POOL: usize = 64;

fn pool(lo: f64, hi: f64, seed: u64) -> Vec<[f64; N]> {
    let mut s = seed;
    (0..POOL)
        .map(|_| {
            let mut x = [0.0; N];
            for v in &mut x {
                s = s
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                *v = lo + (hi - lo) * ((s >> 11) as f64 / (1u64 << 53) as f64);
            }
            x
        })
        .collect()
}

/// The law's transcendental functions for 9 joints, one step.
struct Law {
    down: AdaptiveWindow,
    up: AdaptiveWindow,
    g1: TanhSaturation,
    g2: TanhSaturation,
    dt: f64,
    buf: [[f64; N]; 8],
}

impl Law {
    fn new() -> Self {
        Self {
            down: AdaptiveWindow::new(WindowRole::Downstream, 0, 0.2, 20.0, 5.0).unwrap(),
            up: AdaptiveWindow::new(WindowRole::Upstream, 0, 0.5, 10.0, 2.0).unwrap(),
            g1: TanhSaturation::new(GlobalRole::Downstream, N, &1.0.into(), &2.0.into()).unwrap(),
            g2: TanhSaturation::new(GlobalRole::Upstream, N, &5.0.into(), &8.0.into()).unwrap(),
            dt: 1e-3,
            buf: [[0.0; N]; 8],
        }
    }

    /// Today: per joint, the crate's own calls.
    fn today(&mut self, e: &[f64; N], s: &[f64; N], sigma: &mut [f64; N], rho: &mut [f64; N]) {
        for j in 0..N {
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

    /// The kernels, batched over the joints (the same quantities).
    fn kernels(&mut self, e: &[f64; N], s: &[f64; N], sigma: &mut [f64; N], rho: &mut [f64; N]) {
        let [vs, vr, es, er, g1, g1s, g2, z] = &mut self.buf;
        for j in 0..N {
            vs[j] = -self.down.energy(e[j], sigma[j]);
            vr[j] = -self.up.energy(s[j], rho[j]);
            g1[j] = 2.0 * e[j]; // k/b·x
            g2[j] = 1.6 * s[j];
        }
        kernels::exp_slice(vs, es);
        kernels::exp_slice(vr, er);
        // vs is free again: the argument of v_g1, whose value and slope go to g1, g1s.
        vs.copy_from_slice(g1);
        kernels::tanh_sech2_slice(vs, g1, g1s);
        kernels::tanh_in_place(g2);
        for j in 0..N {
            z[j] = (self.down.expansion_rate() - self.down.contraction_rate() * es[j]) * self.dt;
        }
        kernels::exp_in_place(z);
        for j in 0..N {
            sigma[j] *= z[j];
            z[j] = (self.up.expansion_rate() - self.up.contraction_rate() * er[j]) * self.dt;
        }
        kernels::exp_in_place(z);
        for j in 0..N {
            rho[j] *= z[j];
            es[j] += -g1[j] - 2.0 * g1s[j] + er[j] - 5.0 * g2[j];
        }
    }
}

fn main() {
    let mode = std::env::args().nth(1).unwrap_or_else(|| "base".into());
    // `--hash` hashes the outputs of every round (not under callgrind: it costs instructions).
    let check = std::env::args().nth(2).as_deref() == Some("--hash");
    // More rounds for timing with `time` (CPU time is less sensitive to a loaded machine).
    let rounds: usize = std::env::var("AVA_ROUNDS").map_or(ROUNDS, |r| r.parse().unwrap());
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    let mut law = Law::new();
    let exp_in = pool(-30.0, 0.0, 7);
    let tanh_in = pool(-4.0, 4.0, 11);
    let sat = TanhSaturation::new(GlobalRole::Downstream, N, &1.0.into(), &1.0.into()).unwrap();
    let (mut v, mut s) = ([0.0; N], [0.0; N]);
    for r in 0..rounds {
        let (xe, xt) = (black_box(&exp_in[r % POOL]), black_box(&tanh_in[r % POOL]));
        match mode.as_str() {
            "base" => v.copy_from_slice(xe),
            "libm-exp" => (0..N).for_each(|i| v[i] = black_box(xe[i]).exp()),
            "kernel-exp" => (0..N).for_each(|i| v[i] = kernels::exp(black_box(xe[i]))),
            "slice-exp" => kernels::exp_slice(xe, &mut v),
            "libm-tanh" => (0..N).for_each(|i| v[i] = black_box(xt[i]).tanh()),
            "stable-tanh" => (0..N).for_each(|i| v[i] = sat.value(i, black_box(xt[i]))),
            "kernel-tanh" => (0..N).for_each(|i| v[i] = kernels::tanh(black_box(xt[i]))),
            "slice-tanh" => kernels::tanh_slice(xt, &mut v),
            "stable-slope" => {
                (0..N).for_each(|i| (v[i], s[i]) = sat.value_and_slope(i, black_box(xt[i])))
            }
            "kernel-slope" => {
                (0..N).for_each(|i| (v[i], s[i]) = kernels::tanh_sech2(black_box(xt[i])))
            }
            "slice-slope" => kernels::tanh_sech2_slice(xt, &mut v, &mut s),
            "law-base" => v.copy_from_slice(xt),
            "law-today" | "law-kernels" | "law-today-near" | "law-kernels-near" => {
                let (mut sigma, mut rho) = ([0.2; N], [0.5; N]);
                // Near the desired trajectory every saturation argument is below 0.625.
                let scale = if mode.ends_with("-near") { 0.01 } else { 1.0 };
                let (e, sl) = (xt.map(|x| x * 0.3 * scale), xe.map(|x| x * 0.05 * scale));
                if mode.starts_with("law-today") {
                    law.today(&e, &sl, &mut sigma, &mut rho);
                } else {
                    law.kernels(&e, &sl, &mut sigma, &mut rho);
                }
                v.copy_from_slice(&sigma);
                s.copy_from_slice(&rho);
            }
            other => panic!("unknown mode {other}"),
        }
        black_box((&mut v, &mut s));
        if check {
            // FNV-1a over every output bit: builds for other targets must print the same.
            for x in v.iter().chain(&s) {
                hash = (hash ^ x.to_bits()).wrapping_mul(0x100_0000_01b3);
            }
        }
    }
    println!("{mode}: outputs hash {hash:016x}");
}
