//! Errors of states, references and buffers handed to a checked entry point ([`StateError`],
//! naming the [`Input`] and the joint), of parts made for different numbers of joints
//! ([`DofMismatch`]), and the checks that produce them.

use std::fmt;

/// A named input of a checked entry point: what a [`StateError`] points at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Input {
    /// Measured joint positions ξ (`q`).
    Position,
    /// Measured joint velocities ξ̇ (`v`).
    Velocity,
    /// Joint accelerations ξ̈ (`a`).
    Acceleration,
    /// Desired positions ξ_d.
    DesiredPosition,
    /// Desired velocities ξ̇_d.
    DesiredVelocity,
    /// Desired accelerations ξ̈_d.
    DesiredAcceleration,
    /// Reference velocity ξ̇_r.
    ReferenceVelocity,
    /// Reference acceleration ξ̈_r.
    ReferenceAcceleration,
    /// Sliding variable s.
    Sliding,
    /// Tracking error ξ̃.
    TrackingError,
    /// Downstream window state σ.
    Sigma,
    /// Upstream window state ρ.
    Rho,
    /// Joint torques u.
    Torque,
    /// An inertia matrix M handed in by the caller.
    MassMatrix,
    /// A Coriolis matrix C handed in by the caller.
    CoriolisMatrix,
    /// An output buffer handed in by the caller.
    Output,
    /// A time step dt.
    TimeStep,
    /// A time t (or a horizon).
    Time,
    /// A numerical tolerance.
    Tolerance,
}

impl Input {
    /// The symbol used in the paper and in the docs.
    pub fn symbol(self) -> &'static str {
        match self {
            Input::Position => "q",
            Input::Velocity => "v",
            Input::Acceleration => "a",
            Input::DesiredPosition => "q_d",
            Input::DesiredVelocity => "v_d",
            Input::DesiredAcceleration => "a_d",
            Input::ReferenceVelocity => "v_r",
            Input::ReferenceAcceleration => "a_r",
            Input::Sliding => "s",
            Input::TrackingError => "xi_tilde",
            Input::Sigma => "sigma",
            Input::Rho => "rho",
            Input::Torque => "u",
            Input::MassMatrix => "M",
            Input::CoriolisMatrix => "C",
            Input::Output => "output",
            Input::TimeStep => "dt",
            Input::Time => "t",
            Input::Tolerance => "tol",
        }
    }
}

/// A state, reference or buffer handed to a checked entry point is unusable.
#[derive(Clone, Debug, PartialEq)]
pub enum StateError {
    /// The slice does not have one entry per degree of freedom.
    WrongLength {
        /// Which input.
        input: Input,
        /// The model's degrees of freedom.
        expected: usize,
        /// The slice's length.
        found: usize,
    },
    /// An entry is NaN or infinite.
    NonFinite {
        /// Which input.
        input: Input,
        /// The joint (index into the slice).
        joint: usize,
        /// The offending value.
        value: f64,
    },
    /// A scalar input (a time step) is out of its domain.
    OutOfDomain {
        /// Which input.
        input: Input,
        /// The offending value.
        value: f64,
        /// The condition it must satisfy, e.g. `"dt > 0 and finite"`.
        condition: &'static str,
    },
    /// A scalar input (a time step) exceeds the largest value the entry point accepts.
    ExceedsLimit {
        /// Which input.
        input: Input,
        /// The offending value.
        value: f64,
        /// The largest accepted value.
        limit: f64,
    },
}

impl StateError {
    /// The input the error is about.
    pub fn input(&self) -> Input {
        match self {
            StateError::WrongLength { input, .. }
            | StateError::NonFinite { input, .. }
            | StateError::OutOfDomain { input, .. }
            | StateError::ExceedsLimit { input, .. } => *input,
        }
    }

    /// The joint the error is about, if it is about one entry.
    pub fn joint(&self) -> Option<usize> {
        match self {
            StateError::NonFinite { joint, .. } => Some(*joint),
            StateError::WrongLength { .. }
            | StateError::OutOfDomain { .. }
            | StateError::ExceedsLimit { .. } => None,
        }
    }
}

