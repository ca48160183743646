//! Global controllers v_g1(ξ̃) (downstream, a velocity) and v_g2(s) (upstream, a torque), the
//! actions that the windows blend in far from the desired trajectory (Section IV-A).
//!
//! Theorem 2 needs only the sector condition x·v(x) ≤ 0 per joint (obligations `T2.sector-g1`,
//! `T2.sector-g2`). The built-ins satisfy it by construction: −b·tanh(k·x/b) and −k·x with
//! b, k > 0. For a controller of one's own, [`check_sector_condition`] and [`check_slope`] are
//! test helpers (call them from a property test), and the upstream Lyapunov monitor reports a
//! violation at run time as a negative margin.

use crate::kernels;
use crate::kernels::chunks::{by_chunk_width, chunks};
use crate::params::{ParamError, Parameter, PerJoint};
use num_dual::{Dual64, DualNum};
use serde::{Deserialize, Serialize};
use std::fmt;

/// A global controller: a scalar function per joint with its slope.
///
/// `value` is generic over the scalar so that dual numbers flow through it: the tests take
/// exact derivatives of the control law, and [`check_slope`] compares `slope` with the exact
/// derivative of `value`.
///
/// The methods index by `joint`; the built-ins panic if `joint ≥ dof`, like slice indexing
/// (the controller checks the degrees of freedom once, in [`crate::UnitingController::new`]).
pub trait GlobalController {
    /// v(x) at joint `joint`. Must satisfy x·v(x) ≤ 0 (the sector condition of Theorem 2).
    fn value<D: DualNum<Primitive = f64> + Copy>(&self, joint: usize, x: D) -> D;

    /// dv/dx at x, joint `joint`; used by the closed form of ξ̈_r.
    // obligation: G.slope
    fn slope(&self, joint: usize, x: f64) -> f64;

    /// (v(x), dv/dx); override when the two share work.
    fn value_and_slope(&self, joint: usize, x: f64) -> (f64, f64) {
        (self.value(joint, x), self.slope(joint, x))
    }

    /// `value[j] = v_j(x[j])` for every joint j at once (x, value of the same length, at most
    /// the degrees of freedom): the control step's batched pass. Must give, bit for bit, the
    /// per-joint `value(j, x[j])` (the default does exactly that call); override to evaluate
    /// all joints in one vectorizable pass ([`TanhSaturation`] does, with the batched kernel).
    ///
    /// # Panics
    /// [`TanhSaturation`]'s, if `x` is shorter than `value` or `value` is longer than its
    /// degrees of freedom (as its `value(j, ·)` does for a joint beyond them).
    fn values(&self, x: &[f64], value: &mut [f64]) {
        for (j, (v, &x)) in value.iter_mut().zip(x).enumerate() {
            *v = self.value(j, x);
        }
    }

    /// `(value[j], slope[j]) = value_and_slope(j, x[j])` for every joint at once, bit for bit
    /// (the default calls it per joint); see [`GlobalController::values`], also for the
    /// panics (and if `slope` is shorter than `value`).
    fn values_and_slopes(&self, x: &[f64], value: &mut [f64], slope: &mut [f64]) {
        for (j, ((v, s), &x)) in value.iter_mut().zip(slope.iter_mut()).zip(x).enumerate() {
            (*v, *s) = self.value_and_slope(j, x);
        }
    }

    /// The number of joints it is defined for, or `None` if it takes any joint index.
    fn dof(&self) -> Option<usize>;
}

/// Smooth saturation v(x) = −b·tanh(k·x/b) per joint, b > 0 its bound and k > 0 its slope at 0.
///
/// The formula of Section IV-A carries a stray factor τ; this is the crate's convention
/// (erratum `E2.tanh-saturation`, `proofs/errata.md`). |v| < b, x·v(x) ≤ 0, v'(x) = −k·(1 − tanh²(k·x/b)) ∈ [−k, 0).
#[derive(Clone, Debug, PartialEq)]
// obligation: T2.sector-g1
// obligation: E2.tanh-saturation
pub struct TanhSaturation {
    bound: Vec<f64>,
    gain: Vec<f64>,
    /// k/b, precomputed.
    ratio: Vec<f64>,
}

/// Linear low gain v(x) = −k·x per joint, k > 0.
#[derive(Clone, Debug, PartialEq)]
// obligation: T2.sector-g1
pub struct LinearGain {
    gain: Vec<f64>,
}

