//! Validated parameters: every hypothesis of Theorems 1 and 2 holds by construction.
//!
//! A [`GainSpec`] is what a user writes (in code, JSON or TOML): each gain a number for every
//! joint or a list with one value per joint ([`PerJoint`]). [`GainSpec::validate`] turns it into
//! [`UnitingGains`], whose fields are private, so that a value of that type proves
//! K1 > 0, K2 > K3 > 0, H1 > 0, H2 > H3 > 0, σ̄ > 0 and ρ̄ > 0 at every joint, all finite
//! (obligations `T2.gains`, `T1.gains`). A violation is a [`ParamError`] naming the parameter,
//! the joint and the inequality.

pub use crate::error::{ParamError, Parameter};
use crate::window::{AdaptiveWindow, WindowRole};
use serde::{Deserialize, Serialize};
use std::fmt;

/// A number for every joint, or a list with one value per joint.
///
/// In files: `k1 = 10.0` or `k1 = [10.0, 8.0, 5.0]` (integers are accepted as numbers).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum PerJoint {
    /// The same value at every joint.
    All(f64),
    /// One value per joint.
    Each(Vec<f64>),
}

impl<'de> Deserialize<'de> for PerJoint {
    /// A number or a list of numbers; anything else is an error that says so (an untagged
    /// enum would only say that no variant matched).
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = PerJoint;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number (for every joint) or a list of numbers (one per joint)")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<PerJoint, E> {
                Ok(PerJoint::All(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<PerJoint, E> {
                Ok(PerJoint::All(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<PerJoint, E> {
                Ok(PerJoint::All(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<PerJoint, A::Error> {
                let mut values = Vec::with_capacity(seq.size_hint().unwrap_or(0));
                while let Some(v) = seq.next_element::<f64>()? {
                    values.push(v);
                }
                Ok(PerJoint::Each(values))
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

impl From<f64> for PerJoint {
    fn from(v: f64) -> Self {
        PerJoint::All(v)
    }
}

impl From<Vec<f64>> for PerJoint {
    fn from(v: Vec<f64>) -> Self {
        PerJoint::Each(v)
    }
}

impl From<&[f64]> for PerJoint {
    fn from(v: &[f64]) -> Self {
        PerJoint::Each(v.to_vec())
    }
}

impl<const N: usize> From<[f64; N]> for PerJoint {
    fn from(v: [f64; N]) -> Self {
        PerJoint::Each(v.to_vec())
    }
}

impl PerJoint {
    /// The value at every joint: the number repeated `dof` times, or the list if it has `dof`
    /// entries, else `Err` with the list's length. Finiteness and ranges are the caller's
    /// checks ([`PerJoint::expand`] does them for a parameter of the controller).
    ///
    /// # Errors
    /// The list's length, when it is not `dof`.
    pub fn values(&self, dof: usize) -> Result<Vec<f64>, usize> {
        match self {
            PerJoint::All(v) => Ok(vec![*v; dof]),
            PerJoint::Each(v) if v.len() == dof => Ok(v.clone()),
            PerJoint::Each(v) => Err(v.len()),
        }
    }

    /// The same number or list with `f` applied to every value.
    pub fn map(&self, f: impl Fn(f64) -> f64) -> PerJoint {
        match self {
            PerJoint::All(v) => PerJoint::All(f(*v)),
            PerJoint::Each(v) => PerJoint::Each(v.iter().map(|x| f(*x)).collect()),
        }
    }

    /// The value at every joint, checked for length and finiteness.
    ///
    /// # Errors
    /// [`ParamError::WrongLength`] or [`ParamError::NotFinite`] naming `parameter`.
    pub fn expand(&self, parameter: Parameter, dof: usize) -> Result<Vec<f64>, ParamError> {
        let values = self.values(dof).map_err(|found| ParamError::WrongLength {
            parameter,
            expected: dof,
            found,
        })?;
        if let Some(joint) = values.iter().position(|v| !v.is_finite()) {
            return Err(ParamError::NotFinite {
                parameter,
                joint,
                value: values[joint],
            });
        }
        Ok(values)
    }

    /// As [`PerJoint::expand`], and every value > 0.
    ///
    /// # Errors
    /// As [`PerJoint::expand`], or [`ParamError::NotPositive`].
    pub fn expand_positive(
        &self,
        parameter: Parameter,
        dof: usize,
    ) -> Result<Vec<f64>, ParamError> {
        let values = self.expand(parameter, dof)?;
        check_positive(parameter, &values)?;
        Ok(values)
    }
}

/// Checks `values[i] > 0` for every joint.
///
/// # Errors
/// [`ParamError::NotPositive`] at the first joint that fails (NaN fails too).
pub fn check_positive(parameter: Parameter, values: &[f64]) -> Result<(), ParamError> {
    match values.iter().position(|v| v.is_nan() || *v <= 0.0) {
        Some(joint) => Err(ParamError::NotPositive {
            parameter,
            joint,
            value: values[joint],
        }),
        None => Ok(()),
    }
}

/// The gains of the uniting controller as a user writes them: each a number for every joint or
/// a list. Field names are the keys of gain files (JSON, TOML).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainSpec {
    /// K1 > 0, local gain (1/s).
    pub k1: PerJoint,
    /// K2 > K3, σ contraction rate (1/s).
    pub k2: PerJoint,
    /// K3 > 0, σ expansion rate (1/s).
    pub k3: PerJoint,
    /// H1 > 0, damping gain (N·m·s/rad).
    pub h1: PerJoint,
    /// H2 > H3, ρ contraction rate (1/s).
    pub h2: PerJoint,
    /// H3 > 0, ρ expansion rate (1/s).
    pub h3: PerJoint,
    /// σ̄ > 0, base width of the σ window (rad).
    pub sigma_bar: PerJoint,
    /// ρ̄ > 0, base width of the ρ window (rad/s).
    pub rho_bar: PerJoint,
}

impl GainSpec {
    /// Checks every hypothesis of Theorem 2 on the gains for a robot with `dof` joints.
    ///
    /// # Errors
    /// The first violated hypothesis, in the order K1, the σ window (σ̄, K2, K3, K2 > K3), H1,
    /// the ρ window (ρ̄, H2, H3, H2 > H3), as a [`ParamError`].
    // obligation: T2.gains
    // obligation: T2.widths
    // obligation: E6.implicit-hypotheses
    pub fn validate(&self, dof: usize) -> Result<UnitingGains, ParamError> {
        let local_gain = self.k1.expand_positive(Parameter::LocalGain, dof)?;
        let downstream = windows(
            WindowRole::Downstream,
            dof,
            &self.sigma_bar,
            &self.k2,
            &self.k3,
        )?;
        let damping = self.h1.expand_positive(Parameter::Damping, dof)?;
        let upstream = windows(WindowRole::Upstream, dof, &self.rho_bar, &self.h2, &self.h3)?;
        Ok(UnitingGains {
            local_gain,
            damping,
            downstream,
            upstream,
        })
    }
}

fn windows(
    role: WindowRole,
    dof: usize,
    width: &PerJoint,
    contraction: &PerJoint,
    expansion: &PerJoint,
) -> Result<Vec<AdaptiveWindow>, ParamError> {
    let [pw, pc, pe] = role.parameters();
    let width = width.expand(pw, dof)?;
    let contraction = contraction.expand(pc, dof)?;
    let expansion = expansion.expand(pe, dof)?;
    (0..dof)
        .map(|j| AdaptiveWindow::new(role, j, width[j], contraction[j], expansion[j]))
        .collect()
}

/// Gains of the uniting controller that satisfy every hypothesis of Theorem 2
/// (obligation `T2.gains`). Made by [`GainSpec::validate`].
#[derive(Clone, Debug, PartialEq)]
// obligation: T2.gains
pub struct UnitingGains {
    local_gain: Vec<f64>,
    damping: Vec<f64>,
    downstream: Vec<AdaptiveWindow>,
    upstream: Vec<AdaptiveWindow>,
}

impl UnitingGains {
    /// Degrees of freedom the gains were validated for.
    pub fn dof(&self) -> usize {
        self.local_gain.len()
    }

    /// K1 per joint.
    #[doc(alias = "K1")]
    pub fn local_gain(&self) -> &[f64] {
        &self.local_gain
    }

    /// H1 per joint.
    #[doc(alias = "H1")]
    pub fn damping(&self) -> &[f64] {
        &self.damping
    }

    /// The σ windows (σ̄, K2, K3) per joint.
    pub fn downstream_windows(&self) -> &[AdaptiveWindow] {
        &self.downstream
    }

    /// The ρ windows (ρ̄, H2, H3) per joint.
    pub fn upstream_windows(&self) -> &[AdaptiveWindow] {
        &self.upstream
    }
}

/// Checks an initial window state: finite, ≥ 0, one value per joint.
///
/// Negative states are mathematically allowed (V depends on σ², and the update keeps the sign)
/// but have no meaning as a window width; the checked entry points refuse them so that a sign
/// error in user code is caught.
///
/// # Errors
/// [`ParamError::WrongLength`], [`ParamError::NotFinite`] or [`ParamError::Negative`].
pub fn check_window_state(
    parameter: Parameter,
    values: &[f64],
    dof: usize,
) -> Result<(), ParamError> {
    if values.len() != dof {
        return Err(ParamError::WrongLength {
            parameter,
            expected: dof,
            found: values.len(),
        });
    }
    for (joint, &value) in values.iter().enumerate() {
        if !value.is_finite() {
            return Err(ParamError::NotFinite {
                parameter,
                joint,
                value,
            });
        }
        if value < 0.0 {
            return Err(ParamError::Negative {
                parameter,
                joint,
                value,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn spec() -> GainSpec {
        GainSpec {
            k1: 10.0.into(),
            k2: 20.0.into(),
            k3: 5.0.into(),
            h1: 30.0.into(),
            h2: 10.0.into(),
            h3: 2.0.into(),
            sigma_bar: 0.1.into(),
            rho_bar: [0.5, 1.0, 0.3].into(),
        }
    }

    /// `T2.gains`: values that satisfy every hypothesis are accepted.
    #[test]
    fn accepts_the_hypotheses() {
        let gains = spec().validate(3).unwrap();
        assert_eq!(gains.dof(), 3);
        assert_eq!(gains.local_gain(), &[10.0; 3]);
        assert_eq!(gains.upstream_windows()[1].width(), 1.0);
    }

    /// `T2.gains`: a violation names the parameter, the joint and the inequality.
    #[test]
    fn names_parameter_joint_and_inequality() {
        let mut s = spec();
        s.k3 = [1.0, 25.0, 1.0].into();
        let err = s.validate(3).unwrap_err();
        assert_eq!(
            err,
            ParamError::NotGreater {
                larger: Parameter::DownstreamContraction,
                smaller: Parameter::DownstreamExpansion,
                joint: 1,
                larger_value: 20.0,
                smaller_value: 25.0
            }
        );
        assert!(err.to_string().contains("k2 > k3"), "{err}");

        let mut s = spec();
        s.rho_bar = [0.5, 1.0].into();
        assert!(matches!(
            s.validate(3),
            Err(ParamError::WrongLength {
                parameter: Parameter::UpstreamWidth,
                expected: 3,
                found: 2
            })
        ));

        let mut s = spec();
        s.h1 = [1.0, 1.0, -1.0].into();
        let err = s.validate(3).unwrap_err();
        assert_eq!(
            (err.parameter(), err.joint()),
            (Parameter::Damping, Some(2))
        );
    }

    #[test]
    fn deserializes_numbers_and_lists() {
        let s: GainSpec = serde_json::from_str(
            r#"{"k1": 8, "k2": [20, 20], "k3": 5, "h1": 3, "h2": 10, "h3": 2,
                "sigma_bar": 0.1, "rho_bar": 0.5}"#,
        )
        .unwrap();
        assert_eq!(s.k2, PerJoint::Each(vec![20.0, 20.0]));
        assert!(s.validate(2).is_ok());
        assert!(serde_json::from_str::<GainSpec>(r#"{"k1": 8, "kk": 1}"#).is_err());
        let err = serde_json::from_str::<PerJoint>(r#""a""#)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("a number (for every joint) or a list of numbers"),
            "{err}"
        );
        assert!(serde_json::from_str::<PerJoint>("[1, true]").is_err());
    }

    #[test]
    fn window_state_must_be_nonnegative_and_finite() {
        assert!(check_window_state(Parameter::InitialSigma, &[0.0, 1.0], 2).is_ok());
        assert!(matches!(
            check_window_state(Parameter::InitialSigma, &[0.0, -1.0], 2),
            Err(ParamError::Negative { joint: 1, .. })
        ));
        assert!(check_window_state(Parameter::InitialRho, &[f64::NAN, 0.0], 2).is_err());
        assert!(check_window_state(Parameter::InitialRho, &[0.0], 2).is_err());
    }
}
