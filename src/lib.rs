//! # ava-control
//!
//! The smooth uniting controller of the Adaptive Variance Algorithm (AVA) for robotic
//! manipulators (Theorem 2 of the paper *A Smooth Uniting Controller for Robotic Manipulators*),
//! with the scalar AVA of Theorem 1 as its building block, and every proof obligation of the
//! paper tied to the code and the tests that discharge it (`proofs/register.toml`).
//!
//! The layers, each using only those above it:
//!
//! | module | role |
//! |---|---|
//! | [`params`] | validated gains: every hypothesis of Theorems 1 and 2 holds by construction |
//! | [`window`] | the adaptive Gaussian window (3), (5) and its adaptation law, for σ and ρ |
//! | [`global`] | global controllers v_g1, v_g2 and the sector-condition checkers |
//! | [`model`] | the [`RobotModel`] trait (M, C, g, the fused passivity torque) and a constant-inertia plant |
//! | [`dynamics`] | kinematic trees from URDF or code, with O(n) recursions (RNEA, the fused Christoffel passivity torque, CRBA, Coriolis, gravity, ABA) |
//! | [`cascade`] | the closed loop (10) as typed upstream (s, ρ) and downstream (ξ̃, σ) subsystems |
//! | [`controller`] | the torque (8)–(9) on measured states, allocation-free |
//! | [`lyapunov`] | Lemma 4's U and the downstream bounds as runtime monitors |
//! | [`theorem1`] | the scalar AVA of Section II as a reference system |
//! | [`cost`] | what the controller costs on a given robot (`ava bench`) |
//! | [`sim`] | closed-loop simulation: plants, baselines, trajectories, scenarios, outputs, the paper's experiments |
//! | [`verification`] | the theorems' properties checked on one closed loop against derived bounds and horizons; campaigns (feature `campaign`) |
//! | [`error`] | typed errors of the checked entry points |
//! | `strategies` | proptest strategies for property tests of one's own (cargo feature `strategies`) |

#![warn(missing_docs)]

pub mod cascade;
pub mod controller;
pub mod cost;
pub mod dynamics;
pub mod error;
pub mod global;
pub mod kernels;
pub mod lyapunov;
pub mod model;
pub mod params;
pub mod sim;
/// Proptest strategies for property tests of one's own (random trees, inertia matrices, gains,
/// global controllers, initial conditions, desired trajectories). Needs the cargo feature
/// `strategies`.
#[cfg(feature = "strategies")]
pub mod strategies;
pub mod theorem1;
pub mod verification;
pub mod window;

pub use cascade::{Cascade, Downstream, Upstream};
pub use controller::{ControlError, ControlOutput, Desired, UnitingController};
pub use global::{
    Global, GlobalController, GlobalRole, GlobalSpec, LinearGain, NoGlobal, TanhSaturation,
};
pub use model::{ConstantInertia, RobotModel};
/// The dual numbers of [`GlobalController::value`], re-exported so that a user's own global
/// controller needs no separate dependency.
pub use num_dual;
pub use params::{GainSpec, ParamError, Parameter, PerJoint, UnitingGains};
pub use window::AdaptiveWindow;
