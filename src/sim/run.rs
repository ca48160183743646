//! The closed loop plant + controller along a desired trajectory, in two modes.
//!
//! - **Sampled** ([`Mode::Sampled`]): the controller runs at a fixed rate; its torque is held
//!   over the period (zero-order hold); σ and ρ are advanced by the controller's own
//!   [`Controller::step`] (the windows' exact update with E frozen at the sample); the plant is
//!   integrated between samples by [`Rk4`] with `substeps` fixed steps per period.
//! - **Continuous** ([`Mode::Continuous`]): the controller's internal state is integrated with
//!   the plant by Dormand–Prince 5(4) (`differential-equations`' dopri5) at the given
//!   tolerances, the torque evaluated at every stage; samples are taken on an even grid of
//!   period 1/rate.
//!
//! Both saturate the commanded torque per joint at the plant's limits before applying it and
//! account the time spent saturated (in continuous mode on the sample grid: a sample saturated
//! counts one period), and run the controller's Lyapunov monitors at every sample.

use super::controllers::{Controller, LyapunovSample};
use super::plant::{ForwardDynamics, Plant};
use super::rk4::Rk4;
use super::trajectory::Trajectory;
use crate::controller::{ControlError, Desired};
use differential_equations::prelude::*;
use serde::Serialize;
use std::cell::RefCell;

/// How the loop is integrated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mode {
    /// Controller at a fixed rate, zero-order hold, RK4 with `substeps` steps per period.
    Sampled {
        /// RK4 steps per control period (≥ 1).
        substeps: usize,
    },
    /// Controller and plant integrated together by dopri5.
    Continuous {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
}

/// What to simulate besides the plant and the controller.
#[derive(Clone, Debug, PartialEq)]
pub struct SimOptions {
    /// Integration mode.
    pub mode: Mode,
    /// Control (sampled) or sampling (continuous) rate (Hz).
    pub rate: f64,
    /// Final time (s).
    pub duration: f64,
    /// q(0); `None`: the desired position at t = 0.
    pub initial_position: Option<Vec<f64>>,
    /// v(0); `None`: zero.
    pub initial_velocity: Option<Vec<f64>>,
    /// Keep every `record_every`-th sample in the record (≥ 1; the summary uses every sample).
    pub record_every: usize,
    /// Converged if max |ξ̃_i| at the end is below this (rad).
    pub convergence_tolerance: f64,
    /// Relative tolerance of the sampled decrease check of U (see [`LyapunovSummary`]).
    pub lyapunov_rel_tol: f64,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            mode: Mode::Sampled { substeps: 1 },
            rate: 1000.0,
            duration: 1.0,
            initial_position: None,
            initial_velocity: None,
            record_every: 1,
            convergence_tolerance: 1e-3,
            lyapunov_rel_tol: 0.05,
        }
    }
}

/// One recorded sample (per-joint vectors; NaN where the controller has no such quantity).
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// q.
    pub q: Vec<f64>,
    /// v.
    pub v: Vec<f64>,
    /// q_d.
    pub q_d: Vec<f64>,
    /// σ.
    pub sigma: Vec<f64>,
    /// ρ.
    pub rho: Vec<f64>,
    /// E_σ.
    pub e_sigma: Vec<f64>,
    /// E_ρ.
    pub e_rho: Vec<f64>,
    /// Commanded torque.
    pub commanded: Vec<f64>,
    /// Applied (saturated) torque.
    pub applied: Vec<f64>,
    /// U = ½ sᵀ M s (NaN without a Lyapunov function).
    pub storage: f64,
}

/// The Lyapunov monitors along the run.
///
/// Two checks per sample on a controller with a Lyapunov function: the pointwise inequality
/// (17) of Lemma 4 on the controller's output (which holds whenever the global controller
/// satisfies the sector condition), and its sampled counterpart on the *actual* trajectory of
/// the plant, U(t_k) − U(t_{k−1}) ≤ ∫ −sᵀ E_ρ H1 s dt (trapezoid), within `lyapunov_rel_tol`
/// times the size of the terms: this one fails where the plant differs from the controller's
/// model (payload, friction) or the torque is saturated. The downstream bounds of Lemma 1 are
/// checked too. A violation counts one per failing check.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct LyapunovSummary {
    /// Samples checked.
    pub checked: usize,
    /// Failed checks, all kinds.
    pub violations: usize,
    /// The smallest margin seen (negative: a violation), `null` if nothing was checked.
    pub worst_margin: Option<f64>,
    /// Failures of the pointwise (17).
    pub pointwise_violations: usize,
    /// Failures of the sampled decrease of U along the plant's trajectory.
    pub decrease_violations: usize,
    /// Failures of the downstream bounds.
    pub downstream_violations: usize,
}

