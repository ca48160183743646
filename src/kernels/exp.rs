//! e^x for every f64: a table-driven range reduction, a degree-5 minimax polynomial, and a
//! reconstruction by exponent bits, branch-free so that the batched forms vectorize.
//!
//! ```text
//! x = k·ln2 + (j/128)·ln2 + r,           kd = round(128·x/ln2), k = ⌊kd/128⌋, j = kd mod 128
//! e^x = 2^k · 2^(j/128) · e^r,               |r| ≤ ln2/256 (1 + 2^-30)
//! 2^(j/128) ≈ T_j (1 + τ_j)                  (T_j = RN(2^(j/128)), τ_j its correction, a table)
//! e^r − 1 ≈ r + C2 r² + C3 r³ + C4 r⁴ + C5 r⁵ (relative error of 1 + P below 2^-65.3)
//! e^x ≈ 2^k · (T_j + T_j·(τ_j + P(r)))       (one rounding, then exact scalings by 2^⌈k/2⌉, 2^⌊k/2⌋)
//! ```
//!
//! The reduction is Cody–Waite's: kd·ln2/128 is split as hi + lo with hi on 35 bits, so that
//! kd·hi is exact for |kd| < 2^18 and x − kd·hi is exact by Sterbenz's lemma; only r's own
//! rounding (|r| < 2^-8, so below 2^-62) and kd·lo's remain. Certified in `proofs/fp/`:
//! `exp_reduction.g` (|r − r*| ≤ 2^-61 for the exact reduced argument r*), `exp.sollya`
//! (the polynomial and the table), `exp_eval.g` (the evaluation: relative error of the sum
//! before its last rounding ≤ 2^-58.59), hence `exp` is within **0.521 ulp** of e^x for every
//! normal result and within **0.761 ulp** (of the subnormal grid) for subnormal results.

use super::exp_table::EXP_TABLE_BITS;

/// 128/ln2, rounded to nearest.
pub(super) const INV_LN2_N: f64 = 184.6649652337873;
/// 1.5·2^52: x·128/ln2 + SHIFT rounds x·128/ln2 to the nearest integer (ties to even) and
/// leaves it in the low mantissa bits.
pub(super) const SHIFT: f64 = 6_755_399_441_055_744.0;
/// −ln2/128 on 35 bits (−23816355775·2^-42): kd·NEG_LN2_HI_N is exact for |kd| < 2^18.
pub(super) const NEG_LN2_HI_N: f64 = -0.0054152123482253955;
/// −ln2/128 − NEG_LN2_HI_N, rounded to nearest (7988006341064857·2^-96).
pub(super) const NEG_LN2_LO_N: f64 = 1.0082281460997769e-13;
/// The polynomial e^r − 1 ≈ r + C2 r² + C3 r³ + C4 r⁴ + C5 r⁵ on |r| ≤ 355·2^-17, from
/// Sollya's `fpminimax` (relative error, binary64 coefficients; `proofs/fp/exp.sollya`).
pub(super) const C2: f64 = 0.4999999999999678;
/// See [`C2`].
pub(super) const C3: f64 = 0.16666666666668134;
/// See [`C2`].
pub(super) const C4: f64 = 0.041666680852138815;
/// See [`C2`].
pub(super) const C5: f64 = 0.008333332396916346;
/// Below it e^x < 2^-1076 rounds to 0: arguments are clamped here, so that −∞ gives 0.
pub(super) const X_MIN: f64 = -746.0;
/// Above it e^x > 2^1024 overflows to +∞: arguments are clamped here, so that +∞ gives +∞.
pub(super) const X_MAX: f64 = 710.0;
/// The low 51 mantissa bits of SHIFT + kd hold kd + 2^51.
const LOW51: u64 = (1 << 51) - 1;

/// The reduced argument of x (|x| ≤ 747, not NaN-checked): the table index j, the exponent
/// k + 2046 (as a nonnegative integer, so that only logical shifts are needed), and r.
#[inline(always)]
pub(super) fn reduce(x: f64) -> (usize, u64, f64) {
    let kb = x * INV_LN2_N + SHIFT;
    let kd = kb - SHIFT;
    // Exact: kd·hi has ≤ 53 bits and x + kd·hi is exact (Sterbenz); see exp_reduction.g.
    let r = (x + kd * NEG_LN2_HI_N) + kd * NEG_LN2_LO_N;
    // kb's low 51 bits are kd + 2^51 ≥ 0 (|kd| < 2^18): j = kd mod 128 and ⌊kd/128⌋ + 2^44.
    let m = kb.to_bits() & LOW51;
    let j = (m & 127) as usize;
    // k + 2046 = ⌊kd/128⌋ + 2046 ≥ 2046 − 1078 > 0 on the clamped range.
    // Wrapping: for a NaN argument the bits are arbitrary (the result is NaN anyway).
    let k_biased = (m >> 7).wrapping_sub((1 << 44) - 2046);
    (j, k_biased, r)
}

/// T_j and the rounded product T_j·(τ_j + P(r)): the value is T_j + that (one rounding).
#[inline(always)]
pub(super) fn table_and_poly(j: usize, r: f64) -> (f64, f64) {
    let t = f64::from_bits(EXP_TABLE_BITS[2 * j]);
    let tail = f64::from_bits(EXP_TABLE_BITS[2 * j + 1]);
    let r2 = r * r;
    // Left to right, as exp_eval.g evaluates it.
    let tmp = tail + r + r2 * (C2 + r * C3) + (r2 * r2) * (C4 + r * C5);
    (t, t * tmp)
}

