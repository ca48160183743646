//! Theorem 2 and its lemmas checked on closed-loop trajectories against numbers derived from
//! the gains and the initial condition (`proofs/verification.md`), each check reported under
//! its obligation ID with a margin; the strategies that draw the cases, and campaigns of many.
//!
//! - [`envelope`]: the derived bounds and horizons ([`Envelope`]);
//! - [`closed_loop`]: the closed loop robot + controller as an ODE, the controller the claimed
//!   one or any [`Law`];
//! - [`faults`]: a catalogue of wrong closed loops ([`Fault`]), to show that the checks flag
//!   them;
//! - [`report`]: what a check reports ([`Outcome`], [`CaseReport`]) and how it is configured
//!   ([`CheckOptions`], [`InitialCondition`]);
//! - [`check`]: [`check_closed_loop`] (every obligation of [`CLOSED_LOOP_OBLIGATIONS`] on one
//!   case), [`check_fault`] (the same on a wrong loop) and [`check_unforced_downstream`]
//!   (Lemma 2);
//! - [`case`]: one case (model, gains, globals, initial condition, trajectory);
//! - `strategies` (cargo feature `strategies`): proptest strategies that draw cases and their
//!   parts, for property tests of one's own;
//! - `campaign` (cargo feature `campaign`, on by default): many cases in parallel, each
//!   reproducible from a seed and an index;
//! - `register` (cargo feature `register`, on by default): the proof-obligation register
//!   `proofs/register.toml`, its links to the code and the tests checked at the item, and the
//!   status of its evidence in a saved test log.
//!
//! The crate's property tests (`tests/verification.rs`) and `ava campaign` run the same
//! checks, on cases drawn by the strategies.

#[cfg(feature = "campaign")]
pub mod campaign;
pub mod case;
pub mod check;
pub mod closed_loop;
mod dop853;
pub mod envelope;
pub mod faults;
#[cfg(test)]
mod fixtures;
mod json_float;
mod judge;
mod memo;
#[cfg(feature = "register")]
pub mod register;
pub mod report;
mod sampling;
#[cfg(feature = "strategies")]
pub mod strategies;

pub use case::{Case, CaseModel};
pub use check::{
    CLOSED_LOOP_OBLIGATIONS, check_closed_loop, check_fault, check_unforced_downstream,
};
pub use closed_loop::{ClosedLoop, Law, UnforcedDownstream, UnforcedLaw};
pub use envelope::{
    CascadeStart, Confinement, Envelope, Horizons, InertiaRange, Tolerances, sector_floor,
    sector_slope,
};
pub use faults::{Fault, LateTorque};
pub use report::{CaseReport, CheckError, CheckOptions, InitialCondition, Outcome};
