//! Monte Carlo campaigns: the checks of [`check_closed_loop`](super::check_closed_loop) on many
//! cases drawn by the crate's strategies, in parallel (rayon), each case reproducible from the
//! campaign's seed and its index. Needs the cargo feature `campaign`.

use super::case::{Case, CaseModel};
use super::check::CLOSED_LOOP_OBLIGATIONS;
use super::faults::Fault;
use super::report::{CheckOptions, InitialCondition, Outcome};
use super::strategies::{case_on, constant_inertia_case, tree_case};
use crate::desired::Trajectory;
use crate::dynamics::TreeModel;
use crate::global::GlobalSpec;
use crate::obligation::ObligationId;
use crate::params::GainSpec;
use crate::rng::SplitMix;
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicU64, Ordering};

/// Where the cases' robots come from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Family {
    /// Constant SPD inertias ([`constant_inertia_case`]).
    Constant {
        /// Fewest joints.
        dof_min: usize,
        /// Most joints.
        dof_max: usize,
        /// Largest condition number of M.
        max_condition: f64,
    },
    /// Random kinematic trees ([`tree_case`]).
    Trees {
        /// Fewest joints.
        dof_min: usize,
        /// Most joints.
        dof_max: usize,
    },
    /// One robot, from a shipped name or a URDF file ([`case_on`]); `source` says which.
    Robot {
        /// `ur5`, `panda`, `double_pendulum`, or a path to a URDF file.
        source: String,
    },
}

impl Family {
    /// A one-line description for reports.
    pub fn describe(&self) -> String {
        match self {
            Family::Constant {
                dof_min,
                dof_max,
                max_condition,
            } => format!(
                "constant SPD inertias, {dof_min}-{dof_max} joints, condition number up to {max_condition:e}"
            ),
            Family::Trees { dof_min, dof_max } => {
                format!("random kinematic trees, {dof_min}-{dof_max} joints")
            }
            Family::Robot { source } => format!("the robot {source}"),
        }
    }
}

/// Why a [`Family`] cannot be sampled.
#[derive(Clone, Debug, PartialEq)]
pub enum FamilyError {
    /// The joint range is empty, starts at 0 or ends past [`MAX_CASE_DOF`].
    Joints {
        /// Fewest joints asked for.
        dof_min: usize,
        /// Most joints asked for.
        dof_max: usize,
    },
    /// The largest condition number is not finite or below 1.
    Condition {
        /// The value given.
        max_condition: f64,
    },
    /// [`Family::Robot`] without its loaded model.
    RobotNotLoaded,
}

impl std::fmt::Display for FamilyError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FamilyError::Joints { dof_min, dof_max } => {
                write!(
                    f,
                    "joints {dof_min}..={dof_max}: need 1 <= min <= max <= {MAX_CASE_DOF}"
                )
            }
            FamilyError::Condition { max_condition } => {
                write!(f, "max condition {max_condition} must be finite and >= 1")
            }
            FamilyError::RobotNotLoaded => write!(f, "the family's robot is not loaded"),
        }
    }
}

impl std::error::Error for FamilyError {}

/// The most joints of a drawn case (constant inertias and random trees): each step of a case
/// costs O(n³), and a drawn inertia n² numbers.
pub const MAX_CASE_DOF: usize = 32;

/// The most cases of one campaign run (shards with `first` cover more).
pub const MAX_CASES: u64 = 1_000_000;

/// The most flagged (failed or inconclusive) cases a report keeps whole, with their files; the
/// others are counted.
pub const MAX_FLAGGED: usize = 1000;

/// The largest simulation budget of a case (s).
pub const MAX_BUDGET: f64 = 10_000.0;

fn check_joints(dof_min: usize, dof_max: usize) -> Result<(), FamilyError> {
    if dof_min == 0 || dof_min > dof_max || dof_max > MAX_CASE_DOF {
        Err(FamilyError::Joints { dof_min, dof_max })
    } else {
        Ok(())
    }
}

/// A family with its robot loaded (for [`Family::Robot`]).
#[derive(Clone, Debug)]
pub struct Sampler {
    family: Family,
    robot: Option<TreeModel>,
}

