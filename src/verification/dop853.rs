//! DOP853 (Dormand–Prince 8(5,3)) with the step control of `differential-equations` 0.7, step
//! for step and bit for bit, on buffers allocated once per integrator: the checks' integrator.
//!
//! Why not the crate's own: its `solve` clones a `Vec` per stage and per recorded point (≈ 12 %
//! of a campaign's instructions in malloc and free), and its DOP853 evaluates the three extra
//! stages of its dense output at every accepted step, which the checks never read (3 of the 15
//! right-hand-side evaluations of an accepted step). This module performs the same floating-point
//! operations in the same order as `ExplicitRungeKutta::dop853()` driven by `IVP::solve` (the
//! tableau, the stage sums including their zero coefficients, the two error norms, the step-size
//! factor and its clamps, the reject rule, the stiffness test and its error), so the accepted
//! steps are the same bits; `tests` compares the two on the closed loop and on a scalar flow.

use differential_equations::ode::ODE;
use std::fmt;

/// The stages of the method (the 12th evaluation, at the new point, is the next step's first).
const STAGES: usize = 12;

/// The nodes c_i.
const C: [f64; STAGES] = [
    0.0,
    5.260_015_195_876_773E-2,
    7.890_022_793_815_16E-2,
    1.183_503_419_072_274E-1,
    2.816_496_580_927_726E-1,
    3.333_333_333_333_333E-1,
    0.25E+00,
    3.076_923_076_923_077E-1,
    6.512_820_512_820_513E-1,
    0.6E+00,
    8.571_428_571_428_571E-1,
    1.0,
];

/// The Runge–Kutta matrix, row i holding a_ij for j < i (zeros included: the sums add them,
/// as the crate's do, so that a signed zero or a non-finite stage propagates the same way).
const A: [[f64; STAGES]; STAGES] = {
    let mut a = [[0.0; STAGES]; STAGES];
    a[1][0] = 5.260_015_195_876_773E-2;
    a[2][0] = 1.972_505_698_453_79E-2;
    a[2][1] = 5.917_517_095_361_37E-2;
    a[3][0] = 2.958_758_547_680_685E-2;
    a[3][2] = 8.876_275_643_042_054E-2;
    a[4][0] = 2.413_651_341_592_667E-1;
    a[4][2] = -8.845_494_793_282_861E-1;
    a[4][3] = 9.248_340_032_617_92E-1;
    a[5][0] = 3.703_703_703_703_703_5E-2;
    a[5][3] = 1.708_286_087_294_738_6E-1;
    a[5][4] = 1.254_676_875_668_224_2E-1;
    a[6][0] = 3.7109375E-2;
    a[6][3] = 1.702_522_110_195_440_5E-1;
    a[6][4] = 6.021_653_898_045_596E-2;
    a[6][5] = -1.7578125E-2;
    a[7][0] = 3.709_200_011_850_479E-2;
    a[7][3] = 1.703_839_257_122_399_8E-1;
    a[7][4] = 1.072_620_304_463_732_8E-1;
    a[7][5] = -1.531_943_774_862_440_2E-2;
    a[7][6] = 8.273_789_163_814_023E-3;
    a[8][0] = 6.241_109_587_160_757E-1;
    a[8][3] = -3.360_892_629_446_941_4;
    a[8][4] = -8.682_193_468_417_26E-1;
    a[8][5] = 2.759_209_969_944_671E1;
    a[8][6] = 2.015_406_755_047_789_4E1;
    a[8][7] = -4.348_988_418_106_996E1;
    a[9][0] = 4.776_625_364_382_643_4E-1;
    a[9][3] = -2.488_114_619_971_667_7;
    a[9][4] = -5.902_908_268_368_43E-1;
    a[9][5] = 2.123_005_144_818_119_3E1;
    a[9][6] = 1.527_923_363_288_242_3E1;
    a[9][7] = -3.328_821_096_898_486E1;
    a[9][8] = -2.033_120_170_850_862_7E-2;
    a[10][0] = -9.371_424_300_859_873E-1;
    a[10][3] = 5.186_372_428_844_064;
    a[10][4] = 1.091_437_348_996_729_5;
    a[10][5] = -8.149_787_010_746_927;
    a[10][6] = -1.852_006_565_999_696E1;
    a[10][7] = 2.273_948_709_935_050_5E1;
    a[10][8] = 2.493_605_552_679_652_3;
    a[10][9] = -3.046_764_471_898_219_6;
    a[11][0] = 2.273_310_147_516_538;
    a[11][3] = -1.053_449_546_673_725E1;
    a[11][4] = -2.000_872_058_224_862_5;
    a[11][5] = -1.795_893_186_311_88E1;
    a[11][6] = 2.794_888_452_941_996E1;
    a[11][7] = -2.858_998_277_135_023_5;
    a[11][8] = -8.872_856_933_530_63;
    a[11][9] = 1.236_056_717_579_430_3E1;
    a[11][10] = 6.433_927_460_157_636E-1;
    a
};

