//! The certified kernels of `ava_control::kernels` against correctly rounded values (mpmath at
//! 80 digits or more, `tests/data/kernels/generate.py`): each asserts the certified bound of
//! `proofs/fp/README.md`, not a looser one. Also: special values, monotonicity at the
//! reduction and branch points, the batched forms bit for bit equal to the scalar ones, and no
//! allocation in the batched forms (a counting global allocator).

use ava_control::kernels::{
    self, exp, exp_slice, exp4, sin_cos, sin_cos_slice, tanh, tanh_dual, tanh_sech2,
    tanh_sech2_slice, tanh_sech24, tanh_slice, tanh4,
};
use ava_control::num_dual::Dual64;

/// The certified bounds, in ulps of the exact value (`proofs/fp/ulps.sollya`).
const EXP_NORMAL: f64 = 0.521;
const EXP_SUBNORMAL: f64 = 0.761;
const TANH_RATIONAL: f64 = 0.985;
const TANH_EXPONENTIAL: f64 = 0.764;
/// The certified bounds of `sin_cos`: the sine's and the cosine's own (`ulps.sollya`).
const SIN: f64 = 0.859;
const COS: f64 = 0.846;
/// The slope sech² is not certified: a pen-and-paper bound, 6u relative (division, the
/// compensation, 2 − f, the product and the final scaling each one rounding, plus f's own
/// error in 2 − f; 1 − t² on the rational branch is within 3.2u), plus the final rounding's
/// half-ulp when the result is subnormal.
const SECH2_RELATIVE: f64 = 6.0 * f64::EPSILON / 2.0;

#[path = "common/counting_alloc.rs"]
mod counting_alloc;

fn allocations_in(f: impl FnOnce()) -> usize {
    counting_alloc::allocations_in(f).0
}

/// One correctly rounded reference: RN(f(x)) = `y`, ulp(f(x)) = 2^`e`, and the exact value's
/// offset from y, (f(x) − y)/ulp, = `d`.
#[derive(Clone, Copy, Debug)]
struct Reference {
    y: f64,
    e: i32,
    d: f64,
}

impl Reference {
    fn parse(fields: &[&str]) -> Self {
        Self {
            y: f64::from_bits(u64::from_str_radix(fields[0], 16).unwrap()),
            e: fields[1].parse().unwrap(),
            d: fields[2].parse().unwrap(),
        }
    }

    /// The error of `c` in ulps of the exact value (exact to ~1e-9 ulp: c − y is exact, the
    /// scaling by a power of two too).
    fn ulps(&self, c: f64) -> f64 {
        if self.y.is_infinite() {
            return if c == self.y { 0.0 } else { f64::INFINITY };
        }
        (times_pow2(c - self.y, -self.e) - self.d).abs()
    }

    /// The exact value, to about 2^-53 relative (for relative-error checks).
    fn value(&self) -> f64 {
        self.y + self.d * 2f64.powi(self.e)
    }
}

/// v·2^k in two exact steps (2^k alone overflows for k = 1074).
fn times_pow2(v: f64, k: i32) -> f64 {
    v * 2f64.powi(k / 2) * 2f64.powi(k - k / 2)
}

fn load(name: &str) -> Vec<(f64, Vec<Reference>)> {
    let path = format!("{}/tests/data/kernels/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            let x = f64::from_bits(u64::from_str_radix(f[0], 16).unwrap());
            let refs = f[1..].chunks(3).map(Reference::parse).collect();
            (x, refs)
        })
        .collect()
}

/// `F.exp`.
/// `exp` is within 0.521 ulp of e^x for normal results and 0.761 ulp for subnormal ones, and
/// overflows exactly where e^x rounds to +∞, on 2,281 points: random, tiny and subnormal
/// arguments, both sides of every kind of reduction boundary, the overflow, subnormal and
/// zero thresholds.
#[test]
fn exp_is_within_its_certified_bound() {
    let data = load("exp.txt");
    assert!(data.len() > 2000);
    let (mut worst_normal, mut worst_subnormal) = (0.0f64, 0.0f64);
    for (x, r) in &data {
        let r = r[0];
        let c = exp(*x);
        let err = r.ulps(c);
        if r.e == -1074 {
            assert!(err <= EXP_SUBNORMAL, "exp({x:e}) = {c:e}: {err} ulp, {r:?}");
            worst_subnormal = worst_subnormal.max(err);
        } else {
            assert!(err <= EXP_NORMAL, "exp({x:e}) = {c:e}: {err} ulp, {r:?}");
            worst_normal = worst_normal.max(err);
        }
    }
    eprintln!("exp: worst {worst_normal:.4} ulp (normal), {worst_subnormal:.4} ulp (subnormal)");
}

