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

use super::controllers::Controller;
use super::error::{SetupError, SimError};
use super::options::{Mode, SimOptions};
use super::plant::Plant;
use super::record::{Recorder, SimResult};
use super::rk4::Rk4;
use crate::desired::{Desired, Trajectory};
use crate::error::DofMismatch;
use crate::model::ForwardDynamics;
use differential_equations::prelude::*;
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
        rec.push(t, &q, &v, &qd, controller, &cmd, &applied, &clipped, lyap);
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
    let ContinuousLoop {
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
        plant.saturate(&s.cmd, &mut s.applied, &mut s.clipped);
        let lyap = controller.lyapunov(q, dt);
        rec.push(
            *t, q, v, &s.qd, controller, &s.cmd, &s.applied, &s.clipped, lyap,
        );
    }
    Ok(rec.finish(controller.name(), plant.torque_limit()))
}
