//! tanh(x) and its slope sech²(x) = 1 − tanh²(x), odd-extended from a = |x| by two branches
//! evaluated branch-free (both are computed, a select picks one), so that the batched forms
//! vectorize and agree bit for bit with the scalar calls.
//!
//! - a < 0.625: a + a·(s·P(s)/Q(s)) with s = a², the minimax rational of Cephes' `tanh.c`
//!   (S. L. Moshier, 1989), the same expression as `global::stable_tanh`. Its approximation
//!   error is below 2^-57.50 relative (certified by `proofs/fp/tanh_rational.sollya`); the
//!   rounding of the evaluation by `tanh_rational_[1-5].g`. For a < 2^-27 the result is a itself
//!   (a² underflows or the correction is below half an ulp), which is tanh(a) correctly rounded.
//! - a ≥ 0.625: tanh(a) = 1 − f with f = 2/(1 + E), E = e^{2a} from [`super::exp`]'s core
//!   kept as hi + lo (no rounding of the sum), 1 + E formed with its exact error (Fast2Sum),
//!   one division, 1 − f formed with its exact error, and a first-order correction: only the
//!   division's rounding and the final one remain (certified by `tanh_exp.g` and
//!   `tanh_exp_tail.g`). The computation runs scaled by 2^-k (E = (hi + lo)·2^k), so that
//!   nothing overflows up to a = 373.5, where sech²(a) = 4e^{-2a}/(1 + e^{-2a})² has
//!   underflowed to 0; beyond, a is clamped there.
//!
//! The two branches share one division (the operands are selected before it).
//!
//! Certified accuracy of the value: **0.985 ulp** on the rational branch, **0.764 ulp** on the
//! exponential branch (`proofs/fp/README.md`, `ulps.sollya`), so tanh is faithful: within one ulp everywhere,
//! 0 ↦ 0 with its sign, odd bit for bit, and exactly ±1 for |x| ≥ 19.07 (where tanh rounds to 1).

use super::exp::{exp_split, pow2_biased};

/// The branch point between the rational and the exponential form.
pub(super) const BRANCH: f64 = 0.625;
/// Beyond it tanh(a) rounds to 1 and sech²(a) to 0: a is clamped here.
pub(super) const A_MAX: f64 = 373.5;
/// Cephes' numerator P(s) = P0 s² + P1 s + P2 (the shortest decimals of its binary64 values).
pub(super) const P: [f64; 3] = [
    -0.964_399_179_425_052_3,
    -99.287_723_100_191_85,
    -1_614.687_684_417_084_5,
];
/// Cephes' denominator Q(s) = s³ + Q0 s² + Q1 s + Q2.
pub(super) const Q: [f64; 3] = [
    112.811_678_491_632_93,
    2_235.488_390_601_004_5,
    4_844.063_053_251_255,
];

/// (tanh(a), sech²(a)) for a = |x| ≥ 0 (or NaN), both branches evaluated and one selected.
///
/// The two branches share their one division: (s·p)/q on the rational branch, 2/d on the
/// exponential one; selecting the operands before dividing gives each branch exactly the
/// quotient it would compute alone (one IEEE division of the same operands), and costs one
/// division instead of two per lane. The callers select the branch the same way.
#[inline(always)]
fn tanh_core(a: f64) -> (f64, f64) {
    let small = a < BRANCH;
    // The rational branch, meaningful for a < 0.625: a + a·((s·p)/q).
    let s = a * a;
    let p = (s * P[0] + P[1]) * s + P[2];
    let q = ((s + Q[0]) * s + Q[1]) * s + Q[2];
    let sp = s * p;
    // The exponential branch, for a clamped to [0.625, 373.5] (NaN flows through).
    let ac = if a < BRANCH { BRANCH } else { a };
    let ac = if ac > A_MAX { A_MAX } else { ac };
    // E = e^{2a} = (hi + lo)·2^k with k ∈ [1, 1078]; 2^-k = i1·i2, each half normal.
    let (hi, lo, k) = exp_split(ac + ac);
    let k_low = k >> 1;
    let k_high = k.wrapping_sub(k_low);
    let i1 = pow2_biased(1023u64.wrapping_sub(k_high));
    let i2 = pow2_biased(1023u64.wrapping_sub(k_low));
    let iota = i1 * i2; // 2^-k, or 0 once it underflows (then it is below hi's half ulp)
    // Scaled by 2^-k: d = (1 + E)·2^-k rounded, ed its exact error (Fast2Sum, hi ≥ 1 > iota).
    let d = hi + iota;
    let ed = (hi - d) + iota;
    // The one division: (s·p)/q, or qs = 2/d = f·2^k.
    let quotient = if small { sp } else { 2.0 } / if small { q } else { d };
    let t_small = a + a * quotient;
    let s_small = 1.0 - t_small * t_small;
    let qs = quotient;
    let f = (qs * i1) * i2; // f = 2/(1 + E), rounded once (even when subnormal)
    // 1 − f with its exact error (Fast2Sum, 1 ≥ f), and the first-order correction of f for
    // the neglected parts of 1 + E: f_true ≈ f − f²(ed + lo)2^k/2.
    let h = 1.0 - f;
    let eh = (1.0 - h) - f;
    let c = (f * (qs * 0.5)) * (ed + lo);
    let t_large = h + (eh + c);
    // sech² = f_true (2 − f_true), scaled back once at the end.
    let cs = (qs * (qs * 0.5)) * (ed + lo);
    let s_large = (((qs - cs) * (2.0 - f)) * i1) * i2;
    if small {
        (t_small, s_small)
    } else {
        (t_large, s_large)
    }
}