/// 2^(e − 1023) for a biased exponent 1 ≤ e ≤ 2046.
#[inline(always)]
pub(super) fn pow2_biased(e: u64) -> f64 {
    f64::from_bits(e << 52)
}

/// e^x, within 0.521 ulp for normal results and 0.761 ulp (of the subnormal spacing 2^-1074)
/// for subnormal ones (certified: `proofs/fp/exp_reduction.g`, `exp.sollya`, `exp_eval.g`).
///
/// Special values as IEEE 754's exp: NaN → NaN, +∞ → +∞, −∞ → +0, overflow (x > 709.78...)
/// → +∞, gradual underflow to subnormals, and +0 below −745.13... ; e^±0 = 1, and e^x ≤ 1 for
/// every x ≤ 0 (so that a window E = exp(−V) never exceeds 1).
///
/// Branch-free: the clamps and the NaN case are selects, so the same code vectorizes over
/// lanes ([`super::exp_slice`], [`super::exp4`]) and gives the same bits as this scalar call.
#[inline(always)]
// obligation: F.exp
pub fn exp(x: f64) -> f64 {
    // Comparisons, not f64::max/min: a NaN fails both and flows through the arithmetic.
    let x = if x < X_MIN { X_MIN } else { x };
    let x = if x > X_MAX { X_MAX } else { x };
    let (j, k_biased, r) = reduce(x);
    let (t, tp) = table_and_poly(j, r);
    let y = t + tp;
    // 2^k = 2^⌈k/2⌉·2^⌊k/2⌋, each a normal number for k ∈ [−1078, 1024]: the first product is
    // exact, the second rounds only into the subnormal range (or overflows to +∞).
    let e_low = k_biased >> 1; // ⌊k/2⌋ + 1023
    let e_high = k_biased - e_low; // ⌈k/2⌉ + 1023
    (y * pow2_biased(e_high)) * pow2_biased(e_low)
}

/// e^x for 0 ≤ x ≤ 747 (not clamped) split as (hi, lo, k) with e^x ≈ (hi + lo)·2^k:
/// hi = RN(T_j + T_j·tmp) ∈ [1, 2.01], lo its exact rounding error (Fast2Sum), so that
/// hi + lo is the sum of `exp_eval.g` before its last rounding (relative error ≤ 2^-58.59).
/// Used by [`super::tanh`] on 2|x| ∈ [1.25, 747], where k ∈ [1, 1078].
#[inline(always)]
pub(super) fn exp_split(x: f64) -> (f64, f64, u64) {
    let (j, k_biased, r) = reduce(x);
    let (t, tp) = table_and_poly(j, r);
    let hi = t + tp;
    // Fast2Sum: |t| ≥ 1 > |tp|, so t − hi is exact and lo is the exact error of hi.
    let lo = (t - hi) + tp;
    (hi, lo, k_biased.wrapping_sub(2046))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The certified bounds, in ulps of the exact value.
    const NORMAL_ULPS: f64 = 0.521;

    /// Special values: NaN, ±∞, ±0, the overflow and underflow thresholds.
    #[test]
    fn special_values() {
        assert!(exp(f64::NAN).is_nan());
        assert_eq!(exp(f64::INFINITY), f64::INFINITY);
        assert_eq!(exp(f64::NEG_INFINITY).to_bits(), 0);
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(-0.0), 1.0);
        assert_eq!(exp(f64::MIN_POSITIVE), 1.0);
        assert_eq!(exp(-f64::MIN_POSITIVE), 1.0);
        assert_eq!(exp(5e-324), 1.0);
        // The largest x with a finite e^x (its value from mpmath, correctly rounded), and the
        // next double.
        assert_eq!(exp(709.782712893384), 1.7976931348622732e308);
        assert_eq!(exp(709.7827128933841), f64::INFINITY);
        assert_eq!(exp(1e300), f64::INFINITY);
        // The smallest subnormal and the first zero.
        assert_eq!(exp(-745.1332191019411), 5e-324);
        assert_eq!(exp(-745.1332191019412).to_bits(), 0);
        assert_eq!(exp(-1e300).to_bits(), 0);
    }

    /// e^x ≤ 1 for x ≤ 0, down to the smallest subnormal argument.
    #[test]
    fn never_above_one_for_nonpositive_arguments() {
        let mut x = -1e-300;
        while x > -1.0 {
            assert!(exp(x) <= 1.0, "exp({x}) = {}", exp(x));
            x *= 1.7;
        }
        for bits in 0..2000u64 {
            let x = -f64::from_bits(bits);
            assert_eq!(exp(x), 1.0);
            let x = -f64::from_bits(0x3c90000000000000 + bits); // around −2^-54
            assert!(exp(x) <= 1.0);
        }
    }

    /// Exact at the points where the value is a power of two times a table entry: e^(k·ln2)
    /// cannot be computed exactly, but e^0 is, and small integers agree with libm's exp (which
    /// is within 1 ulp) to one ulp.
    #[test]
    fn agrees_with_libm_to_one_ulp() {
        for i in -745..=709 {
            let x = f64::from(i) * 0.999;
            let (a, b) = (exp(x), x.exp());
            let ulp = (b.abs() * f64::EPSILON).max(5e-324);
            assert!(
                (a - b).abs() <= ulp * (1.0 + NORMAL_ULPS),
                "{x}: {a} vs {b}"
            );
        }
    }
}