/// The weights of the 8th-order solution.
const B: [f64; STAGES] = [
    5.429_373_411_656_876_5E-2,
    0.0,
    0.0,
    0.0,
    0.0,
    4.450_312_892_752_409,
    1.891_517_899_314_500_3,
    -5.801_203_960_010_585,
    3.111_643_669_578_199E-1,
    -1.521_609_496_625_161E-1,
    2.013_654_008_040_303_4E-1,
    4.471_061_572_777_259E-2,
];

/// The weights of the 3rd-order estimate (b − bh is the second error vector).
const BH: [f64; STAGES] = {
    let mut bh = [0.0; STAGES];
    bh[0] = 2.440_944_881_889_764E-1;
    bh[8] = 7.338_466_882_816_118E-1;
    bh[11] = 2.205_882_352_941_176_6E-2;
    bh
};

/// The weights of the 5th-order error vector.
const ER: [f64; STAGES] = {
    let mut er = [0.0; STAGES];
    er[0] = 1.312_004_499_419_488E-2;
    er[5] = -1.225_156_446_376_204_4;
    er[6] = -4.957_589_496_572_502E-1;
    er[7] = 1.664_377_182_454_986_4;
    er[8] = -3.503_288_487_499_736_6E-1;
    er[9] = 3.341_791_187_130_175E-1;
    er[10] = 8.192_320_648_511_571E-2;
    er[11] = -2.235_530_786_388_629_4E-2;
    er
};

/// The crate's defaults for DOP853: the safety factor, the clamps of the step-size factor, and
/// the stiffness test (every 100th step, h·λ > 6.1 fifteen times).
const SAFETY: f64 = 0.9;
const MIN_SCALE: f64 = 0.2;
const MAX_SCALE: f64 = 10.0;
const STIFFNESS_PERIOD: usize = 100;
const STIFFNESS_H_LAMBDA: f64 = 6.1;
const STIFFNESS_COUNT: usize = 15;
const NON_STIFFNESS_COUNT: usize = 6;

/// Why an integration stopped. Its `Debug` text is the crate's for the same error, so that the
/// checks' failure messages read as before.
#[derive(Clone, PartialEq)]
pub(super) enum Failure {
    /// Invalid step-size parameters or interval.
    BadInput(String),
    /// The step limit was reached at (t, y).
    MaxSteps { t: f64, y: Vec<f64> },
    /// The step size fell below 1e-14 of the last accepted one at (t, y).
    StepSize { t: f64, y: Vec<f64> },
    /// The stiffness test fired at (t, y).
    Stiffness { t: f64, y: Vec<f64> },
}

impl fmt::Debug for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadInput(msg) => write!(
                f,
                "Bad input: {msg}. Check your problem definition, dimensions, and solver options."
            ),
            Self::MaxSteps { t, y } => write!(
                f,
                "Maximum step count reached at (t, y) = ({t:?}, {y:?}). Try increasing max_steps, relaxing tolerances, or shortening the integration interval."
            ),
            Self::StepSize { t, y } => write!(
                f,
                "Step size became too small at (t, y) = ({t:?}, {y:?}). This often indicates stiffness or overly tight tolerances. Consider using a stiff solver (DIRK/IRK), relaxing rtol/atol, or rescaling the problem."
            ),
            Self::Stiffness { t, y } => write!(
                f,
                "Stiffness detected at (t, y) = ({t:?}, {y:?}). Switch to a stiff method (e.g., DIRK or IRK) or relax tolerances to improve stability."
            ),
        }
    }
}

