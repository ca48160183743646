// The bodies of the fuzz targets, shared by `fuzz/fuzz_targets/*.rs` (through `include!`) and
// by the root crate's `tests/fuzz_regressions.rs` (through `#[path]`), so that every corpus and
// crash input is replayed by `cargo test` through exactly the code that was fuzzed. Each body
// panics where the property it checks fails; a typed error is a pass.

use ava_control::app::Scenario;
use ava_control::dynamics::{MAX_DOF, TreeModel};
use ava_control::global::{GlobalRole, GlobalSpec};
use ava_control::model::RobotModel;
use ava_control::params::PerJoint;
use ava_control::sim::{Mode, simulate};
use ava_control::verification::CheckOptions;
use ava_control::verification::campaign::{CaseFile, Family, MAX_CASE_DOF, Sampler};
use ava_control::{ConstantInertia, Desired, GainSpec, UnitingController};
use nalgebra::DMatrix;

/// The URDF reader on arbitrary text: a model within the limits, whose checked dynamics calls
/// answer, or a typed error; never a panic, an abort (deep nesting) or a hang.
pub fn urdf(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok((model, _warnings)) = TreeModel::from_urdf_str_with_warnings(text) {
        let n = model.dof();
        assert!((1..=MAX_DOF).contains(&n));
        let mut ws = model.workspace();
        let zero = vec![0.0; n];
        let mut tau = vec![0.0; n];
        let _ = model.passivity_torque(&mut ws, &zero, &zero, &zero, &zero, &mut tau);
    }
}

/// The scenario reader on arbitrary text: parse, check the name and the output folder, build;
/// simulate when the run is short (at most 20 RK4 steps, or 10 samples of the continuous
/// mode). Nothing is written.
pub fn scenario(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // URDF paths resolve in a folder that does not exist: the `urdf` target covers URDF text.
    let Ok(scenario) = Scenario::from_toml(text, "/nonexistent-fuzz-dir") else {
        return;
    };
    let _ = scenario.output_dir(None);
    let Ok(mut built) = scenario.build() else {
        return;
    };
    let o = &built.options;
    let periods = (o.duration * o.rate).round();
    let short = match o.mode {
        Mode::Sampled { substeps } => periods * substeps as f64 <= 20.0,
        Mode::Continuous { .. } => periods <= 10.0 && o.duration <= 0.01,
    };
    if short
        && let Ok(r) = simulate(
            &built.plant,
            built.controller.as_mut(),
            &built.trajectory,
            &built.options,
        )
    {
        assert!(!r.samples.is_empty());
        assert!(!r.summary.final_error_max.is_nan());
    }
}

/// Case files of `ava campaign --replay` on arbitrary text: a typed error for a bad schema,
/// family, budget or draw; an accepted file of constant inertias or random trees regenerates
/// its case within the joint limit, and a check of 1 ms of simulated time answers.
pub fn case_file(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(file) = CaseFile::from_toml(text) else {
        return;
    };
    if matches!(file.family, Family::Robot { .. }) {
        return;
    }
    let sampler = Sampler::new(file.family.clone(), None).expect("from_toml checked the family");
    let case = sampler.case(file.seed, file.index);
    assert!((1..=MAX_CASE_DOF).contains(&case.dof()));
    let options = CheckOptions {
        max_time: 1e-3,
        ..CheckOptions::default()
    };
    let _ = case.check(&options);
}

