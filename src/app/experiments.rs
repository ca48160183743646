//! The paper's two experiments (Section V) on the 6-DoF UR5 with its URDF effort limits, and
//! the claims the paper makes about them, measured on the simulated runs.
//!
//! - Experiment 1 (`scenarios/experiment1.toml`): a step of the desired position on four of
//!   the six joints. Also run with the local controller alone (the uniting controller's K1, H1
//!   with E ≡ 1) on the same step.
//! - Experiment 2 (`scenarios/experiment2.toml`): an unmodeled payload in the hand; the
//!   saturated PD holds the arm first, then the controller switches to AVA with σ̄ and ρ̄ ten
//!   times lower than in experiment 1.
//!
//! The scenarios are embedded in the binary; [`reproduce`] runs them, writes each run's folder
//! and returns the claims table. `docs/claims.md` explains each claim and its threshold.

use super::output::{OutputDir, OutputError, write_file};
use super::scenario::{ControllerSpec, Scenario, ScenarioError};
use crate::desired::Trajectory;
use crate::error::{ParamError, Parameter};
use crate::params::GainSpec;
use crate::sim::{SimResult, Summary};
use serde::Serialize;
use std::fmt;
use std::fmt::Write as _;
use std::path::Path;

/// The shipped scenario of experiment 1.
pub const EXPERIMENT1: &str = include_str!("../../scenarios/experiment1.toml");
/// The shipped scenario of experiment 2.
pub const EXPERIMENT2: &str = include_str!("../../scenarios/experiment2.toml");

/// σ opens: σ_max > `SIGMA_OPEN_FACTOR` σ̄ on every stepped joint.
pub const SIGMA_OPEN_FACTOR: f64 = 1.2;
/// σ closes: σ_final < `SIGMA_CLOSED_FACTOR` σ̄ on every stepped joint.
pub const SIGMA_CLOSED_FACTOR: f64 = 1e-3;
/// E_σ transition times must be pairwise this far apart (s).
pub const TRANSITION_SEPARATION: f64 = 0.05;
/// E_ρ "close to 1": its minimum over the run and the joints is at least this.
pub const E_RHO_CLOSE_TO_ONE: f64 = 0.9;
/// A steady deflection larger than this (rad) counts as not returning.
pub const DEFLECTION_MIN: f64 = 0.1;
/// "Reduces the deflection": the final deflection is below this fraction of the one at the
/// switch.
pub const DEFLECTION_REDUCTION: f64 = 0.5;

/// One claim of the paper, checked on the simulation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Claim {
    /// `experiment1` or `experiment2`.
    pub experiment: &'static str,
    /// The claim, in words.
    pub claim: String,
    /// Whether it held on this run.
    pub held: bool,
    /// The measured figures it was judged on.
    pub measured: String,
}

/// What [`reproduce`] ran and found.
#[derive(Clone, Debug)]
pub struct ReproduceReport {
    /// Experiment 1 with AVA.
    pub experiment1: SimResult,
    /// Experiment 1 with the local controller alone.
    pub experiment1_local: SimResult,
    /// Experiment 2 (saturated PD, then AVA).
    pub experiment2: SimResult,
    /// The claims table.
    pub claims: Vec<Claim>,
}

impl ReproduceReport {
    /// The claims as a Markdown table (claim, held, measured).
    pub fn table(&self) -> String {
        claims_table(&self.claims)
    }

    /// Whether every claim held.
    pub fn all_held(&self) -> bool {
        self.claims.iter().all(|c| c.held)
    }
}

/// The claims as a Markdown table.
pub fn claims_table(claims: &[Claim]) -> String {
    let mut s = String::from("| experiment | claim | held | measured |\n|---|---|---|---|\n");
    for c in claims {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            c.experiment,
            c.claim,
            if c.held { "yes" } else { "NO" },
            c.measured
        );
    }
    s
}

fn ava_gains(spec: &ControllerSpec) -> Option<&GainSpec> {
    match spec {
        ControllerSpec::Ava { gains, .. } => gains.as_ref(),
        _ => None,
    }
}

