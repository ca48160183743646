//! `ava campaign`: the property checks of Theorem 2 as a Monte Carlo campaign on all cores.

use crate::error::CliError;
use ava_control::app::campaign_report::{quantiles, write_campaign};
use ava_control::app::output::OutputDir;
use ava_control::app::robots::{SHIPPED_ROBOTS, shipped_robot};
use ava_control::dynamics::TreeModel;
use ava_control::dynamics::read_bounded;
use ava_control::verification::campaign::{
    self, CampaignReport, CaseFile, Family, MAX_CASE_FILE_BYTES, Sampler,
};
use ava_control::verification::{CheckOptions, Fault};
use clap::Args as ClapArgs;
use std::io::Write;
use std::path::{Path, PathBuf};

pub const LONG_ABOUT: &str = "Run the closed-loop property checks of Theorem 2 and its lemmas \
(UGAS by a derived horizon, the UGB bounds, the decay envelopes, Lemmas 1-4, the hypotheses of \
Theorem 3) on random cases: random gains, global controllers, initial conditions and desired \
trajectories on constant SPD inertias (default), random kinematic trees (--trees) or one robot \
(--robot NAME or --urdf PATH). Cases run in parallel; each is reproducible from --seed and its \
index. Writes into --out: report.json (everything), report.md (summary), convergence.svg \
(histogram of convergence times) and cases/case-INDEX.toml for each failed or inconclusive \
case (the first 1000; replay with --replay FILE, which uses the budget recorded in the file). \
The output folder is checked before the first case runs and replaced as a whole at the end (a \
folder holding files no ava run wrote only with --force). Limits: 1 <= cases <= 1e6, \
first-index + cases <= 2^64 - 1, joints <= 32, threads <= 256, 0 < budget <= 10000 s. With --fault NAME the plants \
are driven by that wrong controller of the catalogue (src/verification/faults.rs) and judged as \
the claimed one: the failures are then the evidence that the checks flag it (exit code 0). \
With --merge DIR... the report.json files of shards (runs of one campaign over consecutive \
--first-index ranges, each its own --out) are merged into one campaign written into --out, as \
one run of all their cases would have written it (the family flags must be the shards' own: \
the case files regenerate each case from them). Exit code 1 if a case failed, 2 for an invalid \
argument.";

/// Arguments of `ava campaign`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// A shipped robot: ur5, panda or double_pendulum.
    #[arg(long, conflicts_with_all = ["urdf", "trees"])]
    pub robot: Option<String>,
    /// A URDF file.
    #[arg(long, conflicts_with = "trees")]
    pub urdf: Option<PathBuf>,
    /// Random kinematic trees instead of constant inertias.
    #[arg(long)]
    pub trees: bool,
    /// Fewest joints (constant inertias, trees).
    #[arg(long, default_value_t = 1)]
    pub dof_min: usize,
    /// Most joints (constant inertias, trees).
    #[arg(long, default_value_t = 4)]
    pub dof_max: usize,
    /// Largest condition number of the constant inertias.
    #[arg(long, default_value_t = 100.0)]
    pub max_condition: f64,
    /// Number of cases.
    #[arg(long, default_value_t = 1000)]
    pub cases: u64,
    /// The campaign's seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The first case's index: runs cases first..first+cases, a shard of the campaign of this
    /// seed (shards of consecutive ranges together are the whole campaign).
    #[arg(long, default_value_t = 0)]
    pub first_index: u64,
    /// Simulation budget per case (s, default 100): a convergence not seen by then, with a
    /// derived horizon beyond it, is inconclusive. With --replay: the file's budget unless
    /// given.
    #[arg(long)]
    pub budget: Option<f64>,
    /// Output directory (replaced as a whole at the end of the campaign).
    #[arg(long, default_value = "campaign-out")]
    pub out: PathBuf,
    /// Replace the output directory even if it holds files no ava run wrote.
    #[arg(long)]
    pub force: bool,
    /// Worker threads, 1 to 256 (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Re-run one case from its file (cases/case-INDEX.toml) and print its outcomes.
    #[arg(long, conflicts_with_all = ["robot", "urdf", "trees"])]
    pub replay: Option<PathBuf>,
    /// No progress bar on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Drive the plants with a wrong controller of the catalogue, judged as the claimed one:
    /// printed-7, e-sigma-one, e-rho-one, rho-bar-not-squared, flipped-v-g1, flipped-v-g2,
    /// k3-above-k2, c-plus-alpha-i, c-non-skew, m-low, m-high, no-gravity.
    #[arg(long)]
    pub fault: Option<String>,
    /// Merge the report.json of these shard folders (earlier `--out`s of one campaign) into
    /// one campaign written into --out; runs no case. The seed is the shards' own; the family
    /// flags must give their family.
    #[arg(long, num_args = 1.., value_name = "SHARD_DIR",
          conflicts_with_all = ["replay", "fault", "cases", "first_index", "seed", "budget", "threads"])]
    pub merge: Vec<PathBuf>,
}

