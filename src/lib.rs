//! # ava-control
//!
//! The smooth uniting controller of the Adaptive Variance Algorithm (AVA) for robotic
//! manipulators (Theorem 2 of the paper *A Smooth Uniting Controller for Robotic Manipulators*),
//! with the scalar AVA of Theorem 1 as its building block, and every proof obligation of the
//! paper tied to the code and the tests that discharge it (`proofs/register.toml`).
//!
//! ## Layers
//!
//! The crate is a house of two wings over one core. **Each module uses only modules of lower
//! layers** (and, inside a folder, its files form no cycle); `tests/layers.rs` reads this table
//! and fails on an import that breaks the rule.
//!
//! | layer | module | role |
//! |---:|---|---|
//! | 0 | [`error`] | typed errors of the checked entry points: which input, parameter, joint, inequality |
//! | 0 | [`obligation`] | the proof obligations' IDs as constants |
//! | 0 | [`rng`] | a seeded deterministic generator for reproducible inputs |
//! | 0 | `parallel` | independent jobs on the machine's cores, results in job order (the gain design's search, a run's figures) |
//! | 0 | [`kernels`] | exp and tanh with certified error bounds (`proofs/fp/`), scalar, batched and dual; the monitors' derived rounding tolerance; the CPU forms (AVX2 or baseline) of the hot loops |
//! | 1 | [`window`] | the adaptive Gaussian window (3), (5) and its adaptation law, for σ and ρ |
//! | 2 | [`params`] | validated gains: every hypothesis of Theorems 1 and 2 holds by construction |
//! | 3 | [`global`] | global controllers v_g1, v_g2 and the sector-condition checkers |
//! | 3 | [`desired`] | the desired trajectory ξ_d(t): one sample, and the kinds a scenario writes |
//! | 4 | [`model`] | the [`RobotModel`] trait (M, C, g, the fused passivity torque), forward dynamics, a constant-inertia plant |
//! | 5 | [`dynamics`] | kinematic trees from URDF or code, with O(n) recursions (RNEA, the fused Christoffel passivity torque, CRBA, Coriolis, gravity, ABA) |
//! | 6 | [`cascade`] | the closed loop (10) as typed upstream (s, ρ) and downstream (ξ̃, σ) subsystems |
//! | 7 | [`controller`] | the torque (8)–(9) on measured states, allocation-free |
//! | 7 | [`theorem1`] | the scalar AVA of Section II as a reference system |
//! | 8 | [`lyapunov`] | every Lyapunov check: Lemma 4's U and (17) pointwise and along a sampled motion, Lemma 1's downstream bounds |
//! | 9 | [`sim`] | the simulation engine: plants, integrators, the loop, the controllers a loop can run |
//! | 10 | [`verification`] | the theorems' properties checked on closed loops against derived bounds; strategies (feature `strategies`), campaigns (feature `campaign`), the obligation register's parser and link checks (feature `register`) |
//! | 11 | [`design`] | gains from the robot: the inertia and gravity bounds over the workspace (estimates), the gain design and its derived figures |
//! | 12 | `app` | the application (feature `app`): scenario files, outputs, the paper's experiments, shipped robots, the designed default gains, cost timing |
//!
//! Layers 0–8 are the **core**: what a user links into a real-time loop. `sim` and
//! `verification` are the **engine** and the **evidence**; `design` is an offline tool above
//! them (it prints the guaranteed horizons of `verification`'s envelopes with the gains); `app`
//! is what the `ava` binary needs. With `default-features = false` only the core, `sim`,
//! `verification` and `design` are built.

#![warn(missing_docs)]

#[cfg(feature = "app")]
pub mod app;
pub mod cascade;
pub mod controller;
pub mod design;
pub mod desired;
pub mod dynamics;
pub mod error;
pub mod global;
pub mod kernels;
pub mod lyapunov;
pub mod model;
pub mod obligation;
mod parallel;
pub mod params;
pub mod rng;
pub mod sim;
pub mod theorem1;
pub mod verification;
pub mod window;

/// Proptest strategies: moved to [`verification::strategies`].
#[cfg(feature = "strategies")]
#[deprecated(note = "moved to `ava_control::verification::strategies`")]
pub mod strategies {
    pub use crate::verification::strategies::*;
}

pub use cascade::{Cascade, Downstream, Upstream};
pub use controller::{ControlError, ControlOutput, UnitingController};
pub use desired::Desired;
pub use error::{ParamError, Parameter};
pub use global::{
    Global, GlobalController, GlobalRole, GlobalSpec, LinearGain, NoGlobal, TanhSaturation,
};
pub use model::{ConstantInertia, RobotModel};
/// The dual numbers of [`GlobalController::value`], re-exported so that a user's own global
/// controller needs no separate dependency.
pub use num_dual;
pub use params::{GainSpec, PerJoint, UnitingGains};
pub use window::AdaptiveWindow;