/// The settings of one integrator (those `check.rs` gave the crate's builder).
#[derive(Clone, Copy, Debug)]
pub(super) struct Settings {
    pub rtol: f64,
    pub atol: f64,
    /// The largest step.
    pub h_max: f64,
    /// The first step of every interval.
    pub h0: f64,
    /// The step limit per interval.
    pub max_steps: usize,
}

/// A DOP853 integrator of states of one dimension, its stages and the accepted steps of its last
/// interval held in buffers that are reused from one interval to the next.
pub(super) struct Dop853 {
    settings: Settings,
    /// The stages k_0 … k_11 (k_0 = f(t, y) of the current point).
    k: [Vec<f64>; STAGES],
    y: Vec<f64>,
    y_stage: Vec<f64>,
    y_new: Vec<f64>,
    /// Σ b_i k_i.
    yseg: Vec<f64>,
    err: Vec<f64>,
    err2: Vec<f64>,
    /// f(t_new, y_new).
    dydt: Vec<f64>,
    /// The accepted steps of the last interval: their times, and their states end to end.
    times: Vec<f64>,
    states: Vec<f64>,
    /// The steps rejected in the last interval.
    rejections: usize,
}

impl Dop853 {
    /// An integrator of states of dimension `n`.
    pub fn new(n: usize, settings: Settings) -> Self {
        let v = || vec![0.0; n];
        Self {
            settings,
            k: std::array::from_fn(|_| v()),
            y: v(),
            y_stage: v(),
            y_new: v(),
            yseg: v(),
            err: v(),
            err2: v(),
            dydt: v(),
            times: Vec::new(),
            states: Vec::new(),
            rejections: 0,
        }
    }

    /// The dimension of the states.
    fn dim(&self) -> usize {
        self.y.len()
    }

    /// Integrates `system` from y(t0) = `y0` to `tf` > t0, recording every accepted step (the
    /// initial point excluded): what `IVP::ode(system, t0, tf, y0).method(dop853).solve()`
    /// computes, the dense output aside.
    ///
    /// # Errors
    /// A [`Failure`], with the state of the last accepted step; the steps accepted before it
    /// stay readable ([`Dop853::accepted`]).
    ///
    /// # Panics
    /// If `y0` is not of the integrator's dimension (a caller's bug).
    pub fn solve<S: ODE<f64, Vec<f64>> + ?Sized>(
        &mut self,
        system: &S,
        t0: f64,
        tf: f64,
        y0: &[f64],
    ) -> Result<(), Failure> {
        assert_eq!(y0.len(), self.dim(), "the state's dimension");
        self.times.clear();
        self.states.clear();
        self.rejections = 0;
        self.validate(t0, tf)?;
        let Settings {
            rtol,
            atol,
            h_max,
            h0,
            max_steps,
        } = self.settings;
        let n = self.dim();
        let tiny = f64::EPSILON * 10.0;
        let mut t = t0;
        let mut h = h0;
        let mut h_prev = 0.0_f64;
        let mut rejected = false;
        let mut steps = 0usize;
        let (mut stiff, mut non_stiff) = (0usize, 0usize);
        self.y.copy_from_slice(y0);
        system.diff(t, &self.y, &mut self.k[0]);
        loop {
            if t + h - tf > 0.0 {
                let h_new = tf - t;
                if h_new.abs() < tiny {
                    return Ok(());
                }
                h = h_new;
            }
            if h.abs() < h_prev.abs() * 1e-14 {
                return Err(Failure::StepSize {
                    t,
                    y: self.y.clone(),
                });
            }
            if steps >= max_steps {
                return Err(Failure::MaxSteps {
                    t,
                    y: self.y.clone(),
                });
            }
            steps += 1;

            // The stages.
            let mut weights = [0.0; STAGES];
            for i in 1..STAGES {
                for (w, a) in weights.iter_mut().zip(&A[i][..i]) {
                    *w = a * h;
                }
                self.y_stage.copy_from_slice(&self.y);
                combine(&mut self.y_stage, &weights[..i], &self.k);
                system.diff(t + C[i] * h, &self.y_stage, &mut self.k[i]);
            }
            // (y_stage now holds the last stage's state, which the stiffness test reads.)
            self.yseg.fill(0.0);
            combine(&mut self.yseg, &B, &self.k);
            self.y_new.copy_from_slice(&self.y);
            add_scaled(&mut self.y_new, h, &self.yseg);
            let t_new = t + h;

            // The error estimate: the 5th-order and the 3rd-order error vectors.
            self.err.fill(0.0);
            combine(&mut self.err, &ER, &self.k);
            let err5 = error_norm(&self.y, &self.y_new, &self.err, atol, rtol);
            self.err2.copy_from_slice(&self.yseg);
            combine(&mut self.err2, &BH.map(|b| -b), &self.k);
            let err3 = error_norm(&self.y, &self.y_new, &self.err2, atol, rtol);
            let mut deno = err5 + 0.01 * err3;
            if deno <= 0.0 {
                deno = 1.0;
            }
            let err = h.abs() * err5 * (1.0 / (deno * n as f64)).sqrt();
            // max then min, not clamp: a NaN error gives the smallest factor, as in the crate.
            #[allow(clippy::manual_clamp)]
            let mut scale = (SAFETY * err.powf(-(1.0 / 8.0)))
                .max(MIN_SCALE)
                .min(MAX_SCALE);

            if err <= 1.0 {
                system.diff(t_new, &self.y_new, &mut self.dydt);
                if steps.is_multiple_of(STIFFNESS_PERIOD) {
                    let stdnum = diff_norm_squared(&self.yseg, &self.k[STAGES - 1]);
                    let stden = diff_norm_squared(&self.dydt, &self.y_stage);
                    if stden > 0.0 {
                        let h_lambda = h * (stdnum / stden).sqrt();
                        if h_lambda > STIFFNESS_H_LAMBDA {
                            non_stiff = 0;
                            stiff += 1;
                            if stiff == STIFFNESS_COUNT {
                                return Err(Failure::Stiffness {
                                    t,
                                    y: self.y.clone(),
                                });
                            }
                        }
                    } else {
                        non_stiff += 1;
                        if non_stiff == NON_STIFFNESS_COUNT {
                            stiff = 0;
                        }
                    }
                }
                h_prev = h;
                t = t_new;
                std::mem::swap(&mut self.y, &mut self.y_new);
                std::mem::swap(&mut self.k[0], &mut self.dydt);
                if rejected {
                    rejected = false;
                    scale = scale.min(1.0);
                }
                h = constrain(h * scale, h_max);
                self.times.push(t);
                self.states.extend_from_slice(&self.y);
                if (tf - t).abs() <= tiny {
                    return Ok(());
                }
            } else {
                rejected = true;
                self.rejections += 1;
                h = constrain(h * scale, h_max);
            }
        }
    }

