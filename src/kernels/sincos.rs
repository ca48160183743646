//! (sin x, cos x) for the joint transforms: a Cody–Waite reduction by π/2 kept as a
//! double-double rh + rl, two minimax polynomials on |r| ≤ 0.78541, and the quadrant's swap
//! and signs as selects; libm beyond |x| = 1024 (and for NaN, ±∞).
//!
//! ```text
//! kd = round(x·2/π),  r* = x − kd·π/2 ≈ rh + rl,     |kd| ≤ 652, |r*| ≤ 0.78541
//! π/2 ≈ C1 + C2 + C3                                  (C1, C2 on 43 bits; |π/2 − ΣC| < 2^-141)
//! sin r ≈ rh + (a + rl·(1 − z/2)),  a = rh·z·S(z)    (z = rh², S of degree 5)
//! cos r ≈ (1 − z/2) + z²·C(z) − (rh + a)·rl           (C of degree 5; 1 − z/2 with its error)
//! ```
//!
//! kd·C1 and kd·C2 are exact (10 + 43 bits), x − kd·C1 is exact, the next subtraction keeps
//! its exact error (2Sum), so r*'s only errors are kd·C3's rounding and rl's own, about 2^-128
//! absolute: that keeps the relative accuracy even where x is closest to a multiple of π/2
//! (|r*| ≥ 2^-60.49 for every double |x| < 1024 with kd ≠ 0). Certified in `proofs/fp/`:
//! `sincos.sollya` (the constants, the polynomials' errors, the closest approach),
//! `sincos_reduction.g` (the reduction), `sin_eval.g`, `cos_eval.g` (the evaluations),
//! `ulps.sollya` (in ulps): both values within **0.859 ulp** of sin x and cos x (the sine
//! 0.859, the cosine 0.846), for every |x| < 1024.
//!
//! Why a kernel of the crate's own: glibc's `sin_cos` was a sixth of the fused torque's time,
//! one call per joint on the recursions' dependency chain; [`sin_cos_slice`] and the
//! recursions' pre-pass (`dynamics::spatial::joint_sin_cos`) take every joint's angle at once,
//! vectorized and off that chain. And the bits no longer depend on the libm.

/// 2/π, rounded to nearest: 0.6366197723675814 (the literal `sincos.sollya` checks; std's
/// constant is the same double, `tests` below).
const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;
/// 1.5·2^52: x·2/π + SHIFT rounds x·2/π to an integer (ties to even), kept in the low bits.
const SHIFT: f64 = 6_755_399_441_055_744.0;
/// π/2 on 43 bits (6908435304715·2^-42): kd·C1 is exact for |kd| < 2^10.
const PIO2_1: f64 = 1.5707963267948344;
/// The next 43 bits of π/2 (4815100994353·2^-86).
const PIO2_2: f64 = 6.223372171896261e-14;
/// π/2 − PIO2_1 − PIO2_2, rounded to nearest (within 2^-141 of it).
const PIO2_3: f64 = 3.5215598651832e-27;
/// Beyond it (or for NaN, ±∞) libm's `sin_cos` takes over: kd·C1 would no longer be exact.
const REDUCE_MAX: f64 = 1024.0;
/// sin r ≈ r + S3 r³ + … + S13 r¹³ on |r| ≤ 0.78541, from Sollya's `fpminimax` (relative
/// error, binary64 coefficients; `proofs/fp/sincos.sollya`).
const S: [f64; 6] = [
    -0.1666666666666663,
    8.333333333321924e-3,
    -1.984126982946496e-4,
    2.755731358502397e-6,
    -2.5050742812777328e-8,
    1.5895974919456187e-10,
];
/// cos r ≈ 1 − r²/2 + C4 r⁴ + … + C14 r¹⁴ on |r| ≤ 0.78541 (as [`S`]).
const C: [f64; 6] = [
    4.1666666666666595e-2,
    -1.3888888888873348e-3,
    2.480158728900809e-5,
    -2.755731421905481e-7,
    2.087570568855178e-9,
    -1.1358764799839055e-11,
];

