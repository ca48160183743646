//! Typed errors of the checked entry points.
//!
//! Every error names what was wrong (which parameter or input, which joint, which inequality),
//! so that a user can fix the call without reading the source. A call that fails leaves every
//! piece of state it was handed exactly as it was.
//!
//! - [`ParamError`]: a gain or global-controller parameter violates a hypothesis of Theorem 1
//!   or 2 ([`Parameter`] names it);
//! - [`StateError`]: a state, reference or buffer is unusable ([`Input`] names it);
//! - [`DofMismatch`]: two parts were made for different numbers of joints.
//!
//! This module is the bottom layer of the crate: every other module may use it, and it uses
//! none of them.

mod param;
mod state;
pub(crate) use state::{all_finite, non_finite_bit};

pub use param::{ParamError, Parameter};
pub use state::{
    DofMismatch, Input, StateError, check_dof, check_length, check_limit, check_square_matrix,
    check_time_step, check_vector,
};
