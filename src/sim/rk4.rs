//! The fixed-step integrator of the sampled mode: classical Runge–Kutta of order 4 on the plant
//! state (q, v) under a torque held constant over the step (zero-order hold), with every buffer
//! preallocated so that a step allocates nothing.
//!
//! It is checked against Dormand–Prince 5(4) (`differential-equations`' dopri5, tight
//! tolerances) in `tests/sim_integrators.rs`.

use super::plant::Plant;
use crate::model::ForwardDynamics;

/// Preallocated RK4 stages for a plant of `dof` joints.
pub struct Rk4<P: ForwardDynamics> {
    ws: P::Workspace,
    // Stage positions/velocities and the four stage derivatives (dq = v, dv = a).
    q: Vec<f64>,
    v: Vec<f64>,
    kq: [Vec<f64>; 4],
    kv: [Vec<f64>; 4],
    scratch: Vec<f64>,
}

impl<P: ForwardDynamics> Rk4<P> {
    /// Buffers for `plant`. Allocates once.
    pub fn new(plant: &Plant<P>) -> Self {
        let n = plant.dof();
        let z = || vec![0.0; n];
        Self {
            ws: plant.model().workspace(),
            q: z(),
            v: z(),
            kq: [z(), z(), z(), z()],
            kv: [z(), z(), z(), z()],
            scratch: z(),
        }
    }

    /// Advances (q, v) in place by `h` under the applied torque `tau`, held constant.
    ///
    /// # Panics
    /// On slices of another length than the plant's degrees of freedom.
    pub fn step(&mut self, plant: &Plant<P>, q: &mut [f64], v: &mut [f64], tau: &[f64], h: f64) {
        let n = q.len();
        const C: [f64; 3] = [0.5, 0.5, 1.0];
        // Stage 1 at (q, v).
        self.kq[0].copy_from_slice(v);
        plant.acceleration(&mut self.ws, q, v, tau, &mut self.scratch, &mut self.kv[0]);
        for s in 1..4 {
            let c = C[s - 1] * h;
            for j in 0..n {
                self.q[j] = q[j] + c * self.kq[s - 1][j];
                self.v[j] = v[j] + c * self.kv[s - 1][j];
            }
            self.kq[s].copy_from_slice(&self.v);
            let (done, rest) = self.kv.split_at_mut(s);
            let _ = done;
            plant.acceleration(
                &mut self.ws,
                &self.q,
                &self.v,
                tau,
                &mut self.scratch,
                &mut rest[0],
            );
        }
        let w = h / 6.0;
        for j in 0..n {
            q[j] += w * (self.kq[0][j] + 2.0 * self.kq[1][j] + 2.0 * self.kq[2][j] + self.kq[3][j]);
            v[j] += w * (self.kv[0][j] + 2.0 * self.kv[1][j] + 2.0 * self.kv[2][j] + self.kv[3][j]);
        }
    }
}
