//! The controllers a simulation can run, behind one interface ([`Controller`]): the uniting
//! controller of Theorem 2 with its Lyapunov monitors ([`UnitingWithMonitors`]), PD with gravity
//! compensation and its variant with the stiffness torque saturated per joint ([`PdGravity`],
//! the baseline of the paper's second experiment), Slotine–Li, which is also the uniting
//! controller's local action alone ([`SlotineLi`]), and a switch from one controller to another
//! at a given time ([`Switched`]).

mod interface;
mod pd_gravity;
mod slotine_li;
mod switched;
mod uniting;

pub use interface::{Controller, LyapunovSample, Telemetry};
pub use pd_gravity::PdGravity;
pub use slotine_li::SlotineLi;
pub use switched::Switched;
pub use uniting::UnitingWithMonitors;

/// The uniting controller in a simulation: the old name of [`UnitingWithMonitors`].
#[deprecated(note = "renamed `UnitingWithMonitors` (it is not a second controller)")]
pub type Ava<R> = UnitingWithMonitors<R>;
