//! The adaptive Gaussian window of AVA, one type for both subsystems.
//!
//! For an error x (ξ̃ downstream, s upstream) and the window state w (σ or ρ) with base width
//! w̄ (σ̄ or ρ̄), equations (3) and (5) (with ρ̄ squared: erratum E1, `proofs/errata.md`) define
//!
//! ```text
//! V(x, w) = x² / (2 (w̄² + w²)),    E(x, w) = exp(−V) ∈ (0, 1],
//! ```
//!
//! and (2b), (10b), (10d) adapt the state at the rate
//!
//! ```text
//! ẇ = (c₃ − c₂ E) w      with c₂ > c₃ > 0 (K2 > K3 or H2 > H3).
//! ```
//!
//! The window may open (ẇ·w > 0) only where E < c₃/c₂, i.e. V > ln(c₂/c₃): for a given error
//! this is |w| < w*(x) with w*(x)² = x²/(2 ln(c₂/c₃)) − w̄² (the [`AdaptiveWindow::ceiling`]).
//! Hence |w(t)| ≤ max(|w(0)|, sup w*(x(t))) (obligation `L1.sigma-ceiling`, `L3.rho-ceiling`).
//! w = 0 is an equilibrium: a window whose state starts at 0 never opens.
//!
//! At rest (x = 0, E = 1) the state contracts as e^{−(c₂ − c₃)t}: below the smallest f64 after
//! about 745/(c₂ − c₃) seconds (50 s with c₂ = 20, c₃ = 5), where a state held as a value
//! would round to a subnormal that no longer moves, or to 0, and never reopen. The state is
//! therefore held as its sign and ln|w| ([`WindowState`]; the controller keeps ln σ and ln ρ),
//! and the update over a period is an addition to the logarithm
//! ([`AdaptiveWindow::advance_ln`]), exact for frozen E for every state the flow can reach
//! (obligation `W.update`). What the mathematics itself does remains: after a rest of T the
//! window needs about (c₂ − c₃)T/c₃ of held error to reopen (`docs/guide.md`).

use crate::error::{ParamError, Parameter};
use num_dual::DualNum;

/// Which subsystem a window belongs to; it fixes the parameter names in errors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WindowRole {
    /// The σ window of the downstream subsystem (ξ̃, σ): σ̄, K2, K3.
    Downstream,
    /// The ρ window of the upstream subsystem (s, ρ): ρ̄, H2, H3.
    Upstream,
}

impl WindowRole {
    /// The parameters [width, contraction rate, expansion rate] of this role.
    pub fn parameters(self) -> [Parameter; 3] {
        match self {
            WindowRole::Downstream => [
                Parameter::DownstreamWidth,
                Parameter::DownstreamContraction,
                Parameter::DownstreamExpansion,
            ],
            WindowRole::Upstream => [
                Parameter::UpstreamWidth,
                Parameter::UpstreamContraction,
                Parameter::UpstreamExpansion,
            ],
        }
    }
}

/// The number of fields of an [`AdaptiveWindow`] ([`AdaptiveWindow::to_fields`]).
pub(crate) const WINDOW_FIELDS: usize = 6;

/// One joint's adaptive window: base width w̄ > 0, contraction rate c₂ > expansion rate c₃ > 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveWindow {
    width: f64,
    contraction: f64,
    expansion: f64,
    /// ln(c₂/c₃) > 0, the level of V above which the window may open.
    growth_threshold: f64,
    /// w̄·√(2 ln(c₂/c₃)): the |x| beyond which the ceiling w*(x) is positive.
    opening_error: f64,
    /// √(2 ln(c₂/c₃)), precomputed for the ceiling (the same bits as computing it there).
    ceiling_divisor: f64,
}

/// V, E and the partial derivatives of E at one point, as the closed-form ξ̈_r needs them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowValue {
    /// V(x, w), (3) or (5).
    pub energy: f64,
    /// E = exp(−V).
    pub value: f64,
    /// ∂E/∂x = −E·x/(w̄² + w²).
    pub d_error: f64,
    /// ∂E/∂w = E·x²·w/(w̄² + w²)².
    pub d_state: f64,
}

/// V = x²/(2s) from the spread s = w̄² + w² where s is a normal number: the common branch of
/// [`AdaptiveWindow::energy`], shared with the control step's lane passes
/// (`controller::lanes`), so that (3)/(5) is written once.
#[inline(always)]
pub(crate) fn energy_in_spread<D: DualNum<Primitive = f64> + Copy>(error: D, spread: D) -> D {
    error * error / (spread * 2.0)
}

/// The adaptation law (c₃ − c₂E)·w with explicit rates: the body of [`AdaptiveWindow::rate`].
#[inline(always)]
pub(crate) fn rate_with<D: DualNum<Primitive = f64> + Copy>(
    value: D,
    contraction: f64,
    expansion: f64,
    state: D,
) -> D {
    (-value * contraction + expansion) * state
}

/// (∂E/∂x, ∂E/∂w) from the spread s = w̄² + w² where s is a normal number and E > 0: the
/// common branch of [`AdaptiveWindow::partials`] (the quotients built from 2V, not from s²).
#[inline(always)]
pub(crate) fn partials_in_spread(
    error: f64,
    state: f64,
    energy: f64,
    value: f64,
    spread: f64,
) -> (f64, f64) {
    let inverse = spread.recip();
    (
        -value * error * inverse,
        value * (2.0 * energy) * (state * inverse),
    )
}

impl AdaptiveWindow {
    /// A window for `joint` of the subsystem `role`.
    ///
    /// # Errors
    /// [`ParamError`] naming the parameter (σ̄/K2/K3 or ρ̄/H2/H3 after `role`) and the joint if
    /// a value is not finite, `width > 0`, `expansion > 0` or `contraction > expansion` fails
    /// (obligations `T1.gains`, `T2.gains`).
    // obligation: T1.gains
    // obligation: T2.widths
    // obligation: E6.implicit-hypotheses
    pub fn new(
        role: WindowRole,
        joint: usize,
        width: f64,
        contraction: f64,
        expansion: f64,
    ) -> Result<Self, ParamError> {
        let w = Self::positive(role, joint, width, contraction, expansion)?;
        // The ratio, not the difference: ln(c₂/c₃) must be a positive number for the ceiling.
        if contraction <= expansion || w.growth_threshold <= 0.0 {
            let [_, pc, pe] = role.parameters();
            return Err(ParamError::NotGreater {
                larger: pc,
                smaller: pe,
                joint,
                larger_value: contraction,
                smaller_value: expansion,
            });
        }
        Ok(w)
    }

    /// A window whose rates are only checked to be finite and positive, not c₂ > c₃: the
    /// dynamics without the hypothesis of Theorems 1 and 2, for tests that show the hypothesis
    /// matters (obligations `T1.necessity`, `L3.necessity`). No controller type accepts it:
    /// [`crate::params::UnitingGains`] is made only by validation.
    ///
    /// With c₃ ≥ c₂ the growth threshold ln(c₂/c₃) is ≤ 0, the window may grow at every error and
    /// [`AdaptiveWindow::ceiling`] is `f64::MAX`.
    ///
    /// # Errors
    /// [`ParamError`] if a value is not finite or not > 0.
    // obligation: T1.necessity
    // obligation: L3.necessity
    pub fn with_unchecked_rates(
        role: WindowRole,
        joint: usize,
        width: f64,
        contraction: f64,
        expansion: f64,
    ) -> Result<Self, ParamError> {
        Self::positive(role, joint, width, contraction, expansion)
    }

