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
//!
//! Both hand every recorded sample to a [`SampleSink`] as the run goes and keep only a
//! bounded, thinned record in memory ([`kept_samples`](super::kept_samples)); the continuous
//! mode takes its samples from the solver's dense output as it steps, within a step budget
//! tied to the duration ([`SimOptions::ode_step_budget`]).

use super::controllers::Controller;
use super::error::{SetupError, SimError};
use super::options::{Mode, SimOptions};
use super::plant::Plant;
use super::record::{Discard, Recorder, SampleSink, SimResult};
use super::rk4::Rk4;
use crate::desired::{Desired, Trajectory};
use crate::error::DofMismatch;
use crate::model::ForwardDynamics;
use differential_equations::interpolate::Interpolation;
use differential_equations::prelude::*;
use differential_equations::solout::{EvenSolout, Solout};
use std::cell::RefCell;

fn check_setup<P: ForwardDynamics>(
    plant: &Plant<P>,
    controller: &dyn Controller,
    trajectory: &Trajectory,
    options: &SimOptions,
) -> Result<(Vec<f64>, Vec<f64>), SetupError> {
    let n = plant.dof();
    if controller.dof() != n {
        return Err(SetupError::Dof(DofMismatch {
            what: "controller",
            expected: n,
            found: controller.dof(),
        }));
    }
    trajectory.validate(n).map_err(SetupError::Trajectory)?;
    options.check(n)?;
    let (mut qd, mut vd, mut ad) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    trajectory.sample(0.0, &mut qd, &mut vd, &mut ad);
    let q0 = options.initial_position.clone().unwrap_or(qd);
    let v0 = options
        .initial_velocity
        .clone()
        .unwrap_or_else(|| vec![0.0; n]);
    Ok((q0, v0))
}

/// Runs the closed loop `plant` + `controller` along `trajectory`, keeping a bounded record
/// ([`SimResult::samples`]); [`simulate_into`] also streams every recorded sample.
///
/// # Errors
/// [`SimError::Setup`] for inconsistent sizes or options, [`SimError::Control`] if the
/// controller refuses a sample, [`SimError::Diverged`] if the state becomes non-finite,
/// [`SimError::Solver`] if dopri5 fails, [`SimError::StepBudget`] if it needs more steps than
/// the budget.
pub fn simulate<P: ForwardDynamics>(
    plant: &Plant<P>,
    controller: &mut dyn Controller,
    trajectory: &Trajectory,
    options: &SimOptions,
) -> Result<SimResult, SimError> {
    simulate_into(plant, controller, trajectory, options, &mut Discard)
}

/// As [`simulate`], handing every recorded sample (every `record_every`-th, and the last) to
/// `sink` as the run goes.
///
/// # Errors
/// As [`simulate`], and [`SimError::Sink`] if the sink fails (the run stops there).
pub fn simulate_into<P: ForwardDynamics>(
    plant: &Plant<P>,
    controller: &mut dyn Controller,
    trajectory: &Trajectory,
    options: &SimOptions,
    sink: &mut dyn SampleSink,
) -> Result<SimResult, SimError> {
    match options.mode {
        Mode::Sampled { substeps } => simulate_sampled(
            plant,
            controller,
            trajectory,
            options,
            substeps.max(1),
            sink,
        ),
        Mode::Continuous { rtol, atol } => {
            simulate_continuous(plant, controller, trajectory, options, rtol, atol, sink)
        }
    }
}

fn sink_error(t: f64, e: &std::io::Error) -> SimError {
    SimError::Sink {
        t,
        kind: e.kind(),
        message: e.to_string(),
    }
}

