//! Gains from the robot: what the workspace of an arm asks of the gains of Theorem 2, and a
//! gain design that meets it.
//!
//! - [`workspace_bounds`]: the range of every Mᵢᵢ(q), λ_m = min_q eig M(q), λ_M = max_q eig M(q),
//!   the largest condition number and the largest |gᵢ(q)| over the box of the joint limits,
//!   each with where it is attained ([`WorkspaceBounds`]); a seeded Latin-hypercube sample
//!   refined by compass searches, eigenvalues by faer ([`SymmetricEigenvalues`]). **Sampled
//!   bounds are estimates, not certificates** (obligation `D.sampled-bounds`, tier
//!   `tested-only`): they are the evidence a user needs for the assumption `T2.inertia-bounds`
//!   of Theorem 2, not a proof of it.
//! - [`design_gains`]: gains from those bounds, the torque limits and a target bandwidth, every
//!   rule with its reason ([`GainDesign`], [`JointDesign`]), and the figures derived from them
//!   ([`DerivedFigures`]: the upstream rate floor, the fastest upstream rate per control
//!   period, the c of (18) and the horizons of `proofs/verification.md` for a reference step).
//! - [`DesignError`]: why a robot or an option was refused, naming the joint or the option.
//!
//! `ava gains --urdf PATH` prints a design and writes its `[controller]` table; the scenario
//! runner uses it when a scenario gives no gains (`docs/guide.md`, "Choosing gains").
//!
//! # Example
//!
//! ```
//! use ava_control::design::{DesignTargets, design_gains};
//! use ava_control::dynamics::TreeModel;
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let arm = TreeModel::from_urdf_file(concat!(
//!     env!("CARGO_MANIFEST_DIR"),
//!     "/tests/data/reference/double_pendulum.urdf"
//! ))?;
//! let design = design_gains(&arm, &DesignTargets::default())?;
//! let b = &design.bounds;
//! assert!(0.0 < b.lambda_min.value && b.lambda_min.value <= b.lambda_max.value);
//! // Every joint's upstream rate H1ᵢ/Mᵢᵢ(q) is at least the upstream ω over the workspace.
//! assert!(design.figures.upstream_rate_floor >= design.upstream_omega * (1.0 - 1e-12));
//! let gains = design.gains.validate(arm.dof())?; // the hypotheses of Theorem 2 hold
//! # let _ = gains;
//! # Ok(())
//! # }
//! ```

mod bounds;
mod eigen;
mod error;
mod figures;
mod gains;

pub use bounds::{
    Extreme, Interval, JointRange, SearchOptions, WorkspaceBounds, joint_ranges,
    largest_damped_rate, workspace_bounds,
};
pub use eigen::{EigenFailure, SymmetricEigenvalues};
pub use error::DesignError;
pub use figures::{DerivedFigures, HORIZON_TOLERANCE, ReferenceStep};
pub use gains::{
    DesignTargets, GainDesign, JointDesign, MAX_RATE_PER_PERIOD, design_from_bounds, design_gains,
};
