//! Errors of parameters: which parameter of the controller (with its symbol in the paper),
//! which joint, and which hypothesis of Theorems 1 and 2 it violates.

use std::fmt;

/// A parameter of the controller, with its symbol in the paper.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Parameter {
    /// K1: local proportional gain of the downstream subsystem (2a), (6).
    LocalGain,
    /// K2: contraction rate of the σ window (2b), (10d).
    DownstreamContraction,
    /// K3: expansion rate of the σ window (2b), (10d).
    DownstreamExpansion,
    /// H1: damping gain of the upstream subsystem (9).
    Damping,
    /// H2: contraction rate of the ρ window (10b).
    UpstreamContraction,
    /// H3: expansion rate of the ρ window (10b).
    UpstreamExpansion,
    /// σ̄: base width of the σ window (3), (5).
    DownstreamWidth,
    /// ρ̄: base width of the ρ window (5).
    UpstreamWidth,
    /// Bound b of the downstream global controller v_g1 (a velocity).
    DownstreamGlobalBound,
    /// Gain k of the downstream global controller v_g1.
    DownstreamGlobalGain,
    /// Bound b of the upstream global controller v_g2 (a torque).
    UpstreamGlobalBound,
    /// Gain k of the upstream global controller v_g2.
    UpstreamGlobalGain,
    /// Initial window state σ(0).
    InitialSigma,
    /// Initial window state ρ(0).
    InitialRho,
}

impl Parameter {
    /// The key of the parameter in gain files (`"k2"`, `"sigma_bar"`, `"upstream_global.bound"`);
    /// the paper's symbol is in [`Parameter::meaning`]'s variant docs (K2, σ̄, ...).
    pub fn symbol(self) -> &'static str {
        match self {
            Parameter::LocalGain => "k1",
            Parameter::DownstreamContraction => "k2",
            Parameter::DownstreamExpansion => "k3",
            Parameter::Damping => "h1",
            Parameter::UpstreamContraction => "h2",
            Parameter::UpstreamExpansion => "h3",
            Parameter::DownstreamWidth => "sigma_bar",
            Parameter::UpstreamWidth => "rho_bar",
            Parameter::DownstreamGlobalBound => "downstream_global.bound",
            Parameter::DownstreamGlobalGain => "downstream_global.gain",
            Parameter::UpstreamGlobalBound => "upstream_global.bound",
            Parameter::UpstreamGlobalGain => "upstream_global.gain",
            Parameter::InitialSigma => "sigma0",
            Parameter::InitialRho => "rho0",
        }
    }

    /// What the parameter is, in words.
    pub fn meaning(self) -> &'static str {
        match self {
            Parameter::LocalGain => "local gain",
            Parameter::DownstreamContraction => "sigma contraction rate",
            Parameter::DownstreamExpansion => "sigma expansion rate",
            Parameter::Damping => "damping gain",
            Parameter::UpstreamContraction => "rho contraction rate",
            Parameter::UpstreamExpansion => "rho expansion rate",
            Parameter::DownstreamWidth => "sigma window base width",
            Parameter::UpstreamWidth => "rho window base width",
            Parameter::DownstreamGlobalBound => "bound of v_g1",
            Parameter::DownstreamGlobalGain => "slope of v_g1",
            Parameter::UpstreamGlobalBound => "bound of v_g2",
            Parameter::UpstreamGlobalGain => "slope of v_g2",
            Parameter::InitialSigma => "initial sigma",
            Parameter::InitialRho => "initial rho",
        }
    }
}

impl fmt::Display for Parameter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} ({})", self.symbol(), self.meaning())
    }
}

/// A hypothesis that a parameter violated.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamError {
    /// A list does not have one value per degree of freedom.
    WrongLength {
        /// The parameter.
        parameter: Parameter,
        /// The robot's degrees of freedom.
        expected: usize,
        /// The list's length.
        found: usize,
    },
    /// The value is NaN or infinite.
    NotFinite {
        /// The parameter.
        parameter: Parameter,
        /// The joint: its index in the coordinates q.
        joint: usize,
        /// The value given.
        value: f64,
    },
    /// The hypothesis `parameter > 0` fails.
    NotPositive {
        /// The parameter.
        parameter: Parameter,
        /// The joint: its index in the coordinates q.
        joint: usize,
        /// The value given.
        value: f64,
    },
    /// The hypothesis `parameter ≥ 0` fails (initial window states).
    Negative {
        /// The parameter.
        parameter: Parameter,
        /// The joint: its index in the coordinates q.
        joint: usize,
        /// The value given.
        value: f64,
    },
    /// The hypothesis `larger > smaller` fails (K2 > K3 or H2 > H3).
    NotGreater {
        /// The parameter that must be the larger (K2 or H2).
        larger: Parameter,
        /// The parameter that must be the smaller (K3 or H3).
        smaller: Parameter,
        /// The joint: its index in the coordinates q.
        joint: usize,
        /// Value of `larger`.
        larger_value: f64,
        /// Value of `smaller`.
        smaller_value: f64,
    },
}

impl ParamError {
    /// The parameter the error is about (for `NotGreater`, the larger one).
    pub fn parameter(&self) -> Parameter {
        match self {
            ParamError::WrongLength { parameter, .. }
            | ParamError::NotFinite { parameter, .. }
            | ParamError::NotPositive { parameter, .. }
            | ParamError::Negative { parameter, .. } => *parameter,
            ParamError::NotGreater { larger, .. } => *larger,
        }
    }

    /// The joint the error is about, if it is about one.
    pub fn joint(&self) -> Option<usize> {
        match self {
            ParamError::WrongLength { .. } => None,
            ParamError::NotFinite { joint, .. }
            | ParamError::NotPositive { joint, .. }
            | ParamError::Negative { joint, .. }
            | ParamError::NotGreater { joint, .. } => Some(*joint),
        }
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamError::WrongLength {
                parameter,
                expected,
                found,
            } => write!(
                f,
                "{parameter} has {found} values, expected one for all joints or {expected}"
            ),
            ParamError::NotFinite {
                parameter,
                joint,
                value,
            } => write!(f, "{parameter} at joint {joint} is {value}, not finite"),
            ParamError::NotPositive {
                parameter,
                joint,
                value,
            } => write!(
                f,
                "{parameter} at joint {joint} is {value}, the hypothesis {} > 0 fails",
                parameter.symbol()
            ),
            ParamError::Negative {
                parameter,
                joint,
                value,
            } => write!(
                f,
                "{parameter} at joint {joint} is {value}, the hypothesis {} >= 0 fails",
                parameter.symbol()
            ),
            ParamError::NotGreater {
                larger,
                smaller,
                joint,
                larger_value,
                smaller_value,
            } => write!(
                f,
                "at joint {joint} the hypothesis {} > {} fails: {larger} = {larger_value}, \
                 {smaller} = {smaller_value}",
                larger.symbol(),
                smaller.symbol()
            ),
        }
    }
}

impl std::error::Error for ParamError {}

#[cfg(test)]
mod tests {
    use super::*;

    /// A parameter is shown as its symbol and its meaning, `k2 (sigma contraction rate)`: the
    /// words a user reads in every `ParamError`.
    #[test]
    fn parameters_show_their_symbol_and_meaning() {
        assert_eq!(
            Parameter::DownstreamContraction.to_string(),
            "k2 (sigma contraction rate)"
        );
        assert_eq!(
            Parameter::UpstreamGlobalGain.to_string(),
            "upstream_global.gain (slope of v_g2)"
        );
        assert_eq!(Parameter::InitialRho.meaning(), "initial rho");
    }
}