/// `F.sincos`.
/// `sin_cos` is within its certified bound of sin x and cos x for |x| < 1024 on 3,709
/// points: random, typical joint angles, tiny and subnormal, both sides of quadrant
/// boundaries, the doubles around every multiple of π/2 up to 1024 (where one of the two is
/// smallest and the reduction's absolute error would show), and each binade's closest approach
/// of a double to a multiple of π/2.
#[test]
fn sin_cos_is_within_its_certified_bound() {
    let data = load("sincos.txt");
    assert!(data.len() > 3500);
    let (mut worst_sin, mut worst_cos) = (0.0f64, 0.0f64);
    for (x, r) in &data {
        let (s, c) = sin_cos(*x);
        let (es, ec) = (r[0].ulps(s), r[1].ulps(c));
        assert!(es <= SIN, "sin({x:e}) = {s:e}: {es} ulp, {:?}", r[0]);
        assert!(ec <= COS, "cos({x:e}) = {c:e}: {ec} ulp, {:?}", r[1]);
        worst_sin = worst_sin.max(es);
        worst_cos = worst_cos.max(ec);
    }
    eprintln!("sin_cos: worst {worst_sin:.4} ulp (sin), {worst_cos:.4} ulp (cos)");
    // Below the certificates, the accuracy measured on these points when the kernel was
    // certified (0.7307 and 0.7338 ulp), as a regression bound: a change that keeps within the
    // certificate but loses accuracy here is flagged (the cosine's rl term as (rh − a)·rl, one
    // sign off, gives 0.7653 ulp), one that gains is not.
    assert!(
        worst_sin <= 0.731 && worst_cos <= 0.734,
        "{worst_sin} {worst_cos}"
    );
}

/// `F.sincos`.
/// Special values, symmetry and the range's edge: sin(±0) = ±0, cos(±0) = 1; x itself and 1
/// for tiny and subnormal x; NaN for NaN and ±∞; libm's values from |x| = 1024 on; sin odd and
/// cos even bit for bit; both in [−1, 1] and sin² + cos² = 1 to a few ulps.
#[test]
fn sin_cos_special_values_and_symmetry() {
    assert_eq!(sin_cos(0.0).0.to_bits(), 0);
    assert_eq!(sin_cos(-0.0).0.to_bits(), (-0.0f64).to_bits());
    assert_eq!((sin_cos(0.0).1, sin_cos(-0.0).1), (1.0, 1.0));
    for x in [
        5e-324,
        1e-310,
        f64::MIN_POSITIVE,
        1e-200,
        2f64.powi(-62),
        1e-19,
    ] {
        assert_eq!(sin_cos(x), (x, 1.0), "{x:e}");
        assert_eq!(sin_cos(-x), (-x, 1.0), "{x:e}");
    }
    for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let (s, c) = sin_cos(x);
        assert!(s.is_nan() && c.is_nan(), "{x}");
    }
    for x in [
        1024.0,
        -1024.0,
        1024.0f64.next_up(),
        1e6,
        -3e10,
        1e300,
        f64::MAX,
    ] {
        let (s, c) = sin_cos(x);
        assert_eq!(
            (s.to_bits(), c.to_bits()),
            (x.sin().to_bits(), x.cos().to_bits())
        );
    }
    let mut x = 1e-300;
    while x < 1024.0 {
        let (s, c) = sin_cos(x);
        let (sn, cn) = sin_cos(-x);
        assert_eq!(
            (sn.to_bits(), cn.to_bits()),
            ((-s).to_bits(), c.to_bits()),
            "{x:e}"
        );
        assert!(s.abs() <= 1.0 && c.abs() <= 1.0, "{x:e}");
        assert!((s * s + c * c - 1.0).abs() <= 4.0 * f64::EPSILON, "{x:e}");
        x *= 1.0137;
    }
}

