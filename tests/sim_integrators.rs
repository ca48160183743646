//! The sampled mode's fixed-step RK4 against Dormand–Prince (dopri5 of differential-equations,
//! tight tolerances), the two simulation modes against each other, and the saturation
//! accounting.

use ava_control::app::shipped_robot;
use ava_control::controller::{ControlError, Desired};
use ava_control::desired::Trajectory;
use ava_control::dynamics::TreeModel;
use ava_control::sim::{Controller, Mode, Payload, Plant, Rk4, SimOptions, simulate, with_payload};
use differential_equations::prelude::*;
use std::cell::RefCell;

/// The plant under a constant torque, for dopri5.
struct Held<'a> {
    plant: &'a Plant<TreeModel>,
    tau: Vec<f64>,
    ws: RefCell<ava_control::dynamics::TreeWorkspace>,
}

impl ODE<f64, Vec<f64>> for Held<'_> {
    fn diff(&self, _t: f64, y: &Vec<f64>, dydt: &mut Vec<f64>) {
        let n = self.plant.dof();
        let mut scratch = vec![0.0; n];
        let mut a = vec![0.0; n];
        self.plant.acceleration(
            &mut self.ws.borrow_mut(),
            &y[..n],
            &y[n..],
            &self.tau,
            &mut scratch,
            &mut a,
        );
        dydt[..n].copy_from_slice(&y[n..]);
        dydt[n..].copy_from_slice(&a);
    }
}

fn ur5_plant_with_payload_and_friction() -> Plant<TreeModel> {
    let model = shipped_robot("ur5").unwrap();
    let payload = Payload {
        joint: "wrist_3_joint".into(),
        mass: 2.0,
        offset: [0.0, 0.1, 0.05],
    };
    Plant::new(with_payload(&model, &payload).unwrap())
        .with_friction(vec![0.5; 6])
        .unwrap()
}

/// RK4 at h = 1 ms matches dopri5 (rtol = atol = 1e-12) on 0.5 s of the UR5 with payload and
/// friction falling under a constant torque, to 1e-8 rad and rad/s.
#[test]
fn rk4_matches_dopri5_on_a_short_run() {
    let plant = ur5_plant_with_payload_and_friction();
    let tau = vec![5.0, -20.0, 3.0, 1.0, -0.5, 0.1];
    let q0 = vec![0.1, -1.0, 1.0, -1.5, -1.5, 0.2];
    let v0 = vec![0.0, 0.2, -0.1, 0.0, 0.3, 0.0];
    let (h, steps) = (1e-3, 500);
    let mut rk4 = Rk4::new(&plant);
    let (mut q, mut v) = (q0.clone(), v0.clone());
    for _ in 0..steps {
        rk4.step(&plant, &mut q, &mut v, &tau, h);
    }
    let sys = Held {
        plant: &plant,
        tau,
        ws: RefCell::new(plant.model().new_workspace()),
    };
    let mut y0 = q0;
    y0.extend(&v0);
    let sol = IVP::ode(&sys, 0.0, h * steps as f64, y0)
        .method(ExplicitRungeKutta::dopri5().rtol(1e-12).atol(1e-12))
        .solve()
        .unwrap();
    let y = sol.y.last().unwrap();
    let dev = (0..6)
        .map(|j| (y[j] - q[j]).abs().max((y[6 + j] - v[j]).abs()))
        .fold(0.0, f64::max);
    assert!(dev < 1e-8, "RK4 vs dopri5: {dev:e}");
    // The run is not trivial: the arm moved.
    let travel: f64 = (0..6).map(|j| (y[j] - sys_q0(j)).abs()).fold(0.0, f64::max);
    assert!(travel > 0.05, "travel {travel}");
}

fn sys_q0(j: usize) -> f64 {
    [0.1, -1.0, 1.0, -1.5, -1.5, 0.2][j]
}