/// The summary of a run (the keys of `summary.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// The controller's name.
    pub controller: String,
    /// Simulated time (s).
    pub duration: f64,
    /// Samples simulated.
    pub samples: usize,
    /// max_i |ξ̃_i| at the end (rad).
    pub final_error_max: f64,
    /// |ξ̃_i| at the end, per joint.
    pub final_error: Vec<f64>,
    /// The tolerance of `converged` (rad).
    pub convergence_tolerance: f64,
    /// `final_error_max < convergence_tolerance`.
    pub converged: bool,
    /// max |commanded torque| per joint (N·m).
    pub max_abs_torque: Vec<f64>,
    /// max |applied torque| per joint (N·m).
    pub max_abs_applied_torque: Vec<f64>,
    /// Torque limits per joint, `null` if unsaturated.
    pub torque_limit: Option<Vec<f64>>,
    /// Time during which at least one joint was saturated (s).
    pub saturation_time: f64,
    /// Time each joint was saturated (s).
    pub saturation_time_per_joint: Vec<f64>,
    /// max σ_i over the run (NaN → null without σ).
    pub sigma_max: Vec<Option<f64>>,
    /// max ρ_i.
    pub rho_max: Vec<Option<f64>>,
    /// σ_i at the end.
    pub sigma_final: Vec<Option<f64>>,
    /// ρ_i at the end.
    pub rho_final: Vec<Option<f64>>,
    /// min E_ρ,i over the run.
    pub e_rho_min: Vec<Option<f64>>,
    /// The Lyapunov monitors.
    pub lyapunov: LyapunovSummary,
}

/// A finished run: the recorded samples and the summary.
#[derive(Clone, Debug)]
pub struct SimResult {
    /// Every `record_every`-th sample, and the last.
    pub samples: Vec<Sample>,
    /// The summary over every sample.
    pub summary: Summary,
}

/// Why a run failed.
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// Sizes or options are inconsistent.
    Setup(String),
    /// The controller refused a call (time of the sample).
    Control {
        /// Time (s).
        t: f64,
        /// The error.
        error: ControlError,
    },
    /// The plant's state became non-finite (time).
    Diverged {
        /// Time (s).
        t: f64,
    },
    /// The ODE solver failed.
    Solver(String),
}

impl std::fmt::Display for SimError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SimError::Setup(m) => write!(f, "simulation setup: {m}"),
            SimError::Control { t, error } => write!(f, "controller at t = {t} s: {error}"),
            SimError::Diverged { t } => write!(f, "the plant state diverged at t = {t} s"),
            SimError::Solver(m) => write!(f, "ODE solver: {m}"),
        }
    }
}

impl std::error::Error for SimError {}

/// Accumulates the record and the summary sample by sample.
struct Recorder {
    n: usize,
    options: SimOptions,
    period: f64,
    samples: Vec<Sample>,
    count: usize,
    max_cmd: Vec<f64>,
    max_applied: Vec<f64>,
    sat_time: f64,
    sat_joint: Vec<f64>,
    sigma_max: Vec<f64>,
    rho_max: Vec<f64>,
    e_rho_min: Vec<f64>,
    last: Option<Sample>,
    lyap: LyapunovSummary,
    worst: f64,
    previous: Option<LyapunovSample>,
    // s and the commanded torque at the previous sample, for the hold slack.
    prev_s: Vec<f64>,
    prev_cmd: Vec<f64>,
    prev_clipped: u64,
    /// The saturated joints of the previous sample, whose torque acted over the period since.
    held_clipped: u64,
    s_now: Vec<f64>,
}

fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() {
        b
    } else if b.is_nan() {
        a
    } else {
        a.max(b)
    }
}

fn nan_min(a: f64, b: f64) -> f64 {
    if a.is_nan() {
        b
    } else if b.is_nan() {
        a
    } else {
        a.min(b)
    }
}