/// No global controller: v ≡ 0. Theorem 1's scalar AVA and the local controller alone use it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NoGlobal;

/// Which subsystem a global controller serves; it fixes the parameter names in errors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
// obligation: E5.separate-bounds
pub enum GlobalRole {
    /// v_g1(ξ̃), the downstream global controller (a velocity, rad/s).
    Downstream,
    /// v_g2(s), the upstream global controller (a torque, N·m).
    Upstream,
}

impl GlobalRole {
    fn parameters(self) -> (Parameter, Parameter) {
        match self {
            GlobalRole::Downstream => (
                Parameter::DownstreamGlobalBound,
                Parameter::DownstreamGlobalGain,
            ),
            GlobalRole::Upstream => (
                Parameter::UpstreamGlobalBound,
                Parameter::UpstreamGlobalGain,
            ),
        }
    }
}

impl TanhSaturation {
    /// −b·tanh(k·x/b) with `bound` b and `gain` k for `dof` joints.
    ///
    /// # Errors
    /// [`ParamError`] naming the bound or gain of `role`, and the joint, unless every value is
    /// finite and > 0, the ratio k/b is finite (else `NotFinite` on the gain, with the ratio as
    /// value), and the lists have `dof` entries.
    pub fn new(
        role: GlobalRole,
        dof: usize,
        bound: &PerJoint,
        gain: &PerJoint,
    ) -> Result<Self, ParamError> {
        let (pb, pg) = role.parameters();
        let bound = bound.expand_positive(pb, dof)?;
        let gain = gain.expand_positive(pg, dof)?;
        let ratio: Vec<f64> = gain.iter().zip(&bound).map(|(k, b)| k / b).collect();
        // k/b must itself be a number: k = 1e200 with b = 1e-200 would make v(0) = 0·∞.
        if let Some(joint) = ratio.iter().position(|r| !r.is_finite()) {
            return Err(ParamError::NotFinite {
                parameter: pg,
                joint,
                value: ratio[joint],
            });
        }
        Ok(Self { bound, gain, ratio })
    }

    /// The bounds b per joint.
    pub fn bound(&self) -> &[f64] {
        &self.bound
    }

    /// The slopes at 0, k per joint.
    pub fn gain(&self) -> &[f64] {
        &self.gain
    }

    /// [`GlobalController::values`] in chunks of W joints (n ≥ W, or none).
    #[inline(always)]
    fn values_in_chunks<const W: usize>(&self, x: &[f64], value: &mut [f64]) {
        let n = value.len();
        let (x, ratio, bound) = (&x[..n], &self.ratio[..n], &self.bound[..n]);
        // Per chunk: the arguments k/b·x, one batched tanh, the bounds (the operations of
        // `value`, in its order).
        for c in chunks::<W>(n) {
            let (x, r, b) = (c.get(x), c.get(ratio), c.get(bound));
            let mut argument = [0.0; W];
            for l in 0..W {
                argument[l] = x[l] * r[l];
            }
            let t = kernels::tanh_chunk(&argument);
            let mut v = [0.0; W];
            for l in 0..W {
                v[l] = t[l] * -b[l];
            }
            c.put(value, v);
        }
    }

    /// [`GlobalController::values_and_slopes`] in chunks of W joints (n ≥ W, or none).
    #[inline(always)]
    fn values_and_slopes_in_chunks<const W: usize>(
        &self,
        x: &[f64],
        value: &mut [f64],
        slope: &mut [f64],
    ) {
        let n = value.len();
        let (x, ratio) = (&x[..n], &self.ratio[..n]);
        let (bound, gain, slope) = (&self.bound[..n], &self.gain[..n], &mut slope[..n]);
        for c in chunks::<W>(n) {
            let (x, r) = (c.get(x), c.get(ratio));
            let (b, k) = (c.get(bound), c.get(gain));
            let mut argument = [0.0; W];
            for l in 0..W {
                argument[l] = x[l] * r[l];
            }
            let (t, s) = kernels::tanh_sech2_chunk(&argument);
            let (mut v, mut d) = ([0.0; W], [0.0; W]);
            for l in 0..W {
                v[l] = t[l] * -b[l];
                d[l] = s[l] * -k[l];
            }
            c.put(value, v);
            c.put(slope, d);
        }
    }
}