impl Sampler {
    /// Prepares `family`; `robot` must be given for [`Family::Robot`] (the caller loads the
    /// URDF and reports its errors).
    ///
    /// # Errors
    /// [`FamilyError`] if the family's ranges are empty or its robot is missing.
    pub fn new(family: Family, robot: Option<TreeModel>) -> Result<Self, FamilyError> {
        match &family {
            Family::Constant {
                dof_min,
                dof_max,
                max_condition,
            } => {
                check_joints(*dof_min, *dof_max)?;
                if !(max_condition.is_finite() && *max_condition >= 1.0) {
                    return Err(FamilyError::Condition {
                        max_condition: *max_condition,
                    });
                }
            }
            Family::Trees { dof_min, dof_max } => check_joints(*dof_min, *dof_max)?,
            Family::Robot { .. } => {
                if robot.is_none() {
                    return Err(FamilyError::RobotNotLoaded);
                }
            }
        }
        Ok(Self { family, robot })
    }

    /// The family.
    pub fn family(&self) -> &Family {
        &self.family
    }

    /// Case `index` of the campaign with seed `seed`: the same on every machine and run.
    pub fn case(&self, seed: u64, index: u64) -> Case {
        let mut runner = TestRunner::new_with_rng(Config::default(), case_rng(seed, index));
        match &self.family {
            Family::Constant {
                dof_min,
                dof_max,
                max_condition,
            } => {
                let c = *max_condition;
                draw(
                    &mut runner,
                    (*dof_min..=*dof_max).prop_flat_map(move |n| constant_inertia_case(n, c)),
                )
            }
            Family::Trees { dof_min, dof_max } => draw(&mut runner, tree_case(*dof_min..=*dof_max)),
            Family::Robot { .. } => {
                let robot = self.robot.clone().expect("checked in new");
                draw(&mut runner, case_on(CaseModel::Tree(robot)))
            }
        }
    }
}

fn draw<S: Strategy>(runner: &mut TestRunner, strategy: S) -> S::Value {
    strategy
        .new_tree(runner)
        .expect("the case strategies never reject")
        .current()
}

/// The RNG of one case: ChaCha seeded from SplitMix64 of (seed, index).
fn case_rng(seed: u64, index: u64) -> TestRng {
    let mut mix = SplitMix(seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let mut bytes = [0u8; 32];
    for chunk in bytes.chunks_mut(8) {
        chunk.copy_from_slice(&mix.next_u64().to_le_bytes());
    }
    TestRng::from_seed(RngAlgorithm::ChaCha, &bytes)
}

/// What one case gave.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseRecord {
    /// Its index in the campaign.
    pub index: u64,
    /// Degrees of freedom.
    pub dof: usize,
    /// Whether every obligation held.
    pub holds: bool,
    /// Whether every convergence was seen within the budget.
    pub conclusive: bool,
    /// The time from which the state stayed inside the tolerances (s).
    pub convergence_time: Option<f64>,
    /// The derived horizon (s); NaN for a case that could not be set up. In JSON a number, or
    /// `"inf"`, `"NaN"`.
    #[serde(with = "super::json_float")]
    pub horizon: f64,
    /// The outcomes (all of them, for the worst margins).
    pub outcomes: Vec<Outcome>,
    /// The setup error, if the case could not be checked (never expected: the strategies
    /// draw valid cases).
    pub setup_error: Option<String>,
}

/// The worst of one obligation over the campaign.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObligationSummary {
    /// The obligation ID.
    pub id: ObligationId,
    /// Cases where it failed.
    pub failures: u64,
    /// Cases where it was inconclusive.
    pub inconclusive: u64,
    /// The smallest margin over the cases: +∞ while no case was judged, −∞ for a diverging
    /// wrong loop. In JSON a number, or `"inf"`, `"-inf"`.
    #[serde(with = "super::json_float")]
    pub worst_margin: f64,
    /// The case of the smallest margin.
    pub worst_case: u64,
    /// What that margin was about.
    pub worst_detail: String,
}