impl Recorder {
    fn new(n: usize, options: &SimOptions) -> Self {
        let nan = || vec![f64::NAN; n];
        Self {
            n,
            options: options.clone(),
            period: 1.0 / options.rate,
            samples: Vec::new(),
            count: 0,
            max_cmd: vec![0.0; n],
            max_applied: vec![0.0; n],
            sat_time: 0.0,
            sat_joint: vec![0.0; n],
            sigma_max: nan(),
            rho_max: nan(),
            e_rho_min: nan(),
            last: None,
            lyap: LyapunovSummary::default(),
            worst: f64::INFINITY,
            previous: None,
            prev_s: vec![0.0; n],
            prev_cmd: vec![0.0; n],
            prev_clipped: 0,
            held_clipped: 0,
            s_now: vec![0.0; n],
        }
    }

    /// Lyapunov bookkeeping of one sample (`s`: the controller's sliding variable).
    fn lyapunov(
        &mut self,
        sample: Option<LyapunovSample>,
        s: Option<&[f64]>,
        commanded: &[f64],
        clipped: u64,
        dt: f64,
    ) {
        let (Some(now), Some(s)) = (sample, s) else {
            self.previous = None;
            return;
        };
        self.s_now.copy_from_slice(s);
        self.lyap.checked += 1;
        let up = now.upstream;
        self.worst = self.worst.min(up.margin);
        if !up.holds() {
            self.lyap.pointwise_violations += 1;
        }
        if !now.downstream_holds {
            self.lyap.downstream_violations += 1;
        }
        self.worst = self.worst.min(now.downstream_margin);
        if let Some(prev) = self.previous {
            let p = prev.upstream;
            let increment = up.value - p.value;
            let allowed = 0.5 * dt * (p.bound + up.bound);
            // Size of the terms: the two bounds' magnitudes and the rate terms' (|s||v|).
            let size = 0.5 * dt * (p.tolerance + up.tolerance) / MONITOR_SCALE
                + 0.5 * dt * (p.bound.abs() + up.bound.abs());
            // Along the plant, U̇ = sᵀ(τ_applied − τ_model(t)) − sᵀ(plant − model terms); on the
            // nominal model the held torque differs from the one the law would give at t by
            // at most the change of the commanded torque over the period: that hold slack,
            // ½ dt Σ (|s_k| + |s_k−1|) |τ_k − τ_k−1|, is allowed twice over (the law's torque
            // need not move monotonically within a period).
            // A joint saturated at either sample gets no hold slack: there the gap between the
            // applied and the law's torque is the saturation's, which the check must report.
            let either = clipped | self.prev_clipped;
            let hold: f64 = (0..self.n)
                .filter(|&j| j >= 64 || either & (1 << j) == 0)
                .map(|j| {
                    0.5 * dt
                        * (self.s_now[j].abs() + self.prev_s[j].abs())
                        * (commanded[j] - self.prev_cmd[j]).abs()
                })
                .sum();
            let tolerance = 2.0 * hold
                + self.options.lyapunov_rel_tol * size
                + 1e-12 * (up.value.abs() + p.value.abs())
                + U_FLOOR
                + 1e-300;
            let margin = allowed - increment;
            self.worst = self.worst.min(margin);
            if margin < -tolerance {
                self.lyap.decrease_violations += 1;
            }
        }
        self.previous = Some(now);
        self.prev_s.copy_from_slice(&self.s_now);
        self.prev_cmd.copy_from_slice(commanded);
        self.prev_clipped = clipped;
    }

    #[allow(clippy::too_many_arguments)]
    fn push(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        qd: &[f64],
        ctrl: &dyn Controller,
        commanded: &[f64],
        applied: &[f64],
        clipped: u64,
        lyap: Option<LyapunovSample>,
    ) {
        let n = self.n;
        let tel = ctrl.telemetry();
        let get = |x: Option<&[f64]>| x.map_or_else(|| vec![f64::NAN; n], <[f64]>::to_vec);
        let storage = lyap.map_or(f64::NAN, |l| l.upstream.value);
        self.lyapunov(lyap, tel.s, commanded, clipped, self.period);
        // A period counts as saturated when the torque held over it, the previous sample's, was
        // clipped: the last sample's torque acts over no period and is not counted.
        let held = std::mem::replace(&mut self.held_clipped, clipped);
        for j in 0..n {
            self.max_cmd[j] = self.max_cmd[j].max(commanded[j].abs());
            self.max_applied[j] = self.max_applied[j].max(applied[j].abs());
            if j < 64 && held & (1 << j) != 0 {
                self.sat_joint[j] += self.period;
            }
        }
        if held != 0 {
            self.sat_time += self.period;
        }
        let sample = Sample {
            t,
            q: q.to_vec(),
            v: v.to_vec(),
            q_d: qd.to_vec(),
            sigma: get(tel.sigma),
            rho: get(tel.rho),
            e_sigma: get(tel.e_sigma),
            e_rho: get(tel.e_rho),
            commanded: commanded.to_vec(),
            applied: applied.to_vec(),
            storage,
        };
        for j in 0..n {
            self.sigma_max[j] = nan_max(self.sigma_max[j], sample.sigma[j]);
            self.rho_max[j] = nan_max(self.rho_max[j], sample.rho[j]);
            self.e_rho_min[j] = nan_min(self.e_rho_min[j], sample.e_rho[j]);
        }
        if self.count.is_multiple_of(self.options.record_every.max(1)) {
            self.samples.push(sample.clone());
        }
        self.count += 1;
        self.last = Some(sample);
    }

