//! How a run is integrated and what it records: [`Mode`] and [`SimOptions`].

/// How the loop is integrated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mode {
    /// Controller at a fixed rate, zero-order hold, RK4 with `substeps` steps per period.
    Sampled {
        /// RK4 steps per control period (≥ 1).
        substeps: usize,
    },
    /// Controller and plant integrated together by dopri5.
    Continuous {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
}

/// What to simulate besides the plant and the controller.
#[derive(Clone, Debug, PartialEq)]
pub struct SimOptions {
    /// Integration mode.
    pub mode: Mode,
    /// Control (sampled) or sampling (continuous) rate (Hz).
    pub rate: f64,
    /// Final time (s).
    pub duration: f64,
    /// q(0); `None`: the desired position at t = 0.
    pub initial_position: Option<Vec<f64>>,
    /// v(0); `None`: zero.
    pub initial_velocity: Option<Vec<f64>>,
    /// Keep every `record_every`-th sample in the record (≥ 1; the summary uses every sample).
    pub record_every: usize,
    /// Converged if max |ξ̃_i| at the end is below this (rad).
    pub convergence_tolerance: f64,
    /// Relative tolerance of the sampled decrease check of U (see [`LyapunovSummary`]).
    pub lyapunov_rel_tol: f64,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            mode: Mode::Sampled { substeps: 1 },
            rate: 1000.0,
            duration: 1.0,
            initial_position: None,
            initial_velocity: None,
            record_every: 1,
            convergence_tolerance: 1e-3,
            lyapunov_rel_tol: 0.05,
        }
    }
}

/// The most control periods one run may have (the record grows with them).
pub const MAX_PERIODS: f64 = 1e8;
