//! Rounding tolerances derived from certified error bounds, for the Lyapunov monitors.
//!
//! Notation (`proofs/fp/README.md`, section "Monitors"): u = 2^-53 the unit roundoff of
//! binary64 with rounding to nearest, η = 2^-1074 the smallest subnormal, and
//!
//! ```text
//! γ_k = k·u / (1 − k·u)      (Higham, Accuracy and Stability of Numerical Algorithms, §3.1)
//! ```
//!
//! which bounds |Π(1 + δ_i) − 1| over k roundings |δ_i| ≤ u. The upstream monitor (Lemma 4,
//! inequality (17)) computes, from the controller's s_i, v_i (the blend (9)), E_i = E_ρ,i,
//! H_i = H1_i and the global action g_i = v_g2(s_i), in this order,
//!
//! ```text
//! rate  = Σ s_i v_i                  (products, then left-to-right sums from 0)
//! bound = −Σ ((E_i H_i) s_i) s_i
//! margin = bound − rate
//! ```
//!
//! and the theory says that, in exact arithmetic on those same E_i and g_i, the margin is
//! M* = −Σ (1 − E_i) s_i g_i, which is ≥ 0 exactly when every computed g_i satisfies the
//! sector condition s_i g_i ≤ 0 (obligation `T2.sector-g2`). [`upstream_margin`] bounds
//! |margin − M*|, rounding of the sums and of the blend included:
//!
//! ```text
//! τ = γ_n·A + (γ_{n+2} + γ_3)·B + γ_3·G + γ_1·|margin| + η·W
//! A = Σ |s_i v_i|,  B = Σ E_i H_i s_i²,  G = Σ (1 − E_i) |s_i g_i|,
//! W = n + Σ (s_i² + |s_i| + 1 + |s_i| (H_i + 2))          (gradual underflow)
//! ```
//!
//! so that the monitor's verdict `margin ≥ −τ` is a statement about real numbers: if every
//! g_i satisfies the sector condition the monitor holds, and if it reports a violation then
//! Σ (1 − E_i) s_i g_i > 0 exactly: some joint's computed global action has the sign of s_i
//! where the window is not fully closed. τ is computed with every operation rounded upward
//! (round to nearest, then the next float up), so the f64 returned is ≥ the real τ.
//!
//! The pieces (each `proofs/fp/README.md` derives; the per-joint ones are Gappa-certified in
//! `monitor.g`):
//! - rate: each product s_i·v_i and each of the n − 1 additions rounds once: γ_n·A
//!   (+ n·η/2·(1 + γ_{n−1}) from products that underflow);
//! - bound: three products and n − 1 additions per term: γ_{n+2}·B (+ η/2·(1 + γ_{n+1})·
//!   Σ (s_i² + |s_i| + 1));
//! - margin: one subtraction, |δ|·|bound − rate| ≤ γ_1·|margin|;
//! - blend (9) v_i = −(E_i s_i) H_i + (1 − E_i) g_i, as `cascade::blend` evaluates it: its
//!   rounding is ≤ γ_3 (E_i H_i |s_i| + (1 − E_i)|g_i|) (+ η/2·(1 + γ_2)(H_i + 2)), which the
//!   margin sees multiplied by |s_i|: γ_3 (B + G).

/// u = 2^-53, the unit roundoff of binary64 with rounding to nearest.
pub const UNIT_ROUNDOFF: f64 = 1.0 / 9_007_199_254_740_992.0;

/// η = 2^-1074, the smallest positive subnormal: twice the largest absolute error of a
/// product that underflows.
pub const SMALLEST_SUBNORMAL: f64 = 5e-324;

/// The relative error of the window energy V = x²/(2(w̄² + w²)) on the plain branch of
/// `window::AdaptiveWindow::energy` (w̄² + w² normal): 4.0001·u (certified: `window.g`).
pub const ENERGY_PLAIN: f64 = 4.4409e-16;

/// The same on the scaled branch (w̄² + w² overflows or is subnormal): 6.5001·u (`window.g`).
pub const ENERGY_SCALED: f64 = 7.2165e-16;

