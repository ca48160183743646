//! The application around the library (cargo feature `app`, which the `ava` binary needs):
//! scenario files, the outputs of a run, the paper's experiments, the shipped robots, the
//! designed default gains for an untuned robot, and the cost measurement of `ava bench`.
//!
//! - [`scenario`]: TOML scenario files ([`Scenario`]) and their typed errors;
//! - [`output`]: `trajectory.csv`, `summary.json` and the SVG figures of a run
//!   ([`OutputError`]);
//! - [`campaign_report`]: `report.json`, `report.md`, `convergence.svg` and the case files of
//!   a campaign, whether run at once or merged from shards;
//! - [`experiments`]: the paper's two experiments on the UR5 and their claims
//!   ([`reproduce`]);
//! - [`robots`]: the URDFs shipped with the crate, by name;
//! - [`gains`]: the gain design as the default of a scenario without gains ([`default_design`]),
//!   and the `[controller]` table and report of `ava gains`;
//! - [`cost`]: the median time of the recursions and of one control step on a robot.
//!
//! Nothing in the library below uses this module.

mod background_sink;
pub mod campaign_report;
pub mod cost;
pub mod experiments;
mod float_text;
pub mod gains;
pub mod output;
pub mod robots;
pub mod scenario;

pub use experiments::{Claim, ReproduceError, ReproduceReport, reproduce, reproduce_with};
pub use gains::default_design;
pub use output::{OutputDir, OutputError, Replaced};
pub use robots::{RobotError, SHIPPED_ROBOTS, shipped_robot};
pub use scenario::{InvalidValue, Scenario, ScenarioError};