/// `F.sincos`.
/// The batched form gives the scalar kernel's bits for every length 0 to 13, with lanes out
/// of range (NaN, ±∞, 1e300) among reduced ones, and allocates nothing.
#[test]
fn sin_cos_slice_is_the_scalar_kernel_bit_for_bit() {
    let x = inputs();
    for n in 0..=13 {
        for chunk in x.chunks(n.max(1)).take(40) {
            let chunk = &chunk[..n.min(chunk.len())];
            let (mut s, mut c) = (vec![0.0; chunk.len()], vec![0.0; chunk.len()]);
            sin_cos_slice(chunk, &mut s, &mut c);
            for (i, &v) in chunk.iter().enumerate() {
                let (ts, tc) = sin_cos(v);
                assert_eq!(
                    (s[i].to_bits(), c[i].to_bits()),
                    (ts.to_bits(), tc.to_bits()),
                    "{v:e}"
                );
            }
        }
    }
    let (mut s, mut c) = (vec![0.0; 9], vec![0.0; 9]);
    let lanes = &x[..9];
    assert_eq!(allocations_in(|| sin_cos_slice(lanes, &mut s, &mut c)), 0);
}

/// `F.tanh`.
/// `tanh` is within 0.985 ulp below |x| = 0.625 and 0.764 ulp above, on 2,279 points:
/// random, tiny and subnormal, both sides of the branch point, of each binade of tanh, of the
/// ranges of tanh_rational_*.g, and of the saturation at 19.07.
#[test]
fn tanh_is_within_its_certified_bound() {
    let data = load("tanh.txt");
    assert!(data.len() > 1500);
    let (mut worst_rational, mut worst_exponential) = (0.0f64, 0.0f64);
    for (x, r) in &data {
        let c = tanh(*x);
        let err = r[0].ulps(c);
        if x.abs() < 0.625 {
            assert!(err <= TANH_RATIONAL, "tanh({x:e}) = {c:e}: {err} ulp");
            worst_rational = worst_rational.max(err);
        } else {
            assert!(err <= TANH_EXPONENTIAL, "tanh({x:e}) = {c:e}: {err} ulp");
            worst_exponential = worst_exponential.max(err);
        }
        // The value of tanh_sech2 is tanh's, bit for bit, and so is the dual number's.
        assert_eq!(tanh_sech2(*x).0.to_bits(), c.to_bits());
        assert_eq!(tanh_dual(Dual64::new(*x, 1.0)).re.to_bits(), c.to_bits());
    }
    eprintln!(
        "tanh: worst {worst_rational:.4} ulp (|x| < 0.625), {worst_exponential:.4} ulp (|x| ≥ 0.625)"
    );
}

/// The slope sech²(x) of `tanh_sech2` and of the dual number is within 6u relative of the
/// exact value (plus half the subnormal spacing where it is subnormal), on the same points:
/// no 1 − tanh² cancellation, down to its underflow near |x| = 373.3.
#[test]
fn the_slope_is_accurate_where_it_is_tiny() {
    let mut worst = 0.0f64;
    for (x, r) in load("tanh.txt") {
        let s = r[1];
        let exact = s.value();
        // In ulps of the exact value: 6u·|s|/ulp(s), and half an ulp more when subnormal.
        let allowed =
            SECH2_RELATIVE * times_pow2(exact, -s.e) + if s.e == -1074 { 0.5 } else { 0.0 };
        for c in [tanh_sech2(x).1, tanh_dual(Dual64::new(x, 1.0)).eps] {
            let err = s.ulps(c);
            assert!(
                err <= allowed,
                "sech²({x:e}) = {c:e}: {err} ulp, exact {exact:e}"
            );
        }
        if exact > 1e-300 {
            worst = worst.max((tanh_sech2(x).1 - exact).abs() / exact);
        }
    }
    eprintln!(
        "sech²: worst relative error {:.3}u",
        worst / (f64::EPSILON / 2.0)
    );
}

