//! The simulation engine: a plant driven by a controller along a desired trajectory, with the
//! Lyapunov monitors run at every sample. No file formats: scenario files, outputs and the
//! paper's experiments are the application's (`ava_control::app`, cargo feature `app`).
//!
//! - [`plant`]: the simulated robot (a [`ForwardDynamics`]
//!   model: ABA on a URDF tree), viscous friction, torque saturation, and an unmodeled payload
//!   ([`with_payload`]).
//! - [`rk4`]: the allocation-free fixed-step integrator of the sampled mode.
//! - [`controllers`]: one [`Controller`] interface for the uniting controller with its monitors
//!   ([`UnitingWithMonitors`]), PD + gravity and saturated PD ([`PdGravity`]), Slotine–Li / the
//!   local controller alone ([`SlotineLi`]) and a switch between two controllers
//!   ([`Switched`]).
//! - [`options`]: sampled or continuous mode, rate, duration, initial state ([`SimOptions`]).
//! - [`run`]: [`simulate`], the loop in either mode.
//! - [`record`]: the recorded [`Sample`]s, the [`Summary`] and the [`LyapunovSummary`].
//! - [`error`]: [`SetupError`], [`SimError`].
//!
//! See `docs/simulation.md` for the modes, the monitors and the outputs.

pub mod controllers;
pub mod error;
pub mod options;
pub mod plant;
pub mod record;
pub mod rk4;
pub mod run;

#[allow(deprecated)]
pub use controllers::Ava;
pub use controllers::{
    Controller, LyapunovSample, PdGravity, SlotineLi, Switched, Telemetry, UnitingWithMonitors,
};
pub use error::{SetupError, SimError};
pub use options::{
    MAX_ODE_TOLERANCE, MAX_PERIODS, MAX_RECORDED_VALUES, MAX_RK4_STEPS, MAX_SUBSTEPS, MIN_ODE_RTOL,
    Mode, ODE_STEPS_BASE, ODE_STEPS_PER_SECOND, SimOptions, check_periods, record_columns,
};
pub use plant::{Payload, Plant, PlantError, with_payload};
pub use record::{
    Discard, GainsUsed, LyapunovSummary, MAX_KEPT_VALUES, Sample, SampleSink, SimResult, Summary,
    kept_samples,
};
pub use rk4::Rk4;
pub use run::{simulate, simulate_into};

/// The desired trajectory: moved to [`crate::desired::Trajectory`].
#[deprecated(note = "moved to `ava_control::desired::Trajectory`")]
pub type Trajectory = crate::desired::Trajectory;

/// Forward dynamics: moved to [`crate::model::ForwardDynamics`].
pub use crate::model::ForwardDynamics;