    /// The crate's checks of the interval and the first step, in its order, and one of its own: a
    /// zero first step is refused (the crate would replace it by a guess of its own).
    fn validate(&self, t0: f64, tf: f64) -> Result<(), Failure> {
        let Settings { h_max, h0, .. } = self.settings;
        let bad = |msg: String| Err(Failure::BadInput(msg));
        if (tf - t0).signum() != 1.0 {
            return bad("Final time tf must be different from initial time t0.".into());
        }
        // (The crate computes a first step when h0 is 0; the checks always give one, so a zero
        // one is refused here rather than integrated with h = 0 up to the step limit.)
        if h0 == 0.0 {
            return bad(format!(
                "Invalid input: Initial step size ({h0:?}) cannot be zero"
            ));
        }
        if h0.signum() != 1.0 {
            return bad(format!(
                "Invalid input: Initial step size ({h0:?}) must have the same sign as the integration direction (sign of tf - t0 = {:?})",
                tf - t0
            ));
        }
        if h_max < 0.0 {
            return bad(format!(
                "Invalid input: Maximum step size ({h_max:?}) must be non-negative"
            ));
        }
        if h0.abs() > h_max {
            return bad(format!(
                "Invalid input: Absolute value of initial step size ({:?}) must be less than or equal to maximum step size ({h_max:?})",
                h0.abs()
            ));
        }
        if h0.abs() > (tf - t0).abs() {
            return bad(format!(
                "Invalid input: Absolute value of initial step size ({:?}) must be less than or equal to the absolute value of the integration interval (tf - t0 = {:?})",
                h0.abs(),
                (tf - t0).abs()
            ));
        }
        Ok(())
    }