/// Reads the fuzzer's bytes as values; past the end, zeros.
struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    fn byte(&mut self) -> u8 {
        match self.0.split_first() {
            Some((b, rest)) => {
                self.0 = rest;
                *b
            }
            None => 0,
        }
    }

    fn u64(&mut self) -> u64 {
        (0..8).fold(0, |acc, _| (acc << 8) | u64::from(self.byte()))
    }

    /// Mostly ordinary magnitudes, sometimes the extremes or a raw bit pattern.
    fn number(&mut self) -> f64 {
        match self.byte() % 10 {
            0 => f64::from_bits(self.u64()),
            1 => [
                0.0,
                -0.0,
                f64::INFINITY,
                f64::NAN,
                f64::MIN_POSITIVE,
                1e300,
                -1e300,
            ][usize::from(self.byte()) % 7],
            _ => {
                let m = f64::from(i16::from_le_bytes([self.byte(), self.byte()])) / 1024.0;
                m * 10f64.powi(i32::from(self.byte() % 25) - 12)
            }
        }
    }

    fn numbers(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.number()).collect()
    }

    fn per_joint(&mut self, n: usize) -> PerJoint {
        if self.byte().is_multiple_of(2) {
            PerJoint::from(self.number())
        } else {
            PerJoint::from(self.numbers(n))
        }
    }

    fn global(&mut self, n: usize) -> GlobalSpec {
        match self.byte() % 3 {
            0 => GlobalSpec::None,
            1 => GlobalSpec::Linear {
                gain: self.per_joint(n),
            },
            _ => GlobalSpec::Tanh {
                bound: self.per_joint(n),
                gain: self.per_joint(n),
            },
        }
    }
}

/// `UnitingController::step` over arbitrary states, gains, global controllers, inertias and
/// dt: Ok with a finite torque and finite σ, ρ ≥ 0, or a typed error that leaves σ and ρ as
/// they were. Returns how many steps succeeded (the regression test checks that the corpus
/// reaches the control law, not only the checks before it).
pub fn controller_step(data: &[u8]) -> usize {
    let mut ok = 0;
    let mut u = Bytes(data);
    let n = usize::from(u.byte() % 6) + 1;
    let spec = GainSpec {
        k1: u.per_joint(n),
        k2: u.per_joint(n),
        k3: u.per_joint(n),
        h1: u.per_joint(n),
        h2: u.per_joint(n),
        h3: u.per_joint(n),
        sigma_bar: u.per_joint(n),
        rho_bar: u.per_joint(n),
    };
    let (g1, g2) = (u.global(n), u.global(n));
    // A symmetric mass matrix A Aᵀ + εI (the constructor refuses what is not SPD or finite).
    let a = DMatrix::from_vec(n, n, u.numbers(n * n));
    let mass = &a * a.transpose() + DMatrix::identity(n, n) * u.number().abs();
    let gravity = u.numbers(n);
    let Ok(gains) = spec.validate(n) else {
        return ok;
    };
    let (Ok(g1), Ok(g2)) = (
        g1.build(GlobalRole::Downstream, n),
        g2.build(GlobalRole::Upstream, n),
    ) else {
        return ok;
    };
    let Ok(model) = ConstantInertia::new(mass, gravity) else {
        return ok;
    };
    let Ok(mut c) = UnitingController::new(model, &gains, g1, g2) else {
        return ok;
    };
    let (s0, r0) = (u.numbers(n), u.numbers(n));
    let _ = c.set_state(&s0, &r0);
    for _ in 0..(u.byte() % 4) + 1 {
        // Now and then a wrong length, to exercise the checks.
        let len = if u.byte().is_multiple_of(16) {
            n + 1
        } else {
            n
        };
        let (q, v) = (u.numbers(len), u.numbers(n));
        let (qd, vd, ad) = (u.numbers(n), u.numbers(n), u.numbers(n));
        let dt = u.number();
        let (sigma, rho) = (c.sigma().to_vec(), c.rho().to_vec());
        match c.step(&q, &v, Desired::new(&qd, &vd, &ad), dt) {
            Ok(out) => {
                ok += 1;
                assert!(out.torque.iter().all(|x| x.is_finite()), "{:?}", out.torque);
                assert!(c.sigma().iter().all(|x| x.is_finite() && *x >= 0.0));
                assert!(c.rho().iter().all(|x| x.is_finite() && *x >= 0.0));
            }
            Err(_) => {
                assert_eq!(c.sigma(), &sigma[..], "a failed step changed sigma");
                assert_eq!(c.rho(), &rho[..], "a failed step changed rho");
            }
        }
    }
    ok
}
