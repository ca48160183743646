//! Closed-loop simulation: a plant driven by a controller along a desired trajectory, the
//! baselines the paper compares with, scenario files, outputs (CSV, SVG, JSON) and the paper's
//! two experiments (Section V) with their claims checked.
//!
//! - [`plant`]: the simulated robot ([`ForwardDynamics`]: ABA on a URDF tree), viscous
//!   friction, torque saturation, and an unmodeled payload ([`with_payload`]).
//! - [`rk4`]: the allocation-free fixed-step integrator of the sampled mode.
//! - [`trajectory`]: hold, step, minimum jerk, sinusoid.
//! - [`controllers`]: one [`Controller`] interface for the uniting controller ([`Ava`]),
//!   PD + gravity and saturated PD ([`PdGravity`]), Slotine–Li / the local controller alone
//!   ([`SlotineLi`]) and a switch between two controllers ([`Switched`]).
//! - [`run`]: [`simulate`] in sampled or continuous mode, the Lyapunov monitors along the run,
//!   the [`Summary`].
//! - [`scenario`]: TOML scenario files.
//! - [`output`]: `trajectory.csv`, `summary.json` and the SVG figures.
//! - [`experiments`]: the paper's experiments on the UR5 and their claims ([`reproduce`]).
//!
//! See `docs/simulation.md` for the modes, the scenario format and the outputs.

pub mod controllers;
pub mod experiments;
pub mod output;
pub mod plant;
pub mod rk4;
pub mod run;
pub mod scenario;
pub mod trajectory;

pub use controllers::{Ava, Controller, LyapunovSample, PdGravity, SlotineLi, Switched, Telemetry};
pub use experiments::{Claim, ReproduceReport, reproduce};
pub use plant::{ForwardDynamics, Payload, Plant, PlantError, with_payload};
pub use rk4::Rk4;
pub use run::{LyapunovSummary, Mode, Sample, SimError, SimOptions, SimResult, Summary, simulate};
pub use scenario::{Scenario, ScenarioError};
pub use trajectory::Trajectory;