    /// The window, with every value checked finite and > 0 (not yet c₂ > c₃).
    fn positive(
        role: WindowRole,
        joint: usize,
        width: f64,
        contraction: f64,
        expansion: f64,
    ) -> Result<Self, ParamError> {
        let values = role
            .parameters()
            .into_iter()
            .zip([width, contraction, expansion]);
        for (parameter, value) in values.clone() {
            if !value.is_finite() {
                return Err(ParamError::NotFinite {
                    parameter,
                    joint,
                    value,
                });
            }
        }
        for (parameter, value) in values {
            if value <= 0.0 {
                return Err(ParamError::NotPositive {
                    parameter,
                    joint,
                    value,
                });
            }
        }
        let growth_threshold = ln_kernel(contraction / expansion);
        Ok(Self {
            width,
            contraction,
            expansion,
            growth_threshold,
            opening_error: if growth_threshold > 0.0 {
                width * (2.0 * growth_threshold).sqrt()
            } else {
                0.0
            },
            // Unused without c₂ > c₃ (no ceiling); 0 there keeps the struct free of NaN.
            ceiling_divisor: if growth_threshold > 0.0 {
                (2.0 * growth_threshold).sqrt()
            } else {
                0.0
            },
        })
    }

    /// The window's six numbers in the order of [`AdaptiveWindow::from_fields`]: the control
    /// step's lanes hold them field by field, in flat arrays over the joints, so that a chunk
    /// of windows is six vector loads rather than a transpose of four structs.
    // obligation: W.update
    pub(crate) fn to_fields(self) -> [f64; WINDOW_FIELDS] {
        [
            self.width,
            self.contraction,
            self.expansion,
            self.growth_threshold,
            self.opening_error,
            self.ceiling_divisor,
        ]
    }

    /// The window whose [`AdaptiveWindow::to_fields`] these are: only for the fields of a
    /// window [`AdaptiveWindow::new`] built (they are not checked again here).
    // obligation: W.update
    #[inline(always)]
    pub(crate) fn from_fields(
        [
            width,
            contraction,
            expansion,
            growth_threshold,
            opening_error,
            ceiling_divisor,
        ]: [f64; WINDOW_FIELDS],
    ) -> Self {
        Self {
            width,
            contraction,
            expansion,
            growth_threshold,
            opening_error,
            ceiling_divisor,
        }
    }

    /// Base width w̄ (σ̄ or ρ̄).
    #[doc(alias = "sigma_bar")]
    #[doc(alias = "rho_bar")]
    pub fn width(&self) -> f64 {
        self.width
    }

    /// Contraction rate c₂ (K2 or H2).
    #[doc(alias = "K2")]
    #[doc(alias = "H2")]
    pub fn contraction_rate(&self) -> f64 {
        self.contraction
    }

    /// Expansion rate c₃ (K3 or H3).
    #[doc(alias = "K3")]
    #[doc(alias = "H3")]
    pub fn expansion_rate(&self) -> f64 {
        self.expansion
    }

    /// ln(c₂/c₃): the window state may grow only where V exceeds it.
    pub fn growth_threshold(&self) -> f64 {
        self.growth_threshold
    }

    /// V(x, w) = x² / (2(w̄² + w²)), equation (3) downstream and (5) upstream (with w̄ squared).
    ///
    /// Generic so that dual numbers flow through (exact derivatives in verification). For
    /// |w| or w̄ beyond about 1e154 (or w̄ below 1e-154), where w̄² + w² is not a normal number,
    /// the quotient is formed on scaled numbers; V is +∞ only when the true value exceeds the
    /// largest f64.
    // obligation: W.window
    // obligation: E1.rho-bar-squared
    // obligation: F.window-energy
    pub fn energy<D: DualNum<Primitive = f64> + Copy>(&self, error: D, state: D) -> D {
        let spread = state * state + self.width * self.width;
        if spread.re().is_normal() {
            energy_in_spread(error, spread)
        } else {
            let scale = state.re().abs().max(self.width);
            let (x, w) = (error / scale, state / scale);
            let wbar = self.width / scale;
            x * x / ((w * w + wbar * wbar) * 2.0)
        }
    }

    /// E(x, w) = exp(−V(x, w)), the window; in (0, 1] (it underflows to 0 only for V > 745).
    // obligation: W.window
    ///
    /// The exponential is the certified kernel [`crate::kernels::exp_dual`]: on f64 the bits of
    /// [`crate::kernels::exp`] (within 0.521 ulp), on dual numbers with exact derivative parts.
    // obligation: F.exp
    pub fn value<D: DualNum<Primitive = f64> + Copy>(&self, error: D, state: D) -> D {
        crate::kernels::exp_dual(-self.energy(error, state))
    }

    /// The adaptation law (c₃ − c₂E)·w: (2b) for σ, (10d) for σ, (10b) for ρ.
    // obligation: L3.converging-input
    // obligation: W.rate
    // obligation: L3.asymptotic-gain
    #[inline(always)]
    pub fn rate<D: DualNum<Primitive = f64> + Copy>(&self, value: D, state: D) -> D {
        rate_with(value, self.contraction, self.expansion, state)
    }

    /// V, E and ∂E/∂x, ∂E/∂w at (x, w), for the closed form of ξ̈_r.
    ///
    /// Where E underflows to 0 the derivatives are returned as 0, their exact limit (E times a
    /// polynomial in x), so that no 0·∞ appears.
    // obligation: W.partials
    pub fn evaluate(&self, error: f64, state: f64) -> WindowValue {
        let energy = self.energy(error, state);
        self.partials(error, state, energy, exp_kernel(-energy))
    }

    /// [`AdaptiveWindow::evaluate`] from V = `energy` (computed by [`AdaptiveWindow::energy`]
    /// at (x, w)) and E = `value` = exp(−V) (by [`crate::kernels::exp`], one at a time or
    /// batched over the joints): the partials of E, bit for bit those of `evaluate`. The
    /// controller evaluates E for all joints in one pass and then calls this per joint.
    // obligation: W.partials
    pub fn partials(&self, error: f64, state: f64, energy: f64, value: f64) -> WindowValue {
        if value == 0.0 {
            return WindowValue {
                energy,
                value,
                d_error: 0.0,
                d_state: 0.0,
            };
        }
        // E > 0 means V < 746, so 2V = x²/(w̄² + w²) and x/(w̄² + w²) are finite here; the
        // quotients are built from 2V to avoid squaring w̄² + w² (which may overflow).
        let spread = self.width * self.width + state * state;
        let (d_error, d_state) = if spread.is_normal() {
            partials_in_spread(error, state, energy, value, spread)
        } else {
            let scale = state.abs().max(self.width);
            let s = (self.width / scale).powi(2) + (state / scale).powi(2);
            (
                -value * (error / scale) / s / scale,
                value * (2.0 * energy) * (state / scale) / s / scale,
            )
        };
        WindowValue {
            energy,
            value,
            d_error,
            d_state,
        }
    }

    /// w*(x): the largest |w| at which the state may still grow for the error x, i.e. the
    /// root of V(x, w) = ln(c₂/c₃): w*² = x²/(2 ln(c₂/c₃)) − w̄², or 0 if that is negative (then
    /// the window contracts for every w). Beyond it E > c₃/c₂ and |w| decreases.
    ///
    /// Finite for every finite x (it saturates at `f64::MAX`).
    // obligation: L1.sigma-ceiling
    // obligation: T1.sigma-bound
    // obligation: L3.rho-ceiling
    // obligation: T1.stability
    // obligation: L3.asymptotic-gain
    // obligation: L3.iss
    pub fn ceiling(&self, error: f64) -> f64 {
        if self.growth_threshold <= 0.0 {
            // Only for windows without the hypothesis c₂ > c₃: no ceiling.
            return f64::MAX;
        }
        let a = error.abs() / self.ceiling_divisor;
        if a <= self.width {
            return 0.0;
        }
        // √((a − w̄)(a + w̄)) without forming a², which may overflow.
        let c = (a - self.width).sqrt() * (a + self.width).sqrt();
        if c.is_finite() { c } else { f64::MAX }
    }

