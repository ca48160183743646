//! The closed loop (10) as a cascade (12) of two typed subsystems.
//!
//! ```text
//! upstream   z₁ = (s, ρ):   M ṡ = −(C + E_ρ H1) s + (I − E_ρ) v_g2(s)        (10a)
//!                           ρ̇ = (H3 − E_ρ H2) ρ                               (10b)
//! downstream z₂ = (ξ̃, σ):  ξ̃̇ = −E_σ K1 ξ̃ + (I − E_σ) v_g1(ξ̃) + s          (10c)
//!                           σ̇ = (K3 − E_σ K2) σ                               (10d)
//! ```
//!
//! The upstream does not depend on z₂ except through time (M(ξ(t)), C(ξ(t), ξ̇(t))); the
//! downstream is driven by s alone (the selection G of (12b)). The types enforce this wiring:
//! [`Downstream::derivative`] takes a [`SlidingVariable`], which only [`UpstreamState::sliding`]
//! makes, and [`Cascade::new`] takes the upstream first and the downstream second. A slice of
//! numbers is not a sliding variable:
//!
//! ```compile_fail
//! use ava_control::cascade::{Downstream, DownstreamState, SlidingVariable};
//! use ava_control::global::NoGlobal;
//! fn wire(d: &Downstream<NoGlobal>, z2: &DownstreamState, out: &mut DownstreamState) {
//!     // The downstream's own error is not the upstream's s: this does not compile.
//!     let _ = d.derivative(z2, SlidingVariable(&z2.xi_tilde), out);
//! }
//! ```
//!
//! nor can the subsystems be swapped in the composition:
//!
//! ```compile_fail
//! use ava_control::cascade::{Cascade, Downstream, Upstream};
//! use ava_control::global::NoGlobal;
//! fn swap(u: Upstream<NoGlobal>, d: Downstream<NoGlobal>) {
//!     let _ = Cascade::new(d, u); // expected Upstream, found Downstream
//! }
//! ```
//!
//! while the right wiring does:
//!
//! ```
//! use ava_control::cascade::{Downstream, DownstreamState, UpstreamState};
//! use ava_control::global::NoGlobal;
//! fn wire(d: &Downstream<NoGlobal>, z1: &UpstreamState, z2: &DownstreamState,
//!         out: &mut DownstreamState) -> Result<(), ava_control::error::StateError> {
//!     d.derivative(z2, z1.sliding(), out)
//! }
//! ```

mod blend;
mod composition;
mod downstream;
mod error;
mod sliding;
mod upstream;

pub use blend::blend;
pub use composition::{Cascade, CascadeState};
pub(crate) use downstream::terms_at as downstream_terms_at;
pub use downstream::{Downstream, DownstreamState, DownstreamTerms};
pub use error::CascadeError;
pub use sliding::SlidingVariable;
pub(crate) use upstream::terms_at as upstream_terms_at;
pub use upstream::{Upstream, UpstreamState, UpstreamTerms};