/// A finished campaign, as `report.json` holds it: [`CampaignReport::merge`] folds the
/// reports of consecutive shards into the report of the whole campaign, and serde reads back
/// what it writes (non-finite margins included, [`ObligationSummary::worst_margin`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CampaignReport {
    /// The family, described.
    pub family: String,
    /// The wrong loop of the catalogue the cases ran, if any (`super::faults`): then a failing
    /// case is the evidence that the checks flag it. Read back by [`Fault::from_name`].
    #[serde(deserialize_with = "fault_name")]
    pub fault: Option<String>,
    /// The seed.
    pub seed: u64,
    /// The first case's index (cases `first..first + cases` ran).
    pub first: u64,
    /// Cases run.
    pub cases: u64,
    /// Cases where every obligation held and every convergence was seen.
    pub passed: u64,
    /// Cases where an obligation failed.
    pub failed: u64,
    /// Cases where nothing failed but a convergence was not seen within the budget.
    pub inconclusive: u64,
    /// Per obligation, in the order of [`CLOSED_LOOP_OBLIGATIONS`].
    pub obligations: Vec<ObligationSummary>,
    /// Convergence times of the cases that converged (s), in case order.
    pub convergence_times: Vec<f64>,
    /// Convergence time over derived horizon, per converged case.
    pub horizon_use: Vec<f64>,
    /// The failing and inconclusive cases, whole: the first [`MAX_FLAGGED`] by index.
    pub flagged: Vec<CaseRecord>,
    /// The failing and inconclusive cases, all of them counted.
    pub flagged_total: u64,
    /// Wall time (s).
    pub elapsed: f64,
    /// The check options' budget (s).
    pub budget: f64,
}

/// A wrong loop's name, read back only if the catalogue has it.
fn fault_name<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<String>, D::Error> {
    match Option::<String>::deserialize(d)? {
        None => Ok(None),
        Some(name) if Fault::from_name(&name).is_some() => Ok(Some(name)),
        Some(name) => Err(serde::de::Error::custom(format!(
            "unknown wrong loop `{name}`"
        ))),
    }
}

impl CampaignReport {
    /// The report of the whole campaign from the reports of its shards (in any order): runs
    /// of one family, wrong loop, seed and budget on consecutive ranges `first..first + cases`
    /// without gap or overlap. The fold is the one [`run`] reduces its threads with, so the
    /// result equals the report of one run over the whole range, case for case, except
    /// [`elapsed`](Self::elapsed), which is the sum of the shards' wall times.
    ///
    /// # Errors
    /// [`MergeError`]: no report, shards of different campaigns, a gap or an overlap, or
    /// reports of another obligation list.
    pub fn merge(parts: impl IntoIterator<Item = CampaignReport>) -> Result<Self, MergeError> {
        let mut parts: Vec<CampaignReport> = parts.into_iter().collect();
        parts.sort_by_key(|r| r.first);
        let mut rest = parts.into_iter();
        let head = rest.next().ok_or(MergeError::Empty)?;
        let (family, fault, seed, first, budget) = (
            head.family.clone(),
            head.fault.clone(),
            head.seed,
            head.first,
            head.budget,
        );
        let mut end = head.end()?;
        let mut elapsed = head.elapsed;
        let mut acc = Partial::from_report(head)?;
        for r in rest {
            let differ = |field: &'static str, a: String, b: String| {
                Err(MergeError::Differ {
                    field,
                    first: a,
                    other: b,
                })
            };
            if r.family != family {
                return differ("family", family, r.family);
            }
            if r.fault != fault {
                return differ("fault", format!("{fault:?}"), format!("{:?}", r.fault));
            }
            if r.seed != seed {
                return differ("seed", seed.to_string(), r.seed.to_string());
            }
            if r.budget.to_bits() != budget.to_bits() {
                return differ("budget", budget.to_string(), r.budget.to_string());
            }
            if r.first != end {
                return Err(MergeError::NotConsecutive { end, next: r.first });
            }
            end = r.end()?;
            elapsed += r.elapsed;
            acc = acc.merge(Partial::from_report(r)?);
        }
        let mut report = acc.into_report(family, seed, first, budget, elapsed);
        report.fault = fault;
        Ok(report)
    }

    /// `first + cases`, once the counts are checked to add up to `cases` (a report read from
    /// a file may have been edited).
    fn end(&self) -> Result<u64, MergeError> {
        let counted = self
            .passed
            .checked_add(self.failed)
            .and_then(|n| n.checked_add(self.inconclusive));
        match (counted, self.first.checked_add(self.cases)) {
            (Some(n), Some(end)) if n == self.cases => Ok(end),
            _ => Err(MergeError::Counts { first: self.first }),
        }
    }
}

