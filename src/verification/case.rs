//! One closed-loop case: a model, gains, global controllers, an initial condition and a
//! desired trajectory; what the property tests and campaigns draw and check.

use super::check::{check_closed_loop, check_fault};
use super::faults::Fault;
use super::report::{CaseReport, CheckError, CheckOptions, InitialCondition};
use crate::desired::Trajectory;
use crate::dynamics::TreeModel;
use crate::global::{GlobalRole, GlobalSpec};
use crate::model::{ConstantInertia, RobotModel};
use crate::params::GainSpec;

/// The robot of a case.
#[derive(Clone, Debug, PartialEq)]
pub enum CaseModel {
    /// A constant SPD inertia with constant gravity (C = 0).
    Constant(ConstantInertia),
    /// A kinematic tree (URDF or random).
    Tree(TreeModel),
}

impl CaseModel {
    /// Degrees of freedom.
    pub fn dof(&self) -> usize {
        match self {
            CaseModel::Constant(m) => m.dof(),
            CaseModel::Tree(m) => m.dof(),
        }
    }
}

/// One closed-loop case.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// The robot (also the controller's model: Theorem 2's setting).
    pub model: CaseModel,
    /// The gains (validated by [`Case::check`]).
    pub gains: GainSpec,
    /// v_g1.
    pub downstream_global: GlobalSpec,
    /// v_g2.
    pub upstream_global: GlobalSpec,
    /// ξ̃(0), ξ̇(0), σ(0), ρ(0).
    pub initial: InitialCondition,
    /// ξ_d(t).
    pub trajectory: Trajectory,
}

impl Case {
    /// Degrees of freedom.
    pub fn dof(&self) -> usize {
        self.model.dof()
    }

    /// Runs [`check_closed_loop`] on the case.
    ///
    /// # Errors
    /// [`CheckError::Param`] if the gains or global controllers are invalid for the model, or
    /// as [`check_closed_loop`].
    pub fn check(&self, options: &CheckOptions) -> Result<CaseReport, CheckError> {
        self.check_with(None, options)
    }

    /// Runs [`check_fault`] on the case: the plant driven by `fault`'s wrong law, judged as the
    /// case's claimed controller.
    ///
    /// # Errors
    /// As [`Case::check`], and [`CheckError::Fault`] (see [`check_fault`]).
    pub fn check_fault(
        &self,
        fault: Fault,
        options: &CheckOptions,
    ) -> Result<CaseReport, CheckError> {
        self.check_with(Some(fault), options)
    }

    fn check_with(
        &self,
        fault: Option<Fault>,
        options: &CheckOptions,
    ) -> Result<CaseReport, CheckError> {
        let n = self.dof();
        let setup = CheckError::Param;
        let gains = self.gains.validate(n).map_err(setup)?;
        let g1 = self
            .downstream_global
            .build(GlobalRole::Downstream, n)
            .map_err(setup)?;
        let g2 = self
            .upstream_global
            .build(GlobalRole::Upstream, n)
            .map_err(setup)?;
        let (initial, trajectory) = (&self.initial, &self.trajectory);
        match (&self.model, fault) {
            (CaseModel::Constant(m), None) => {
                check_closed_loop(m.clone(), &gains, &g1, &g2, initial, trajectory, options)
            }
            (CaseModel::Tree(m), None) => {
                check_closed_loop(m.clone(), &gains, &g1, &g2, initial, trajectory, options)
            }
            (CaseModel::Constant(m), Some(f)) => {
                check_fault(f, m.clone(), &gains, &g1, &g2, initial, trajectory, options)
            }
            (CaseModel::Tree(m), Some(f)) => {
                check_fault(f, m.clone(), &gains, &g1, &g2, initial, trajectory, options)
            }
        }
    }
}
