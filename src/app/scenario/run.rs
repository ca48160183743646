//! Running a scenario: build it, simulate it, write its outputs.

use super::error::ScenarioError;
use super::schema::Scenario;
use crate::app::output;
use crate::sim::{SimResult, simulate};
use std::path::Path;

impl Scenario {
    /// Builds and simulates the scenario; writes its outputs into `out` if given.
    ///
    /// # Errors
    /// As [`Scenario::build`], [`ScenarioError::Run`] if the simulation fails,
    /// [`ScenarioError::Output`] if an output cannot be written.
    pub fn run(&self, out: Option<&Path>) -> Result<SimResult, ScenarioError> {
        let mut built = self.build()?;
        let result = simulate(
            &built.plant,
            built.controller.as_mut(),
            &built.trajectory,
            &built.options,
        )
        .map_err(ScenarioError::Run)?;
        let mut result = result;
        result.summary.gains = std::mem::take(&mut built.gains);
        if let Some(dir) = out {
            output::write_all(dir, self.name(), &result, &built.model)?;
        }
        Ok(result)
    }
}