fn simulate_sampled<P: ForwardDynamics>(
    plant: &Plant<P>,
    controller: &mut dyn Controller,
    trajectory: &Trajectory,
    options: &SimOptions,
    substeps: usize,
    sink: &mut dyn SampleSink,
) -> Result<SimResult, SimError> {
    let (mut q, mut v) = check_setup(plant, controller, trajectory, options)?;
    let n = plant.dof();
    let dt = 1.0 / options.rate;
    let h = dt / substeps as f64;
    let mut rk4 = Rk4::new(plant);
    let mut rec = Recorder::new(n, options);
    let (mut qd, mut vd, mut ad) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut cmd, mut applied) = (vec![0.0; n], vec![0.0; n]);
    let mut clipped = vec![false; n];
    let total = options.periods();
    for k in 0..=total {
        let t = k as f64 * dt;
        trajectory.sample(t, &mut qd, &mut vd, &mut ad);
        controller
            .step(t, &q, &v, Desired::new(&qd, &vd, &ad), dt, &mut cmd)
            .map_err(|error| SimError::Control { t, error })?;
        plant.saturate(&cmd, &mut applied, &mut clipped);
        let lyap = controller.lyapunov(&q, dt);
        rec.push(
            t, &q, &v, &qd, controller, &cmd, &applied, &clipped, lyap, sink,
        )
        .map_err(|e| sink_error(t, &e))?;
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
    let t_end = rec.last_time();
    rec.finish(controller.name(), plant.torque_limit(), sink)
        .map_err(|e| sink_error(t_end, &e))
}

/// The continuous closed loop, state [q, v, x_controller], for dopri5.
struct ContinuousLoop<'a, P: ForwardDynamics> {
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
    clipped: Vec<bool>,
    tmp: Vec<f64>,
    acc: Vec<f64>,
    rate: Vec<f64>,
    state: Vec<f64>,
}

impl<P: ForwardDynamics> ODE<f64, Vec<f64>> for ContinuousLoop<'_, P> {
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
        self.plant.saturate(&s.cmd, &mut s.applied, &mut s.clipped);
        self.plant
            .acceleration(&mut s.ws, q, v, &s.applied, &mut s.tmp, &mut s.acc);
        dydt[..n].copy_from_slice(v);
        dydt[n..2 * n].copy_from_slice(&s.acc);
        dydt[2 * n..].copy_from_slice(&s.rate);
    }
}

/// The even sample grid of the continuous mode, handed to the recorder as the solver steps
/// (nothing accumulates in the solver's solution but the sample in hand, which the grid may
/// still replace by the exact final time).
struct Streaming<'s, 'a, P: ForwardDynamics> {
    grid: EvenSolout<f64>,
    sys: &'s ContinuousLoop<'a, P>,
    recorder: Recorder,
    sink: &'s mut dyn SampleSink,
    dt: f64,
    failure: Option<SimError>,
}

impl<P: ForwardDynamics> Streaming<'_, '_, P> {
    /// Records one sample of the state y at t: the controller's output there, the saturation,
    /// the monitors.
    fn sample(&mut self, t: f64, y: &[f64]) -> Result<(), SimError> {
        let n = self.sys.plant.dof();
        let (q, rest) = y.split_at(n);
        let (v, x) = rest.split_at(n);
        if !y.iter().all(|x| x.is_finite()) {
            return Err(SimError::Diverged { t });
        }
        let mut c = self.sys.controller.borrow_mut();
        let controller: &mut dyn Controller = &mut **c;
        let mut s = self.sys.scratch.borrow_mut();
        let s = &mut *s;
        for (dst, src) in s.state.iter_mut().zip(x) {
            *dst = src.max(0.0);
        }
        self.sys
            .trajectory
            .sample(t, &mut s.qd, &mut s.vd, &mut s.ad);
        controller
            .set_state(&s.state)
            .and_then(|()| {
                controller.evaluate(
                    t,
                    q,
                    v,
                    Desired::new(&s.qd, &s.vd, &s.ad),
                    &mut s.cmd,
                    &mut s.rate,
                )
            })
            .map_err(|error| SimError::Control { t, error })?;
        self.sys
            .plant
            .saturate(&s.cmd, &mut s.applied, &mut s.clipped);
        let lyap = controller.lyapunov(q, self.dt);
        self.recorder
            .push(
                t, q, v, &s.qd, controller, &s.cmd, &s.applied, &s.clipped, lyap, self.sink,
            )
            .map_err(|e| sink_error(t, &e))
    }