/// Why shard reports cannot be merged ([`CampaignReport::merge`]).
#[derive(Clone, Debug, PartialEq)]
pub enum MergeError {
    /// No report was given.
    Empty,
    /// Two shards belong to different campaigns.
    Differ {
        /// `family`, `fault`, `seed` or `budget`.
        field: &'static str,
        /// The first shard's value.
        first: String,
        /// The other shard's value.
        other: String,
    },
    /// The shards, ordered by `first`, leave a gap or overlap.
    NotConsecutive {
        /// Where the cases so far end (`first + cases` of the previous shard).
        end: u64,
        /// Where the next shard starts.
        next: u64,
    },
    /// A report's passed, failed and inconclusive do not add up to its cases, or its range
    /// passes the largest index (an edited file).
    Counts {
        /// The shard's first index.
        first: u64,
    },
    /// A report's obligations are not [`CLOSED_LOOP_OBLIGATIONS`] in order (a report of
    /// another version of the crate).
    Obligations {
        /// The shard's first index.
        first: u64,
    },
}

impl std::fmt::Display for MergeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MergeError::Empty => f.write_str("no shard reports to merge"),
            MergeError::Differ {
                field,
                first,
                other,
            } => write!(
                f,
                "the shards are of different campaigns: {field} {first} and {other}"
            ),
            MergeError::NotConsecutive { end, next } if next < end => write!(
                f,
                "the shards overlap: the cases so far end at {end}, the next shard starts at {next}"
            ),
            MergeError::NotConsecutive { end, next } => write!(
                f,
                "the shards leave a gap: the cases so far end at {end}, the next shard starts at {next}"
            ),
            MergeError::Counts { first } => write!(
                f,
                "the shard from case {first} has counts that do not add up to its cases, or a \
                 range past the largest index"
            ),
            MergeError::Obligations { first } => write!(
                f,
                "the shard from case {first} lists other obligations than this version's"
            ),
        }
    }
}

impl std::error::Error for MergeError {}

/// Why a campaign cannot run.
#[derive(Clone, Debug, PartialEq)]
pub enum CampaignError {
    /// `cases` is 0 or more than [`MAX_CASES`].
    Cases {
        /// The number asked for.
        cases: u64,
    },
    /// `first + cases` passes the largest index (`u64::MAX`).
    IndexOverflow {
        /// The first index.
        first: u64,
        /// The number of cases.
        cases: u64,
    },
}

impl std::fmt::Display for CampaignError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CampaignError::Cases { cases } => {
                write!(f, "{cases} cases: need 1 <= cases <= {MAX_CASES}")
            }
            CampaignError::IndexOverflow { first, cases } => write!(
                f,
                "cases {first}..{first}+{cases} pass the largest index {}",
                u64::MAX
            ),
        }
    }
}

impl std::error::Error for CampaignError {}

/// Checks a range of cases: 1 to [`MAX_CASES`] of them, `first + cases` without overflow.
///
/// # Errors
/// [`CampaignError`].
pub fn check_range(first: u64, cases: u64) -> Result<(), CampaignError> {
    if cases == 0 || cases > MAX_CASES {
        return Err(CampaignError::Cases { cases });
    }
    first
        .checked_add(cases)
        .map(|_| ())
        .ok_or(CampaignError::IndexOverflow { first, cases })
}