    fn finish(mut self, name: &str, torque_limit: Option<&[f64]>) -> SimResult {
        let last = self.last.take().expect("at least one sample");
        if self.samples.last().map(|s| s.t) != Some(last.t) {
            self.samples.push(last.clone());
        }
        let opt = |x: &[f64]| -> Vec<Option<f64>> {
            x.iter().map(|v| (!v.is_nan()).then_some(*v)).collect()
        };
        let final_error: Vec<f64> = (0..self.n)
            .map(|j| (last.q[j] - last.q_d[j]).abs())
            .collect();
        let final_error_max = final_error.iter().copied().fold(0.0, f64::max);
        self.lyap.violations = self.lyap.pointwise_violations
            + self.lyap.decrease_violations
            + self.lyap.downstream_violations;
        self.lyap.worst_margin = (self.lyap.checked > 0).then_some(self.worst);
        let summary = Summary {
            controller: name.to_owned(),
            duration: self.options.duration,
            samples: self.count,
            final_error_max,
            final_error,
            convergence_tolerance: self.options.convergence_tolerance,
            converged: final_error_max < self.options.convergence_tolerance,
            max_abs_torque: self.max_cmd,
            max_abs_applied_torque: self.max_applied,
            torque_limit: torque_limit.map(<[f64]>::to_vec),
            saturation_time: self.sat_time,
            saturation_time_per_joint: self.sat_joint,
            sigma_max: opt(&self.sigma_max),
            rho_max: opt(&self.rho_max),
            sigma_final: opt(&last.sigma),
            rho_final: opt(&last.rho),
            e_rho_min: opt(&self.e_rho_min),
            lyapunov: self.lyap,
        };
        SimResult {
            samples: self.samples,
            summary,
        }
    }
}

/// Below this U (J) increments are rounding: the absolute floor of the decrease check.
const U_FLOOR: f64 = 1e-20;

/// The monitors' tolerance is `MONITOR_REL_TOL × size`; dividing by it recovers the size.
const MONITOR_SCALE: f64 = 1e-9;

fn check_setup<P: ForwardDynamics>(
    plant: &Plant<P>,
    controller: &dyn Controller,
    trajectory: &Trajectory,
    options: &SimOptions,
) -> Result<(Vec<f64>, Vec<f64>), SimError> {
    let n = plant.dof();
    if controller.dof() != n {
        return Err(SimError::Setup(format!(
            "the controller has {} joints, the plant {n}",
            controller.dof()
        )));
    }
    trajectory.validate(n).map_err(SimError::Setup)?;
    if !(options.rate.is_finite() && options.rate > 0.0) {
        return Err(SimError::Setup(format!(
            "rate {} must be > 0",
            options.rate
        )));
    }
    if !(options.duration.is_finite() && options.duration > 0.0) {
        return Err(SimError::Setup(format!(
            "duration {} must be > 0",
            options.duration
        )));
    }
    check_periods(options.duration, options.rate).map_err(SimError::Setup)?;
    let (mut qd, mut vd, mut ad) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    trajectory.sample(0.0, &mut qd, &mut vd, &mut ad);
    let q0 = options.initial_position.clone().unwrap_or(qd);
    let v0 = options
        .initial_velocity
        .clone()
        .unwrap_or_else(|| vec![0.0; n]);
    for (what, x) in [("initial_position", &q0), ("initial_velocity", &v0)] {
        if x.len() != n || !x.iter().all(|v| v.is_finite()) {
            return Err(SimError::Setup(format!(
                "{what} needs {n} finite values, has {}",
                x.len()
            )));
        }
    }
    Ok((q0, v0))
}

