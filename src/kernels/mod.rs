//! Certified floating-point kernels for the control law and the dynamics: `exp` and `tanh` (with
//! its slope) as range reduction plus a minimax polynomial or rational, one at a time and
//! batched over the joints; their dual-number forms; `sin_cos` for the joint transforms; and
//! the rounding tolerances of the Lyapunov monitors, derived from certified bounds instead of a
//! fixed relative slack.
//!
//! Every bound below is proved by the scripts of `proofs/fp/` (Sollya for the approximation
//! errors, Gappa for the rounding of each evaluation as written here: same operations in the
//! same order, binary64, round to nearest, no FMA), which `proofs/fp/check.sh` re-checks; the
//! claims and what each assumes are listed in `proofs/fp/README.md`.
//!
//! | kernel | domain | certified error | scripts |
//! |---|---|---|---|
//! | [`exp`] | every f64 | 0.521 ulp (normal results), 0.761 ulp (subnormal results) | `exp.sollya`, `exp_reduction.g`, `exp_eval.g` |
//! | [`tanh`] | \|x\| ≤ 0.625 | 0.985 ulp (x itself for \|x\| < 2^-27) | `tanh_rational.sollya`, `tanh_rational_[1-5].g` |
//! | [`tanh`] | \|x\| ≥ 0.625 | 0.764 ulp (±1 exactly for \|x\| ≥ 19.07) | `exp_reduction.g`, `exp_eval.g`, `tanh_exp[_tail].g` |
//! | [`tolerance`] | the upstream monitor's margin | τ (module docs) | `monitor.g`, `window.g`, README |
//! | [`tanh_sech2`] | every f64 | value: as [`tanh`]; slope: tested only | `tests/kernels.rs` |
//! | [`sin_cos`] | \|x\| < 1024 (libm beyond) | sin 0.859 ulp, cos 0.846 ulp | `sincos.sollya`, `sincos_reduction.g`, `sin_eval.g`, `cos_eval.g` |
//!
//! No kernel allocates or branches on its data (but for [`sin_cos`]'s one test, to libm beyond
//! |x| = 1024, which [`sin_cos_slice`] takes once per call, outside its lane loop): the special
//! cases (NaN, ±∞, overflow, underflow, the two branches of tanh) are selects, so that the
//! batched forms
//! ([`exp_slice`], [`exp_in_place`], [`exp4`], [`tanh_slice`], [`tanh_in_place`], [`tanh4`],
//! [`tanh_sech2_slice`], [`tanh_sech24`], [`sin_cos_slice`]) vectorize on the
//! x86-64 baseline (SSE2) and give, lane for lane, the bits of the scalar calls. Outputs are
//! deterministic: the same input gives the same bits on every build of the same target
//! (Rust never contracts a·b + c into an FMA).
//!
//! The window value E = exp(−V) is [`exp`] itself: a version for nonpositive arguments would
//! save one select per lane and nothing else (the two-step scaling is needed for the
//! subnormal results either way).

//! ## Where they serve the law (issue 15)
//!
//! - `window::AdaptiveWindow::value<D>` is `exp_dual(-self.energy(x, w))`; `evaluate` and
//!   `window::state_value` (σ = exp(ln σ), ρ = exp(ln ρ)) are [`exp`]. The logarithms (a
//!   state's ln|w|, the ceiling's ln w*) stay libm's `ln`.
//! - `global::stable_tanh<D>` is [`tanh_dual`]; `TanhSaturation::value_and_slope` is
//!   [`tanh_sech2`] (its slope −k·sech² has no 1 − t² cancellation); the batched
//!   `GlobalController::values` and `values_and_slopes` of `TanhSaturation` are [`tanh`] and
//!   [`tanh_sech2`] in chunks of joints (one chunk of all of them below four joints).
//! - `UnitingController::compute`/`step`: passes over the joint arrays instead of one call per
//!   joint, in chunks of joints: ξ̃, V_σ and E_σ = exp(−V_σ) into `out.e_sigma` (one lane
//!   pass, `controller::lanes`); the downstream saturation (values and slopes); the algebra of
//!   (6), (7), ξ̈_r, V_ρ and E_ρ = exp(−V_ρ) (one lane pass); the upstream saturation; the
//!   feedback (9); after the update of ln σ, ln ρ, [`exp`] over them. Bit for bit the
//!   per-joint calls.
//! - `lyapunov::upstream_report`: `tolerance` = [`tolerance::upstream_margin`] (plus, if
//!   wanted, a user slack on top).
//! - Every recursion of `dynamics::algorithms` (the passivity torque, RNEA, ABA, CRBA, the
//!   gravity and Coriolis terms) first takes sin and cos of every joint angle at once
//!   (`dynamics::spatial::joint_sin_cos`: [`sin_cos`]'s branch-free form over the joints on
//!   f64, the scalar's own `sin_cos` on dual numbers), then builds each joint transform from
//!   them.

mod batch;
pub(crate) mod chunks;
mod dual;
mod exp;
mod exp_table;
pub mod forms;
mod sincos;
mod tanh;
pub mod tolerance;

pub(crate) use batch::{exp_chunks, tanh_chunk, tanh_sech2_chunk};
pub use batch::{
    exp_in_place, exp_slice, exp4, tanh_in_place, tanh_sech2_in_place, tanh_sech2_slice,
    tanh_sech24, tanh_slice, tanh4,
};
pub use dual::{exp_dual, tanh_dual};
pub use exp::exp;
pub use sincos::{sin_cos, sin_cos_slice};
pub(crate) use sincos::{sin_cos_in_range, sin_cos_reduced};
pub use tanh::{tanh, tanh_sech2};