/// Runs the cases `first..first + cases` of `sampler` with `seed` on rayon's pool, calling
/// `progress(done, failed)` now and then; with `fault`, each case's plant is driven by that
/// wrong law of the catalogue instead of the claimed controller. Shards of one campaign
/// (consecutive ranges of the same seed) together are exactly the whole campaign. Memory stays
/// bounded whatever the number of cases: each case is folded into the summary as it finishes,
/// and at most [`MAX_FLAGGED`] flagged cases are kept whole.
///
/// # Errors
/// [`CampaignError`] unless [`check_range`] accepts the range (checked before any case runs).
pub fn run(
    sampler: &Sampler,
    seed: u64,
    first: u64,
    cases: u64,
    fault: Option<Fault>,
    options: &CheckOptions,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<CampaignReport, CampaignError> {
    check_range(first, cases)?;
    let start = std::time::Instant::now();
    let done = AtomicU64::new(0);
    let failed = AtomicU64::new(0);
    let partial = (first..first + cases)
        .into_par_iter()
        .fold(Partial::new, |mut acc, index| {
            let record = run_case(sampler, seed, index, fault, options);
            if !record.holds {
                failed.fetch_add(1, Ordering::Relaxed);
            }
            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
            if d.is_multiple_of(64) || d == cases {
                progress(d, failed.load(Ordering::Relaxed));
            }
            acc.add(record);
            acc
        })
        .reduce(Partial::new, Partial::merge);
    let mut report = partial.report(sampler, seed, first, options, start.elapsed().as_secs_f64());
    report.fault = fault.map(|f| f.name().to_owned());
    Ok(report)
}

/// Checks one case of the campaign (on `fault`'s wrong law, if given).
pub fn run_case(
    sampler: &Sampler,
    seed: u64,
    index: u64,
    fault: Option<Fault>,
    options: &CheckOptions,
) -> CaseRecord {
    let case = sampler.case(seed, index);
    let checked = match fault {
        None => case.check(options),
        Some(f) => case.check_fault(f, options),
    };
    match checked {
        Ok(r) => CaseRecord {
            index,
            dof: case.dof(),
            holds: r.holds(),
            conclusive: r.conclusive(),
            convergence_time: r.convergence_time,
            horizon: r.horizon,
            outcomes: r.outcomes,
            setup_error: None,
        },
        Err(e) => CaseRecord {
            index,
            dof: case.dof(),
            holds: false,
            conclusive: true,
            convergence_time: None,
            horizon: f64::NAN,
            outcomes: Vec::new(),
            setup_error: Some(e.to_string()),
        },
    }
}

/// The summary of the cases seen so far, in index order (rayon's reduce keeps the order of
/// the range, so that the report is the same on any number of threads).
struct Partial {
    obligations: Vec<ObligationSummary>,
    passed: u64,
    failed: u64,
    inconclusive: u64,
    convergence_times: Vec<f64>,
    horizon_use: Vec<f64>,
    flagged: Vec<CaseRecord>,
    flagged_total: u64,
}

impl Partial {
    fn new() -> Self {
        Self {
            obligations: CLOSED_LOOP_OBLIGATIONS
                .iter()
                .map(|id| ObligationSummary {
                    id: *id,
                    failures: 0,
                    inconclusive: 0,
                    worst_margin: f64::INFINITY,
                    worst_case: 0,
                    worst_detail: String::new(),
                })
                .collect(),
            passed: 0,
            failed: 0,
            inconclusive: 0,
            convergence_times: Vec::new(),
            horizon_use: Vec::new(),
            flagged: Vec::new(),
            flagged_total: 0,
        }
    }

    fn add(&mut self, r: CaseRecord) {
        for (o, summary) in r.outcomes.iter().zip(self.obligations.iter_mut()) {
            summary.failures += u64::from(!o.holds);
            summary.inconclusive += u64::from(o.inconclusive);
            if o.margin < summary.worst_margin {
                summary.worst_margin = o.margin;
                summary.worst_case = r.index;
                summary.worst_detail = o.detail.clone();
            }
        }
        if let Some(t) = r.convergence_time {
            self.convergence_times.push(t);
            if r.horizon > 0.0 {
                self.horizon_use.push(t / r.horizon);
            }
        }
        if !r.holds {
            self.failed += 1;
        } else if !r.conclusive {
            self.inconclusive += 1;
        } else {
            self.passed += 1;
        }
        if !r.holds || !r.conclusive {
            self.flagged_total += 1;
            if self.flagged.len() < MAX_FLAGGED {
                self.flagged.push(r);
            }
        }
    }

    /// `self` then `later` (the cases of `later` have the larger indices).
    fn merge(mut self, later: Self) -> Self {
        for (a, b) in self.obligations.iter_mut().zip(later.obligations) {
            a.failures += b.failures;
            a.inconclusive += b.inconclusive;
            // The first of equal worst margins, as a sequential pass keeps.
            if b.worst_margin < a.worst_margin {
                a.worst_margin = b.worst_margin;
                a.worst_case = b.worst_case;
                a.worst_detail = b.worst_detail;
            }
        }
        self.passed += later.passed;
        self.failed += later.failed;
        self.inconclusive += later.inconclusive;
        self.convergence_times.extend(later.convergence_times);
        self.horizon_use.extend(later.horizon_use);
        self.flagged_total += later.flagged_total;
        let room = MAX_FLAGGED - self.flagged.len().min(MAX_FLAGGED);
        self.flagged.extend(later.flagged.into_iter().take(room));
        self
    }

    /// A shard's report as the summary of its cases.
    fn from_report(r: CampaignReport) -> Result<Self, MergeError> {
        let ids = r.obligations.iter().map(|o| o.id);
        if !ids.eq(CLOSED_LOOP_OBLIGATIONS.iter().copied()) {
            return Err(MergeError::Obligations { first: r.first });
        }
        Ok(Self {
            obligations: r.obligations,
            passed: r.passed,
            failed: r.failed,
            inconclusive: r.inconclusive,
            convergence_times: r.convergence_times,
            horizon_use: r.horizon_use,
            flagged: r.flagged,
            flagged_total: r.flagged_total,
        })
    }

    fn report(
        self,
        sampler: &Sampler,
        seed: u64,
        first: u64,
        options: &CheckOptions,
        elapsed: f64,
    ) -> CampaignReport {
        let family = sampler.family().describe();
        self.into_report(family, seed, first, options.max_time, elapsed)
    }

    fn into_report(
        self,
        family: String,
        seed: u64,
        first: u64,
        budget: f64,
        elapsed: f64,
    ) -> CampaignReport {
        CampaignReport {
            family,
            fault: None,
            seed,
            first,
            cases: self.passed + self.failed + self.inconclusive,
            passed: self.passed,
            failed: self.failed,
            inconclusive: self.inconclusive,
            obligations: self.obligations,
            convergence_times: self.convergence_times,
            horizon_use: self.horizon_use,
            flagged: self.flagged,
            flagged_total: self.flagged_total,
            elapsed,
            budget,
        }
    }
}

/// A file that reproduces one case: the campaign's family, seed and the case's index (which
/// regenerate it exactly), with the drawn values written out for reading.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseFile {
    /// The family.
    pub family: Family,
    /// The campaign's seed.
    pub seed: u64,
    /// The case's index.
    pub index: u64,
    /// The simulation budget of the campaign that flagged it (s): with the drawn case, all
    /// that decides its verdict (the other check options are the code's defaults). Files
    /// written before it was recorded replay with the default, 100 s.
    #[serde(default = "default_budget")]
    pub budget: f64,
    /// The drawn values (informative; the replay regenerates them and checks they agree).
    pub drawn: DrawnCase,
}