    /// ln w*(x), the logarithm of [`AdaptiveWindow::ceiling`], without forming w* (so without
    /// overflow): −∞ where w* = 0 (the window contracts for every state), [`LN_MAX_STATE`] for a
    /// window without the hypothesis c₂ > c₃ (no ceiling). One `ln`.
    // obligation: W.update
    pub fn ln_ceiling(&self, error: f64) -> f64 {
        if self.growth_threshold <= 0.0 {
            return LN_MAX_STATE;
        }
        let a = error.abs() / self.ceiling_divisor;
        if a <= self.width {
            return f64::NEG_INFINITY;
        }
        // ln √((a − w̄)(a + w̄)); the product may overflow (a ≳ 1e154) or be subnormal.
        let product = (a - self.width) * (a + self.width);
        let ln = if product.is_normal() {
            0.5 * ln_kernel(product)
        } else {
            0.5 * (ln_kernel(a - self.width) + ln_kernel(a + self.width))
        };
        ln.min(LN_MAX_STATE)
    }

    /// A bracket [low, high] of [`AdaptiveWindow::ln_ceiling`]'s value without a logarithm,
    /// from the binary exponent e and the significand m ∈ [1, 2) of w*² = 2^e·m: ln m lies
    /// between its chord (m − 1)·ln 2 and its tangent m − 1 (ln is concave), so ln w* ∈
    /// [(e + m − 1)·ln2/2, (e·ln 2 + m − 1)/2], at most (1 − ln 2)/2 = 0.1534 wide (against
    /// ln2/2 = 0.347 from the exponent alone), widened by 1e-9: far more than the rounding of
    /// these operations and of `ln_ceiling`'s `ln` (libm's, within an ulp of |ln| ≤ 710, i.e.
    /// 1.2e-13). The flag is false where `ln_ceiling` takes another branch
    /// (no ceiling, w* = 0, w*² not a normal number) and the bracket means nothing. Lets
    /// [`AdaptiveWindow::advance_ln`] skip the `ln` where its limit cannot bind: the same bits.
    /// Branch-free (comparisons, selects and integer operations SSE2 has), so that it
    /// vectorizes.
    #[inline(always)]
    fn ln_ceiling_bracket(&self, error: f64) -> (f64, f64, bool) {
        const HALF_LN_2: f64 = 0.5 * std::f64::consts::LN_2;
        const SLACK: f64 = 1e-9;
        // 2^52 as bits: ORed into an integer below 2^52, it gives the double 2^52 + integer.
        const TWO_52: u64 = 0x4330_0000_0000_0000;
        const SIGNIFICAND: u64 = (1 << 52) - 1;
        let a = error.abs() / self.ceiling_divisor;
        let product = (a - self.width) * (a + self.width);
        // The product is positive where a > w̄; normal there means within [MIN_POSITIVE, MAX].
        // `&`, not `&&`: no branches, so that the callers' loops vectorize.
        let valid = (self.growth_threshold > 0.0)
            & (a > self.width)
            & (f64::MIN_POSITIVE..=f64::MAX).contains(&product);
        let bits = product.to_bits();
        // e = biased exponent − 1023, converted exactly (the biased exponent is below 2^11).
        let biased = f64::from_bits(((bits >> 52) & 0x7ff) | TWO_52) - 4_503_599_627_370_496.0;
        let e = biased - 1023.0;
        // m − 1 ∈ [0, 1), exactly.
        let m_minus_1 = f64::from_bits((bits & SIGNIFICAND) | 1.0f64.to_bits()) - 1.0;
        (
            (e + m_minus_1) * HALF_LN_2 - SLACK,
            (e * HALF_LN_2 + 0.5 * m_minus_1) + SLACK,
            valid,
        )
    }

    /// Advances ln|w| over dt > 0 with the window value E (`value`, evaluated at the sample's
    /// (x, w)) frozen: the exact solution of ẇ = (c₃ − c₂E)w is w·exp((c₃ − c₂E)dt), so its
    /// logarithm advances by (c₃ − c₂E)·dt, an addition that neither underflows nor overflows.
    /// Then, with the error x frozen too:
    ///
    /// - where the window grows, ln|w| stops at ln w*(x): the true flow never crosses w*(x)
    ///   (ẇ changes sign there), so the limit removes only the overshoot of frozen E;
    /// - where it contracts from above a ceiling w*(x) > 0, ln|w| stops at ln w*(x), where the
    ///   flow of frozen x settles (from above, E falls to c₃/c₂ as |w| falls to w*);
    /// - where it contracts with w*(x) = 0, ln|w| decreases without bound, and stays finite:
    ///   a nonzero state never becomes 0 (it is at least `f64::MIN`).
    ///
    /// ln|w| = −∞ (w = 0) is an equilibrium (obligation `W.zero-equilibrium`). ln|w| never moves
    /// against the rate and never past ln w*(x) (obligation `W.update`). The flow of |w| does
    /// not depend on the sign of w, so the sign is the caller's to keep ([`WindowState`]).
    /// Transcendental calls: one `ln` (of the ceiling) where the window grows or contracts
    /// near a ceiling, none otherwise (where ln|w| is outside a bracket of ln w*(x), at most
    /// 0.154 wide, the limit cannot bind and the `ln` is skipped, with the same result). The
    /// cases without the `ln` are [`AdaptiveWindow::advance_ln_without_ceiling`], branch-free,
    /// which the control step runs over all joints at once.
    // obligation: W.zero-equilibrium
    // obligation: W.update
    pub fn advance_ln(&self, error: f64, ln_magnitude: f64, value: f64, dt: f64) -> f64 {
        match self.advance_ln_without_ceiling(error, ln_magnitude, value, dt) {
            (next, true) => next,
            // Near the ceiling (or without the bracket): the limit may bind.
            (_, false) => self.advance_ln_to_ceiling(error, ln_magnitude, value, dt),
        }
    }

    /// [`AdaptiveWindow::advance_ln`]'s branch through the ceiling's `ln`, the one it takes
    /// where [`AdaptiveWindow::advance_ln_without_ceiling`] does not decide: the free update
    /// limited by ln w*(x) (from below where the window grows, from above where it contracts).
    /// Where that function does decide, this gives the same bits too, at the cost of the `ln`.
    // obligation: W.update
    pub(crate) fn advance_ln_to_ceiling(
        &self,
        error: f64,
        ln_magnitude: f64,
        value: f64,
        dt: f64,
    ) -> f64 {
        let exponent = self.rate(value, 1.0) * dt;
        let free = ln_magnitude + exponent;
        if ln_magnitude == f64::NEG_INFINITY {
            return ln_magnitude;
        }
        if exponent > 0.0 {
            // Rounding in the ceiling must not turn a growing window into a shrinking one.
            free.min(self.ln_ceiling(error)).max(ln_magnitude)
        } else if exponent < 0.0 {
            // Nor rounding in the floor a shrinking window into a growing one; at or below
            // the opening error there is no floor (w* = 0).
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            let floor = if !(error.abs() > self.opening_error) {
                f64::NEG_INFINITY
            } else {
                self.ln_ceiling(error)
            };
            free.max(floor).min(ln_magnitude).max(f64::MIN)
        } else {
            ln_magnitude
        }
    }

