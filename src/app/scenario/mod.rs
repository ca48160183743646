//! Scenario files (TOML): robot, plant (payload, friction, torque limits), controller and an
//! optional switch to a second one, desired trajectory, simulation mode and rate, output folder.
//! Every table denies unknown keys; errors name the key ([`ScenarioError::Invalid`]). The
//! format is documented key by key in `docs/simulation.md`.
//!
//! - `schema`: the tables ([`Scenario`], [`RobotSpec`], [`PlantSpec`], [`ControllerSpec`], ...)
//!   and reading a file;
//! - `build`: the plant, controller, trajectory and options a scenario describes
//!   ([`Scenario::build`]), each value checked and its key named in the error;
//! - `run`: [`Scenario::run`], build, simulate and write the outputs;
//! - `diagnose`: the key of a mistyped value, where the TOML parser names only the table;
//! - `error`: [`ScenarioError`], [`InvalidValue`].

mod build;
mod diagnose;
mod error;
mod run;
mod schema;

pub use build::{Built, build_controller};
pub use error::{InvalidValue, ScenarioError};
pub use schema::{
    ControllerSpec, ModeName, PayloadSpec, PlantSpec, RobotSpec, Scenario, SimulationSpec,
    SwitchSpec, TorqueLimitSpec,
};