/// Why the experiments could not be reproduced.
#[derive(Clone, Debug, PartialEq)]
pub enum ReproduceError {
    /// A shipped scenario failed to build or run.
    Scenario(ScenarioError),
    /// A shipped scenario does not have the shape its claims read (a broken build).
    Shape(&'static str),
    /// A joint the claims read is missing from the robot (a broken build).
    MissingJoint(&'static str),
    /// A gain the claims read is invalid (a broken build).
    Param(ParamError),
    /// `claims.md` or `claims.json` could not be written.
    Output(OutputError),
}

impl fmt::Display for ReproduceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ReproduceError::Scenario(e) => e.fmt(f),
            ReproduceError::Shape(what) => write!(f, "shipped scenario: {what}"),
            ReproduceError::MissingJoint(j) => write!(f, "shipped robot: no joint `{j}`"),
            ReproduceError::Param(e) => write!(f, "shipped scenario: {e}"),
            ReproduceError::Output(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for ReproduceError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ReproduceError::Scenario(e) => Some(e),
            ReproduceError::Param(e) => Some(e),
            ReproduceError::Output(e) => Some(e),
            ReproduceError::Shape(_) | ReproduceError::MissingJoint(_) => None,
        }
    }
}

impl From<ScenarioError> for ReproduceError {
    fn from(e: ScenarioError) -> Self {
        ReproduceError::Scenario(e)
    }
}

fn internal(what: &'static str) -> ReproduceError {
    ReproduceError::Shape(what)
}

/// The first time after which E_σ,j rose through 0.5 having been below it.
fn transition_time(r: &SimResult, j: usize) -> Option<f64> {
    let mut below = false;
    for s in &r.samples {
        if s.e_sigma[j] < 0.5 {
            below = true;
        } else if below {
            return Some(s.t);
        }
    }
    None
}

fn joint_index(names: &[String], name: &'static str) -> Result<usize, ReproduceError> {
    names
        .iter()
        .position(|n| n == name)
        .ok_or(ReproduceError::MissingJoint(name))
}

/// Runs both experiments (and experiment 1 with the local controller alone), writes
/// `experiment1/`, `experiment1_local/`, `experiment2/` and `claims.md` under `out` if given,
/// and returns the runs with the claims table.
///
/// # Errors
/// [`ReproduceError::Scenario`] if a shipped scenario fails to build or run (or its outputs
/// cannot be written), [`ReproduceError::Output`] if the claims cannot be written.
pub fn reproduce(out: Option<&Path>) -> Result<ReproduceReport, ReproduceError> {
    reproduce_with(out, false)
}

/// As [`reproduce`]; the three run folders follow the output contract of
/// [`crate::app::output`]: all three are checked and staged before the first run, and put in
/// place (each replaced as a whole; one holding files no ava run wrote only with `force`)
/// after the last one and the claims, so that a failure leaves the previous results intact.
///
/// # Errors
/// As [`reproduce`], and [`ReproduceError::Output`] if a folder is refused.
pub fn reproduce_with(out: Option<&Path>, force: bool) -> Result<ReproduceReport, ReproduceError> {
    let staged = match out {
        Some(o) => {
            let prepare = |name: &str| {
                OutputDir::prepare(&o.join(name), "reproduce", force)
                    .map_err(ReproduceError::Output)
            };
            Some([
                prepare("experiment1")?,
                prepare("experiment1_local")?,
                prepare("experiment2")?,
            ])
        }
        None => None,
    };
    let dir = |k: usize| staged.as_ref().map(|s| &s[k]);
    let e1 = Scenario::from_toml(EXPERIMENT1, ".")?;
    let mut local = e1.clone();
    local.name = Some("experiment1_local".into());
    local.controller = ControllerSpec::Local {
        gains: ava_gains(&e1.controller).cloned(),
    };
    let e2 = Scenario::from_toml(EXPERIMENT2, ".")?;
    let r1 = e1.run_in(dir(0))?;
    let r1l = local.run_in(dir(1))?;
    let r2 = e2.run_in(dir(2))?;
    // The same experiment without the payload: the monitor's reference for what is the payload.
    let mut nominal = e2.clone();
    nominal.plant.payload = None;
    let r2_nominal = nominal.run(None)?;
    let model = e1.robot_model()?;
    let names: Vec<String> = model.joint_names().map(str::to_owned).collect();
    let mut claims = experiment1_claims(&e1, &r1, &r1l, &names)?;
    claims.extend(experiment2_claims(&e2, &r2, &r2_nominal.summary, &names)?);
    let report = ReproduceReport {
        experiment1: r1,
        experiment1_local: r1l,
        experiment2: r2,
        claims,
    };
    if let (Some(o), Some(staged)) = (out, staged) {
        for dir in staged {
            dir.commit().map_err(ReproduceError::Output)?;
        }
        write_file(&o.join("claims.md"), report.table().as_bytes())
            .map_err(ReproduceError::Output)?;
        let json = serde_json::to_string_pretty(&report.claims).unwrap_or_default() + "\n";
        write_file(&o.join("claims.json"), json.as_bytes()).map_err(ReproduceError::Output)?;
    }
    Ok(report)
}