fn default_budget() -> f64 {
    CheckOptions::default().max_time
}

/// Why a case file was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum CaseFileError {
    /// Not TOML, or not the case-file schema (the parser's message, naming the key).
    Parse(String),
    /// The family cannot be sampled.
    Family(FamilyError),
    /// The budget is not finite, or not in (0, [`MAX_BUDGET`]].
    Budget(f64),
    /// The drawn values differ from what the seed and index give (edited, or written by
    /// another version).
    Drawn {
        /// The seed.
        seed: u64,
        /// The index.
        index: u64,
    },
}

impl std::fmt::Display for CaseFileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CaseFileError::Parse(m) => f.write_str(m.trim_end()),
            CaseFileError::Family(e) => write!(f, "family: {e}"),
            CaseFileError::Budget(b) => {
                write!(f, "budget = {b}: need 0 < budget <= {MAX_BUDGET} (s)")
            }
            CaseFileError::Drawn { seed, index } => write!(
                f,
                "the drawn values differ from what seed {seed} and index {index} give (edited, \
                 or written by another version)"
            ),
        }
    }
}

impl std::error::Error for CaseFileError {}

/// Checks a simulation budget: finite, in (0, [`MAX_BUDGET`]].
///
/// # Errors
/// [`CaseFileError::Budget`].
pub fn check_budget(budget: f64) -> Result<(), CaseFileError> {
    if budget.is_finite() && budget > 0.0 && budget <= MAX_BUDGET {
        Ok(())
    } else {
        Err(CaseFileError::Budget(budget))
    }
}

/// The largest case file read (1 MiB).
pub const MAX_CASE_FILE_BYTES: usize = 1 << 20;

impl CaseFile {
    /// Reads a case file's text and checks what can be checked without its robot: the schema,
    /// the budget, and for constant inertias and random trees the family and the drawn
    /// values against a regeneration. A [`Family::Robot`] case needs the robot loaded:
    /// [`CaseFile::check_drawn`].
    ///
    /// # Errors
    /// [`CaseFileError`].
    pub fn from_toml(text: &str) -> Result<Self, CaseFileError> {
        let file: CaseFile =
            toml::from_str(text).map_err(|e| CaseFileError::Parse(e.to_string()))?;
        check_budget(file.budget)?;
        if !matches!(file.family, Family::Robot { .. }) {
            let sampler = Sampler::new(file.family.clone(), None).map_err(CaseFileError::Family)?;
            file.check_drawn(&sampler)?;
        }
        Ok(file)
    }

