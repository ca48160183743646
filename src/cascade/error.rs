//! Why a cascade vector field could not be evaluated.

use crate::error::StateError;

/// Why a cascade vector field could not be evaluated.
#[derive(Clone, Debug, PartialEq)]
pub enum CascadeError {
    /// A state, matrix or buffer has the wrong size or a non-finite entry.
    State(StateError),
    /// The inertia matrix is not positive definite.
    NotPositiveDefinite,
}

impl std::fmt::Display for CascadeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CascadeError::State(e) => e.fmt(f),
            CascadeError::NotPositiveDefinite => {
                write!(f, "the inertia matrix is not positive definite")
            }
        }
    }
}

impl std::error::Error for CascadeError {}

impl From<StateError> for CascadeError {
    fn from(e: StateError) -> Self {
        CascadeError::State(e)
    }
}