    /// Records every sample of `solution` but the last.
    fn drain(&mut self, solution: &mut Solution<f64, Vec<f64>>) -> Result<(), SimError> {
        let keep = solution.t.len().saturating_sub(1);
        let ts: Vec<f64> = solution.t.drain(..keep).collect();
        for (t, y) in ts
            .into_iter()
            .zip(solution.y.drain(..keep).collect::<Vec<_>>())
        {
            self.sample(t, &y)?;
        }
        Ok(())
    }
}

impl<P: ForwardDynamics> Solout<f64, Vec<f64>> for Streaming<'_, '_, P> {
    fn solout<I>(
        &mut self,
        t_curr: f64,
        t_prev: f64,
        y_curr: &Vec<f64>,
        y_prev: &Vec<f64>,
        interpolator: &mut I,
        solution: &mut Solution<f64, Vec<f64>>,
    ) -> ControlFlag<f64, Vec<f64>>
    where
        I: Interpolation<f64, Vec<f64>> + ?Sized,
    {
        let flag = self
            .grid
            .solout(t_curr, t_prev, y_curr, y_prev, interpolator, solution);
        if self.failure.is_none()
            && let Err(e) = self.drain(solution)
        {
            self.failure = Some(e);
        }
        if self.failure.is_some() || self.sys.failure.borrow().is_some() {
            return ControlFlag::Terminate;
        }
        flag
    }
}

/// A solout lent to the solver, so that the recorder inside comes back after the solve.
struct ByRef<'r, S>(&'r mut S);

impl<S: Solout<f64, Vec<f64>>> Solout<f64, Vec<f64>> for ByRef<'_, S> {
    fn solout<I>(
        &mut self,
        t_curr: f64,
        t_prev: f64,
        y_curr: &Vec<f64>,
        y_prev: &Vec<f64>,
        interpolator: &mut I,
        solution: &mut Solution<f64, Vec<f64>>,
    ) -> ControlFlag<f64, Vec<f64>>
    where
        I: Interpolation<f64, Vec<f64>> + ?Sized,
    {
        self.0
            .solout(t_curr, t_prev, y_curr, y_prev, interpolator, solution)
    }
}

#[allow(clippy::too_many_arguments)]
fn simulate_continuous<P: ForwardDynamics>(
    plant: &Plant<P>,
    controller: &mut dyn Controller,
    trajectory: &Trajectory,
    options: &SimOptions,
    rtol: f64,
    atol: f64,
    sink: &mut dyn SampleSink,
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
    let tf = options.periods() as f64 * dt;
    let z = || vec![0.0; n];
    let sys = ContinuousLoop {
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
            clipped: vec![false; n],
            tmp: z(),
            acc: z(),
            rate: vec![0.0; m],
            state: vec![0.0; m],
        }),
        failure: RefCell::new(None),
    };
    let budget = options.ode_step_budget();
    let mut stream = Streaming {
        grid: EvenSolout::new(dt, 0.0, tf),
        sys: &sys,
        recorder: Recorder::new(n, options),
        sink,
        dt,
        failure: None,
    };
    let solved = IVP::ode(&sys, 0.0, tf, y0)
        .method(
            ExplicitRungeKutta::dopri5()
                .rtol(rtol)
                .atol(atol)
                .max_steps(budget),
        )
        .solout(ByRef(&mut stream))
        .solve();
    if let Some(e) = sys.failure.borrow_mut().take() {
        return Err(e);
    }
    if let Some(e) = stream.failure.take() {
        return Err(e);
    }
    let mut solution = match solved {
        Ok(solution) => solution,
        Err(differential_equations::error::Error::MaxSteps { t, .. }) => {
            return Err(SimError::StepBudget { t, steps: budget });
        }
        Err(e) => return Err(SimError::Solver(format!("{e:?}"))),
    };
    // The sample the grid held back: the final one.
    let (ts, ys) = (
        std::mem::take(&mut solution.t),
        std::mem::take(&mut solution.y),
    );
    for (t, y) in ts.into_iter().zip(ys) {
        stream.sample(t, &y)?;
    }
    let Streaming { recorder, sink, .. } = stream;
    let t_end = recorder.last_time();
    let name = sys.controller.borrow().name().to_owned();
    recorder
        .finish(&name, plant.torque_limit(), sink)
        .map_err(|e| sink_error(t_end, &e))
}