impl fmt::Display for StateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StateError::WrongLength {
                input,
                expected,
                found,
            } => write!(
                f,
                "{} has {found} entries, the model has {expected} degrees of freedom",
                input.symbol()
            ),
            StateError::NonFinite {
                input,
                joint,
                value,
            } => write!(
                f,
                "{} at joint {joint} is {value}, expected a finite number",
                input.symbol()
            ),
            StateError::OutOfDomain {
                input,
                value,
                condition,
            } => write!(f, "{} = {value} violates {condition}", input.symbol()),
            StateError::ExceedsLimit {
                input,
                value,
                limit,
            } => write!(
                f,
                "{} = {value} exceeds the largest accepted value {limit}",
                input.symbol()
            ),
        }
    }
}

impl std::error::Error for StateError {}

/// Two parts of a controller were made for different numbers of joints.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DofMismatch {
    /// What disagrees (`"downstream global controller"`, `"downstream subsystem"`, ...).
    pub what: &'static str,
    /// The degrees of freedom it should have.
    pub expected: usize,
    /// The degrees of freedom it has.
    pub found: usize,
}

impl fmt::Display for DofMismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} has {} degrees of freedom, expected {}",
            self.what, self.found, self.expected
        )
    }
}

impl std::error::Error for DofMismatch {}

/// Checks that a part made for `found` joints (`None`: any number) fits `expected` joints.
///
/// # Errors
/// [`DofMismatch`] naming `what`.
pub fn check_dof(
    what: &'static str,
    expected: usize,
    found: Option<usize>,
) -> Result<(), DofMismatch> {
    match found {
        Some(found) if found != expected => Err(DofMismatch {
            what,
            expected,
            found,
        }),
        _ => Ok(()),
    }
}

/// Checks that `x` has `dof` entries, all finite.
///
/// # Errors
/// [`StateError::WrongLength`] or [`StateError::NonFinite`] naming `input` and the joint.
// obligation: C.checked-door
// obligation: M.joint-space
pub fn check_vector(input: Input, x: &[f64], dof: usize) -> Result<(), StateError> {
    check_length(input, x.len(), dof)?;
    // One branch-free pass (the control step checks five inputs); the position only on failure.
    if all_finite(x) {
        return Ok(());
    }
    match x.iter().position(|v| !v.is_finite()) {
        Some(joint) => Err(StateError::NonFinite {
            input,
            joint,
            value: x[joint],
        }),
        None => Ok(()),
    }
}

/// Whether every entry is finite, in one branch-free pass of integer operations on the bits
/// (which vectorizes, unlike a search for the first non-finite entry).
#[inline]
pub(crate) fn all_finite(x: &[f64]) -> bool {
    x.iter().fold(0, |any, v| any | non_finite_bit(*v)) == 0
}

/// 1 if x is NaN or ±∞, else 0: its 11 exponent bits are all ones exactly then.
#[inline(always)]
pub(crate) fn non_finite_bit(x: f64) -> u64 {
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    ((x.to_bits() & EXPONENT) + (1 << 52)) >> 63
}

/// Checks that a buffer of `len` entries has `dof` of them.
///
/// # Errors
/// [`StateError::WrongLength`] naming `input`.
pub fn check_length(input: Input, len: usize, dof: usize) -> Result<(), StateError> {
    if len == dof {
        Ok(())
    } else {
        Err(StateError::WrongLength {
            input,
            expected: dof,
            found: len,
        })
    }
}

/// Checks that a matrix is `dof × dof` with finite entries.
///
/// # Errors
/// [`StateError::WrongLength`] (rows, then columns) or [`StateError::NonFinite`] (the joint is
/// the column-major index of the entry) naming `input`.
pub fn check_square_matrix(
    input: Input,
    m: &nalgebra::DMatrix<f64>,
    dof: usize,
) -> Result<(), StateError> {
    check_length(input, m.nrows(), dof)?;
    check_length(input, m.ncols(), dof)?;
    check_vector(input, m.as_slice(), dof * dof)
}