/// The reduced argument of |x| < 1024: (kd mod 4, rh, rl) with rh + rl within
/// 2^-106·|rh| + 2^-129 of x − kd·π/2 (`sincos_reduction.g`).
#[inline(always)]
fn reduce(x: f64) -> (u64, f64, f64) {
    let kb = x * TWO_OVER_PI + SHIFT;
    let kd = kb - SHIFT;
    let y1 = x - kd * PIO2_1; // exact (Sterbenz; kd·PIO2_1 exact)
    let p2 = kd * PIO2_2; // exact
    let rh = y1 - p2;
    // 2Sum: y1 − p2 = rh + e exactly.
    let bv = rh - y1;
    let e = (y1 - (rh - bv)) - (p2 + bv);
    let rl = e - kd * PIO2_3;
    // kb's low bits hold kd + 2^51: its last two are kd mod 4.
    (kb.to_bits() & 3, rh, rl)
}

/// (sin r, cos r) for r = rh + rl, |rh| ≤ 0.78541, |rl| ≤ 2^-52·|rh| + 2^-77 (`sin_eval.g`,
/// `cos_eval.g`).
#[inline(always)]
fn kernel(rh: f64, rl: f64) -> (f64, f64) {
    let z = rh * rh;
    let s = S[0] + z * (S[1] + z * (S[2] + z * (S[3] + z * (S[4] + z * S[5]))));
    let a = (z * rh) * s; // sin rh − rh
    let sin = rh + (a + (rl - (z * 0.5) * rl));
    let c = C[0] + z * (C[1] + z * (C[2] + z * (C[3] + z * (C[4] + z * C[5]))));
    let hz = z * 0.5;
    let w = 1.0 - hz;
    // (1 − w) − hz is the rounding error of w (1 − w is exact: w ∈ [0.69, 1]); rl's term is
    // rl·sin rh, with sin rh ≈ rh + a (rl·rh alone would cost 0.13 ulp at |r| = π/4).
    let cos = w + (((1.0 - w) - hz) + ((z * z) * c - (rh + a) * rl));
    (sin, cos)
}

/// Whether x is in the reduced kernel's range |x| < 1024 (NaN is not).
#[inline(always)]
pub(crate) fn sin_cos_in_range(x: f64) -> bool {
    x.abs() < REDUCE_MAX
}

/// (sin x, cos x) for |x| < 1024, branch-free (the body of [`sin_cos`]).
#[inline(always)]
pub(crate) fn sin_cos_reduced(x: f64) -> (f64, f64) {
    let (n, rh, rl) = reduce(x);
    let (s, c) = kernel(rh, rl);
    let (sin, cos) = quadrant(n, s, c);
    // sin(±0) = ±0 (rh + 0 would give +0 for −0).
    (if x == 0.0 { x } else { sin }, cos)
}

/// (sin x, cos x) from (s, c) = (sin r, cos r) in quadrant n = kd mod 4: (s, c), (c, −s),
/// (−s, −c), (−c, s), as selects and sign flips.
#[inline(always)]
fn quadrant(n: u64, s: f64, c: f64) -> (f64, f64) {
    let (a, b) = if n & 1 == 1 { (c, s) } else { (s, c) };
    let sin_sign = (n & 2) << 62;
    let cos_sign = ((n + 1) & 2) << 62;
    (
        f64::from_bits(a.to_bits() ^ sin_sign),
        f64::from_bits(b.to_bits() ^ cos_sign),
    )
}

/// (sin x, cos x). For |x| < 1024 each within **0.859 ulp** of the exact value (certified:
/// `proofs/fp/sincos.sollya`, `sincos_reduction.g`, `sin_eval.g`, `cos_eval.g`,
/// `ulps.sollya`), and the same bits on every build of the same target, whatever the libm;
/// beyond, and for NaN and ±∞, libm's `sin_cos` (NaN for ±∞ and NaN). sin(±0) = ±0,
/// cos(±0) = 1, sin is odd and cos even bit for bit.
#[inline(always)]
// obligation: F.sincos
pub fn sin_cos(x: f64) -> (f64, f64) {
    if sin_cos_in_range(x) {
        sin_cos_reduced(x)
    } else {
        x.sin_cos()
    }
}