    /// The accepted steps of the last interval, in order: (t, y).
    pub fn accepted(&self) -> impl Iterator<Item = (f64, &[f64])> {
        self.times
            .iter()
            .copied()
            .zip(self.states.chunks_exact(self.dim().max(1)))
    }

    /// The number of steps rejected in the last interval.
    #[cfg(test)]
    fn rejections(&self) -> usize {
        self.rejections
    }

    /// The state of the last accepted step of the last interval, if one was accepted.
    pub fn last(&self) -> Option<&[f64]> {
        let n = self.dim();
        (!self.times.is_empty()).then(|| &self.states[self.states.len() - n..])
    }
}

/// `h` with its magnitude capped at `h_max` (the crate's `constrain_step_size` with no
/// smallest step: a NaN step stays NaN).
fn constrain(h: f64, h_max: f64) -> f64 {
    if h.abs() > h_max {
        h.signum() * h_max
    } else {
        h
    }
}

/// out += α·x, entry by entry (the crate's `add_scaled`: one product and one sum, unfused).
fn add_scaled(out: &mut [f64], alpha: f64, x: &[f64]) {
    let x = &x[..out.len()];
    for m in 0..out.len() {
        out[m] += alpha * x[m];
    }
}

/// out += w_0·k_0, then out += w_1·k_1, …: the crate's `add_scaled` once per weight, in its
/// order, zero weights included; two weights per pass over `out` (the same operations on each
/// entry, in the same order, with one load and store of it instead of two).
fn combine(out: &mut [f64], weights: &[f64], k: &[Vec<f64>]) {
    let mut pairs = weights.chunks_exact(2).zip(k.chunks_exact(2));
    for (w, kj) in &mut pairs {
        let (w0, w1) = (w[0], w[1]);
        let (k0, k1) = (&kj[0][..out.len()], &kj[1][..out.len()]);
        for m in 0..out.len() {
            out[m] = (out[m] + w0 * k0[m]) + w1 * k1[m];
        }
    }
    if weights.len() % 2 == 1 {
        let last = weights.len() - 1;
        add_scaled(out, weights[last], &k[last]);
    }
}

/// Σ (a_i − b_i)².
fn diff_norm_squared(a: &[f64], b: &[f64]) -> f64 {
    let mut sum = 0.0;
    for (x, y) in a.iter().zip(b) {
        let d = x - y;
        sum += d * d;
    }
    sum
}