/// The largest shard report read by --merge: the merged report of the 100,000-case campaign
/// of record is 8.4 MB, so one of a campaign's most cases (1e6) is about 50 MB.
pub const MAX_REPORT_FILE_BYTES: usize = 1 << 28;

fn fault(args: &Args) -> Result<Option<Fault>, CliError> {
    let Some(name) = &args.fault else {
        return Ok(None);
    };
    match Fault::from_name(name) {
        Some(Fault::LateTorque) | None => {
            let names: Vec<_> = Fault::CATALOGUE
                .iter()
                .filter(|f| **f != Fault::LateTorque)
                .map(|f| f.name())
                .collect();
            Err(CliError::Input(format!(
                "--fault {name}: not a wrong loop with a continuous-time law (one of {})",
                names.join(", ")
            )))
        }
        Some(f) => Ok(Some(f)),
    }
}

fn load_robot(source: &str) -> Result<TreeModel, CliError> {
    if SHIPPED_ROBOTS.iter().any(|(n, _)| *n == source) {
        shipped_robot(source).map_err(|e| CliError::Input(e.to_string()))
    } else {
        TreeModel::from_urdf_file(source).map_err(|e| CliError::Input(format!("{source}: {e}")))
    }
}

fn sampler_of(family: Family) -> Result<Sampler, CliError> {
    let robot = match &family {
        Family::Robot { source } => Some(load_robot(source)?),
        _ => None,
    };
    Sampler::new(family, robot).map_err(|e| CliError::Input(e.to_string()))
}

fn family(args: &Args) -> Result<Family, CliError> {
    if let Some(name) = &args.robot {
        if !SHIPPED_ROBOTS.iter().any(|(n, _)| n == name) {
            let names: Vec<_> = SHIPPED_ROBOTS.iter().map(|(n, _)| *n).collect();
            return Err(CliError::Input(format!(
                "--robot {name}: not a shipped robot (one of {})",
                names.join(", ")
            )));
        }
        return Ok(Family::Robot {
            source: name.clone(),
        });
    }
    if let Some(path) = &args.urdf {
        return Ok(Family::Robot {
            source: path.display().to_string(),
        });
    }
    Ok(if args.trees {
        Family::Trees {
            dof_min: args.dof_min,
            dof_max: args.dof_max,
        }
    } else {
        Family::Constant {
            dof_min: args.dof_min,
            dof_max: args.dof_max,
            max_condition: args.max_condition,
        }
    })
}

/// The most worker threads.
pub const MAX_THREADS: usize = 256;

fn options(budget: f64) -> Result<CheckOptions, CliError> {
    campaign::check_budget(budget).map_err(|_| CliError::Argument {
        flag: "--budget",
        value: budget,
        condition: "0 < budget <= 10000 (s)",
    })?;
    Ok(CheckOptions {
        max_time: budget,
        ..CheckOptions::default()
    })
}