impl GlobalController for TanhSaturation {
    fn value<D: DualNum<Primitive = f64> + Copy>(&self, joint: usize, x: D) -> D {
        stable_tanh(x * self.ratio[joint]) * (-self.bound[joint])
    }

    fn slope(&self, joint: usize, x: f64) -> f64 {
        self.value_and_slope(joint, x).1
    }

    fn value_and_slope(&self, joint: usize, x: f64) -> (f64, f64) {
        // The same tanh as `value`, with sech² computed without the cancellation of 1 − t².
        let (t, s) = kernels::tanh_sech2(x * self.ratio[joint]);
        (-self.bound[joint] * t, -self.gain[joint] * s)
    }

    // obligation: F.tanh
    #[inline(always)]
    fn values(&self, x: &[f64], value: &mut [f64]) {
        // Chunks of four in both forms of the control step: at two, the compiler leaves the
        // baseline form's tanh scalar (SSE2), which costs more than the overlap at four.
        // Fewer joints: one chunk of all of them.
        by_chunk_width!(value.len(), W => self.values_in_chunks::<W>(x, value))
    }

    // obligation: F.tanh
    #[inline(always)]
    fn values_and_slopes(&self, x: &[f64], value: &mut [f64], slope: &mut [f64]) {
        by_chunk_width!(value.len(), W => self.values_and_slopes_in_chunks::<W>(x, value, slope))
    }

    fn dof(&self) -> Option<usize> {
        Some(self.bound.len())
    }
}

/// tanh(x) of the saturation: the certified kernel [`kernels::tanh_dual`], on f64 the bits of
/// [`kernels::tanh`] (within 0.985 ulp for |x| < 0.625 and 0.764 ulp above, exactly x for
/// |x| < 2^-27 and ±1 for |x| ≥ 19.07; `proofs/fp/README.md`), on dual numbers with exact
/// derivative parts from sech², which stays finite and accurate where cosh overflows.
///
/// Before issue 15 this was its own expression (the same Cephes rational below 0.625, and
/// (1 − u)/(1 + u) with u = libm's exp(−2|x|) above, 2.1 ulp if libm's exp is within 1 ulp);
/// the kernel has the same rational branch bit for bit and needs no libm.
// obligation: E2.tanh-saturation
// obligation: F.tanh
fn stable_tanh<D: DualNum<Primitive = f64> + Copy>(x: D) -> D {
    kernels::tanh_dual(x)
}

impl LinearGain {
    /// −k·x with `gain` k for `dof` joints.
    ///
    /// # Errors
    /// [`ParamError`] naming the gain of `role` and the joint, unless every value is finite and
    /// > 0 and the list has `dof` entries.
    pub fn new(role: GlobalRole, dof: usize, gain: &PerJoint) -> Result<Self, ParamError> {
        Ok(Self {
            gain: gain.expand_positive(role.parameters().1, dof)?,
        })
    }

    /// The gains k per joint.
    pub fn gain(&self) -> &[f64] {
        &self.gain
    }
}

impl GlobalController for LinearGain {
    fn value<D: DualNum<Primitive = f64> + Copy>(&self, joint: usize, x: D) -> D {
        x * (-self.gain[joint])
    }

    fn slope(&self, joint: usize, _x: f64) -> f64 {
        -self.gain[joint]
    }

    fn dof(&self) -> Option<usize> {
        Some(self.gain.len())
    }
}

impl GlobalController for NoGlobal {
    fn value<D: DualNum<Primitive = f64> + Copy>(&self, _joint: usize, x: D) -> D {
        x * 0.0
    }

    fn slope(&self, _joint: usize, _x: f64) -> f64 {
        0.0
    }

    fn dof(&self) -> Option<usize> {
        None
    }
}

/// A global controller as written in a gain file: `{"kind": "tanh", "bound": b, "gain": k}`,
/// `{"kind": "linear", "gain": k}` or `{"kind": "none"}`; `b`, `k` a number or a list.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum GlobalSpec {
    /// −b·tanh(k·x/b).
    Tanh {
        /// b > 0.
        bound: PerJoint,
        /// k > 0.
        gain: PerJoint,
    },
    /// −k·x.
    Linear {
        /// k > 0.
        gain: PerJoint,
    },
    /// v ≡ 0.
    None,
}