/// `F.exp` (and `F.tanh`).
/// Special values of both kernels, as IEEE 754's exp and tanh.
#[test]
fn special_values() {
    assert!(exp(f64::NAN).is_nan() && tanh(f64::NAN).is_nan());
    assert_eq!(exp(f64::INFINITY), f64::INFINITY);
    assert_eq!(exp(f64::NEG_INFINITY).to_bits(), 0);
    assert_eq!(exp(f64::MAX), f64::INFINITY);
    assert_eq!(exp(f64::MIN).to_bits(), 0);
    assert_eq!((exp(0.0), exp(-0.0)), (1.0, 1.0));
    assert_eq!((tanh(f64::INFINITY), tanh(f64::NEG_INFINITY)), (1.0, -1.0));
    assert_eq!(tanh(-0.0).to_bits(), (-0.0f64).to_bits());
    assert_eq!(tanh_sech2(f64::NEG_INFINITY), (-1.0, 0.0));
    for b in 1..64u64 {
        let x = f64::from_bits(b); // subnormals
        assert_eq!((tanh(x), tanh(-x)), (x, -x));
        assert_eq!((exp(x), exp(-x)), (1.0, 1.0));
    }
}

/// The smallest double above `x`.
fn up(x: f64) -> f64 {
    x.next_up()
}

/// `F.tanh`.
/// Nondecreasing, ulp by ulp, across the places where the evaluation changes: exp at the
/// boundaries of its reduction (kd changes at (m + ½)·ln2/128, k at multiples of ln2), at the
/// subnormal and zero thresholds; tanh across its branch point 0.625, near 2^-27, at the
/// saturation and where its slope underflows. (Not implied by the error bounds: a faithful
/// function may step back by an ulp; these do not, here.)
#[test]
fn monotone_across_the_branch_points() {
    let ln2n = std::f64::consts::LN_2 / 128.0;
    let mut starts: Vec<f64> = vec![-745.1332191019411, -708.3964185322641, 709.78271289338];
    for m in [-137_000i32, -12_345, -1, 0, 1, 77, 128, 10_000, 131_000] {
        starts.push((f64::from(m) + 0.5) * ln2n);
    }
    for k in [-1074i32, -1022, -500, -1, 1, 2, 500, 1023] {
        starts.push(f64::from(k) * std::f64::consts::LN_2);
    }
    for x0 in starts {
        let mut x = x0;
        for _ in 0..300 {
            x = x.next_down();
        }
        let mut previous = exp(x);
        for _ in 0..600 {
            x = up(x);
            let v = exp(x);
            assert!(
                v >= previous,
                "exp decreases at {x:e}: {previous:e} then {v:e}"
            );
            previous = v;
        }
    }
    for x0 in [0.625, 2f64.powi(-27), 19.06, 373.3] {
        let mut x = x0;
        for _ in 0..500 {
            x = x.next_down();
        }
        // The value only: the slope, accurate to a few ulps, may step back by one.
        let mut t0 = tanh(x);
        for _ in 0..1000 {
            x = up(x);
            let t = tanh(x);
            assert!(t >= t0, "tanh decreases at {x:e}: {t0:e} then {t:e}");
            t0 = t;
        }
    }
}

/// Inputs for the batched checks: special values and a deterministic spread.
fn inputs() -> Vec<f64> {
    let mut v = vec![
        0.0,
        -0.0,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        5e-324,
        -1e-310,
        0.625,
        -0.625,
        0.6249999999999999,
        19.07,
        -745.2,
        709.8,
        1e300,
    ];
    let mut s = 0x9E37_79B9_7F4A_7C15u64;
    for _ in 0..400 {
        s = s
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        let u = (s >> 11) as f64 / (1u64 << 53) as f64;
        v.push((u - 0.5) * 1600.0);
        v.push((u - 0.5) * 3.0);
    }
    v
}

