//! The desired trajectory ξ_d(t): a [`Desired`] sample of ξ_d, ξ̇_d and ξ̈_d at one instant
//! (what the control law takes), and the [`Trajectory`] kinds a scenario or a test writes: hold,
//! step, minimum-jerk point-to-point, and a sinusoid per joint. Each list has one value per
//! joint.

use serde::{Deserialize, Serialize};
use std::fmt;

/// The desired trajectory ξ_d(t) and its first two derivatives at the current instant.
#[derive(Clone, Copy, Debug)]
pub struct Desired<'a> {
    /// ξ_d.
    pub position: &'a [f64],
    /// ξ̇_d.
    pub velocity: &'a [f64],
    /// ξ̈_d.
    pub acceleration: &'a [f64],
}

impl<'a> Desired<'a> {
    /// A desired trajectory sample from position, velocity and acceleration.
    pub fn new(position: &'a [f64], velocity: &'a [f64], acceleration: &'a [f64]) -> Self {
        Self {
            position,
            velocity,
            acceleration,
        }
    }
}

/// Why a [`Trajectory`] does not fit a robot: the key (`target`, `duration`, ...) of the
/// `[trajectory]` table, the joint where it applies, and what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub enum TrajectoryError {
    /// A list does not have one value per joint.
    WrongLength {
        /// The key of the list.
        key: &'static str,
        /// The robot's joints.
        expected: usize,
        /// The list's length.
        found: usize,
    },
    /// A value is NaN or infinite.
    NonFinite {
        /// The key.
        key: &'static str,
        /// The joint, for a list.
        joint: Option<usize>,
        /// The value given.
        value: f64,
    },
    /// The duration of a minimum-jerk motion is not > 0.
    NonPositiveDuration {
        /// The duration given (s).
        value: f64,
    },
}

impl TrajectoryError {
    /// The key of the `[trajectory]` table the error is about (`target`, `duration`, ...).
    pub fn key(&self) -> &'static str {
        match self {
            TrajectoryError::WrongLength { key, .. } | TrajectoryError::NonFinite { key, .. } => {
                key
            }
            TrajectoryError::NonPositiveDuration { .. } => "duration",
        }
    }
}

impl fmt::Display for TrajectoryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TrajectoryError::WrongLength {
                key,
                expected,
                found,
            } => write!(
                f,
                "trajectory.{key}: {found} values for a robot with {expected} joints"
            ),
            TrajectoryError::NonFinite {
                key,
                joint: Some(j),
                ..
            } => write!(f, "trajectory.{key}: joint {j} is not finite"),
            TrajectoryError::NonFinite {
                key,
                joint: None,
                value,
            } => write!(f, "trajectory.{key}: {value} is not finite"),
            TrajectoryError::NonPositiveDuration { value } => {
                write!(f, "trajectory.duration: {value} must be > 0")
            }
        }
    }
}

impl std::error::Error for TrajectoryError {}

/// A desired joint trajectory, as written in a scenario's `[trajectory]` table (`kind = ...`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Trajectory {
    /// ξ_d ≡ `position`.
    Hold {
        /// The held position.
        position: Vec<f64>,
    },
    /// ξ_d = `initial` before `at` and `target` from `at` on; ξ̇_d = ξ̈_d = 0.
    Step {
        /// Position before the step.
        initial: Vec<f64>,
        /// Position after the step.
        target: Vec<f64>,
        /// Time of the step (s); 0 makes the goal `target` from the start.
        #[serde(default)]
        at: f64,
    },
    /// Minimum-jerk point-to-point motion from `initial` (held before `start`) to `target`
    /// (reached at `start + duration`): ξ_d = ξ_0 + Δ(10τ³ − 15τ⁴ + 6τ⁵), τ = (t − start)/duration.
    MinimumJerk {
        /// Start position.
        initial: Vec<f64>,
        /// Goal.
        target: Vec<f64>,
        /// Start time (s).
        #[serde(default)]
        start: f64,
        /// Duration (s), > 0.
        duration: f64,
    },
    /// ξ_d,i = c_i + a_i sin(2π f_i t + φ_i).
    Sinusoid {
        /// Centre c (rad).
        center: Vec<f64>,
        /// Amplitude a (rad).
        amplitude: Vec<f64>,
        /// Frequency f (Hz).
        frequency: Vec<f64>,
        /// Phase φ (rad); zero when omitted.
        #[serde(default)]
        phase: Option<Vec<f64>>,
    },
}