fn peak_ratio(s: &Summary) -> (f64, usize) {
    let limit = s.torque_limit.clone().unwrap_or_default();
    s.max_abs_torque
        .iter()
        .zip(&limit)
        .enumerate()
        .map(|(j, (t, l))| (t / l, j))
        .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a })
}

fn experiment1_claims(
    scenario: &Scenario,
    ava: &SimResult,
    local: &SimResult,
    names: &[String],
) -> Result<Vec<Claim>, ReproduceError> {
    let n = names.len();
    let (initial, target) = match &scenario.trajectory {
        Trajectory::Step {
            initial, target, ..
        } => (initial.clone(), target.clone()),
        _ => return Err(internal("experiment 1 must be a step")),
    };
    let stepped: Vec<usize> = (0..n).filter(|&j| initial[j] != target[j]).collect();
    let gains = ava_gains(&scenario.controller).ok_or_else(|| internal("AVA gains"))?;
    let sigma_bar = gains
        .sigma_bar
        .expand(Parameter::DownstreamWidth, n)
        .map_err(ReproduceError::Param)?;
    let s = &ava.summary;
    let limit = s.torque_limit.clone().ok_or_else(|| internal("limits"))?;
    let mut claims = Vec::new();

    let (ratio, jr) = peak_ratio(s);
    let within = s.max_abs_torque.iter().zip(&limit).all(|(t, l)| t <= l);
    claims.push(Claim {
        experiment: "experiment1",
        claim: format!(
            "AVA reaches the goal (step on {} joints) within the torque limits",
            stepped.len()
        ),
        held: s.converged && within && s.saturation_time == 0.0,
        measured: format!(
            "final max error {:.1e} rad (tolerance {:.0e}); peak torque/limit {:.2} ({}); saturated {} s",
            s.final_error_max, s.convergence_tolerance, ratio, names[jr], s.saturation_time
        ),
    });

    let l = &local.summary;
    let (lratio, lj) = peak_ratio(l);
    claims.push(Claim {
        experiment: "experiment1",
        claim: "the local controller alone would exceed the torque limits".into(),
        held: lratio > 1.0,
        measured: format!(
            "peak torque {:.0} N m on {} vs limit {:.0} N m ({:.2}x); saturated {:.3} s",
            l.max_abs_torque[lj], names[lj], limit[lj], lratio, l.saturation_time
        ),
    });

    let mut open_close = true;
    let mut figures = Vec::new();
    for &j in &stepped {
        let max = s.sigma_max[j].unwrap_or(f64::NAN);
        let fin = s.sigma_final[j].unwrap_or(f64::NAN);
        open_close &=
            max > SIGMA_OPEN_FACTOR * sigma_bar[j] && fin < SIGMA_CLOSED_FACTOR * sigma_bar[j];
        figures.push(format!(
            "{}: max {:.2} sigma_bar, final {:.0e} sigma_bar",
            names[j],
            max / sigma_bar[j],
            fin / sigma_bar[j]
        ));
    }
    claims.push(Claim {
        experiment: "experiment1",
        claim: "sigma opens and closes on every stepped joint".into(),
        held: open_close,
        measured: figures.join("; "),
    });

    let times: Vec<Option<f64>> = stepped.iter().map(|&j| transition_time(ava, j)).collect();
    let mut distinct = times.iter().all(Option::is_some);
    for a in 0..times.len() {
        for b in a + 1..times.len() {
            if let (Some(x), Some(y)) = (times[a], times[b]) {
                distinct &= (x - y).abs() > TRANSITION_SEPARATION;
            }
        }
    }
    claims.push(Claim {
        experiment: "experiment1",
        claim: "E_sigma transitions (rises through 0.5) at different times per joint".into(),
        held: distinct,
        measured: stepped
            .iter()
            .zip(&times)
            .map(|(&j, t)| match t {
                Some(t) => format!("{} {t:.3} s", names[j]),
                None => format!("{} none", names[j]),
            })
            .collect::<Vec<_>>()
            .join("; "),
    });

    let e_rho_min = s
        .e_rho_min
        .iter()
        .flatten()
        .copied()
        .fold(f64::INFINITY, f64::min);
    claims.push(Claim {
        experiment: "experiment1",
        claim: "with the default rho_bar, E_rho stays close to 1".into(),
        held: e_rho_min >= E_RHO_CLOSE_TO_ONE,
        measured: format!("min E_rho {e_rho_min:.3} (threshold {E_RHO_CLOSE_TO_ONE})"),
    });
    Ok(claims)
}