/// The rational branch alone, for |x| < 0.625: exactly the bits of [`tanh_sech2`] there (the
/// same operations; the division's operands are the ones `tanh_core` selects for it).
#[inline(always)]
pub(super) fn tanh_sech2_small(x: f64) -> (f64, f64) {
    let a = x.abs();
    let s = a * a;
    let p = (s * P[0] + P[1]) * s + P[2];
    let q = ((s + Q[0]) * s + Q[1]) * s + Q[2];
    let t = a + a * ((s * p) / q);
    (t.copysign(x), 1.0 - t * t)
}

/// tanh(x), within 0.985 ulp (|x| < 0.625) and 0.764 ulp (|x| ≥ 0.625) of the exact value
/// (certified: `proofs/fp/tanh_rational.sollya`, `tanh_rational_[1-5].g`, `tanh_exp[_tail].g`).
///
/// Odd (tanh(−x) = −tanh(x) bit for bit, −0 ↦ −0), exactly ±1 for |x| ≥ 19.07, x itself for
/// |x| < 2^-27 (subnormals included), NaN ↦ NaN. Branch-free (see the module docs).
#[inline(always)]
// obligation: F.tanh
pub fn tanh(x: f64) -> f64 {
    tanh_core(x.abs()).0.copysign(x)
}

/// (tanh(x), sech²(x)), the value of [`tanh`] and the slope d tanh/dx = 1 − tanh²(x) computed
/// without cancellation: 1 − t² on the rational branch (t² ≤ 0.31), f(2 − f) with f = 1 − tanh
/// on the exponential one, so that the slope keeps its relative accuracy where it is tiny
/// (down to its underflow at |x| ≈ 373.3). The value is bit for bit [`tanh`]'s. The slope's
/// accuracy is tested against correctly rounded values (`tests/kernels.rs`), not certified.
#[inline(always)]
pub fn tanh_sech2(x: f64) -> (f64, f64) {
    let (t, s) = tanh_core(x.abs());
    (t.copysign(x), s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn special_values() {
        assert!(tanh(f64::NAN).is_nan());
        assert!(tanh_sech2(f64::NAN).0.is_nan() && tanh_sech2(f64::NAN).1.is_nan());
        assert_eq!(tanh(f64::INFINITY), 1.0);
        assert_eq!(tanh(f64::NEG_INFINITY), -1.0);
        assert_eq!(tanh_sech2(f64::INFINITY), (1.0, 0.0));
        assert_eq!(tanh(0.0).to_bits(), 0);
        assert_eq!(tanh(-0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(tanh_sech2(0.0), (0.0, 1.0));
        for x in [5e-324, 1e-310, f64::MIN_POSITIVE, 1e-200, 1e-20, 7.0e-9] {
            assert_eq!(tanh(x), x);
            assert_eq!(tanh(-x), -x);
            assert_eq!(tanh_sech2(x).1, 1.0);
        }
    }

    /// Exactly ±1 from 19.07 on (where tanh(x) > 1 − 2^-54), and below 1 just before.
    #[test]
    fn saturates_exactly() {
        assert!(tanh(19.06) < 1.0);
        for x in [
            19.07,
            19.5,
            20.0,
            25.0,
            100.0,
            373.0,
            373.5,
            374.0,
            1e10,
            f64::MAX,
        ] {
            assert_eq!(tanh(x), 1.0, "{x}");
            assert_eq!(tanh(-x), -1.0, "{x}");
        }
        // sech² reaches 0 only where 4e^{-2x} < 2^-1075.
        assert!(tanh_sech2(373.0).1 > 0.0);
        assert_eq!(tanh_sech2(373.5).1, 0.0);
        assert_eq!(tanh_sech2(1e300).1, 0.0);
    }

    /// Odd bit for bit over a sweep of magnitudes.
    #[test]
    fn is_odd() {
        let mut x = 1e-310;
        while x < 500.0 {
            assert_eq!(tanh(-x).to_bits(), (-tanh(x)).to_bits());
            let (t, s) = tanh_sech2(-x);
            assert_eq!((t, s), (-tanh_sech2(x).0, tanh_sech2(x).1));
            x *= 1.37;
        }
    }
}