/// Checks that a time step is positive and finite.
///
/// # Errors
/// [`StateError::OutOfDomain`] naming `dt`.
pub fn check_time_step(dt: f64) -> Result<(), StateError> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(StateError::OutOfDomain {
            input: Input::TimeStep,
            value: dt,
            condition: "dt > 0 and finite",
        })
    }
}

/// Checks that a scalar input is at most `limit`.
///
/// # Errors
/// [`StateError::ExceedsLimit`] naming `input`.
pub fn check_limit(input: Input, value: f64, limit: f64) -> Result<(), StateError> {
    if value <= limit {
        Ok(())
    } else {
        Err(StateError::ExceedsLimit {
            input,
            value,
            limit,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A mismatch names the part, what it has and what it should have; `None` (a part made
    /// for any number of joints) and an equal count pass.
    #[test]
    fn dof_check_names_the_part_and_both_counts() {
        let err = check_dof("downstream global controller", 3, Some(2)).unwrap_err();
        assert_eq!(
            err,
            DofMismatch {
                what: "downstream global controller",
                expected: 3,
                found: 2
            }
        );
        assert_eq!(
            err.to_string(),
            "downstream global controller has 2 degrees of freedom, expected 3"
        );
        assert_eq!(check_dof("x", 3, Some(3)), Ok(()));
        assert_eq!(check_dof("x", 3, None), Ok(()));
    }

    /// The bit test of `all_finite` is `f64::is_finite` on every class of double.
    #[test]
    fn all_finite_is_is_finite() {
        let specials = [
            0.0,
            -0.0,
            5e-324,
            -1e-310,
            f64::MIN_POSITIVE,
            1.0,
            -3.5,
            f64::MAX,
            f64::MIN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
            f64::from_bits(0x7ff0_0000_0000_0001),
            f64::from_bits(0xfff8_0000_0000_0000),
        ];
        for &x in &specials {
            assert_eq!(all_finite(&[x]), x.is_finite(), "{x:e}");
            assert_eq!(all_finite(&[1.0, x, 2.0, 3.0, 4.0]), x.is_finite(), "{x:e}");
        }
        assert!(all_finite(&[]));
        // Two, three and four non-finite entries: the flags are or-ed, never cancelled (an
        // exclusive or would call an even number of them finite).
        for &x in specials.iter().filter(|x| !x.is_finite()) {
            assert!(!all_finite(&[x, x]), "{x:e}");
            assert!(!all_finite(&[x, 1.0, f64::NAN]), "{x:e}");
            assert!(!all_finite(&[x, x, x, x, 0.0]), "{x:e}");
        }
    }

    #[test]
    fn vector_check_names_input_and_joint() {
        let err = check_vector(Input::Velocity, &[0.0, f64::NAN], 2).unwrap_err();
        assert!(matches!(
            err,
            StateError::NonFinite {
                input: Input::Velocity,
                joint: 1,
                ..
            }
        ));
        assert!(err.to_string().contains("v at joint 1"));
        assert_eq!((err.input(), err.joint()), (Input::Velocity, Some(1)));
        let err = check_vector(Input::Position, &[0.0], 2).unwrap_err();
        assert_eq!(
            err,
            StateError::WrongLength {
                input: Input::Position,
                expected: 2,
                found: 1
            }
        );
    }

    #[test]
    fn time_step_must_be_positive_and_finite() {
        assert!(check_time_step(1e-3).is_ok());
        assert!(check_limit(Input::TimeStep, 1.0, 1.0).is_ok());
        let e = check_limit(Input::TimeStep, 1.5, 1.0).unwrap_err();
        assert_eq!(e.input(), Input::TimeStep);
        assert_eq!(e.joint(), None);
        assert_eq!(
            e.to_string(),
            "dt = 1.5 exceeds the largest accepted value 1"
        );
        for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(check_time_step(dt).is_err(), "dt = {dt}");
        }
    }
}
