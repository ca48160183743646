//! What the controller costs on a given robot: the median time per call of the dynamics
//! recursions and of one full control step, on seeded random states (`ava bench`).
//!
//! This is a quick measurement for a user's own URDF; the project's benchmarks (criterion,
//! `benches/`) and their side-by-side comparison with Pinocchio are in `docs/performance.md`.

use crate::controller::{ControlError, Desired, UnitingController};
use crate::dynamics::{TreeModel, algorithms};
use crate::global::{Global, GlobalRole, GlobalSpec};
use crate::model::RobotModel;
use crate::params::{GainSpec, ParamError};
use nalgebra::DMatrix;
use serde::Serialize;
use std::hint::black_box;
use std::time::Instant;

/// Median nanoseconds per call, with the keys of `ava bench --json`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CostReport {
    /// Degrees of freedom.
    pub dof: usize,
    /// The fused passivity torque M a_r + C v_r + g.
    pub passivity_torque_ns: f64,
    /// RNEA.
    pub rnea_ns: f64,
    /// CRBA (the mass matrix).
    pub crba_ns: f64,
    /// ABA (forward dynamics).
    pub aba_ns: f64,
    /// One [`UnitingController::step`] with the default gains of [`default_gains`].
    pub control_step_ns: f64,
}

/// How long to measure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CostOptions {
    /// Batches; the report gives the median of the per-batch means.
    pub batches: usize,
    /// Calls per batch.
    pub calls: usize,
    /// Seed of the random states.
    pub seed: u64,
}

impl Default for CostOptions {
    fn default() -> Self {
        Self {
            batches: 41,
            calls: 2000,
            seed: 0x5EED,
        }
    }
}

/// Gains for a first run on an unknown robot, scaled to it: K1 = 10/s, K2 = 20/s, K3 = 5/s,
/// σ̄ = 0.1 rad; H1ᵢ = 20·Mᵢᵢ(0) (damping proportional to the inertia each joint sees at
/// q = 0), H2 = 10/s, H3 = 2/s, ρ̄ = 0.5 rad/s; v_g1 = −1·tanh(2ξ̃/1) (at most 1 rad/s);
/// v_g2 = −bᵢ·tanh(H1ᵢ s/bᵢ) with bᵢ the joint's effort limit, or 10·H1ᵢ without one.
///
/// # Errors
/// [`ParamError`] if the scaled values violate a hypothesis (a joint with no inertia at q = 0
/// gives H1 = 0).
pub fn default_gains(model: &TreeModel) -> Result<(GainSpec, GlobalSpec, GlobalSpec), ParamError> {
    let n = model.dof();
    let mut ws = model.workspace();
    let mut mass = DMatrix::zeros(n, n);
    model.do_mass_matrix(&mut ws, &vec![0.0; n], &mut mass);
    let h1: Vec<f64> = (0..n).map(|i| 20.0 * mass[(i, i)]).collect();
    let bound: Vec<f64> = model
        .joints()
        .iter()
        .zip(&h1)
        .map(|(j, h)| j.limits().effort.unwrap_or(10.0 * h))
        .collect();
    let spec = GainSpec {
        k1: 10.0.into(),
        k2: 20.0.into(),
        k3: 5.0.into(),
        h1: h1.clone().into(),
        h2: 10.0.into(),
        h3: 2.0.into(),
        sigma_bar: 0.1.into(),
        rho_bar: 0.5.into(),
    };
    spec.validate(n)?;
    let g1 = GlobalSpec::Tanh {
        bound: 1.0.into(),
        gain: 2.0.into(),
    };
    let g2 = GlobalSpec::Tanh {
        bound: bound.into(),
        gain: h1.into(),
    };
    g1.build(GlobalRole::Downstream, n)?;
    g2.build(GlobalRole::Upstream, n)?;
    Ok((spec, g1, g2))
}

/// A small deterministic generator (SplitMix64) for seeded inputs: the random states here and
/// the benchmarks' inputs.
#[derive(Clone, Debug)]
pub struct SplitMix(pub u64);

impl SplitMix {
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [−1, 1).
    pub fn symmetric(&mut self) -> f64 {
        2.0 * self.unit() - 1.0
    }

    /// `n` values uniform in [−half_width, half_width).
    pub fn vector(&mut self, n: usize, half_width: f64) -> Vec<f64> {
        (0..n).map(|_| self.symmetric() * half_width).collect()
    }
}