impl Trajectory {
    /// Checks that every list has `dof` finite entries and the duration is positive.
    ///
    /// # Errors
    /// [`TrajectoryError`] naming the offending key (and joint).
    pub fn validate(&self, dof: usize) -> Result<(), TrajectoryError> {
        let check = |key: &'static str, v: &[f64]| {
            if v.len() != dof {
                return Err(TrajectoryError::WrongLength {
                    key,
                    expected: dof,
                    found: v.len(),
                });
            }
            match v.iter().position(|x| !x.is_finite()) {
                Some(j) => Err(TrajectoryError::NonFinite {
                    key,
                    joint: Some(j),
                    value: v[j],
                }),
                None => Ok(()),
            }
        };
        let finite = |key: &'static str, x: f64| {
            if x.is_finite() {
                Ok(())
            } else {
                Err(TrajectoryError::NonFinite {
                    key,
                    joint: None,
                    value: x,
                })
            }
        };
        match self {
            Trajectory::Hold { position } => check("position", position),
            Trajectory::Step {
                initial,
                target,
                at,
            } => {
                check("initial", initial)?;
                check("target", target)?;
                finite("at", *at)
            }
            Trajectory::MinimumJerk {
                initial,
                target,
                start,
                duration,
            } => {
                check("initial", initial)?;
                check("target", target)?;
                finite("start", *start)?;
                if !(duration.is_finite() && *duration > 0.0) {
                    return Err(TrajectoryError::NonPositiveDuration { value: *duration });
                }
                Ok(())
            }
            Trajectory::Sinusoid {
                center,
                amplitude,
                frequency,
                phase,
            } => {
                check("center", center)?;
                check("amplitude", amplitude)?;
                check("frequency", frequency)?;
                if let Some(p) = phase {
                    check("phase", p)?;
                }
                Ok(())
            }
        }
    }

    /// The number of joints of the lists (of the first list).
    pub fn dof(&self) -> usize {
        match self {
            Trajectory::Hold { position } => position.len(),
            Trajectory::Step { initial, .. } | Trajectory::MinimumJerk { initial, .. } => {
                initial.len()
            }
            Trajectory::Sinusoid { center, .. } => center.len(),
        }
    }

    /// Writes ξ_d(t), ξ̇_d(t), ξ̈_d(t). Allocates nothing.
    ///
    /// # Panics
    /// If a buffer is shorter than the trajectory's lists (call [`Trajectory::validate`]).
    pub fn sample(&self, t: f64, q: &mut [f64], v: &mut [f64], a: &mut [f64]) {
        match self {
            Trajectory::Hold { position } => {
                q.copy_from_slice(position);
                v.fill(0.0);
                a.fill(0.0);
            }
            Trajectory::Step {
                initial,
                target,
                at,
            } => {
                q.copy_from_slice(if t < *at { initial } else { target });
                v.fill(0.0);
                a.fill(0.0);
            }
            Trajectory::MinimumJerk {
                initial,
                target,
                start,
                duration,
            } => {
                let tau = ((t - start) / duration).clamp(0.0, 1.0);
                let (t2, t3) = (tau * tau, tau * tau * tau);
                let p = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
                let dp = 30.0 * t2 * (1.0 - 2.0 * tau + t2) / duration;
                // Divided twice: duration² may underflow to 0 where the polynomial is 0 too.
                let ddp = 60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2) / duration / duration;
                for j in 0..q.len() {
                    let d = target[j] - initial[j];
                    q[j] = initial[j] + d * p;
                    v[j] = d * dp;
                    a[j] = d * ddp;
                }
            }
            Trajectory::Sinusoid {
                center,
                amplitude,
                frequency,
                phase,
            } => {
                for j in 0..q.len() {
                    let w = 2.0 * std::f64::consts::PI * frequency[j];
                    let arg = w * t + phase.as_ref().map_or(0.0, |p| p[j]);
                    let (s, c) = arg.sin_cos();
                    q[j] = center[j] + amplitude[j] * s;
                    v[j] = amplitude[j] * w * c;
                    a[j] = -amplitude[j] * w * w * s;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Velocity and acceleration are the derivatives of the position (central differences).
    #[test]
    fn derivatives_are_consistent() {
        let trajectories = [
            Trajectory::MinimumJerk {
                initial: vec![0.0, 1.0],
                target: vec![1.0, -1.0],
                start: 0.2,
                duration: 1.5,
            },
            Trajectory::Sinusoid {
                center: vec![0.1, 0.0],
                amplitude: vec![0.5, 0.2],
                frequency: vec![0.5, 1.0],
                phase: Some(vec![0.3, 1.0]),
            },
        ];
        let h = 1e-5;
        for tr in &trajectories {
            for &t in &[0.5, 0.9, 1.3] {
                let (mut q0, mut v0, mut a0) = ([0.0; 2], [0.0; 2], [0.0; 2]);
                let (mut qp, mut vp, mut ap) = ([0.0; 2], [0.0; 2], [0.0; 2]);
                let (mut qm, mut vm, mut am) = ([0.0; 2], [0.0; 2], [0.0; 2]);
                tr.sample(t, &mut q0, &mut v0, &mut a0);
                tr.sample(t + h, &mut qp, &mut vp, &mut ap);
                tr.sample(t - h, &mut qm, &mut vm, &mut am);
                for j in 0..2 {
                    assert!(((qp[j] - qm[j]) / (2.0 * h) - v0[j]).abs() < 1e-6, "{tr:?}");
                    assert!(((vp[j] - vm[j]) / (2.0 * h) - a0[j]).abs() < 1e-5, "{tr:?}");
                }
            }
        }
    }

    /// Each kind against its closed form, written independently (the minimum-jerk polynomial
    /// expanded, not factored as in `sample`), at times where every term matters: a start
    /// and a phase that are not 0, the step's own instant.
    #[test]
    fn samples_are_the_closed_forms() {
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * (1.0 + y.abs());
        let (mut q, mut v, mut a) = ([0.0; 2], [0.0; 2], [0.0; 2]);

        let hold = Trajectory::Hold {
            position: vec![0.3, -0.4],
        };
        hold.sample(7.0, &mut q, &mut v, &mut a);
        assert_eq!((q, v, a), ([0.3, -0.4], [0.0; 2], [0.0; 2]));

        let step = Trajectory::Step {
            initial: vec![0.0, 1.0],
            target: vec![2.0, 3.0],
            at: 0.5,
        };
        for (t, expected) in [(0.4999, [0.0, 1.0]), (0.5, [2.0, 3.0]), (0.6, [2.0, 3.0])] {
            step.sample(t, &mut q, &mut v, &mut a);
            assert_eq!((q, v, a), (expected, [0.0; 2], [0.0; 2]), "t = {t}");
        }

        let (start, duration) = (0.2, 1.5);
        let jerk = Trajectory::MinimumJerk {
            initial: vec![0.0, 1.0],
            target: vec![1.0, -1.0],
            start,
            duration,
        };
        for t in [0.0, 0.2, 0.575, 0.95, 1.3, 1.7, 2.5] {
            let tau = ((t - start) / duration).clamp(0.0, 1.0);
            let p = 10.0 * tau.powi(3) - 15.0 * tau.powi(4) + 6.0 * tau.powi(5);
            let dp = (30.0 * tau.powi(2) - 60.0 * tau.powi(3) + 30.0 * tau.powi(4)) / duration;
            let ddp = (60.0 * tau - 180.0 * tau.powi(2) + 120.0 * tau.powi(3)) / duration.powi(2);
            jerk.sample(t, &mut q, &mut v, &mut a);
            for (j, d) in [1.0, -2.0].into_iter().enumerate() {
                let q0 = [0.0, 1.0][j];
                assert!(close(q[j], q0 + d * p), "t = {t}, joint {j}: q {}", q[j]);
                assert!(close(v[j], d * dp), "t = {t}, joint {j}: v {}", v[j]);
                assert!(close(a[j], d * ddp), "t = {t}, joint {j}: a {}", a[j]);
            }
        }

        for phase in [Some(vec![0.3, 1.0]), None] {
            let sine = Trajectory::Sinusoid {
                center: vec![0.1, 0.0],
                amplitude: vec![0.5, 0.2],
                frequency: vec![0.5, 1.5],
                phase: phase.clone(),
            };
            let t = 0.7;
            sine.sample(t, &mut q, &mut v, &mut a);
            for j in 0..2 {
                let (c, amp, f) = ([0.1, 0.0][j], [0.5, 0.2][j], [0.5, 1.5][j]);
                let arg = 2.0 * std::f64::consts::PI * f * t + phase.as_ref().map_or(0.0, |p| p[j]);
                let w = 2.0 * std::f64::consts::PI * f;
                assert!(close(q[j], c + amp * arg.sin()), "joint {j}: q {}", q[j]);
                assert!(close(v[j], amp * w * arg.cos()), "joint {j}: v {}", v[j]);
                assert!(
                    close(a[j], -amp * w * w * arg.sin()),
                    "joint {j}: a {}",
                    a[j]
                );
            }
            assert_eq!(sine.dof(), 2);
        }
        for tr in [&hold, &step, &jerk] {
            assert_eq!(tr.dof(), 2, "{tr:?}");
        }
    }

    /// The error names the key and the joint, and says what is wrong.
    #[test]
    fn validation_names_the_key_and_the_joint() {
        let step = Trajectory::Step {
            initial: vec![0.0, 0.0],
            target: vec![1.0, f64::NAN],
            at: 0.0,
        };
        let err = step.validate(2).unwrap_err();
        assert_eq!(err.key(), "target");
        assert!(matches!(
            err,
            TrajectoryError::NonFinite { joint: Some(1), .. }
        ));
        assert_eq!(err.to_string(), "trajectory.target: joint 1 is not finite");
        let err = step.validate(3).unwrap_err();
        assert_eq!(
            err,
            TrajectoryError::WrongLength {
                key: "initial",
                expected: 3,
                found: 2
            }
        );
        let jerk = Trajectory::MinimumJerk {
            initial: vec![0.0],
            target: vec![1.0],
            start: 0.0,
            duration: 0.0,
        };
        assert_eq!(
            jerk.validate(1),
            Err(TrajectoryError::NonPositiveDuration { value: 0.0 })
        );
        assert_eq!(jerk.validate(1).unwrap_err().key(), "duration");
    }

    #[test]
    fn minimum_jerk_reaches_the_target_at_rest() {
        let tr = Trajectory::MinimumJerk {
            initial: vec![0.0],
            target: vec![2.0],
            start: 1.0,
            duration: 2.0,
        };
        let (mut q, mut v, mut a) = ([0.0], [0.0], [0.0]);
        tr.sample(0.5, &mut q, &mut v, &mut a);
        assert_eq!((q[0], v[0], a[0]), (0.0, 0.0, 0.0));
        tr.sample(3.5, &mut q, &mut v, &mut a);
        assert_eq!((q[0], v[0], a[0]), (2.0, 0.0, 0.0));
    }
}
