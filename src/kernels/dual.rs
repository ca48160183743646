//! The kernels on dual numbers, for the generic paths (`DualNum`) of the window and the
//! global controllers: the value is the f64 kernel's, bit for bit, and the derivative parts
//! come from the exact derivative formulas applied to it,
//!
//! ```text
//! f(x + h) = f(x) + f'(x)·h + f''(x)·h²/2 + f'''(x)·h³/6    (h = x − re(x), nilpotent)
//! exp:  f' = f'' = f''' = e^x
//! tanh: f' = s = sech² x,  f'' = −2·t·s,  f''' = s·(6t² − 2)    (t = tanh x)
//! ```
//!
//! which is exact in the truncated Taylor arithmetic of every dual number of order ≤ 3
//! (`Dual64`, `Dual2_64`, `HyperDual64`, `Dual3_64`, and their vector forms): the slopes are
//! the derivatives of the functions, to the rounding of the kernels' values (s comes from
//! [`tanh_sech2`], accurate where it is tiny, so no 1 − t² cancels). Numbers of higher order
//! fall back to num-dual's own `exp` and `tanh` (whose tanh overflows for |x| > 355).

use super::exp::exp;
use super::tanh::tanh_sech2;
use num_dual::DualNum;

/// The Taylor expansion of f at re(x), from its value and first three derivatives there.
#[inline]
fn taylor<D: DualNum<Primitive = f64> + Copy>(x: D, derivatives: [f64; 4]) -> D {
    const FACTORIAL: [f64; 4] = [1.0, 1.0, 2.0, 6.0];
    let h = x - D::from(x.re());
    let mut out = D::from(derivatives[0]);
    let mut power = D::from(1.0);
    for k in 1..=D::NDERIV {
        power *= h;
        out += power * (derivatives[k] / FACTORIAL[k]);
    }
    out
}

/// e^x on dual numbers: the value of [`super::exp`] (certified, 0.521 ulp) with exact
/// derivative parts.
#[inline]
pub fn exp_dual<D: DualNum<Primitive = f64> + Copy>(x: D) -> D {
    if D::NDERIV > 3 {
        return x.exp();
    }
    let e = exp(x.re());
    taylor(x, [e; 4])
}

/// tanh(x) on dual numbers: the value of [`super::tanh`] (certified, ≤ 0.985 ulp) with exact
/// derivative parts built from sech² = [`tanh_sech2`]'s slope.
#[inline]
pub fn tanh_dual<D: DualNum<Primitive = f64> + Copy>(x: D) -> D {
    if D::NDERIV > 3 {
        return x.tanh();
    }
    let (t, s) = tanh_sech2(x.re());
    taylor(x, [t, s, -2.0 * t * s, s * (6.0 * t * t - 2.0)])
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::{Dual2_64, Dual3_64, Dual64, HyperDual64};

    /// On f64 (order 0) the dual forms are the kernels themselves, bit for bit.
    #[test]
    fn plain_numbers_are_the_kernels() {
        for x in [-800.0f64, -3.5, -1e-9, 0.0, 0.3, 0.625, 2.0, 30.0, 700.0] {
            assert_eq!(exp_dual(x).to_bits(), exp(x).to_bits());
            assert_eq!(tanh_dual(x).to_bits(), super::super::tanh(x).to_bits());
        }
    }

    /// The derivative parts are the exact derivatives, to a few ulps, for orders 1, 2 (both
    /// kinds) and 3: against sech² = 1/cosh² from libm (no cancellation), and against
    /// num-dual's own exp and tanh where 1 − tanh² does not cancel (|x| ≤ 0.7); the real part is the
    /// kernel's.
    #[test]
    fn derivatives_are_exact_to_rounding() {
        let close = |a: f64, b: f64| (a - b).abs() <= 8.0 * f64::EPSILON * b.abs().max(1e-300);
        // f''' = s(6t² − 2) cancels near t² = 1/3: judged against the size of its terms.
        let close3 = |a: f64, b: f64, scale: f64| (a - b).abs() <= 8.0 * f64::EPSILON * scale;
        for x in [
            -20.0f64, -2.0, -0.6, -0.1, 1e-5, 0.3, 0.62, 0.63, 1.0, 5.0, 40.0,
        ] {
            let (t, s) = (x.tanh(), 1.0 / (x.cosh() * x.cosh()));
            let (f2, f3) = (-2.0 * t * s, s * (6.0 * t * t - 2.0));
            let scale3 = s * (6.0 * t * t + 2.0);
            let d = tanh_dual(Dual64::new(x, 1.0));
            assert!(close(d.eps, s), "{x}: {d} vs {s}");
            assert_eq!(d.re, super::super::tanh(x));
            let d = tanh_dual(Dual2_64::new(x, 1.0, 0.0));
            assert!(close(d.v1, s) && close(d.v2, f2), "{x}: {d}");
            let d = tanh_dual(HyperDual64::new(x, 1.0, 1.0, 0.0));
            assert!(close(d.eps1, s) && close(d.eps1eps2, f2), "{x}: {d}");
            let d = tanh_dual(Dual3_64::new(x, 1.0, 0.0, 0.0));
            assert!(close(d.v2, f2) && close3(d.v3, f3, scale3), "{x}: {d}");
            let e = exp(x);
            let d = exp_dual(Dual3_64::new(x, 1.0, 0.0, 0.0));
            // (e/6)·6 may differ from e by an ulp: the third part is e to rounding.
            assert!(
                d.re == e && d.v1 == e && d.v2 == e && close(d.v3, e),
                "{x}: {d}"
            );
            if x.abs() <= 0.7 {
                let r = Dual3_64::new(x, 1.0, 0.0, 0.0).tanh();
                let d = tanh_dual(Dual3_64::new(x, 1.0, 0.0, 0.0));
                assert!(
                    close(d.v1, r.v1) && close(d.v2, r.v2) && close3(d.v3, r.v3, scale3),
                    "{x}: {d} vs {r}"
                );
                let r = Dual64::new(x, 1.0).exp();
                assert!(close(exp_dual(Dual64::new(x, 1.0)).eps, r.eps));
            }
        }
    }

    /// Where num-dual's tanh overflows (sinh, cosh of 400), the slope is still the right tiny
    /// number: sech²(x) = 4e^{-2x}/(1 + e^{-2x})², here 4e^{-2x} to rounding.
    #[test]
    fn slope_is_finite_and_accurate_far_out() {
        for x in [30.0f64, 100.0, 354.0, 360.0] {
            let d = tanh_dual(Dual64::new(x, 1.0));
            let exact = 4.0 * (-2.0 * x).exp();
            assert_eq!(d.re, 1.0);
            let tol = 4.0 * f64::EPSILON * exact + 4.0 * 5e-324;
            assert!((d.eps - exact).abs() <= tol, "{x}: {} vs {exact}", d.eps);
        }
        assert_eq!(tanh_dual(Dual64::new(1e4, 1.0)).eps, 0.0);
    }
}