    /// Checks that the drawn values are what `sampler` gives for the seed and index.
    ///
    /// # Errors
    /// [`CaseFileError::Drawn`].
    pub fn check_drawn(&self, sampler: &Sampler) -> Result<(), CaseFileError> {
        if DrawnCase::of(&sampler.case(self.seed, self.index)) == self.drawn {
            Ok(())
        } else {
            Err(CaseFileError::Drawn {
                seed: self.seed,
                index: self.index,
            })
        }
    }
}

/// The drawn values of a case, as written to a [`CaseFile`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrawnCase {
    /// Degrees of freedom.
    pub dof: usize,
    /// M's rows, for a constant inertia.
    pub mass: Option<Vec<Vec<f64>>>,
    /// The gains.
    pub gains: GainSpec,
    /// v_g1.
    pub downstream_global: GlobalSpec,
    /// v_g2.
    pub upstream_global: GlobalSpec,
    /// The initial condition.
    pub initial: InitialCondition,
    /// ξ_d.
    pub trajectory: Trajectory,
}

impl CaseFile {
    /// The file of case `index`, with the default budget.
    pub fn new(sampler: &Sampler, seed: u64, index: u64) -> Self {
        let case = sampler.case(seed, index);
        Self {
            family: sampler.family().clone(),
            seed,
            index,
            budget: default_budget(),
            drawn: DrawnCase::of(&case),
        }
    }

    /// The file with the campaign's simulation budget (s).
    pub fn with_budget(mut self, budget: f64) -> Self {
        self.budget = budget;
        self
    }
}

impl DrawnCase {
    /// The values of `case`.
    pub fn of(case: &Case) -> Self {
        let mass = match &case.model {
            CaseModel::Constant(m) => Some(
                (0..m.mass().nrows())
                    .map(|i| m.mass().row(i).iter().copied().collect())
                    .collect(),
            ),
            CaseModel::Tree(_) => None,
        };
        Self {
            dof: case.dof(),
            mass,
            gains: case.gains.clone(),
            downstream_global: case.downstream_global.clone(),
            upstream_global: case.upstream_global.clone(),
            initial: case.initial.clone(),
            trajectory: case.trajectory.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sampler() -> Sampler {
        Sampler::new(
            Family::Constant {
                dof_min: 1,
                dof_max: 3,
                max_condition: 100.0,
            },
            None,
        )
        .unwrap()
    }

    #[test]
    fn cases_are_reproducible_from_seed_and_index() {
        let s = sampler();
        assert_eq!(s.case(7, 11), s.case(7, 11));
        assert_ne!(s.case(7, 11), s.case(7, 12));
        assert_ne!(s.case(7, 11), s.case(8, 11));
    }

    #[test]
    fn a_case_file_round_trips_through_toml() {
        let file = CaseFile::new(&sampler(), 3, 5);
        let text = toml::to_string(&file).unwrap();
        let back: CaseFile = toml::from_str(&text).unwrap();
        assert_eq!(back, file);
        assert_eq!(
            DrawnCase::of(&sampler().case(back.seed, back.index)),
            file.drawn
        );
    }

    #[test]
    fn a_small_campaign_passes_and_counts_every_case() {
        let report = run(
            &sampler(),
            1,
            0,
            6,
            None,
            &CheckOptions::default(),
            &|_, _| {},
        )
        .unwrap();
        assert_eq!(report.cases, 6);
        assert_eq!(report.failed, 0, "{:?}", report.flagged);
        assert_eq!(report.obligations.len(), CLOSED_LOOP_OBLIGATIONS.len());
    }

    #[test]
    fn bad_families_are_refused() {
        let bad = Family::Constant {
            dof_min: 0,
            dof_max: 2,
            max_condition: 10.0,
        };
        assert!(Sampler::new(bad, None).is_err());
        let robot = Family::Robot {
            source: "ur5".into(),
        };
        assert!(Sampler::new(robot, None).is_err());
    }
}
