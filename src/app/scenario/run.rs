//! Running a scenario: build it, simulate it, stream its CSV and write its outputs under the
//! output contract of [`crate::app::output`].

use super::error::ScenarioError;
use super::schema::Scenario;
use crate::app::output::{self, OutputDir, Replaced};
use crate::sim::{Discard, SimError, SimResult, simulate_into};
use std::path::Path;

impl Scenario {
    /// Builds and simulates the scenario; writes its outputs into `out` if given, replacing a
    /// folder of an earlier run as a whole and refusing one that holds other files (see
    /// [`Scenario::run_with`]).
    ///
    /// # Errors
    /// As [`Scenario::run_with`].
    pub fn run(&self, out: Option<&Path>) -> Result<SimResult, ScenarioError> {
        self.run_with(out, false).map(|(result, _)| result)
    }

    /// As [`Scenario::run`]; with `force`, a folder holding files no ava run wrote is replaced
    /// as a whole too. The folder is checked before the run starts, the CSV streamed into a
    /// staging folder as the run goes, and the staging folder renamed into place at the end:
    /// a run that fails leaves the folder as it was.
    ///
    /// # Errors
    /// As [`Scenario::build`] (checked before the folder is touched),
    /// [`ScenarioError::Output`] if the folder is refused or cannot be written (before the
    /// run, for the checks), [`ScenarioError::Run`] if the simulation fails.
    pub fn run_with(
        &self,
        out: Option<&Path>,
        force: bool,
    ) -> Result<(SimResult, Option<Replaced>), ScenarioError> {
        // The scenario is checked first (cheap, and a refused one touches no file), then the
        // folder, then the run starts.
        let built = self.build()?;
        let dir = out
            .map(|d| OutputDir::prepare(d, "simulate", force))
            .transpose()?;
        let result = self.run_built(built, dir.as_ref())?;
        let replaced = dir.map(OutputDir::commit).transpose()?;
        Ok((result, replaced))
    }

    /// Builds and simulates the scenario, writing its outputs into a prepared folder (not
    /// committed: the caller commits, e.g. several runs together).
    ///
    /// # Errors
    /// As [`Scenario::run_with`].
    pub fn run_in(&self, dir: Option<&OutputDir>) -> Result<SimResult, ScenarioError> {
        self.run_built(self.build()?, dir)
    }

    fn run_built(
        &self,
        mut built: super::Built,
        dir: Option<&OutputDir>,
    ) -> Result<SimResult, ScenarioError> {
        // Which gains were used and where they came from, for the summary.
        let gains = std::mem::take(&mut built.gains);
        let mut simulate = |sink: &mut dyn crate::sim::SampleSink| -> Result<SimResult, SimError> {
            simulate_into(
                &built.plant,
                built.controller.as_mut(),
                &built.trajectory,
                &built.options,
                sink,
            )
        };
        let Some(dir) = dir else {
            let mut result = simulate(&mut Discard).map_err(ScenarioError::Run)?;
            result.summary.gains = gains;
            return Ok(result);
        };
        let names = output::joint_names(&built.model);
        let mut sink = output::trajectory_sink(dir, &names)?;
        let mut result = simulate(&mut sink).map_err(|e| match e {
            SimError::Sink { kind, message, .. } => ScenarioError::Output(output::OutputError {
                path: dir.target().join("trajectory.csv"),
                kind,
                message,
            }),
            e => ScenarioError::Run(e),
        })?;
        sink.finish()
            .and_then(output::CsvSink::finish)
            .map_err(|e| {
                ScenarioError::Output(output::OutputError {
                    path: dir.target().join("trajectory.csv"),
                    kind: e.kind(),
                    message: e.to_string(),
                })
            })?;
        result.summary.gains = gains;
        output::write_summary_and_figures(dir, self.name(), &result, &names)?;
        Ok(result)
    }
}
