//! Errors of the `ava` command line and their exit codes.

use ava_control::ParamError;
use std::fmt;

/// Why a subcommand failed.
#[derive(Debug)]
pub enum CliError {
    /// A parameter violates a hypothesis of Theorem 1 or 2 (exit code 2). The library's message
    /// names the parameter, the joint and the inequality.
    Param(ParamError),
    /// An argument is outside its domain (exit code 2), e.g. a non-positive horizon.
    Argument {
        /// The flag, e.g. `--horizon`.
        flag: &'static str,
        /// The value given.
        value: f64,
        /// The condition it must satisfy.
        condition: &'static str,
    },
    /// An input file is unreadable or invalid (exit code 2); the message names the file and
    /// the element.
    Input(String),
    /// A computation failed (exit code 1), e.g. the integrator gave up.
    Computation(String),
    /// Writing the output failed (exit code 1).
    Output(std::io::Error),
}

impl CliError {
    /// The process exit code: 2 for invalid input (as clap uses for usage errors), 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Param(_) | CliError::Argument { .. } | CliError::Input(_) => 2,
            CliError::Computation(_) | CliError::Output(_) => 1,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Param(e) => e.fmt(f),
            CliError::Argument {
                flag,
                value,
                condition,
            } => write!(f, "{flag} = {value} violates {condition}"),
            CliError::Input(message) | CliError::Computation(message) => f.write_str(message),
            CliError::Output(e) => write!(f, "cannot write the output: {e}"),
        }
    }
}

impl std::error::Error for CliError {}

impl From<ParamError> for CliError {
    fn from(e: ParamError) -> Self {
        CliError::Param(e)
    }
}

impl From<std::io::Error> for CliError {
    fn from(e: std::io::Error) -> Self {
        CliError::Output(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ava_control::Parameter;

    #[test]
    fn invalid_input_exits_with_2_and_failures_with_1() {
        let param = CliError::from(ParamError::NotPositive {
            parameter: Parameter::LocalGain,
            joint: 0,
            value: -1.0,
        });
        assert_eq!(param.exit_code(), 2);
        assert!(param.to_string().contains("k1 > 0"), "{param}");
        let arg = CliError::Argument {
            flag: "--horizon",
            value: 0.0,
            condition: "horizon > 0 and finite",
        };
        assert_eq!(arg.exit_code(), 2);
        assert_eq!(
            arg.to_string(),
            "--horizon = 0 violates horizon > 0 and finite"
        );
        assert_eq!(CliError::Computation("x".into()).exit_code(), 1);
    }
}