/// The slice, in-place and lane forms give exactly the scalar kernels' bits, for every length
/// from 0 to 13 (so remainders after any vector width), on lanes of 4, and on the tanh forms'
/// rational-only path (every argument below 0.625).
#[test]
fn batched_forms_are_the_scalar_kernels_bit_for_bit() {
    let x = inputs();
    for n in 0..=13 {
        for chunk in x.chunks(n.max(1)).take(40) {
            let chunk = &chunk[..n.min(chunk.len())];
            let (mut e, mut t, mut v, mut s) = (
                vec![0.0; chunk.len()],
                vec![0.0; chunk.len()],
                vec![0.0; chunk.len()],
                vec![0.0; chunk.len()],
            );
            exp_slice(chunk, &mut e);
            tanh_slice(chunk, &mut t);
            tanh_sech2_slice(chunk, &mut v, &mut s);
            let (mut vi, mut si) = (chunk.to_vec(), vec![0.0; chunk.len()]);
            kernels::tanh_sech2_in_place(&mut vi, &mut si);
            for i in 0..chunk.len() {
                assert_eq!(
                    (vi[i].to_bits(), si[i].to_bits()),
                    (v[i].to_bits(), s[i].to_bits())
                );
                assert_eq!(e[i].to_bits(), exp(chunk[i]).to_bits(), "{}", chunk[i]);
                assert_eq!(t[i].to_bits(), tanh(chunk[i]).to_bits(), "{}", chunk[i]);
                let (tv, ts) = tanh_sech2(chunk[i]);
                assert_eq!(
                    (v[i].to_bits(), s[i].to_bits()),
                    (tv.to_bits(), ts.to_bits())
                );
            }
        }
    }
    // All below the branch point: the batched tanh forms take their rational-only path.
    let small: Vec<f64> = x
        .iter()
        .filter(|v| v.abs() < 0.625)
        .copied()
        .chain([
            0.6249999999999999,
            -0.6249999999999999,
            -0.0,
            1e-310,
            2f64.powi(-27),
        ])
        .collect();
    assert!(small.len() > 150, "{}", small.len());
    for chunk in small.chunks(7) {
        let (mut t, mut v, mut s) = (
            vec![0.0; chunk.len()],
            vec![0.0; chunk.len()],
            vec![0.0; chunk.len()],
        );
        tanh_slice(chunk, &mut t);
        tanh_sech2_slice(chunk, &mut v, &mut s);
        let mut inplace = chunk.to_vec();
        kernels::tanh_in_place(&mut inplace);
        let (mut vi, mut si) = (chunk.to_vec(), vec![0.0; chunk.len()]);
        kernels::tanh_sech2_in_place(&mut vi, &mut si);
        for i in 0..chunk.len() {
            let (tv, ts) = tanh_sech2(chunk[i]);
            assert_eq!(
                (vi[i].to_bits(), si[i].to_bits()),
                (tv.to_bits(), ts.to_bits())
            );
            assert_eq!(t[i].to_bits(), tanh(chunk[i]).to_bits(), "{}", chunk[i]);
            assert_eq!(inplace[i].to_bits(), t[i].to_bits());
            assert_eq!(
                (v[i].to_bits(), s[i].to_bits()),
                (tv.to_bits(), ts.to_bits())
            );
        }
    }
    let mut inplace = x.clone();
    kernels::exp_in_place(&mut inplace);
    assert!(
        inplace
            .iter()
            .zip(&x)
            .all(|(e, &v)| e.to_bits() == exp(v).to_bits())
    );
    for lane in x.chunks_exact(4) {
        let lane: [f64; 4] = lane.try_into().unwrap();
        let (e, t, (v, s)) = (exp4(lane), tanh4(lane), tanh_sech24(lane));
        for i in 0..4 {
            assert_eq!(e[i].to_bits(), exp(lane[i]).to_bits());
            assert_eq!(t[i].to_bits(), tanh(lane[i]).to_bits());
            assert_eq!(v[i].to_bits(), tanh_sech2(lane[i]).0.to_bits());
            assert_eq!(s[i].to_bits(), tanh_sech2(lane[i]).1.to_bits());
        }
    }
}

/// The batched forms allocate nothing (they are meant for the control step).
#[test]
fn batched_forms_allocate_nothing() {
    let x: Vec<f64> = inputs().into_iter().take(9).collect();
    let (mut a, mut b, mut c) = (vec![0.0; 9], vec![0.0; 9], vec![0.0; 9]);
    let count = allocations_in(|| {
        for _ in 0..100 {
            exp_slice(&x, &mut a);
            tanh_slice(&x, &mut b);
            tanh_sech2_slice(&x, &mut b, &mut c);
            std::hint::black_box(exp4([x[0], x[1], x[2], x[3]]));
            std::hint::black_box(tanh_sech24([x[4], x[5], x[6], x[7]]));
            std::hint::black_box(kernels::tolerance::upstream_margin(&x, &a, &b, &c, &x, 1.0));
        }
    });
    assert_eq!(count, 0);
    // The counter works: a Vec allocates.
    assert!(allocations_in(|| drop(std::hint::black_box(vec![1.0f64; 3]))) > 0);
}

/// The batched forms refuse slices of different lengths, like `copy_from_slice`.
#[test]
#[should_panic(expected = "lengths differ")]
fn batched_forms_check_lengths() {
    exp_slice(&[1.0, 2.0], &mut [0.0]);
}

