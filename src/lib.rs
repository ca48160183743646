//! # ava-control
//!
//! The smooth uniting controller of the Adaptive Variance Algorithm (AVA) for robotic
//! manipulators (Theorem 2 of `paper/ava-uniting-controller.md`), with the scalar AVA of
//! Theorem 1 as its building block, and every proof obligation of the paper tied to the code
//! and the tests that discharge it (see `proofs/`).

pub mod cascade;
pub mod controller;
pub mod error;
pub mod global;
pub mod model;
pub mod params;
pub mod window;

pub use cascade::{Cascade, Downstream, Upstream};
pub use controller::{ControlError, ControlOutput, Desired, UnitingController};
pub use global::{Global, GlobalController, GlobalSpec, LinearGain, NoGlobal, TanhSaturation};
pub use model::{ConstantInertia, RobotModel};
pub use params::{GainSpec, ParamError, Parameter, PerJoint, UnitingGains};
pub use window::AdaptiveWindow;
pub mod lyapunov;
pub mod theorem1;