/// Runs `ava campaign`.
pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), CliError> {
    if !args.merge.is_empty() {
        return merge(args, out);
    }
    let fault = fault(args)?;
    if let Some(file) = &args.replay {
        return replay(file, args.budget, fault, out);
    }
    let budget = args.budget.unwrap_or(CheckOptions::default().max_time);
    let options = options(budget)?;
    campaign::check_range(args.first_index, args.cases).map_err(|e| {
        CliError::Input(format!(
            "--cases {} --first-index {}: {e}",
            args.cases, args.first_index
        ))
    })?;
    if let Some(t) = args.threads
        && !(1..=MAX_THREADS).contains(&t)
    {
        return Err(CliError::Argument {
            flag: "--threads",
            value: t as f64,
            condition: "1 <= threads <= 256",
        });
    }
    let sampler = sampler_of(family(args)?)?;
    // The folder is checked, and staged, before any case runs.
    let dir = prepare(args)?;
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = args.threads {
        pool = pool.num_threads(t);
    }
    let pool = pool
        .build()
        .map_err(|e| CliError::Computation(format!("thread pool: {e}")))?;
    let start = std::time::Instant::now();
    let quiet = args.quiet;
    let total = args.cases;
    let progress = move |done: u64, failed: u64| {
        if quiet {
            return;
        }
        let elapsed = start.elapsed().as_secs_f64();
        let eta = elapsed / done as f64 * (total - done) as f64;
        let width = 30;
        let filled = (done * width / total) as usize;
        eprint!(
            "\r[{}{}] {done}/{total} cases, {failed} failed, {elapsed:.0} s, about {eta:.0} s left ",
            "#".repeat(filled),
            ".".repeat(width as usize - filled)
        );
        if done == total {
            eprintln!();
        }
    };
    let report = pool
        .install(|| {
            campaign::run(
                &sampler,
                args.seed,
                args.first_index,
                args.cases,
                fault,
                &options,
                &progress,
            )
        })
        .map_err(|e| CliError::Input(e.to_string()))?;
    finish(args, &sampler, &report, dir, out)
}

/// Writes `report` into the staged `dir`, puts it in place and prints the summary; a failed
/// case of the claimed controller is exit code 1.
fn finish(
    args: &Args,
    sampler: &Sampler,
    report: &CampaignReport,
    dir: OutputDir,
    out: &mut dyn Write,
) -> Result<(), CliError> {
    write_campaign(&dir, sampler, report).map_err(|e| CliError::Computation(e.to_string()))?;
    let replaced = dir
        .commit()
        .map_err(|e| CliError::Computation(e.to_string()))?;
    eprintln!("{}", crate::simulate::wrote(&args.out, replaced));
    print_summary(out, report, &args.out)?;
    if report.failed > 0 && report.fault.is_none() {
        return Err(CliError::Computation(format!(
            "{} of {} cases failed; see {}",
            report.failed,
            report.cases,
            args.out.join("report.md").display()
        )));
    }
    Ok(())
}

fn prepare(args: &Args) -> Result<OutputDir, CliError> {
    OutputDir::prepare(&args.out, "campaign", args.force).map_err(|e| {
        if crate::simulate::is_refusal(e.kind) {
            CliError::Input(e.to_string())
        } else {
            CliError::Computation(e.to_string())
        }
    })
}

/// `--merge`: the shards' reports, checked to be one campaign ([`CampaignReport::merge`]) of
/// the family the flags give, written as one run of all their cases.
fn merge(args: &Args, out: &mut dyn Write) -> Result<(), CliError> {
    let mut parts = Vec::with_capacity(args.merge.len());
    for shard in &args.merge {
        let path = shard.join("report.json");
        let input = |e: &dyn std::fmt::Display| CliError::Input(format!("{}: {e}", path.display()));
        let text = read_bounded(&path, MAX_REPORT_FILE_BYTES).map_err(|e| input(&e))?;
        let report: CampaignReport = serde_json::from_str(&text).map_err(|e| input(&e))?;
        parts.push(report);
    }
    let report =
        CampaignReport::merge(parts).map_err(|e| CliError::Input(format!("--merge: {e}")))?;
    let sampler = sampler_of(family(args)?)?;
    let described = sampler.family().describe();
    if described != report.family {
        return Err(CliError::Input(format!(
            "--merge: the shards are of the family {}, the flags give {described}: give the \
             shards' own family flags (the case files regenerate each case from them)",
            report.family
        )));
    }
    let dir = prepare(args)?;
    finish(args, &sampler, &report, dir, out)
}