/// How the generic (dual-number) paths keep exact slopes once wired: the window value as
/// `exp_dual(−energy(x, w))` has the kernel's value bit for bit and the partials of
/// `AdaptiveWindow::evaluate` (closed form) to rounding; the saturation −b·tanh(k x / b) as
/// `tanh_dual` has the slope −k·sech², also where cosh overflows.
#[test]
fn dual_paths_through_the_window_and_the_saturation() {
    use ava_control::window::{AdaptiveWindow, WindowRole};
    let w = AdaptiveWindow::new(WindowRole::Downstream, 0, 0.2, 20.0, 5.0).unwrap();
    for &(x, s) in &[
        (0.3, 0.1),
        (-1.0, 0.0),
        (0.05, 2.0),
        (2.0, 0.5),
        (1e-3, 1e-4),
        (5.0, 0.2),
    ] {
        let ev = w.evaluate(x, s);
        let v: f64 = w.energy(x, s);
        let dx = kernels::exp_dual(-w.energy(Dual64::new(x, 1.0), Dual64::new(s, 0.0)));
        let ds = kernels::exp_dual(-w.energy(Dual64::new(x, 0.0), Dual64::new(s, 1.0)));
        assert_eq!(dx.re.to_bits(), exp(-v).to_bits());
        let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * b.abs().max(1e-300);
        assert!(
            close(dx.eps, ev.d_error),
            "{x} {s}: {} vs {}",
            dx.eps,
            ev.d_error
        );
        assert!(
            close(ds.eps, ev.d_state),
            "{x} {s}: {} vs {}",
            ds.eps,
            ev.d_state
        );
    }
    let (b, k) = (2.0, 4.0);
    for x in [-3.0, -0.2, 0.0, 0.1, 0.3, 5.0, 100.0, 200.0] {
        let d = tanh_dual(Dual64::new(x * k / b, k / b)) * -b;
        let slope = -k * tanh_sech2(x * k / b).1;
        assert_eq!(d.re, -b * tanh(x * k / b));
        assert!(
            (d.eps - slope).abs() <= 4.0 * f64::EPSILON * slope.abs(),
            "{x}"
        );
    }
}

/// `F.monitor-rounding`.
/// The derived tolerance of the upstream monitor (`kernels::tolerance::upstream_margin`):
/// where the exact margin M* = −Σ (1 − E_i) s_i g_i is 0 (no global action, or windows fully
/// open) the monitor's margin is pure rounding, of either sign, and always within τ; with a
/// global action that satisfies the sector condition (M* ≥ 0) the monitor always holds; a
/// sector violation larger than τ is always reported. The margin is computed by the monitor
/// itself (`lyapunov::upstream_report`) on the blend as `cascade::blend` computes it.
#[test]
#[allow(clippy::needless_range_loop)] // i indexes five per-joint arrays at once
fn the_derived_monitor_tolerance_is_exact_about_the_sector_condition() {
    use ava_control::ControlOutput;
    use ava_control::cascade::blend;
    use ava_control::kernels::tolerance::upstream_margin;
    use ava_control::lyapunov::upstream_report;
    use nalgebra::DMatrix;
    let mut seed = 0x2545_F491_4F6C_DD1Du64;
    let mut uniform = |lo: f64, hi: f64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    let (mut noisy, mut negative, mut reported) = (0, 0, 0);
    for case in 0..4000 {
        let n = 1 + case % 9;
        let mut out = ControlOutput::zeros(n);
        let damping: Vec<f64> = (0..n).map(|_| 10f64.powf(uniform(-1.0, 2.0))).collect();
        let kind = case % 4; // 0: g = 0; 1: E = 1; 2: sector holds; 3: one joint violates it
        for i in 0..n {
            let s = uniform(-1.0, 1.0) * 10f64.powf(uniform(-3.0, 2.0));
            let e = if kind == 1 {
                1.0
            } else {
                exp(-uniform(0.0, 8.0))
            };
            let g = match kind {
                0 => 0.0,
                _ => -s.signum() * 10f64.powf(uniform(-2.0, 2.0)),
            };
            out.s[i] = s;
            out.e_rho[i] = e;
            out.v_g2[i] = if kind == 3 && i == 0 { -g } else { g };
            out.feedback[i] = blend(e, damping[i], s, out.v_g2[i]);
        }
        let mass = DMatrix::identity(n, n);
        let r = upstream_report(&mass, &out, &damping, 0.0).unwrap();
        let tau = upstream_margin(
            &out.s,
            &out.feedback,
            &out.e_rho,
            &damping,
            &out.v_g2,
            r.margin,
        );
        // M* in f64: its own rounding, below (n + 3)u·G ≤ 4τ, cannot decide the cases below.
        let exact: f64 = (0..n)
            .map(|i| -(1.0 - out.e_rho[i]) * out.s[i] * out.v_g2[i])
            .sum();
        match kind {
            0 | 1 => {
                assert!(
                    r.margin.abs() <= tau,
                    "case {case}: margin {} τ {tau}",
                    r.margin
                );
                noisy += (r.margin != 0.0) as usize;
                negative += (r.margin < 0.0) as usize;
            }
            2 => assert!(r.margin >= -tau, "case {case}: {} < −{tau}", r.margin),
            _ => {
                if exact < -4.0 * tau {
                    assert!(r.margin < -tau, "case {case}: violation not reported");
                    reported += 1;
                }
            }
        }
    }
    // The rounding noise is real: a zero tolerance would report violations that are not.
    assert!(noisy > 100 && negative > 50, "{noisy} {negative}");
    assert!(reported > 200, "{reported}");
}