/// The relative error of the blend (9) when the local and global actions have the same sign
/// (the sector condition): γ_3 = 3u/(1 − 3u) ≤ 3.3307e-16 (certified: `monitor.g`).
pub const BLEND_SECTOR: f64 = 3.3307e-16;

/// a + b rounded upward (to nearest, then one step up): ≥ the real sum for finite a, b ≥ 0.
#[inline]
fn add_up(a: f64, b: f64) -> f64 {
    (a + b).next_up()
}

/// a·b rounded upward: ≥ the real product for finite a, b ≥ 0.
#[inline]
fn mul_up(a: f64, b: f64) -> f64 {
    (a * b).next_up()
}

/// An f64 ≥ γ_k = k·u/(1 − k·u) (k·u < 1/2; `f64::INFINITY` beyond, where no bound holds).
pub fn gamma(k: usize) -> f64 {
    let ku = k as f64 * UNIT_ROUNDOFF; // exact: k < 2^53 and u a power of two
    if ku >= 0.5 {
        return f64::INFINITY;
    }
    // 1 − k·u rounded down, then the quotient rounded up.
    (ku / (1.0 - ku).next_down()).next_up()
}

/// The slack τ of the upstream inequality (17) for one sample: |margin − M*| ≤ τ where
/// `margin` is the monitor's bound − rate and M* = −Σ (1 − E_i) s_i g_i (module docs).
///
/// `s`, `feedback` (v), `e_rho` (E_ρ ∈ [0, 1]), `damping` (H1 > 0) and `global` (v_g2(s)) are
/// the controller's per-joint values, all finite (the monitor checks them at the door).
///
/// # Panics
/// If the slices differ in length.
// obligation: F.monitor-rounding
pub fn upstream_margin(
    s: &[f64],
    feedback: &[f64],
    e_rho: &[f64],
    damping: &[f64],
    global: &[f64],
    margin: f64,
) -> f64 {
    let n = s.len();
    assert!(
        feedback.len() == n && e_rho.len() == n && damping.len() == n && global.len() == n,
        "upstream_margin: lengths differ"
    );
    let (mut a, mut b, mut g, mut w) = (0.0, 0.0, 0.0, n as f64);
    for i in 0..n {
        let si = s[i].abs();
        a = add_up(a, mul_up(si, feedback[i].abs()));
        b = add_up(b, mul_up(mul_up(mul_up(e_rho[i], damping[i]), si), si));
        // 1 − E ∈ [0, 1] rounded up: (1 − E) itself if E ≥ 1/2 (Sterbenz), else one step up.
        let open = (1.0 - e_rho[i]).next_up();
        g = add_up(g, mul_up(mul_up(open, si), global[i].abs()));
        let wi = add_up(
            add_up(add_up(mul_up(si, si), si), 1.0),
            mul_up(si, add_up(damping[i], 2.0)),
        );
        w = add_up(w, wi.next_up());
    }
    let gamma_3 = gamma(3);
    let terms = [
        mul_up(gamma(n), a),
        mul_up(add_up(gamma(n + 2), gamma_3), b),
        mul_up(gamma_3, g),
        mul_up(gamma(1), margin.abs()),
        mul_up(SMALLEST_SUBNORMAL, w),
    ];
    terms.into_iter().fold(0.0, add_up)
}

/// A bound on the rounding of the blend (9) as `cascade::blend` evaluates it,
/// v = −(E·x)·k + (1 − E)·g: |v̂ − v| ≤ γ_3 (E·k·|x| + (1 − E)|g|) + η(k + 2), for E ∈ [0, 1],
/// k > 0 (certified per operation in `proofs/fp/monitor.g`). Rounded upward.
pub fn blend_error(window: f64, gain: f64, x: f64, global: f64) -> f64 {
    let local = mul_up(mul_up(window, gain), x.abs());
    let far = mul_up((1.0 - window).next_up(), global.abs());
    add_up(
        mul_up(gamma(3), add_up(local, far)),
        mul_up(SMALLEST_SUBNORMAL, add_up(gain, 2.0)),
    )
}