    /// The cases of [`AdaptiveWindow::advance_ln`] that need no logarithm, branch-free: (its
    /// result, true) where w = 0, where the rate is 0, where the window contracts with w*(x) = 0
    /// or from far above w*(x), and where it grows far below w*(x): there the limit cannot
    /// bind. "Far" is outside a bracket of ln w*(x) read from the exponent and significand of
    /// w*² without a logarithm, at most (1 − ln 2)/2 + 2·10⁻⁹ wide. (anything, false)
    /// otherwise, where `advance_ln` takes the ceiling's `ln`. The control step runs it over all
    /// joints in one pass that vectorizes, and the ceiling's branch only where it is false: the
    /// same bits as `advance_ln` on every joint (`tests/controller_batched.rs`).
    // obligation: W.update
    #[inline(always)]
    pub fn advance_ln_without_ceiling(
        &self,
        error: f64,
        ln_magnitude: f64,
        value: f64,
        dt: f64,
    ) -> (f64, bool) {
        let exponent = self.rate(value, 1.0) * dt;
        let free = ln_magnitude + exponent;
        let (low, high, bracketed) = self.ln_ceiling_bracket(error);
        // Growing: far below the ceiling the limit cannot bind.
        // (`&` and `|` rather than `&&` and `||` throughout: no branches.)
        let grows_freely = (free <= LN_MAX_STATE) & bracketed & (free < low);
        let grown = free.max(ln_magnitude);
        // Contracting: without a ceiling below the opening error, or far above it.
        // (Not `<=`: a NaN error, which the public `advance_ln` may be given, is floorless.)
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        let floorless = !(error.abs() > self.opening_error) | (bracketed & (free > high));
        let shrunk = free.max(f64::NEG_INFINITY).min(ln_magnitude).max(f64::MIN);
        let grows = exponent > 0.0;
        let shrinks = exponent < 0.0;
        // w = 0 stays 0, and so does a state whose rate is 0 (or NaN).
        let held = (ln_magnitude == f64::NEG_INFINITY) | !(grows | shrinks);
        let next = if held {
            ln_magnitude
        } else if grows {
            grown
        } else {
            shrunk
        };
        let decided = held | (grows & grows_freely) | (shrinks & floorless);
        (next, decided)
    }

    /// [`AdaptiveWindow::advance_ln`] on a [`WindowState`], keeping its sign.
    pub fn advance_state(
        &self,
        error: f64,
        state: WindowState,
        value: f64,
        dt: f64,
    ) -> WindowState {
        WindowState {
            ln_magnitude: self.advance_ln(error, state.ln_magnitude, value, dt),
            negative: state.negative,
        }
    }

    /// Advances a state held as a value w over dt > 0 with E evaluated at (x, w) and frozen:
    /// [`AdaptiveWindow::advance_state`] from ln|w|, reported as the value exp(ln|w|)·sign(w),
    /// which is 0 where that underflows (a state held as a value dies there: the controller
    /// holds ln|w| instead, [`WindowState`]).
    pub fn advance(&self, error: f64, state: f64, dt: f64) -> f64 {
        let value = self.value(error, state);
        let held = WindowState::from_value(state).unwrap_or(WindowState::ZERO);
        self.advance_state(error, held, value, dt).value()
    }
}

/// ln(f64::MAX): the largest ln|w| whose value is a finite number.
pub const LN_MAX_STATE: f64 = 709.782_712_893_384;

/// The exponential of the window's f64 path (E = exp(−V), a state's value from its logarithm):
/// every f64 `exp` of this module is the certified kernel [`crate::kernels::exp`] (0.521 ulp;
/// the controller's batched passes, [`crate::kernels::exp_in_place`], give the same bits).
#[inline(always)]
fn exp_kernel(x: f64) -> f64 {
    crate::kernels::exp(x)
}

/// The logarithm of the window's f64 path (a state's ln|w|, the ceiling's ln w*).
#[inline]
fn ln_kernel(x: f64) -> f64 {
    x.ln()
}

/// A window state w held as its sign and ln|w|, so that no update underflows: a state that
/// contracts at rest for minutes is e^{−(c₂ − c₃)t}, far below the smallest f64, and still
/// grows back at the exact rate when an error is held (obligation `W.update`).
///
/// ln|w| ∈ [−∞, [`LN_MAX_STATE`]]; −∞ is w = 0, the equilibrium that never opens.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowState {
    ln_magnitude: f64,
    negative: bool,
}

impl WindowState {
    /// w = 0.
    pub const ZERO: Self = Self {
        ln_magnitude: f64::NEG_INFINITY,
        negative: false,
    };

    /// The state of the finite value `w` (ln|w|, −∞ for 0); `None` if `w` is not finite.
    pub fn from_value(w: f64) -> Option<Self> {
        w.is_finite().then(|| Self {
            ln_magnitude: state_ln(w.abs()),
            negative: w.is_sign_negative() && w != 0.0,
        })
    }

    /// The state with ln|w| = `ln_magnitude` and the given sign; `None` if `ln_magnitude` is
    /// NaN or above [`LN_MAX_STATE`] (its value would not be finite).
    pub fn from_ln(ln_magnitude: f64, negative: bool) -> Option<Self> {
        (ln_magnitude <= LN_MAX_STATE).then_some(Self {
            ln_magnitude,
            negative: negative && ln_magnitude > f64::NEG_INFINITY,
        })
    }

    /// ln|w|, always representable (−∞ for w = 0).
    pub fn ln_magnitude(self) -> f64 {
        self.ln_magnitude
    }

    /// Whether w < 0.
    pub fn is_negative(self) -> bool {
        self.negative
    }

    /// Whether w = 0 exactly (not merely too small to be a nonzero f64).
    pub fn is_zero(self) -> bool {
        self.ln_magnitude == f64::NEG_INFINITY
    }

    /// The value w where it is representable: ±exp(ln|w|), a subnormal or 0 below about
    /// e^{−708}, finite always.
    pub fn value(self) -> f64 {
        let magnitude = state_value(self.ln_magnitude);
        if self.negative { -magnitude } else { magnitude }
    }
}

/// exp(ln|w|), the magnitude of a state held as its logarithm: 0 for −∞, subnormal or 0 where
/// it is below the normal range, finite up to [`LN_MAX_STATE`]. The certified
/// [`crate::kernels::exp`]; [`crate::kernels::exp_in_place`] over ln σ gives the same bits.
// obligation: F.exp
pub fn state_value(ln_magnitude: f64) -> f64 {
    exp_kernel(ln_magnitude)
}