impl GlobalSpec {
    /// The validated controller.
    ///
    /// # Errors
    /// As [`TanhSaturation::new`] and [`LinearGain::new`].
    // obligation: E5.separate-bounds
    pub fn build(&self, role: GlobalRole, dof: usize) -> Result<Global, ParamError> {
        Ok(match self {
            GlobalSpec::Tanh { bound, gain } => {
                Global::Tanh(TanhSaturation::new(role, dof, bound, gain)?)
            }
            GlobalSpec::Linear { gain } => Global::Linear(LinearGain::new(role, dof, gain)?),
            GlobalSpec::None => Global::None(NoGlobal),
        })
    }
}

/// One of the built-in global controllers, chosen at run time (from a file, say).
#[derive(Clone, Debug, PartialEq)]
pub enum Global {
    /// [`TanhSaturation`].
    Tanh(TanhSaturation),
    /// [`LinearGain`].
    Linear(LinearGain),
    /// [`NoGlobal`].
    None(NoGlobal),
}

impl GlobalController for Global {
    fn value<D: DualNum<Primitive = f64> + Copy>(&self, joint: usize, x: D) -> D {
        match self {
            Global::Tanh(g) => g.value(joint, x),
            Global::Linear(g) => g.value(joint, x),
            Global::None(g) => g.value(joint, x),
        }
    }

    fn slope(&self, joint: usize, x: f64) -> f64 {
        match self {
            Global::Tanh(g) => g.slope(joint, x),
            Global::Linear(g) => g.slope(joint, x),
            Global::None(g) => g.slope(joint, x),
        }
    }

    fn value_and_slope(&self, joint: usize, x: f64) -> (f64, f64) {
        match self {
            Global::Tanh(g) => g.value_and_slope(joint, x),
            Global::Linear(g) => g.value_and_slope(joint, x),
            Global::None(g) => g.value_and_slope(joint, x),
        }
    }

    #[inline(always)]
    fn values(&self, x: &[f64], value: &mut [f64]) {
        match self {
            Global::Tanh(g) => g.values(x, value),
            Global::Linear(g) => g.values(x, value),
            Global::None(g) => g.values(x, value),
        }
    }

    #[inline(always)]
    fn values_and_slopes(&self, x: &[f64], value: &mut [f64], slope: &mut [f64]) {
        match self {
            Global::Tanh(g) => g.values_and_slopes(x, value, slope),
            Global::Linear(g) => g.values_and_slopes(x, value, slope),
            Global::None(g) => g.values_and_slopes(x, value, slope),
        }
    }

    fn dof(&self) -> Option<usize> {
        match self {
            Global::Tanh(g) => g.dof(),
            Global::Linear(g) => g.dof(),
            Global::None(g) => g.dof(),
        }
    }
}

/// A point where a global controller breaks the sector condition x·v(x) ≤ 0 or returns a
/// non-finite value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SectorViolation {
    /// The joint: its index in the coordinates q.
    pub joint: usize,
    /// The argument.
    pub x: f64,
    /// v(x).
    pub value: f64,
}

impl fmt::Display for SectorViolation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "sector condition x*v(x) <= 0 fails at joint {}: x = {}, v(x) = {}",
            self.joint, self.x, self.value
        )
    }
}

impl std::error::Error for SectorViolation {}

/// Checks the sector condition x·v(x) ≤ 0 (and finiteness) of `controller` at `joint` for every
/// `x` in `points`: a property-test helper for controllers of one's own
/// (obligations `T2.sector-g1`, `T2.sector-g2`).
///
/// # Errors
/// The first [`SectorViolation`].
// obligation: T2.sector-g1
// obligation: T2.sector-g2
pub fn check_sector_condition<G: GlobalController>(
    controller: &G,
    joint: usize,
    points: impl IntoIterator<Item = f64>,
) -> Result<(), SectorViolation> {
    for x in points {
        let value: f64 = controller.value(joint, x);
        if !value.is_finite() || x * value > 0.0 {
            return Err(SectorViolation { joint, x, value });
        }
    }
    Ok(())
}

/// The slope reported by `controller` differs from the exact derivative of its value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlopeMismatch {
    /// The joint: its index in the coordinates q.
    pub joint: usize,
    /// The argument.
    pub x: f64,
    /// `slope(x)`.
    pub slope: f64,
    /// d/dx value(x) by dual numbers.
    pub exact: f64,
}

