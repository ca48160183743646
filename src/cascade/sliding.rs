//! The sliding variable s as the downstream's input: only the upstream's state hands one out
//! ([`UpstreamState::sliding`](super::UpstreamState::sliding)), so that a wrong wiring does not
//! compile (see the module docs of [`cascade`](super)).

/// The sliding variable s as the input of the downstream subsystem; see the module docs.
#[derive(Clone, Copy, Debug)]
// obligation: T3.cascade
pub struct SlidingVariable<'a>(pub(super) &'a [f64]);

impl SlidingVariable<'_> {
    /// The values of s.
    pub fn as_slice(&self) -> &[f64] {
        self.0
    }
}