/// `F.window-energy`: the window energy V = x²/(2(w̄² + w²)) of `AdaptiveWindow::energy` is
/// within its certified relative error 4.0001·u on the plain branch (w̄² + w² normal), against
/// a double-double evaluation (error-free products by `mul_add`, so the reference's own
/// relative error is below 2⁻¹⁰⁰), on 100,000 seeded inputs spanning forty decades; and the
/// bound is not vacuous: the worst case seen is more than 1u.
#[test]
fn window_energy_is_within_its_certified_bound() {
    use ava_control::window::{AdaptiveWindow, WindowRole};
    // x·y = hi + lo exactly.
    let two_prod = |x: f64, y: f64| {
        let hi = x * y;
        (hi, x.mul_add(y, -hi))
    };
    // a + b = hi + lo exactly (Knuth's TwoSum).
    let two_sum = |a: f64, b: f64| {
        let s = a + b;
        let bb = s - a;
        (s, (a - (s - bb)) + (b - bb))
    };
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    let mut uniform = |lo: f64, hi: f64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    let u = f64::EPSILON / 2.0;
    let mut worst = 0.0f64;
    for _ in 0..100_000 {
        let width = 10f64.powf(uniform(-20.0, 20.0));
        let state = uniform(-1.0, 1.0) * 10f64.powf(uniform(-20.0, 20.0));
        let error = uniform(-1.0, 1.0) * width.max(state.abs()) * 10f64.powf(uniform(-3.0, 1.5));
        if !(state * state + width * width).is_normal() || error == 0.0 {
            continue;
        }
        let w = AdaptiveWindow::new(WindowRole::Downstream, 0, width, 2.0, 1.0).unwrap();
        let v: f64 = w.energy(error, state);
        // The exact value, in double-double: n/d with n = x², d = 2(w̄² + w²).
        let (n_hi, n_lo) = two_prod(error, error);
        let (a_hi, a_lo) = two_prod(state, state);
        let (b_hi, b_lo) = two_prod(width, width);
        let (s_hi, s_lo) = two_sum(a_hi, b_hi);
        let (d_hi, d_lo) = two_sum(s_hi, s_lo + a_lo + b_lo);
        let (d_hi, d_lo) = (2.0 * d_hi, 2.0 * d_lo);
        let q = n_hi / d_hi;
        // One Newton correction: (n − q·d)/d, with q·d formed exactly.
        let (qd_hi, qd_lo) = two_prod(q, d_hi);
        let residual = ((n_hi - qd_hi) - qd_lo + n_lo - q * d_lo) / d_hi;
        let exact_hi = q + residual;
        let relative = ((v - exact_hi) - (q - exact_hi + residual)).abs() / exact_hi.abs();
        assert!(
            relative <= 4.0001 * u,
            "V({error:e}, {state:e}; {width:e}) = {v:e}: {} u",
            relative / u
        );
        worst = worst.max(relative / u);
    }
    assert!(
        worst > 1.0,
        "the inputs never reached the interesting region: {worst} u"
    );
    eprintln!("window energy: worst {worst:.3} u (certified 4.0001 u)");
}