/// `(sin[i], cos[i]) = sin_cos(x[i])`: the branch-free kernel over every lane (it vectorizes),
/// then libm's for the lanes beyond |x| = 1024 (or NaN), if any: the bits of [`sin_cos`].
///
/// # Panics
/// If `sin`, `cos` and `x` differ in length.
// obligation: F.sincos
pub fn sin_cos_slice(x: &[f64], sin: &mut [f64], cos: &mut [f64]) {
    assert!(
        x.len() == sin.len() && x.len() == cos.len(),
        "sin_cos_slice: lengths differ"
    );
    let mut all_reduced = true;
    for ((s, c), &x) in sin.iter_mut().zip(cos.iter_mut()).zip(x) {
        (*s, *c) = sin_cos_reduced(x);
        all_reduced &= sin_cos_in_range(x);
    }
    if !all_reduced {
        for ((s, c), &x) in sin.iter_mut().zip(cos.iter_mut()).zip(x) {
            (*s, *c) = sin_cos(x);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The certified bound (ulps.sollya) that `tests/kernels.rs` asserts.
    const BOUND: f64 = 0.859;

    /// The worst error in ulps of `f`'s sine and cosine over `tests/data/kernels/sincos.txt`
    /// (x, then RN(sin x), its ulp's exponent and the exact value's offset, the same for cos).
    fn worst_ulps(f: impl Fn(f64) -> (f64, f64)) -> f64 {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/kernels/sincos.txt");
        let bits = |s: &str| f64::from_bits(u64::from_str_radix(s, 16).unwrap());
        let mut worst = 0.0f64;
        for line in std::fs::read_to_string(path).unwrap().lines() {
            if line.starts_with('#') {
                continue;
            }
            let v: Vec<&str> = line.split_whitespace().collect();
            let (s, c) = f(bits(v[0]));
            for (got, r) in [(s, &v[1..4]), (c, &v[4..7])] {
                let e: i32 = r[1].parse().unwrap();
                let d: f64 = r[2].parse().unwrap();
                // (got − y) is exact; scaled by 2^-e in two steps (e can be −1074).
                let diff = (got - bits(r[0])) * 2f64.powi(-e / 2) * 2f64.powi(-e + e / 2);
                worst = worst.max((diff - d).abs());
            }
        }
        worst
    }

    /// The constant std gives for 2/π is the double `sincos.sollya` certifies.
    #[test]
    fn two_over_pi_is_the_certified_double() {
        assert_eq!(TWO_OVER_PI.to_bits(), 0x3fe4_5f30_6dc9_c883);
    }

    /// `F.sincos`.
    /// The evidence discriminates: the kernel meets its bound on the reference points, and
    /// each of these wrong kernels fails it: π/2 in two parts instead of three (the reduction's
    /// absolute error 2^-80 shows near multiples of π/2), the sine without rl's term, and the
    /// cosine's rl term with the wrong sign.
    #[test]
    fn the_reference_points_flag_wrong_kernels() {
        assert!(worst_ulps(sin_cos) <= BOUND);
        let two_part = |x: f64| {
            let kb = x * TWO_OVER_PI + SHIFT;
            let kd = kb - SHIFT;
            let rh = (x - kd * PIO2_1) - kd * PIO2_2;
            let (s, c) = kernel(rh, 0.0);
            quadrant(kb.to_bits() & 3, s, c)
        };
        let no_rl_in_sin = |x: f64| {
            let (n, rh, rl) = reduce(x);
            let (_, c) = kernel(rh, rl);
            let (s, _) = kernel(rh, 0.0);
            quadrant(n, s, c)
        };
        let wrong_sign_in_cos = |x: f64| {
            let (n, rh, rl) = reduce(x);
            let (s, _) = kernel(rh, rl);
            let (_, c) = kernel(rh, -rl);
            quadrant(n, s, c)
        };
        for (name, f) in [
            ("two-part pi/2", &two_part as &dyn Fn(f64) -> (f64, f64)),
            ("sine without rl", &no_rl_in_sin),
            ("cosine's rl term negated", &wrong_sign_in_cos),
        ] {
            let worst = worst_ulps(f);
            eprintln!("{name}: worst {worst:.3e} ulp");
            assert!(worst > BOUND, "{name}: worst {worst} ulp, not flagged");
        }
    }
}