/// The sampled loop (ZOH, RK4, exact window update) converges to the continuous loop (dopri5
/// on plant and σ, ρ) as the rate grows: on a 2 s tracking run of the UR5 with the uniting
/// controller the deviation is below dt·max|v| (one period of delay at the peak speed) at
/// 1 kHz, and falls at least threefold from 1 kHz to 4 kHz (first order in dt, the hold).
#[test]
fn sampled_mode_converges_to_continuous() {
    let text = |mode: &str, rate: f64, every: usize| {
        format!(
            r#"
[robot]
name = "ur5"
initial_position = [0.05, -1.0, 1.0, -1.5, -1.5, 0.0]
[controller]
kind = "ava"
[trajectory]
kind = "minimum_jerk"
initial = [0.0, -1.0, 1.0, -1.5, -1.5, 0.0]
target = [0.3, -0.8, 0.7, -1.2, -1.3, 0.2]
duration = 1.5
[simulation]
duration = 2.0
mode = "{mode}"
rate = {rate}
record_every = {every}
rtol = 1e-10
atol = 1e-10
"#
        )
    };
    let run = |mode, rate, every| {
        ava_control::app::Scenario::from_toml(&text(mode, rate, every), ".")
            .unwrap()
            .run(None)
            .unwrap()
    };
    let reference = run("continuous", 1000.0, 1);
    let deviation = |r: &ava_control::sim::SimResult| {
        let mut dev: f64 = 0.0;
        let mut compared = 0;
        for y in &reference.samples {
            let Some(x) = r.samples.iter().find(|x| (x.t - y.t).abs() < 1e-9) else {
                continue;
            };
            compared += 1;
            for j in 0..6 {
                dev = dev.max((x.q[j] - y.q[j]).abs());
            }
        }
        assert!(compared > 190, "{compared} common samples");
        dev
    };
    let coarse = run("sampled", 1000.0, 10);
    let fine = run("sampled", 4000.0, 40);
    let vmax = reference
        .samples
        .iter()
        .flat_map(|s| s.v.iter())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let (d1, d4) = (deviation(&coarse), deviation(&fine));
    assert!(
        d1 < 1e-3 * vmax,
        "1 kHz: {d1:e} vs dt max|v| = {:e}",
        1e-3 * vmax
    );
    assert!(d4 < d1 / 3.0, "1 kHz {d1:e}, 4 kHz {d4:e}");
    assert!(reference.summary.converged && coarse.summary.converged);
}

/// Commands twice the limit for the first 0.1 s, then nothing.
struct Burst {
    limit: Vec<f64>,
}

impl Controller for Burst {
    fn name(&self) -> &str {
        "burst"
    }
    fn dof(&self) -> usize {
        self.limit.len()
    }
    fn evaluate(
        &mut self,
        t: f64,
        _q: &[f64],
        _v: &[f64],
        _d: Desired<'_>,
        torque: &mut [f64],
        _rate: &mut [f64],
    ) -> Result<(), ControlError> {
        for (j, tau) in torque.iter_mut().enumerate() {
            // Joint 0 only is pushed beyond its limit.
            *tau = if t < 0.1 && j == 0 {
                -2.0 * self.limit[j]
            } else {
                0.0
            };
        }
        Ok(())
    }
    fn step(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        d: Desired<'_>,
        _dt: f64,
        torque: &mut [f64],
    ) -> Result<(), ControlError> {
        self.evaluate(t, q, v, d, torque, &mut [])
    }
}

/// Saturated time and peaks are accounted per joint: 100 samples of 1 ms beyond the limit.
#[test]
fn saturation_is_accounted() {
    let model = shipped_robot("double_pendulum").unwrap();
    let limit = vec![3.0, 2.0];
    let plant = Plant::new(model)
        .with_torque_limit(Some(limit.clone()))
        .unwrap();
    let mut c = Burst {
        limit: limit.clone(),
    };
    let options = SimOptions {
        mode: Mode::Sampled { substeps: 2 },
        rate: 1000.0,
        duration: 0.3,
        ..SimOptions::default()
    };
    let traj = Trajectory::Hold {
        position: vec![0.0, 0.0],
    };
    let r = simulate(&plant, &mut c, &traj, &options).unwrap();
    let s = &r.summary;
    assert!(
        (s.saturation_time - 0.1).abs() < 1e-9,
        "{}",
        s.saturation_time
    );
    assert!((s.saturation_time_per_joint[0] - 0.1).abs() < 1e-9);
    assert_eq!(s.saturation_time_per_joint[1], 0.0);
    assert_eq!(s.max_abs_torque[0], 6.0);
    assert_eq!(s.max_abs_applied_torque[0], 3.0);
    assert_eq!(s.torque_limit.as_deref(), Some(&limit[..]));
    for x in &r.samples {
        assert!(x.applied[0].abs() <= 3.0);
    }
}
