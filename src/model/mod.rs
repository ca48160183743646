//! Robot models: the dynamics (4) M(ξ)ξ̈ + C(ξ, ξ̇)ξ̇ + g(ξ) = u that the uniting controller
//! compensates.
//!
//! [`RobotModel`] follows Drake's split between a checked entry point and an implementor's hook
//! (`CalcTimeDerivatives` over `DoCalcTimeDerivatives`): the `do_*` methods are the kernels an
//! implementation writes, trusted to receive slices of length [`RobotModel::dof`] with finite
//! entries; the methods without the prefix check their inputs, return a [`StateError`](crate::error::StateError) naming the
//! input and the joint, and call the kernel. The controller checks its inputs once at its own door
//! and then calls the kernels.
//!
//! Model and workspace are apart (Pinocchio's `Model`/`Data`): the model is immutable and the
//! workspace, made once by [`RobotModel::workspace`], holds all scratch memory, so that no kernel
//! allocates.
//!
//! - [`RobotModel`]: M, C, g and the fused passivity torque M a_r + C v_r + g of (8);
//! - [`ForwardDynamics`]: the acceleration under a torque, for a model a simulation can run;
//! - [`MatrixPath`]: any model with its passivity torque formed from the three matrices (the
//!   reference a fused recursion is checked against), and [`matrix_passivity_torque`], the same
//!   for an implementation of one's own;
//! - [`ConstantInertia`]: a constant SPD M with C = 0 and a constant g;
//! - [`eigen_bounds`]: λ_m and λ_M of a mass matrix, for the bound (16) of Lemma 4.

mod constant_inertia;
mod eigen;
mod forward;
mod matrix_path;
mod robot_model;

pub use constant_inertia::{ConstantInertia, ConstantInertiaError};
pub use eigen::{EigenBounds, eigen_bounds};
pub use forward::ForwardDynamics;
pub use matrix_path::{MatrixPath, MatrixPathWorkspace, MatrixScratch, matrix_passivity_torque};
pub use robot_model::RobotModel;