fn replay(
    file: &Path,
    budget: Option<f64>,
    fault: Option<Fault>,
    out: &mut dyn Write,
) -> Result<(), CliError> {
    let input = |e: &dyn std::fmt::Display| CliError::Input(format!("{}: {e}", file.display()));
    let text = read_bounded(file, MAX_CASE_FILE_BYTES).map_err(|e| input(&e))?;
    let case_file = CaseFile::from_toml(&text).map_err(|e| input(&e))?;
    let sampler = sampler_of(case_file.family.clone())?;
    case_file.check_drawn(&sampler).map_err(|e| input(&e))?;
    // The file's budget decides the verdict it recorded; --budget overrides it, said so.
    let (budget, from) = match budget {
        Some(b) => (b, "--budget"),
        None => (case_file.budget, "the case file"),
    };
    let options = options(budget)?;
    let record = campaign::run_case(&sampler, case_file.seed, case_file.index, fault, &options);
    writeln!(
        out,
        "case {} of seed {} ({}), {} joints, budget {budget} s (from {from})",
        record.index,
        case_file.seed,
        case_file.family.describe(),
        record.dof
    )?;
    if let Some(e) = &record.setup_error {
        writeln!(out, "setup error: {e}")?;
    }
    for o in &record.outcomes {
        let status = if !o.holds {
            "FAILED"
        } else if o.inconclusive {
            "inconclusive"
        } else {
            "held"
        };
        writeln!(
            out,
            "{:<20} {:<12} margin {:>10.3e} at t = {:.3} s: {}",
            o.id, status, o.margin, o.at, o.detail
        )?;
    }
    if record.holds {
        Ok(())
    } else {
        Err(CliError::Computation("the case fails".into()))
    }
}

fn print_summary(out: &mut dyn Write, r: &CampaignReport, dir: &Path) -> Result<(), CliError> {
    writeln!(
        out,
        "campaign: cases {}..{} of {}, seed {}, {:.1} s",
        r.first,
        r.first + r.cases,
        r.family,
        r.seed,
        r.elapsed
    )?;
    if let Some(f) = &r.fault {
        writeln!(out, "wrong loop: {f} (a failure is the checks flagging it)")?;
    }
    writeln!(
        out,
        "passed {}, failed {}, inconclusive {} (not converged within the {} s budget, derived horizon beyond it)",
        r.passed, r.failed, r.inconclusive, r.budget
    )?;
    writeln!(
        out,
        "{:<20} {:>8} {:>12} {:>14}  worst case",
        "obligation", "failures", "inconclusive", "worst margin"
    )?;
    for o in &r.obligations {
        writeln!(
            out,
            "{:<20} {:>8} {:>12} {:>14.3e}  {}",
            o.id, o.failures, o.inconclusive, o.worst_margin, o.worst_case
        )?;
    }
    if let Some((median, p99, max)) = quantiles(&r.convergence_times) {
        writeln!(
            out,
            "convergence time: median {median:.2} s, 99th percentile {p99:.2} s, max {max:.2} s"
        )?;
    }
    if let Some((median, _, max)) = quantiles(&r.horizon_use) {
        writeln!(
            out,
            "convergence time / derived horizon: median {median:.2e}, max {max:.3}"
        )?;
    }
    writeln!(out, "report: {}", dir.join("report.md").display())?;
    Ok(())
}