fn experiment2_claims(
    scenario: &Scenario,
    r: &SimResult,
    nominal: &Summary,
    names: &[String],
) -> Result<Vec<Claim>, ReproduceError> {
    let n = names.len();
    let elbow = joint_index(names, "elbow_joint")?;
    let switch = scenario
        .switch
        .as_ref()
        .ok_or_else(|| internal("experiment 2 switches"))?;
    let gains = ava_gains(&switch.controller).ok_or_else(|| internal("AVA gains"))?;
    let sigma_bar = gains
        .sigma_bar
        .expand(Parameter::DownstreamWidth, n)
        .map_err(ReproduceError::Param)?;
    let rho_bar = gains
        .rho_bar
        .expand(Parameter::UpstreamWidth, n)
        .map_err(ReproduceError::Param)?;
    let error_at = |t: f64, j: usize| -> f64 {
        // The last sample before t.
        r.samples
            .iter()
            .rev()
            .find(|s| s.t < t - 1e-12)
            .map_or(f64::NAN, |s| (s.q[j] - s.q_d[j]).abs())
    };
    let at_switch = error_at(switch.at, elbow);
    let second_before = error_at(switch.at - 1.0, elbow);
    let s = &r.summary;
    let final_elbow = s.final_error[elbow];
    let mut claims = vec![Claim {
        experiment: "experiment2",
        claim: "the saturated PD cannot return to the desired position (steady deflection)".into(),
        held: at_switch > DEFLECTION_MIN && at_switch >= second_before,
        measured: format!(
            "elbow deflection {second_before:.3} rad at t = {:.0} s, {at_switch:.3} rad at the switch (t = {:.0} s)",
            switch.at - 1.0,
            switch.at
        ),
    }];
    let max_at_switch = (0..n).map(|j| error_at(switch.at, j)).fold(0.0, f64::max);
    claims.push(Claim {
        experiment: "experiment2",
        claim: "switching to AVA (sigma_bar, rho_bar lowered tenfold) reduces the deflection".into(),
        held: final_elbow < DEFLECTION_REDUCTION * at_switch,
        measured: format!(
            "elbow {at_switch:.3} -> {final_elbow:.3} rad ({:.2}x); max over joints {max_at_switch:.3} -> {:.3} rad",
            final_elbow / at_switch,
            s.final_error_max
        ),
    });
    let sigma_final = s.sigma_final[elbow].unwrap_or(f64::NAN);
    let rho_final = s.rho_final[elbow].unwrap_or(f64::NAN);
    claims.push(Claim {
        experiment: "experiment2",
        claim: "sigma and rho do not return to 0 at the end (elbow)".into(),
        held: sigma_final > sigma_bar[elbow] && rho_final > rho_bar[elbow],
        measured: format!(
            "sigma {sigma_final:.3} rad (sigma_bar {}), rho {rho_final:.3} rad/s (rho_bar {})",
            sigma_bar[elbow], rho_bar[elbow]
        ),
    });
    // Judged against the same run without the payload, so that a few false positives of the
    // sampled check (seen on nominal runs) cannot make the claim hold.
    let (l, l0) = (&s.lyapunov, &nominal.lyapunov);
    claims.push(Claim {
        experiment: "experiment2",
        claim: "the unmodeled payload shows as violations of the sampled decrease of U".into(),
        held: 2 * l.decrease_violations > l.checked && 100 * l0.decrease_violations < l0.checked,
        measured: format!(
            "{} of {} AVA samples violate with the payload, {} of {} without",
            l.decrease_violations, l.checked, l0.decrease_violations, l0.checked
        ),
    });
    Ok(claims)
}