/// ln(m) of a magnitude m ≥ 0 (−∞ for 0), the logarithm a state is held as.
pub fn state_ln(magnitude: f64) -> f64 {
    ln_kernel(magnitude)
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;

    fn window() -> AdaptiveWindow {
        AdaptiveWindow::new(WindowRole::Downstream, 0, 0.2, 20.0, 5.0).unwrap()
    }

    /// `W.update`: the fields the update reads round-trip, each in its place (the accessors read
    /// them back).
    #[test]
    fn fields_round_trip() {
        let w = AdaptiveWindow::new(WindowRole::Upstream, 2, 0.3, 12.0, 4.0).unwrap();
        let fields = w.to_fields();
        assert_eq!(AdaptiveWindow::from_fields(fields), w);
        assert_eq!(fields[0], w.width());
        assert_eq!(fields[1], w.contraction_rate());
        assert_eq!(fields[2], w.expansion_rate());
        assert_eq!(fields[3], w.growth_threshold());
    }

    /// `W.window`: V and E at known points, including where w̄² + w² overflows.
    #[test]
    fn energy_and_value() {
        let w = window();
        let v: f64 = w.energy(1.0, 0.3);
        assert!((v - 1.0 / (2.0 * (0.04 + 0.09))).abs() < 1e-15);
        assert_eq!(w.value(0.0, 0.0), 1.0f64);
        assert!(w.value(1e10, 0.0) >= 0.0f64);
        // Scaled branch: w̄² + w² overflows, V still exact.
        let big = 1e200;
        assert!((w.energy(big, big) - 0.5f64).abs() < 1e-15);
        assert_eq!(w.energy(0.0, big), 0.0f64);
    }

    /// `W.window`: in the scaled branch (w̄² + w² overflows or is subnormal) both w̄² and w²
    /// still count: V = x²/(2(w̄² + w²)) with w̄ = w = x gives 1/4 at both ends of the range.
    #[test]
    fn energy_scaled_branch_keeps_both_widths() {
        for scale in [1e200, 1e-160] {
            let w = AdaptiveWindow::new(WindowRole::Upstream, 0, scale, 2.0, 1.0).unwrap();
            let v: f64 = w.energy(scale, scale);
            assert!((v - 0.25).abs() < 1e-15, "V = {v} at scale {scale}");
            let v: f64 = w.energy(scale, 0.5 * scale);
            assert!((v - 0.4).abs() < 1e-15, "V = {v} at scale {scale}");
        }
    }

    /// `W.partials`: the partials of E equal the exact derivatives also where w̄² + w²
    /// overflows or is subnormal (the scaled branch of `evaluate`).
    #[test]
    fn partials_match_dual_numbers_at_extreme_scales() {
        for scale in [1e200, 1e-160] {
            let w = AdaptiveWindow::new(WindowRole::Upstream, 0, scale, 2.0, 1.0).unwrap();
            for &(x, s) in &[(1.0, 1.0), (2.0, 0.5), (-0.7, 3.0), (0.3, -0.2)] {
                let (x, s) = (x * scale, s * scale);
                let ev = w.evaluate(x, s);
                let dx = w.value(Dual64::new(x, 1.0), Dual64::new(s, 0.0)).eps;
                let ds = w.value(Dual64::new(x, 0.0), Dual64::new(s, 1.0)).eps;
                assert!(dx != 0.0 && ds != 0.0);
                assert!(
                    (ev.d_error - dx).abs() <= 1e-14 * dx.abs(),
                    "{ev:?} vs {dx}"
                );
                assert!(
                    (ev.d_state - ds).abs() <= 1e-14 * ds.abs(),
                    "{ev:?} vs {ds}"
                );
            }
        }
    }

    /// `L1.sigma-ceiling`: the growth threshold is ln(c₂/c₃), the level of V at which the rate
    /// (c₃ − c₂E)·w changes sign: the window grows just above it and contracts just below.
    #[test]
    fn growth_threshold_is_where_the_rate_changes_sign() {
        let w = window();
        assert!((w.growth_threshold() - 4.0f64.ln()).abs() < 1e-15);
        let state = 0.5;
        // x with V(x, state) = threshold·(1 ± 1e-3).
        let at = |factor: f64| (2.0 * (0.04 + 0.25) * w.growth_threshold() * factor).sqrt();
        for (factor, grows) in [(1.001, true), (0.999, false)] {
            let x = at(factor);
            let rate: f64 = w.rate(w.value(x, state), state);
            assert_eq!(w.energy(x, state) > w.growth_threshold(), grows);
            assert_eq!(rate > 0.0, grows, "rate {rate} at V/threshold = {factor}");
        }
    }

    /// `W.partials`: the closed-form partials of E equal the exact derivatives.
    #[test]
    fn partials_match_dual_numbers() {
        let w = window();
        for &(x, s) in &[(0.3, 0.1), (-1.0, 0.0), (0.05, 2.0), (2.0, 0.5)] {
            let ev = w.evaluate(x, s);
            let dx = w.value(Dual64::new(x, 1.0), Dual64::new(s, 0.0)).eps;
            let ds = w.value(Dual64::new(x, 0.0), Dual64::new(s, 1.0)).eps;
            assert!((ev.d_error - dx).abs() <= 1e-15 * dx.abs().max(1.0));
            assert!((ev.d_state - ds).abs() <= 1e-15 * ds.abs().max(1.0));
        }
    }

    /// `L1.sigma-ceiling`: E at the ceiling is exactly c₃/c₂.
    #[test]
    fn ceiling_is_the_growth_boundary() {
        let w = window();
        let x = 3.0;
        let c = w.ceiling(x);
        assert!(c > 0.0);
        let e = w.value(x, c);
        assert!((e - 5.0 / 20.0).abs() < 1e-14, "E at the ceiling is c3/c2");
        assert_eq!(w.ceiling(0.1), 0.0);
        assert!(w.ceiling(f64::MAX).is_finite());
    }

    /// The relative accuracy W.update promises for a value: ln|w| is advanced by one rounded
    /// sum, so exp of it carries the rounding of |ln|w|| and |(c₃ − c₂E)dt| (proofs/controller.md).
    fn update_tolerance(ln_magnitude: f64, exponent: f64) -> f64 {
        4.0 * f64::EPSILON * (1.0 + ln_magnitude.abs() + exponent.abs())
    }

    /// `W.update` and `W.zero-equilibrium`: contracting, the update is w·exp((c₃ − c₂E)dt) to
    /// the rounding of the logarithm; growing, it stops at the ceiling even for an enormous
    /// step; the sign is kept and 0 stays 0.
    #[test]
    fn advance_is_exact_for_frozen_window_and_bounded() {
        let w = window();
        let (x, s, dt) = (0.01, 0.5, 1e-3);
        let e = w.value(x, s);
        let expected = s * ((5.0 - 20.0 * e) * dt).exp();
        let tol = update_tolerance(s.ln(), (5.0 - 20.0 * e) * dt) * expected;
        assert!((w.advance(x, s, dt) - expected).abs() <= tol);
        assert!(w.advance(x, s, dt) < s);
        let (x, s) = (5.0, 0.01);
        let c = w.ceiling(x);
        let top = w.advance(x, s, 1e300);
        assert!(
            (top - c).abs() <= update_tolerance(c.ln(), 0.0) * c,
            "{top} vs {c}"
        );
        assert!(w.advance(x, s, 1e-3) > s);
        assert_eq!(w.advance(x, 0.0, 1.0), 0.0);
        assert_eq!(w.advance(x, -0.01, 1e300), -top);
        // ln w* is the logarithm of the ceiling, also where w* overflows a product.
        for x in [0.1, 1.0, 3.0, 1e10, 1e200, f64::MAX] {
            let (c, l) = (w.ceiling(x), w.ln_ceiling(x));
            if c == 0.0 {
                assert_eq!(l, f64::NEG_INFINITY, "x = {x}");
            } else {
                assert!(
                    (l - c.ln()).abs() <= 4.0 * f64::EPSILON * l.abs().max(1.0),
                    "x = {x}"
                );
            }
        }
    }

    /// `W.update`: contracting from above a positive ceiling, the state stops at w*(x), where
    /// the flow of frozen x settles, however large the step: before, a step of dt = 100 took
    /// the state from above w* to exactly 0, an absorbing state.
    #[test]
    fn contraction_from_above_stops_at_the_ceiling() {
        let w = window();
        let (x, s) = (5.0, 10.0);
        let c = w.ceiling(x);
        assert!(c > 2.9 && c < s);
        let rate: f64 = w.rate(w.value(x, s), 1.0);
        assert!(rate < 0.0);
        for dt in [100.0, 1e6, 1e300] {
            let new = w.advance(x, s, dt);
            assert!(
                (new - c).abs() <= update_tolerance(c.ln(), 0.0) * c,
                "dt {dt}: {new}"
            );
        }
        // A short step does not reach the ceiling: exact.
        let dt = 1e-3;
        let exact = s * (rate * dt).exp();
        assert!((w.advance(x, s, dt) - exact).abs() <= update_tolerance(s.ln(), rate * dt) * exact);
        // At rest (w* = 0) it contracts without bound, and a nonzero state stays nonzero in
        // the log domain however long the step.
        let l = w.advance_ln(0.0, s.ln(), 1.0, 1e300);
        assert!(l.is_finite() && l < -1e300, "{l}");
        assert_eq!(w.advance_ln(0.0, f64::MIN, 1.0, 1e300), f64::MIN);
        assert_eq!(
            w.advance_ln(0.0, f64::NEG_INFINITY, 1.0, 1.0),
            f64::NEG_INFINITY
        );
    }

    /// `W.update`: the floor at w*(x) binds for every error whose ceiling is positive, from the
    /// opening error w̄√(2 ln(c₂/c₃)) on (where w* leaves 0), not only for large errors; below
    /// it, contraction is unbounded. (The update compares |x| with the opening error before
    /// it takes the ceiling's `ln`: a larger one would skip the floor where it binds.) On
    /// c₂/c₃ = 4 and 1.2, on either side of 2 ln(c₂/c₃) = 1.
    #[test]
    fn the_floor_binds_from_the_opening_error_on() {
        for (c2, c3) in [(20.0f64, 5.0f64), (6.0, 5.0)] {
            let w = AdaptiveWindow::new(WindowRole::Downstream, 0, 0.2, c2, c3).unwrap();
            let opening = 0.2 * (2.0 * (c2 / c3).ln()).sqrt();
            let l0 = 10.0f64.ln();
            for x in [
                opening * (1.0 + 1e-6),
                1.05 * opening,
                1.5 * opening,
                5.0 * opening,
            ] {
                let c = w.ceiling(x);
                assert!(c > 0.0 && c < 10.0, "{c2}/{c3}, x {x}: w* = {c}");
                let l = w.advance_ln(x, l0, w.value(x, 10.0), 100.0);
                assert!(
                    (l - c.ln()).abs() <= update_tolerance(c.ln(), 0.0),
                    "{c2}/{c3}, x {x}: ln|w| = {l}, ln w* = {}",
                    c.ln()
                );
            }
            let x = opening * (1.0 - 1e-6);
            assert_eq!(w.ceiling(x), 0.0);
            let rate: f64 = w.rate(w.value(x, 10.0), 1.0);
            assert_eq!(
                w.advance_ln(x, l0, w.value(x, 10.0), 100.0),
                l0 + rate * 100.0
            );
        }
    }

    /// The parameters read back as given (K2 = 20, K3 = 5, σ̄ = 0.2), and the growth threshold
    /// is ln(c₂/c₃).
    #[test]
    fn the_parameters_read_back() {
        let w = window();
        assert_eq!(
            (w.width(), w.contraction_rate(), w.expansion_rate()),
            (0.2, 20.0, 5.0)
        );
        assert!((w.growth_threshold() - 4.0f64.ln()).abs() <= f64::EPSILON);
    }

    /// ln|w| advanced at E frozen (Euler in the logarithm) for the time `t` with error `x`.
    fn run(w: &AdaptiveWindow, x: f64, mut l: f64, t: f64, dt: f64) -> f64 {
        let steps = (t / dt).round() as usize;
        for _ in 0..steps {
            let e = w.value(x, state_value(l));
            l = w.advance_ln(x, l, e, dt);
        }
        l
    }

    /// The exact time the flow ℓ̇ = c₃ − c₂E(x, e^ℓ) of frozen x needs from ℓ₀ to ℓ₁ < ln w*(x):
    /// ∫ dℓ/(c₃ − c₂E): in closed form where e^{2ℓ} is below the rounding of w̄² (E is the
    /// constant E(x, 0) there), by composite Simpson above.
    fn flow_time(w: &AdaptiveWindow, x: f64, l0: f64, l1: f64) -> f64 {
        let f = |l: f64| w.rate(w.value(x, l.exp()), 1.0);
        let split = (w.width().ln() - 20.0).clamp(l0, l1);
        let constant = (split - l0) / f(l0);
        let panels = 200_000;
        let h = (l1 - split) / panels as f64;
        let mut sum = 1.0 / f(split) + 1.0 / f(l1);
        for k in 1..panels {
            let weight = if k % 2 == 1 { 4.0 } else { 2.0 };
            sum += weight / f(split + k as f64 * h);
        }
        constant + sum * h / 3.0
    }

    /// `W.update`, `W.zero-equilibrium`: the issue's case. σ̄ = 0.2, K2 = 20, K3 = 5,
    /// dt = 1 ms: 200 s at ξ̃ = 0, then ξ̃ = 5 held. At rest ln σ falls by exactly
    /// (K2 − K3)·t (to 3000 below ln σ̄, where σ as a value is 0); held at ξ̃ = 5 it grows back
    /// on the exact frozen-error flow, whose time from one level to another is
    /// T(ℓ₁) − T(ℓ₀) = ∫ dℓ/(K3 − K2E). The update is Euler in ℓ with the rate at the left end,
    /// and the rate falls with ℓ, so each step covers between dt and dt·f(ℓ_k)/f(ℓ_{k+1}) of
    /// exact time: after k steps the exact time covered is in
    /// [k dt, k dt + dt(1 + ln(f(ℓ₀)/f(ℓ_k)))]. The state then reaches the ceiling and stays.
    /// With σ held as a value it stalled at 1.63e-322 and never reopened.
    #[test]
    fn long_rest_then_held_error_follows_the_exact_flow() {
        let w = window();
        let dt = 1e-3;
        let rest = run(&w, 0.0, 0.2f64.ln(), 200.0, dt);
        let closed_form = 0.2f64.ln() - 15.0 * 200.0;
        assert!(
            (rest - closed_form).abs() <= 200_000.0 * f64::EPSILON * 3002.0,
            "{rest} vs {closed_form}"
        );
        assert_eq!(state_value(rest), 0.0);
        let x = 5.0;
        let target = (0.5 * w.ceiling(x)).ln();
        let f = |l: f64| w.rate(w.value(x, l.exp()), 1.0);
        // Step until the target is passed, counting steps.
        let (mut l, mut k) = (rest, 0usize);
        while l < target {
            l = w.advance_ln(x, l, w.value(x, state_value(l)), dt);
            k += 1;
        }
        let exact = flow_time(&w, x, rest, l);
        let covered = k as f64 * dt;
        // Σ (r_k − 1) ≤ r_max Σ ln r_k with r_k = f(ℓ_k)/f(ℓ_{k+1}) ≤ 1.1 here.
        let lead = dt * (1.0 + 1.1 * (f(rest) / f(l)).ln());
        assert!(
            exact >= covered - 1e-9 && exact <= covered + lead + 1e-9,
            "exact {exact} s, {k} steps of {dt} s, lead up to {lead} s"
        );
        // About (K2 − K3)/K3 · 200 s = 600 s: what the mathematics does after a long rest.
        assert!((exact - 600.0).abs() < 2.0, "{exact}");
        // Then the ceiling, and it stays there.
        let top = run(&w, x, l, 100.0, dt);
        let c = w.ln_ceiling(x);
        assert!((top - c).abs() <= 1e-9, "{top} vs {c}");
    }

    /// `W.update`: tiny and huge steps, and states in and below the subnormal range, which a
    /// state held as a value cannot hold: the logarithm moves by exactly (c₃ − c₂E)dt.
    #[test]
    fn extreme_steps_and_subnormal_states() {
        let w = window();
        // E = 0 at x = 1e20: the rate is c₃ = 5 exactly.
        let x = 1e20;
        for l0 in [(5e-324f64).ln(), (1e-310f64).ln(), -1e4, -1e15] {
            for dt in [1e-300, 1e-9, 1e-3, 1.0, 144.0] {
                let l1 = w.advance_ln(x, l0, 0.0, dt);
                let exact = l0 + 5.0 * dt;
                assert!(
                    (l1 - exact).abs() <= f64::EPSILON * exact.abs().max(1.0),
                    "{l0} + 5 * {dt}: {l1}"
                );
            }
        }
        // A subnormal value is held exactly enough to grow back: 5e-324 · e^{720}.
        let s = 5e-324;
        let grown = w.advance(x, s, 144.0);
        let expected = (s.ln() + 720.0).exp();
        assert!(
            (grown - expected).abs() <= 1e-12 * expected,
            "{grown} vs {expected}"
        );
        // A huge step from a tiny state grows to the ceiling, never past it.
        let l = w.advance_ln(x, -1e15, 0.0, 1e300);
        assert_eq!(l, w.ln_ceiling(x));
    }

    /// `W.update`: a growth factor beyond f64 (rate·dt ≥ 700) from a tiny state is still
    /// exactly w·exp(rate·dt) while that is below the ceiling (an addition to the logarithm).
    #[test]
    fn advance_is_exact_when_the_growth_factor_overflows() {
        let w = window();
        let (x, s, dt) = (1e20, 1e-300, 144.0);
        // E = 0 at this error, so the rate is c₃ = 5 and rate·dt = 720.
        assert_eq!(w.value(x, s), 0.0);
        let expected = (720.0 + s.ln()).exp();
        assert!(expected < w.ceiling(x));
        let new = w.advance(x, s, dt);
        assert!(
            (new - expected).abs() <= update_tolerance(s.ln(), 720.0) * expected,
            "{new} vs {expected}"
        );
        assert_eq!(w.advance(x, -s, dt), -new);
    }

    /// `W.update`: a state is its sign and ln|w|: 0 is −∞, tiny values keep their logarithm,
    /// and the value is reported where representable.
    #[test]
    fn window_state_holds_sign_and_logarithm() {
        let zero = WindowState::from_value(0.0).unwrap();
        assert!(zero.is_zero() && !zero.is_negative() && zero.value() == 0.0);
        assert_eq!(zero, WindowState::ZERO);
        assert_eq!(WindowState::from_value(-0.0), Some(WindowState::ZERO));
        let s = WindowState::from_value(-0.25).unwrap();
        assert!(s.is_negative() && !s.is_zero());
        assert!((s.ln_magnitude() - 0.25f64.ln()).abs() < 1e-16);
        assert_eq!(s.value(), -0.25);
        assert!(WindowState::from_value(f64::NAN).is_none());
        assert!(WindowState::from_value(f64::INFINITY).is_none());
        let tiny = WindowState::from_ln(-3000.0, false).unwrap();
        assert_eq!(tiny.value(), 0.0);
        // A negative state given by its logarithm keeps its sign, even where its value is 0.
        for l in [-3000.0, -3.0, 0.0, LN_MAX_STATE] {
            let s = WindowState::from_ln(l, true).unwrap();
            assert!(s.is_negative() && s.ln_magnitude() == l, "ln|w| = {l}");
        }
        let v = WindowState::from_ln(-3.0, true).unwrap().value();
        assert!((v + (-3.0f64).exp()).abs() <= f64::EPSILON * 0.05, "{v}");
        assert_eq!(tiny.ln_magnitude(), -3000.0);
        assert!(WindowState::from_ln(f64::NAN, false).is_none());
        assert!(WindowState::from_ln(LN_MAX_STATE * 1.0001, false).is_none());
        assert!(
            WindowState::from_ln(LN_MAX_STATE, false)
                .unwrap()
                .value()
                .is_finite()
        );
        assert!(
            !WindowState::from_ln(f64::NEG_INFINITY, true)
                .unwrap()
                .is_negative()
        );
        let w = window();
        let grown = w.advance_state(5.0, s, 0.0, 1e-3);
        assert!(grown.is_negative() && grown.value() < -0.25);
        assert!((LN_MAX_STATE - f64::MAX.ln()).abs() == 0.0);
    }

    /// `W.update`: ln w*(x) is the logarithm of w*(x) also where the product (a − w̄)(a + w̄)
    /// is subnormal (a window of width 1e-160 and errors just past its opening error), and
    /// where it overflows; there `ln_ceiling` takes the two logarithms separately.
    #[test]
    fn ln_ceiling_is_the_log_of_the_ceiling_where_the_product_is_not_normal() {
        let w = AdaptiveWindow::new(WindowRole::Downstream, 0, 1e-160, 20.0, 5.0).unwrap();
        let opening = 1e-160 * (2.0 * 4.0f64.ln()).sqrt();
        let mut subnormal = 0;
        for x in [
            1.0001 * opening,
            1.5 * opening,
            3.0 * opening,
            1e200,
            f64::MAX,
        ] {
            let a = x / w.ceiling_divisor;
            if !((a - 1e-160) * (a + 1e-160)).is_normal() {
                subnormal += 1;
            }
            let (c, l) = (w.ceiling(x), w.ln_ceiling(x));
            assert!(c > 0.0 && c.is_normal(), "x = {x}: w* = {c}");
            assert!(
                (l - c.ln()).abs() <= 4.0 * f64::EPSILON * l.abs(),
                "x = {x}: {l} against ln {c} = {}",
                c.ln()
            );
        }
        assert!(subnormal >= 3, "{subnormal}");
    }

    /// `W.update`: skipping the ceiling's `ln` where the limit cannot bind changes no bit:
    /// `advance_ln` equals the update with the limit always computed, over errors inside and
    /// outside the window, states far below, near and above the ceiling, and both signs of the
    /// rate.
    #[test]
    fn skipping_the_ceiling_log_changes_no_bit() {
        let w = window();
        let full = |x: f64, l: f64, e: f64, dt: f64| {
            let exponent = w.rate(e, 1.0) * dt;
            let free = l + exponent;
            if exponent > 0.0 {
                free.min(w.ln_ceiling(x)).max(l)
            } else if exponent < 0.0 {
                let floor = if x.abs() > w.opening_error {
                    w.ln_ceiling(x)
                } else {
                    f64::NEG_INFINITY
                };
                free.max(floor).min(l).max(f64::MIN)
            } else {
                l
            }
        };
        // Errors where w*² is within a few ulps of 1 and of 2 (either side of a binade edge),
        // where the bracket's slack is all that keeps the skip exact.
        let mut xs = vec![
            0.0, 0.05, 0.3, 0.33, 0.34, 1.0, 3.0, -7.5, 1e3, 1e10, 1e160, 1e300,
        ];
        for square in [1.0f64, 2.0] {
            let mut x = w.ceiling_divisor * (square + 0.04).sqrt();
            x = f64::from_bits(x.to_bits() - 8);
            for _ in 0..17 {
                xs.push(x);
                x = f64::from_bits(x.to_bits() + 1);
            }
        }
        let mut checked = 0;
        for x in xs {
            let c = w.ln_ceiling(x);
            let mut ls = vec![-1e4, -700.0, -30.0, -3.0, 0.0, 2.0, 700.0, LN_MAX_STATE];
            if c.is_finite() {
                for d in [
                    -1.0, -0.4, -1e-3, -1e-9, -1e-10, -1e-12, 0.0, 1e-12, 1e-10, 1e-9, 1e-3, 0.4,
                    1.0,
                ] {
                    ls.push(c + d);
                }
            }
            for l in ls {
                // E = c₃/c₂ ± 1e-11 = 1/4 ± 1e-11: rates of ∓2e-10 that move ln|w| across
                // the ceiling by less than the bracket's slack.
                for e in [
                    0.0,
                    0.1,
                    0.24999999999,
                    0.25,
                    0.25000000001,
                    0.2500001,
                    0.9,
                    1.0,
                ] {
                    for dt in [1e-3, 0.1, 1.0] {
                        let (got, want) = (w.advance_ln(x, l, e, dt), full(x, l, e, dt));
                        assert_eq!(got.to_bits(), want.to_bits(), "x {x} l {l} E {e} dt {dt}");
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 20_000, "{checked}");
    }

    /// `W.update`: at the opening error itself w* = 0, so a contracting window has no floor
    /// there, also where |x|/√(2 ln(c₂/c₃)) rounds one ulp above w̄ and the ceiling's formula
    /// would give a spurious w* of about 1e-10 (a floor at ln w* ≈ −22 that a state contracting
    /// from below it would be clamped to). Such widths exist: the test finds them. Both for
    /// `advance_ln` and for its ceiling branch called alone.
    #[test]
    fn at_the_opening_error_there_is_no_floor() {
        let mut rounded_up = 0;
        for (c2, c3) in [(20.0f64, 5.0f64), (6.0, 5.0)] {
            for i in 1..400 {
                let w = AdaptiveWindow::new(WindowRole::Downstream, 0, i as f64 / 1000.0, c2, c3)
                    .unwrap();
                let x = w.opening_error;
                if x / w.ceiling_divisor <= w.width {
                    continue;
                }
                rounded_up += 1;
                let l = -25.0;
                for x in [x, -x] {
                    let free = l + w.rate(1.0, 1.0) * 1.0;
                    assert_eq!(w.advance_ln(x, l, 1.0, 1.0), free, "w̄ {} c₂ {c2}", w.width);
                    // The ceiling's branch alone too (the whole update, for every input).
                    let through = w.advance_ln_to_ceiling(x, l, 1.0, 1.0);
                    assert_eq!(through, free, "w̄ {} c₂ {c2}", w.width);
                }
            }
        }
        assert!(rounded_up > 10, "{rounded_up}");
    }

    /// `W.update`: the bracket from w*²'s exponent and significand encloses `ln_ceiling`'s
    /// value wherever it is flagged valid, and is flagged exactly where `ln_ceiling` takes its
    /// one-`ln` branch; it is also at most (1 − ln 2)/2 + 2·10⁻⁹ wide (what keeps the updates
    /// that need the `ln` few). Over errors from the opening error to 1e150, and around the
    /// binade edges of w*², on windows with c₂/c₃ = 4 and 1.2. The slack is needed: without it the
    /// ceiling's `ln` exceeds the bracket's top by 2e-15 at one of the edges (x ≈ 436498.39).
    #[test]
    fn the_ceiling_bracket_encloses_the_ceiling_log() {
        // (1 − ln 2)/2, the widest gap between the chord and the tangent of ln m / 2 on [1, 2],
        // and the slack on both sides.
        const WIDEST: f64 = 0.153_426_409_720_027_35 + 2e-9 + 1e-15;
        let mut enclosed = 0;
        for (c2, c3) in [(20.0f64, 5.0f64), (6.0, 5.0)] {
            let w = AdaptiveWindow::new(WindowRole::Upstream, 0, 0.2, c2, c3).unwrap();
            let mut x = w.opening_error * 0.5;
            while x < 1e150 {
                for x in [x, f64::from_bits(x.to_bits() + 1), -x] {
                    let (low, high, valid) = w.ln_ceiling_bracket(x);
                    let product = {
                        let a = x.abs() / w.ceiling_divisor;
                        (a - w.width) * (a + w.width)
                    };
                    let one_ln_branch =
                        x.abs() / w.ceiling_divisor > w.width && product.is_normal();
                    assert_eq!(valid, one_ln_branch, "x {x}");
                    if valid {
                        let c = w.ln_ceiling(x);
                        assert!(low <= c && c <= high, "x {x}: {low} ≤ {c} ≤ {high}");
                        assert!(high - low <= WIDEST, "x {x}: width {}", high - low);
                        enclosed += 1;
                    }
                }
                x *= 1.013;
            }
            // Around binade edges of w*², where ln m ≈ 0 and only the slack covers the
            // rounding of e·ln2/2 and of the `ln` (w*² = 2^e for e up to ±1000).
            for e in (-1000..=1000).step_by(37) {
                let edge = 2.0f64.powi(e);
                let x0 = w.ceiling_divisor * (edge + w.width * w.width).sqrt();
                for k in -16i64..=16 {
                    let x = f64::from_bits(x0.to_bits().wrapping_add_signed(k));
                    let (low, high, valid) = w.ln_ceiling_bracket(x);
                    if valid {
                        let c = w.ln_ceiling(x);
                        assert!(low <= c && c <= high, "x {x}: {low} ≤ {c} ≤ {high}");
                        enclosed += 1;
                    }
                }
            }
        }
        assert!(enclosed > 10_000, "{enclosed}");
    }

    /// `W.update`: the ceiling branch of the update is the update with its limit always
    /// computed, for every input (also where the branch-free cases would decide), and where
    /// those cases decide they give its bits: on states far below, near and above the ceiling,
    /// both decided and not.
    #[test]
    fn the_ceiling_branch_is_the_whole_update() {
        let w = window();
        let (mut decided, mut undecided) = (0, 0);
        for x in [0.0, 0.2, 0.4, 1.0, -3.0, 50.0, 1e100] {
            let c = w.ln_ceiling(x);
            let centre = if c.is_finite() { c } else { 0.0 };
            for d in [
                -30.0, -1.0, -0.2, -0.05, -1e-6, 0.0, 1e-6, 0.05, 0.2, 1.0, 30.0,
            ] {
                let l = centre + d;
                for e in [0.0, 0.1, 0.25, 0.5, 1.0] {
                    for dt in [1e-3, 0.5] {
                        let whole = w.advance_ln(x, l, e, dt);
                        let through = w.advance_ln_to_ceiling(x, l, e, dt);
                        assert_eq!(whole.to_bits(), through.to_bits(), "x {x} l {l} E {e}");
                        match w.advance_ln_without_ceiling(x, l, e, dt) {
                            (next, true) => {
                                assert_eq!(next.to_bits(), whole.to_bits(), "x {x} l {l} E {e}");
                                decided += 1;
                            }
                            (_, false) => undecided += 1,
                        }
                    }
                }
            }
        }
        assert!(decided > 300 && undecided > 300, "{decided} / {undecided}");
    }

    /// `T1.gains`, `T2.widths`: widths and rates must be finite and positive, c₂ > c₃.
    #[test]
    fn rejects_violated_hypotheses() {
        let e = AdaptiveWindow::new(WindowRole::Upstream, 2, 0.5, 1.0, 1.0).unwrap_err();
        assert!(matches!(
            e,
            ParamError::NotGreater {
                larger: Parameter::UpstreamContraction,
                joint: 2,
                ..
            }
        ));
        assert!(AdaptiveWindow::new(WindowRole::Upstream, 0, 0.0, 2.0, 1.0).is_err());
        assert!(AdaptiveWindow::new(WindowRole::Upstream, 0, 1.0, 2.0, 0.0).is_err());
        assert!(AdaptiveWindow::new(WindowRole::Upstream, 0, 1.0, f64::INFINITY, 1.0).is_err());
    }
}