/// Σ (err_i / (atol + rtol·max(|y_i|, |y_new,i|)))²: the crate's `error_norm`.
fn error_norm(y: &[f64], y_new: &[f64], err: &[f64], atol: f64, rtol: f64) -> f64 {
    let mut sum = 0.0;
    for ((yi, ni), ei) in y.iter().zip(y_new).zip(err) {
        let sk = atol + rtol * yi.abs().max(ni.abs());
        let e = ei / sk;
        sum += e * e;
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use differential_equations::prelude::*;

    /// A damped nonlinear oscillator with a forcing term (t enters the field).
    struct Forced;

    impl ODE<f64, Vec<f64>> for Forced {
        fn diff(&self, t: f64, y: &Vec<f64>, dydt: &mut Vec<f64>) {
            dydt[0] = y[1];
            dydt[1] = -0.3 * y[1] - 4.0 * y[0].sin() + (1.7 * t).cos();
            dydt[2] = -y[2] * y[0].abs();
        }
    }

    /// The scalar flow ẋ = −x³ + sin t: slow, then stiffer as x grows.
    struct Cubic;

    impl ODE<f64, Vec<f64>> for Cubic {
        fn diff(&self, t: f64, y: &Vec<f64>, dydt: &mut Vec<f64>) {
            dydt[0] = -y[0] * y[0] * y[0] + t.sin();
        }
    }

    fn settings() -> Settings {
        Settings {
            rtol: 1e-9,
            atol: 1e-11,
            h_max: 0.1,
            h0: 1e-4,
            max_steps: 10_000_000,
        }
    }

    /// The crate's DOP853 with the same settings: its accepted points after the first.
    fn crate_solution<S: ODE<f64, Vec<f64>>>(
        system: &S,
        t0: f64,
        tf: f64,
        y0: &[f64],
        s: Settings,
    ) -> Result<Vec<(f64, Vec<f64>)>, String> {
        IVP::ode(system, t0, tf, y0.to_vec())
            .method(
                ExplicitRungeKutta::dop853()
                    .rtol(s.rtol)
                    .atol(s.atol)
                    .max_steps(s.max_steps)
                    .h_max(s.h_max)
                    .h0(s.h0),
            )
            .solve()
            .map(|sol| sol.t.into_iter().zip(sol.y).skip(1).collect())
            .map_err(|e| format!("{e:?}"))
    }

    fn ours<S: ODE<f64, Vec<f64>>>(
        dop: &mut Dop853,
        system: &S,
        t0: f64,
        tf: f64,
        y0: &[f64],
    ) -> Result<Vec<(f64, Vec<f64>)>, String> {
        dop.solve(system, t0, tf, y0)
            .map(|()| dop.accepted().map(|(t, y)| (t, y.to_vec())).collect())
            .map_err(|e| format!("{e:?}"))
    }

    /// Bit for bit equal, step for step, over several intervals reusing the buffers.
    fn assert_same(a: &[(f64, Vec<f64>)], b: &[(f64, Vec<f64>)]) {
        assert_eq!(a.len(), b.len(), "the number of accepted steps");
        for ((ta, ya), (tb, yb)) in a.iter().zip(b) {
            assert_eq!(ta.to_bits(), tb.to_bits(), "t {ta} against {tb}");
            let bits = |y: &[f64]| y.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(ya), bits(yb), "y at t = {ta}");
        }
    }

    #[test]
    fn the_accepted_steps_are_the_crates_bit_for_bit() {
        let mut dop = Dop853::new(3, settings());
        let mut y0 = vec![1.2, -0.4, 2.0];
        let (mut t, mut steps) = (0.0, 0);
        for end in [1.0, 2.0, 2.35, 5.0] {
            let expected = crate_solution(&Forced, t, end, &y0, settings()).unwrap();
            let got = ours(&mut dop, &Forced, t, end, &y0).unwrap();
            assert_same(&got, &expected);
            steps += got.len();
            y0 = got.last().unwrap().1.clone();
            t = end;
        }
        assert!(steps > 50, "{steps} steps");
        let mut scalar = Dop853::new(1, settings());
        let expected = crate_solution(&Cubic, 0.0, 30.0, &[3.0], settings()).unwrap();
        assert_same(
            &ours(&mut scalar, &Cubic, 0.0, 30.0, &[3.0]).unwrap(),
            &expected,
        );
    }

    /// Rejected steps (a first step far too large for the tolerance) follow the crate's rule,
    /// the factor after a rejection capped at 1 included.
    #[test]
    fn rejections_follow_the_crates_rule() {
        let s = Settings {
            rtol: 1e-12,
            atol: 1e-14,
            h_max: 1.0,
            h0: 1.0,
            max_steps: 10_000_000,
        };
        let mut dop = Dop853::new(3, s);
        let expected = crate_solution(&Forced, 0.0, 3.0, &[1.2, -0.4, 2.0], s).unwrap();
        assert_same(
            &ours(&mut dop, &Forced, 0.0, 3.0, &[1.2, -0.4, 2.0]).unwrap(),
            &expected,
        );
        assert!(dop.rejections() >= 3, "{} rejections", dop.rejections());
    }

    /// The crate's stiffness test stops the run after as many steps as in the crate, with the
    /// same error. (Every 100th step it compares h·√(|Σb_ik_i − k_11|² / |f(y_new) − y_11|²)
    /// with 6.1 and fires the 15th time; its quotient compares a rate with a state, so ẏ = y,
    /// where the two nearly agree, trips it.)
    #[test]
    fn the_stiffness_test_fires_as_the_crates() {
        struct Growth;
        impl ODE<f64, Vec<f64>> for Growth {
            fn diff(&self, _t: f64, y: &Vec<f64>, dydt: &mut Vec<f64>) {
                dydt[0] = y[0];
            }
        }
        let s = Settings {
            h_max: 1e-3,
            ..settings()
        };
        let mut dop = Dop853::new(1, s);
        let expected = crate_solution(&Growth, 0.0, 5.0, &[1.0], s).unwrap_err();
        let got = ours(&mut dop, &Growth, 0.0, 5.0, &[1.0]).unwrap_err();
        assert!(got.starts_with("Stiffness detected"), "{got}");
        assert_eq!(got, expected);
        // (The text holds the time and state of the stop, so equal texts are equal stops.)
        let stopped = dop.accepted().last().unwrap().0;
        assert!(stopped < 4.0, "stopped at {stopped}");
    }

    /// The closed loop of Theorem 2 on a constant inertia, over three chunks restarted from the
    /// last state: the checks' own system, step for step the crate's.
    #[test]
    fn the_closed_loop_integrates_as_with_the_crate() {
        use crate::controller::UnitingController;
        use crate::desired::Trajectory;
        use crate::verification::closed_loop::ClosedLoop;

        let (model, gains, g1, g2) = crate::verification::fixtures::two_joint_parts();
        let controller = UnitingController::new(model, &gains, g1, g2).unwrap();
        let trajectory = Trajectory::Sinusoid {
            center: vec![0.2, -0.1],
            amplitude: vec![0.5, 0.3],
            frequency: vec![0.4, 0.7],
            phase: None,
        };
        let closed = ClosedLoop::new(controller, trajectory);
        // [ξ, ξ̇, σ, ρ, ∫|s|, D]
        let mut y0 = vec![1.5, -2.0, 0.5, 0.0, 0.1, 0.2, 0.5, 4.0, 0.0, 0.0, 0.0];
        let s = Settings {
            rtol: 1e-9,
            atol: 1e-12,
            h_max: 0.1,
            h0: 1e-4,
            max_steps: 10_000_000,
        };
        let mut dop = Dop853::new(y0.len(), s);
        let mut steps = 0;
        for (t0, tf) in [(0.0, 1.0), (1.0, 2.0), (2.0, 3.0)] {
            let expected = crate_solution(&closed, t0, tf, &y0, s).unwrap();
            let got = ours(&mut dop, &closed, t0, tf, &y0).unwrap();
            assert_same(&got, &expected);
            steps += got.len();
            y0 = got.last().unwrap().1.clone();
        }
        assert!(steps > 30, "{steps} steps");
    }

    /// The step limit and a bad interval fail as the crate's do, with its text.
    #[test]
    fn failures_read_as_the_crates() {
        let s = Settings {
            max_steps: 7,
            ..settings()
        };
        let mut dop = Dop853::new(3, s);
        let expected = crate_solution(&Forced, 0.0, 3.0, &[1.2, -0.4, 2.0], s).unwrap_err();
        let got = ours(&mut dop, &Forced, 0.0, 3.0, &[1.2, -0.4, 2.0]).unwrap_err();
        assert_eq!(got, expected);
        assert!(got.starts_with("Maximum step count reached"), "{got}");
        // The steps before the failure stay readable.
        assert_eq!(dop.accepted().count(), 7);
        let bad = ours(&mut dop, &Forced, 1.0, 1.0, &[1.2, -0.4, 2.0]).unwrap_err();
        assert!(bad.starts_with("Bad input"), "{bad}");
        let zero = Settings {
            h0: 0.0,
            ..settings()
        };
        let err = Dop853::new(3, zero)
            .solve(&Forced, 0.0, 1.0, &[1.2, -0.4, 2.0])
            .unwrap_err();
        assert!(format!("{err:?}").contains("cannot be zero"), "{err:?}");
        let too_long = Settings {
            h0: 0.5,
            ..settings()
        };
        let err = Dop853::new(3, too_long)
            .solve(&Forced, 0.0, 1.0, &[1.2, -0.4, 2.0])
            .unwrap_err();
        assert!(format!("{err:?}").contains("maximum step size"), "{err:?}");
    }

    /// A NaN field rejects every step until the step size collapses, as in the crate.
    #[test]
    fn a_nan_field_fails_on_the_step_size_as_the_crates() {
        struct Nan;
        impl ODE<f64, Vec<f64>> for Nan {
            fn diff(&self, t: f64, _y: &Vec<f64>, dydt: &mut Vec<f64>) {
                dydt[0] = if t > 0.5 { f64::NAN } else { -1.0 };
            }
        }
        let mut dop = Dop853::new(1, settings());
        let expected = crate_solution(&Nan, 0.0, 2.0, &[1.0], settings()).unwrap_err();
        let got = ours(&mut dop, &Nan, 0.0, 2.0, &[1.0]).unwrap_err();
        assert_eq!(got, expected);
    }
}
