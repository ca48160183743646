//! What the controller costs on a given robot: the median time per call of the dynamics
//! recursions and of one full control step, on seeded random states (`ava bench`).
//!
//! This is a quick measurement for a user's own URDF; the project's benchmarks (criterion,
//! `benches/`) and their side-by-side comparison with Pinocchio are in `docs/performance.md`.
//! The recursions are timed in the form the model's entry points and the control step run
//! ([`crate::dynamics::wide`]: AVX2 where the CPU has it), so that the step minus the fused
//! torque is the law's own cost; the two are timed in alternated batches, so that their
//! difference is taken on the same machine speed.

use crate::controller::{ControlError, UnitingController};
use crate::desired::Desired;
use crate::dynamics::{TreeModel, wide};
use crate::global::{Global, GlobalRole, GlobalSpec};
use crate::model::RobotModel;
use crate::params::GainSpec;
use crate::rng::SplitMix;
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
    /// One [`UnitingController::step`] with fixed gains (the operations do not depend on their
    /// values).
    pub control_step_ns: f64,
    /// The law's own cost per joint: the step without its fused torque (input and output
    /// checks, the law (6)–(9) with ξ̈_r, the window update), divided by `dof`. The torque and
    /// the step are timed in alternated batches on the same states, and this is the median over
    /// the pairs of (step − torque) / `dof`: on a steady machine close to the difference of
    /// the two medians, on a loaded one much steadier than it.
    pub law_ns_per_joint: f64,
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

/// The mean time per call of `f(k)` over one batch of calls, k cycling over the states.
fn batch_mean_ns(options: &CostOptions, states: usize, f: &mut impl FnMut(usize)) -> f64 {
    let calls = options.calls.max(1);
    let start = Instant::now();
    for k in 0..calls {
        f(k % states);
    }
    start.elapsed().as_nanos() as f64 / calls as f64
}

/// The median of a non-empty list.
fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

/// The median over `batches` of the mean time per call of `f(k)`, k cycling over the states.
fn median_ns(options: &CostOptions, states: usize, mut f: impl FnMut(usize)) -> f64 {
    for k in 0..states {
        f(k); // warm up caches and branch predictors
    }
    median(
        (0..options.batches.max(1))
            .map(|_| batch_mean_ns(options, states, &mut f))
            .collect(),
    )
}

/// The medians of `f`'s and `g`'s times per call, their batches alternated (f, g, f, g, …),
/// and the median over the pairs of g's time minus f's. A shared machine changes speed from
/// one batch to the next; the two batches of a pair see nearly the same speed, so the paired
/// difference is steadier than the difference of the two medians.
fn paired_median_ns(
    options: &CostOptions,
    states: usize,
    mut f: impl FnMut(usize),
    mut g: impl FnMut(usize),
) -> (f64, f64, f64) {
    for k in 0..states {
        f(k);
        g(k);
    }
    let (mut fs, mut gs, mut differences) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..options.batches.max(1) {
        let a = batch_mean_ns(options, states, &mut f);
        let b = batch_mean_ns(options, states, &mut g);
        fs.push(a);
        gs.push(b);
        differences.push(b - a);
    }
    (median(fs), median(gs), median(differences))
}

/// Times the passivity torque, RNEA, CRBA, ABA and one control step on `model`.
///
/// # Errors
/// [`ControlError`] if a control step fails.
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

    let rnea_ns = median_ns(options, STATES, |k| {
        let [q, v, _, a] = &states[k];
        wide::rnea(model, &mut ws, q, v, a, &mut out);
        black_box(&out);
    });
    let crba_ns = median_ns(options, STATES, |k| {
        wide::crba(model, &mut ws, &states[k][0], &mut mass);
        black_box(&mass);
    });
    let aba_ns = median_ns(options, STATES, |k| {
        let [q, v, _, tau] = &states[k];
        wide::aba(model, &mut ws, q, v, tau, &mut out);
        black_box(&out);
    });

    // The step performs the same operations whatever the gains' values, so the timing uses
    // fixed ones (a design would refuse robots the cost can still be measured on, such as one
    // with an unlimited prismatic joint).
    let spec = GainSpec {
        k1: 10.0.into(),
        k2: 20.0.into(),
        k3: 5.0.into(),
        h1: 10.0.into(),
        h2: 10.0.into(),
        h3: 2.0.into(),
        sigma_bar: 0.1.into(),
        rho_bar: 0.5.into(),
    };
    let (g1, g2) = (
        GlobalSpec::Tanh {
            bound: 1.0.into(),
            gain: 2.0.into(),
        },
        GlobalSpec::Tanh {
            bound: 10.0.into(),
            gain: 10.0.into(),
        },
    );
    let gains = spec.validate(n)?;
    let g1: Global = g1.build(GlobalRole::Downstream, n)?;
    let g2: Global = g2.build(GlobalRole::Upstream, n)?;
    let mut controller = UnitingController::new(model.clone(), &gains, g1, g2)?;
    let desired: Vec<[Vec<f64>; 3]> = (0..STATES)
        .map(|_| [rng.vector(n, 1.0), rng.vector(n, 1.0), rng.vector(n, 1.0)])
        .collect();
    let mut failure = None;
    // The torque and the step in alternated batches: the law's figure is their paired
    // difference.
    let (passivity_torque_ns, control_step_ns, law_ns) = paired_median_ns(
        options,
        STATES,
        |k| {
            let [q, v, vr, ar] = &states[k];
            wide::passivity_torque(model, &mut ws, q, v, vr, ar, &mut out);
            black_box(&out);
        },
        |k| {
            let [q, v, ..] = &states[k];
            let [qd, vd, ad] = &desired[k];
            match controller.step(q, v, Desired::new(qd, vd, ad), 1e-3) {
                Ok(o) => {
                    black_box(&o.torque);
                }
                Err(e) => failure = Some(e),
            }
        },
    );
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
        law_ns_per_joint: law_ns / n.max(1) as f64,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The middle entry of an odd list, the upper middle of an even one, whatever the order.
    #[test]
    fn median_is_the_middle_entry() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 3.0, 2.0]), 3.0);
        assert_eq!(median(vec![7.5]), 7.5);
    }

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
        assert!(r.law_ns_per_joint.is_finite(), "{r:?}");
        let json = serde_json::to_value(r).unwrap();
        for key in [
            "dof",
            "passivity_torque_ns",
            "rnea_ns",
            "crba_ns",
            "aba_ns",
            "control_step_ns",
            "law_ns_per_joint",
        ] {
            assert!(json.get(key).is_some(), "missing {key}");
        }
    }
}