/// Runs the closed loop `plant` + `controller` along `trajectory`.
///
/// # Errors
/// [`SimError::Setup`] for inconsistent sizes or options, [`SimError::Control`] if the
/// controller refuses a sample, [`SimError::Diverged`] if the state becomes non-finite,
/// [`SimError::Solver`] if dopri5 fails.
pub fn simulate<P: ForwardDynamics>(
    plant: &Plant<P>,
    controller: &mut dyn Controller,
    trajectory: &Trajectory,
    options: &SimOptions,
) -> Result<SimResult, SimError> {
    match options.mode {
        Mode::Sampled { substeps } => {
            simulate_sampled(plant, controller, trajectory, options, substeps.max(1))
        }
        Mode::Continuous { rtol, atol } => {
            simulate_continuous(plant, controller, trajectory, options, rtol, atol)
        }
    }
}

/// The most control periods one run may have (the record grows with them).
pub const MAX_PERIODS: f64 = 1e8;

/// Checks that `duration` is a whole number of control periods at `rate`, between 1 and
/// [`MAX_PERIODS`] (a fraction would silently change the simulated time).
///
/// # Errors
/// A message saying which condition fails.
pub fn check_periods(duration: f64, rate: f64) -> Result<(), String> {
    let periods = duration * rate;
    let whole = (periods - periods.round()).abs() <= 1e-9 * periods.max(1.0);
    if (1.0 - 1e-9..=MAX_PERIODS).contains(&periods) && whole {
        Ok(())
    } else {
        Err(format!(
            "{duration} s at {rate} Hz is {periods} control periods: it must be a whole number \
             from 1 to {MAX_PERIODS:e}"
        ))
    }
}

fn steps(options: &SimOptions) -> usize {
    (options.duration * options.rate).round() as usize
}

fn simulate_sampled<P: ForwardDynamics>(
    plant: &Plant<P>,
    controller: &mut dyn Controller,
    trajectory: &Trajectory,
    options: &SimOptions,
    substeps: usize,
) -> Result<SimResult, SimError> {
    let (mut q, mut v) = check_setup(plant, controller, trajectory, options)?;
    let n = plant.dof();
    let dt = 1.0 / options.rate;
    let h = dt / substeps as f64;
    let mut rk4 = Rk4::new(plant);
    let mut rec = Recorder::new(n, options);
    let (mut qd, mut vd, mut ad) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut cmd, mut applied) = (vec![0.0; n], vec![0.0; n]);
    let total = steps(options);
    for k in 0..=total {
        let t = k as f64 * dt;
        trajectory.sample(t, &mut qd, &mut vd, &mut ad);
        controller
            .step(t, &q, &v, Desired::new(&qd, &vd, &ad), dt, &mut cmd)
            .map_err(|error| SimError::Control { t, error })?;
        let clipped = plant.saturate(&cmd, &mut applied);
        let lyap = controller.lyapunov(&q, dt);
        rec.push(t, &q, &v, &qd, controller, &cmd, &applied, clipped, lyap);
        if k == total {
            break;
        }
        for _ in 0..substeps {
            rk4.step(plant, &mut q, &mut v, &applied, h);
        }
        if !q.iter().chain(&v).all(|x| x.is_finite()) {
            return Err(SimError::Diverged { t: t + dt });
        }
    }
    Ok(rec.finish(controller.name(), plant.torque_limit()))
}

/// The continuous closed loop, state [q, v, x_controller], for dopri5.
struct ClosedLoop<'a, P: ForwardDynamics> {
    plant: &'a Plant<P>,
    controller: RefCell<&'a mut dyn Controller>,
    trajectory: &'a Trajectory,
    scratch: RefCell<Scratch<P>>,
    failure: RefCell<Option<SimError>>,
}

struct Scratch<P: ForwardDynamics> {
    ws: P::Workspace,
    qd: Vec<f64>,
    vd: Vec<f64>,
    ad: Vec<f64>,
    cmd: Vec<f64>,
    applied: Vec<f64>,
    tmp: Vec<f64>,
    acc: Vec<f64>,
    rate: Vec<f64>,
    state: Vec<f64>,
}