impl fmt::Display for SlopeMismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "slope at joint {} x = {} is {}, the derivative of the value is {}",
            self.joint, self.x, self.slope, self.exact
        )
    }
}

impl std::error::Error for SlopeMismatch {}

/// Checks that `slope` (and `value_and_slope`) agree with the exact derivative of `value`,
/// taken by dual numbers, to `rel_tol` relative to max(1, |exact|). The closed form of ξ̈_r is
/// only as right as the slope.
///
/// # Errors
/// The first [`SlopeMismatch`].
// obligation: G.slope
// obligation: T2.lipschitz
// obligation: E6.implicit-hypotheses
pub fn check_slope<G: GlobalController>(
    controller: &G,
    joint: usize,
    x: f64,
    rel_tol: f64,
) -> Result<(), SlopeMismatch> {
    let exact = controller.value(joint, Dual64::new(x, 1.0)).eps;
    let (value, slope_pair) = controller.value_and_slope(joint, x);
    let value_plain: f64 = controller.value(joint, x);
    for slope in [controller.slope(joint, x), slope_pair] {
        let ok = (slope - exact).abs() <= rel_tol * exact.abs().max(1.0)
            && (value - value_plain).abs() <= rel_tol * value_plain.abs().max(1.0);
        if !ok {
            return Err(SlopeMismatch {
                joint,
                x,
                slope,
                exact,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    /// The smooth saturation is accurate to rounding from tiny to huge arguments, against
    /// libm's tanh (which does not overflow for f64), for values and slopes.
    #[test]
    fn stable_tanh_is_accurate_over_the_whole_range() {
        for e in -300..=3 {
            for m in [1.0, 2.5, 7.0] {
                for sign in [1.0, -1.0] {
                    let x = sign * m * 10f64.powi(e);
                    let t: f64 = stable_tanh(x);
                    let exact = x.tanh();
                    assert!(
                        (t - exact).abs() <= 4.0 * f64::EPSILON * exact.abs(),
                        "x = {x}: {t} vs {exact}"
                    );
                }
            }
        }
        assert_eq!(stable_tanh(0.0f64), 0.0);
        assert_eq!(stable_tanh(1e4f64), 1.0);
    }

    /// `E2.tanh-saturation`: tanh correctly rounded, from mpmath at 200 bits (`tanh(mpf(x))`, then the nearest f64),
    /// on both branches, at the branch point and its neighbours, and where 1 − exp(−2|x|)
    /// cancels. The worst error of the same double arithmetic (Python floats, libm's exp)
    /// against mpmath over 60,000 random points, log-uniform in [1e-20, 30] and uniform in
    /// [0.3, 1], was 1.47 ulp: hence the bound of 1.5 ulp.
    #[test]
    fn stable_tanh_matches_high_precision_values() {
        const REFERENCE: [(f64, f64); 38] = [
            (1e-300, 1e-300),
            (3e-200, 3e-200),
            (1e-100, 1e-100),
            (2.5e-30, 2.5e-30),
            (1e-17, 1e-17),
            (7e-15, 7e-15),
            (1e-10, 1e-10),
            (3.3e-07, 3.2999999999998805e-07),
            (0.0001, 9.999999966666667e-05),
            (0.01, 0.00999966667999946),
            (0.05, 0.04995837495787998),
            (0.123, 0.12238344189440876),
            (0.25, 0.24491866240370913),
            (0.3, 0.2913126124515909),
            (0.4, 0.3799489622552249),
            (0.5, 0.46211715726000974),
            (0.55, 0.5005202111902353),
            (0.6, 0.5370495669980353),
            (0.624, 0.5539069192039145),
            (0.6249999999999999, 0.5545997223493823),
            (0.625, 0.5545997223493823),
            (0.6250000000000001, 0.5545997223493824),
            (0.63, 0.5580522155596244),
            (0.7, 0.6043677771171635),
            (0.8, 0.664036770267849),
            (1.0, 0.7615941559557649),
            (1.5, 0.9051482536448664),
            (2.0, 0.9640275800758169),
            (3.0, 0.9950547536867305),
            (5.0, 0.9999092042625951),
            (8.0, 0.9999997749296758),
            (12.0, 0.9999999999244973),
            (18.0, 0.9999999999999996),
            (19.5, 1.0),
            (25.0, 1.0),
            (100.0, 1.0),
            (400.0, 1.0),
            (10000.0, 1.0),
        ];
        for (x, exact) in REFERENCE {
            let ulp = f64::from_bits(exact.to_bits() + 1) - exact;
            for sign in [1.0, -1.0] {
                let t: f64 = stable_tanh(sign * x);
                let ulps = (t - sign * exact).abs() / ulp;
                assert!(
                    ulps <= 1.5,
                    "x = {}: {t} vs {}, {ulps} ulp",
                    sign * x,
                    sign * exact
                );
            }
        }
    }

    /// `E2.tanh-saturation`: the two branches meet at 0.625: the value is nondecreasing
    /// across it, ulp by ulp, and the dual-number slope (of the rational below, of the
    /// exponential form above) agrees with sech² on both sides, and stays finite where cosh
    /// overflows.
    #[test]
    fn stable_tanh_is_continuous_at_the_branch() {
        let mut x = 0.625f64;
        for _ in 0..64 {
            x = f64::from_bits(x.to_bits() - 1);
        }
        let mut previous: f64 = stable_tanh(x);
        for _ in 0..128 {
            x = f64::from_bits(x.to_bits() + 1);
            let t: f64 = stable_tanh(x);
            assert!(t >= previous, "tanh decreases at {x}: {previous} then {t}");
            previous = t;
        }
        for x in [0.3, 0.624, 0.625, 0.626, 1.0, 3.0, 1e-8, 700.0, 1e4] {
            let d = stable_tanh(Dual64::new(x, 1.0));
            // sech² from cosh: 1 − tanh² would cancel for large x.
            let slope = 1.0 / (x.cosh() * x.cosh());
            assert!(
                (d.eps - slope).abs() <= 4.0 * f64::EPSILON * slope,
                "x = {x}: slope {} vs {slope}",
                d.eps
            );
            assert!(d.re.is_finite() && d.eps.is_finite());
        }
    }

    use super::*;

    /// `G.slope`, `T2.lipschitz`: the formula, its bound, and its slope.
    #[test]
    fn tanh_saturation_formula_and_slope() {
        let g =
            TanhSaturation::new(GlobalRole::Upstream, 2, &2.0.into(), &[4.0, 1.0].into()).unwrap();
        let v: f64 = g.value(0, 0.3);
        assert!((v - (-2.0 * (4.0f64 * 0.3 / 2.0).tanh())).abs() < 1e-15);
        assert!((g.slope(0, 0.0) + 4.0).abs() < 1e-15, "slope at 0 is -k");
        let big: f64 = g.value(1, 1e6);
        assert!((big + 2.0).abs() < 1e-15, "bounded by b");
        let saturated = g.value(0, Dual64::new(1e4, 1.0));
        assert_eq!(
            (saturated.re, saturated.eps),
            (-2.0, 0.0),
            "no NaN where cosh overflows"
        );
        for x in [-3.0, -1e-3, 0.0, 0.7, 50.0] {
            check_slope(&g, 0, x, 1e-14).unwrap();
        }
    }

    /// `T2.sector-g1`, `T2.sector-g2` for the built-ins.
    #[test]
    fn built_ins_satisfy_the_sector_condition() {
        let points = || (-50..=50).map(|i| f64::from(i) * 0.37);
        let tanh =
            TanhSaturation::new(GlobalRole::Downstream, 1, &1.0.into(), &3.0.into()).unwrap();
        let lin = LinearGain::new(GlobalRole::Downstream, 1, &2.0.into()).unwrap();
        check_sector_condition(&tanh, 0, points()).unwrap();
        check_sector_condition(&lin, 0, points()).unwrap();
        check_sector_condition(&NoGlobal, 0, points()).unwrap();
    }

    /// The checkers fail on a controller that breaks `T2.sector-g1` and `G.slope`.
    #[test]
    fn checker_catches_a_bad_controller() {
        struct Wrong;
        impl GlobalController for Wrong {
            fn value<D: DualNum<Primitive = f64> + Copy>(&self, _: usize, x: D) -> D {
                x * 0.5
            }
            fn slope(&self, _: usize, _: f64) -> f64 {
                0.4
            }
            fn dof(&self) -> Option<usize> {
                None
            }
        }
        let err = check_sector_condition(&Wrong, 3, [0.0, 1.0]).unwrap_err();
        assert_eq!((err.joint, err.x), (3, 1.0));
        assert!(check_slope(&Wrong, 0, 1.0, 1e-12).is_err());
    }

    /// `G.slope`: `check_slope` judges the slope relative to max(1, |exact|) and the value of
    /// `value_and_slope` relative to max(1, |value|): with |v| = |v'| = 100, an error of 1e-9
    /// relative passes at `rel_tol` = 1e-8 and one of 1e-7 relative does not, for each of the two.
    #[test]
    fn check_slope_tolerances_are_relative_to_the_magnitudes() {
        /// v(x) = −100·x, reporting slope −100 + `slope_error` and, from `value_and_slope`,
        /// value v(x) + `value_error`.
        struct Skewed {
            slope_error: f64,
            value_error: f64,
        }
        impl GlobalController for Skewed {
            fn value<D: DualNum<Primitive = f64> + Copy>(&self, _: usize, x: D) -> D {
                x * -100.0
            }
            fn slope(&self, _: usize, _: f64) -> f64 {
                -100.0 + self.slope_error
            }
            fn value_and_slope(&self, joint: usize, x: f64) -> (f64, f64) {
                let v: f64 = self.value(joint, x);
                (v + self.value_error, self.slope(joint, x))
            }
            fn dof(&self) -> Option<usize> {
                None
            }
        }
        let check = |slope_error, value_error| {
            check_slope(
                &Skewed {
                    slope_error,
                    value_error,
                },
                2,
                1.0,
                1e-8,
            )
        };
        check(0.0, 0.0).unwrap();
        check(1e-7, 0.0).unwrap();
        check(0.0, 1e-7).unwrap();
        let err = check(1e-5, 0.0).unwrap_err();
        assert_eq!(
            (err.joint, err.x, err.slope, err.exact),
            (2, 1.0, -100.0 + 1e-5, -100.0)
        );
        assert!(check(0.0, 1e-5).is_err());
        assert!(check(0.0, 0.5).is_err());
    }

    /// `T2.sector-g1`, `G.slope`: the checkers' errors say where and what failed.
    #[test]
    fn checker_errors_name_the_joint_the_point_and_the_values() {
        let sector = SectorViolation {
            joint: 1,
            x: 0.5,
            value: 2.0,
        };
        assert_eq!(
            sector.to_string(),
            "sector condition x*v(x) <= 0 fails at joint 1: x = 0.5, v(x) = 2"
        );
        let slope = SlopeMismatch {
            joint: 0,
            x: -1.5,
            slope: 0.25,
            exact: -3.0,
        };
        assert_eq!(
            slope.to_string(),
            "slope at joint 0 x = -1.5 is 0.25, the derivative of the value is -3"
        );
    }

    /// `G.slope`: v ≡ 0 reports slope 0, alone and as `Global::None`, at 0 and away from it.
    #[test]
    fn no_global_has_slope_zero() {
        for x in [-2.0, 0.0, 3.5] {
            assert_eq!(NoGlobal.slope(7, x), 0.0);
            check_slope(&NoGlobal, 7, x, 1e-12).unwrap();
            check_slope(&Global::None(NoGlobal), 7, x, 1e-12).unwrap();
        }
    }

    #[test]
    fn an_overflowing_slope_ratio_is_refused() {
        let err = TanhSaturation::new(GlobalRole::Upstream, 1, &1e-200.into(), &1e200.into())
            .unwrap_err();
        assert_eq!(
            (err.parameter(), err.joint()),
            (Parameter::UpstreamGlobalGain, Some(0))
        );
    }

    #[test]
    fn spec_parses_and_validates() {
        let s: GlobalSpec =
            serde_json::from_str(r#"{"kind": "tanh", "bound": [20, 15], "gain": 5}"#).unwrap();
        let g = s.build(GlobalRole::Upstream, 2).unwrap();
        assert_eq!(g.dof(), Some(2));
        let s: GlobalSpec = serde_json::from_str(r#"{"kind": "linear", "gain": -1}"#).unwrap();
        let err = s.build(GlobalRole::Downstream, 2).unwrap_err();
        assert_eq!(err.parameter(), Parameter::DownstreamGlobalGain);
        assert!(serde_json::from_str::<GlobalSpec>(r#"{"kind": "cubic"}"#).is_err());
    }
}