/// A bound on the relative error of the window value Ê = exp(−V̂) against the exact
/// E = exp(−V) when the energy V̂ carries a relative error ≤ `energy_rel` ([`ENERGY_PLAIN`]
/// or [`ENERGY_SCALED`], by the branch `window::AdaptiveWindow::energy` took) and `exp` is
/// within 0.521 ulp:
///
/// ```text
/// |Ê/E − 1| ≤ (1 + 0.521·2^-52)·exp(V·energy_rel) − 1
/// ```
///
/// for V·energy_rel ≤ 1/2 and E normal (V ≤ 708.39); rounded upward (the exponential by its
/// series bound e^y − 1 ≤ y + y² for 0 ≤ y ≤ 1/2).
pub fn window_value_relative_error(energy: f64, energy_rel: f64) -> f64 {
    let y = mul_up(energy.abs(), energy_rel);
    if y > 0.5 || energy.abs() > 708.39 {
        return f64::INFINITY;
    }
    let exp_rel = 0.521 * 2.0 * UNIT_ROUNDOFF; // 0.521 ulp ≤ 0.521·2^-52 relative (exact)
    // (1 + ε)(1 + y + y²) − 1 = ε + (1 + ε)(y + y²)
    let growth = add_up(y, mul_up(y, y));
    add_up(exp_rel, mul_up(add_up(1.0, exp_rel), growth))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_bounds_the_product_of_roundings() {
        let u = UNIT_ROUNDOFF;
        assert_eq!(u, 2f64.powi(-53));
        assert!(gamma(0) >= 0.0 && gamma(0) <= 5e-324);
        // γ_1 = u/(1 − u) > u, and γ_k ≥ (1 + u)^k − 1 (which is what it bounds).
        assert!(gamma(1) > u && gamma(1) <= u * (1.0 + 8.0 * u));
        for k in [1usize, 2, 3, 6, 9, 100, 1 << 20] {
            let kf = k as f64;
            assert!(gamma(k) >= kf * u, "{k}");
            assert!(
                gamma(k) <= kf * u * (1.0 + 2.0 * kf * u) * (1.0 + 4.0 * u),
                "{k}"
            );
        }
        assert_eq!(gamma(1 << 52), f64::INFINITY);
    }

    /// The tolerance grows with the sizes of the terms and of the margin, and is tiny against
    /// them: about 2n·u times the terms for a few joints.
    #[test]
    fn upstream_margin_scales_with_the_terms() {
        let s = [1.0, -2.0];
        let v = [-3.0, 0.5];
        let e = [0.5, 0.25];
        let h = [2.0, 4.0];
        let g = [-1.0, 0.3];
        let tau = upstream_margin(&s, &v, &e, &h, &g, -1.0);
        // A = 4, B = 5, G = 0.5·1 + 0.75·0.6 = 0.95, |margin| = 1.
        let u = UNIT_ROUNDOFF;
        let floor = 2.0 * u * 4.0 + 7.0 * u * 5.0 + 3.0 * u * 0.95 + u;
        assert!(tau >= floor, "{tau} vs {floor}");
        assert!(tau <= floor * (1.0 + 1e-10) + 1e-320, "{tau} vs {floor}");
        let big = upstream_margin(&s.map(|x| x * 1e3), &v.map(|x| x * 1e3), &e, &h, &g, -1.0);
        assert!(big > 1e5 * tau);
        assert!(upstream_margin(&[], &[], &[], &[], &[], 0.0) <= 1e-322);
    }

    #[test]
    fn window_error_grows_with_the_energy() {
        let u = UNIT_ROUNDOFF;
        let at0 = window_value_relative_error(0.0, ENERGY_PLAIN);
        assert!(at0 >= 0.521 * 2.0 * u && at0 < 1.1 * 2.0 * u);
        let at10 = window_value_relative_error(10.0, ENERGY_PLAIN);
        assert!(at10 > 40.0 * u && at10 < 43.0 * u, "{at10}");
        assert_eq!(
            window_value_relative_error(800.0, ENERGY_PLAIN),
            f64::INFINITY
        );
    }
}