impl<P: ForwardDynamics> ODE<f64, Vec<f64>> for ClosedLoop<'_, P> {
    fn diff(&self, t: f64, y: &Vec<f64>, dydt: &mut Vec<f64>) {
        let n = self.plant.dof();
        let mut c = self.controller.borrow_mut();
        let mut s = self.scratch.borrow_mut();
        let s = &mut *s;
        let (q, rest) = y.split_at(n);
        let (v, x) = rest.split_at(n);
        // σ, ρ ≥ 0 is invariant; clamp rounding below 0.
        for (dst, src) in s.state.iter_mut().zip(x) {
            *dst = src.max(0.0);
        }
        self.trajectory.sample(t, &mut s.qd, &mut s.vd, &mut s.ad);
        let result = c.set_state(&s.state).and_then(|()| {
            c.evaluate(
                t,
                q,
                v,
                Desired::new(&s.qd, &s.vd, &s.ad),
                &mut s.cmd,
                &mut s.rate,
            )
        });
        if let Err(error) = result {
            self.failure
                .borrow_mut()
                .get_or_insert(SimError::Control { t, error });
            dydt.fill(0.0);
            return;
        }
        self.plant.saturate(&s.cmd, &mut s.applied);
        self.plant
            .acceleration(&mut s.ws, q, v, &s.applied, &mut s.tmp, &mut s.acc);
        dydt[..n].copy_from_slice(v);
        dydt[n..2 * n].copy_from_slice(&s.acc);
        dydt[2 * n..].copy_from_slice(&s.rate);
    }
}

fn simulate_continuous<P: ForwardDynamics>(
    plant: &Plant<P>,
    controller: &mut dyn Controller,
    trajectory: &Trajectory,
    options: &SimOptions,
    rtol: f64,
    atol: f64,
) -> Result<SimResult, SimError> {
    let (q0, v0) = check_setup(plant, controller, trajectory, options)?;
    let n = plant.dof();
    let m = controller.state_len();
    let mut y0 = q0;
    y0.extend(&v0);
    let mut x0 = vec![0.0; m];
    controller.state(&mut x0);
    y0.extend(&x0);
    let dt = 1.0 / options.rate;
    let tf = steps(options) as f64 * dt;
    let z = || vec![0.0; n];
    let sys = ClosedLoop {
        plant,
        controller: RefCell::new(controller),
        trajectory,
        scratch: RefCell::new(Scratch {
            ws: plant.model().workspace(),
            qd: z(),
            vd: z(),
            ad: z(),
            cmd: z(),
            applied: z(),
            tmp: z(),
            acc: z(),
            rate: vec![0.0; m],
            state: vec![0.0; m],
        }),
        failure: RefCell::new(None),
    };
    let solution = IVP::ode(&sys, 0.0, tf, y0)
        .method(
            ExplicitRungeKutta::dopri5()
                .rtol(rtol)
                .atol(atol)
                .max_steps(100_000_000),
        )
        .even(dt)
        .solve()
        .map_err(|e| SimError::Solver(format!("{e:?}")))?;
    if let Some(e) = sys.failure.borrow_mut().take() {
        return Err(e);
    }
    let ClosedLoop {
        controller,
        scratch,
        ..
    } = sys;
    let controller = controller.into_inner();
    let mut s = scratch.into_inner();
    let mut rec = Recorder::new(n, options);
    for (t, y) in solution.t.iter().zip(&solution.y) {
        let (q, rest) = y.split_at(n);
        let (v, x) = rest.split_at(n);
        if !y.iter().all(|x| x.is_finite()) {
            return Err(SimError::Diverged { t: *t });
        }
        for (dst, src) in s.state.iter_mut().zip(x) {
            *dst = src.max(0.0);
        }
        trajectory.sample(*t, &mut s.qd, &mut s.vd, &mut s.ad);
        controller
            .set_state(&s.state)
            .and_then(|()| {
                controller.evaluate(
                    *t,
                    q,
                    v,
                    Desired::new(&s.qd, &s.vd, &s.ad),
                    &mut s.cmd,
                    &mut s.rate,
                )
            })
            .map_err(|error| SimError::Control { t: *t, error })?;
        let clipped = plant.saturate(&s.cmd, &mut s.applied);
        let lyap = controller.lyapunov(q, dt);
        rec.push(
            *t, q, v, &s.qd, controller, &s.cmd, &s.applied, clipped, lyap,
        );
    }
    Ok(rec.finish(controller.name(), plant.torque_limit()))
}