/// The median over `batches` of the mean time per call of `f(k)`, k cycling over the states.
fn median_ns(options: &CostOptions, states: usize, mut f: impl FnMut(usize)) -> f64 {
    for k in 0..states {
        f(k); // warm up caches and branch predictors
    }
    let mut means: Vec<f64> = (0..options.batches.max(1))
        .map(|_| {
            let start = Instant::now();
            for k in 0..options.calls.max(1) {
                f(k % states);
            }
            start.elapsed().as_nanos() as f64 / options.calls.max(1) as f64
        })
        .collect();
    means.sort_by(f64::total_cmp);
    means[means.len() / 2]
}

/// Times the passivity torque, RNEA, CRBA, ABA and one control step on `model`.
///
/// # Errors
/// [`ControlError`] if the default gains do not apply to the robot or a control step fails.
pub fn measure(model: &TreeModel, options: &CostOptions) -> Result<CostReport, ControlError> {
    const STATES: usize = 64;
    let n = model.dof();
    let mut rng = SplitMix(options.seed);
    let states: Vec<[Vec<f64>; 4]> = (0..STATES)
        .map(|_| {
            [
                rng.vector(n, std::f64::consts::PI),
                rng.vector(n, 2.0),
                rng.vector(n, 2.0),
                rng.vector(n, 5.0),
            ]
        })
        .collect();
    let mut ws = model.workspace();
    let mut out = vec![0.0; n];
    let mut mass = DMatrix::zeros(n, n);

    let passivity_torque_ns = median_ns(options, STATES, |k| {
        let [q, v, vr, ar] = &states[k];
        algorithms::passivity_torque(model, &mut ws, q, v, vr, ar, &mut out);
        black_box(&out);
    });
    let rnea_ns = median_ns(options, STATES, |k| {
        let [q, v, _, a] = &states[k];
        algorithms::rnea(model, &mut ws, q, v, a, &mut out);
        black_box(&out);
    });
    let crba_ns = median_ns(options, STATES, |k| {
        algorithms::crba(model, &mut ws, &states[k][0], &mut mass);
        black_box(&mass);
    });
    let aba_ns = median_ns(options, STATES, |k| {
        let [q, v, _, tau] = &states[k];
        algorithms::aba(model, &mut ws, q, v, tau, &mut out);
        black_box(&out);
    });

    let (spec, g1, g2) = default_gains(model)?;
    let gains = spec.validate(n)?;
    let g1: Global = g1.build(GlobalRole::Downstream, n)?;
    let g2: Global = g2.build(GlobalRole::Upstream, n)?;
    let mut controller = UnitingController::new(model.clone(), &gains, g1, g2)?;
    let desired: Vec<[Vec<f64>; 3]> = (0..STATES)
        .map(|_| [rng.vector(n, 1.0), rng.vector(n, 1.0), rng.vector(n, 1.0)])
        .collect();
    let mut failure = None;
    let control_step_ns = median_ns(options, STATES, |k| {
        let [q, v, ..] = &states[k];
        let [qd, vd, ad] = &desired[k];
        match controller.step(q, v, Desired::new(qd, vd, ad), 1e-3) {
            Ok(o) => {
                black_box(&o.torque);
            }
            Err(e) => failure = Some(e),
        }
    });
    if let Some(e) = failure {
        return Err(e);
    }
    Ok(CostReport {
        dof: n,
        passivity_torque_ns,
        rnea_ns,
        crba_ns,
        aba_ns,
        control_step_ns,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measures_every_entry_on_a_real_arm() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/reference/ur5_robot.urdf");
        let model = TreeModel::from_urdf_file(path).unwrap();
        let options = CostOptions {
            batches: 3,
            calls: 20,
            seed: 1,
        };
        let r = measure(&model, &options).unwrap();
        assert_eq!(r.dof, 6);
        for ns in [
            r.passivity_torque_ns,
            r.rnea_ns,
            r.crba_ns,
            r.aba_ns,
            r.control_step_ns,
        ] {
            assert!(ns.is_finite() && ns > 0.0, "{r:?}");
        }
        let json = serde_json::to_value(r).unwrap();
        for key in [
            "dof",
            "passivity_torque_ns",
            "rnea_ns",
            "crba_ns",
            "aba_ns",
            "control_step_ns",
        ] {
            assert!(json.get(key).is_some(), "missing {key}");
        }
    }

    #[test]
    fn default_gains_use_the_effort_limits() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/reference/ur5_robot.urdf");
        let model = TreeModel::from_urdf_file(path).unwrap();
        let (_, _, g2) = default_gains(&model).unwrap();
        let GlobalSpec::Tanh { bound, .. } = g2 else {
            panic!("tanh expected")
        };
        let effort: Vec<f64> = model
            .joints()
            .iter()
            .map(|j| j.limits().effort.unwrap())
            .collect();
        assert_eq!(bound, effort.into());
    }
}
