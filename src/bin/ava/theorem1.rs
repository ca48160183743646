//! `ava theorem1`: the scalar AVA of Theorem 1 on the integrator ξ̇ = v,
//!
//! ```text
//! v = −k1·E·ξ,   σ̇ = (k3 − k2·E)·σ,   E = exp(−V),   V = ξ²/(2(σ̄² + σ²))     (2a), (2b), (3)
//! ```
//!
//! integrated by `ava_control::theorem1::ScalarAva::simulate` and summarized by
//! `ScalarAva::summarize`; this module only validates the arguments and formats the result.

use crate::error::CliError;
use ava_control::Parameter;
use ava_control::params::check_window_state;
use ava_control::theorem1::{ScalarAva, Solution, SolutionSummary};
use serde_json::{Value, json};
use std::io::Write;

/// The long help of the subcommand.
pub const LONG_ABOUT: &str = "\
Simulate the scalar Adaptive Variance Algorithm of Theorem 1 on the integrator ξ̇ = v:

    v  = −k1·E·ξ                  (2a)   the proportional action, scaled by the window E
    σ̇  = (k3 − k2·E)·σ            (2b)   the adaptation of the window state σ
    E  = exp(−ξ²/(2(σ̄² + σ²)))    (3)    an unnormalized Gaussian of variance σ̄² + σ²

Theorem 1: the origin (ξ, σ) = (0, 0) is globally asymptotically stable if k1 > 0 and
k2 > k3 > 0. Far from the origin E is small, so the gain k1·E is small; σ then grows (E < k3/k2,
i.e. V > ln(k2/k3)), the window widens and the gain returns to k1; near the origin E > k3/k2
and σ contracts back to 0. |ξ| never increases and |σ(t)| ≤ max(|σ0|, σ*(ξ0)) with
σ*(ξ)² = ξ²/(2 ln(k2/k3)) − σ̄², the ceiling above which σ cannot grow.

Prints a table of (t, ξ, σ, E) at about 12 instants spaced geometrically in time (to show both
the transient and the tail), then the peak of σ and its time, the bound on σ, the final ξ and σ,
the smallest effective gain k1·E and the settling time. With --json, one JSON object instead.

Defaults are the reference run of the test suite: k1 = 2, k2 = 4, k3 = 1, σ̄ = 0.1 from
ξ0 = 10 = 100·σ̄, σ0 = σ̄, where with σ held at σ0 the gain would be k1·exp(−2500), which is 0
in floating point: only the adaptation of σ moves ξ.

Parameters violating a hypothesis (e.g. k3 ≥ k2) are refused with exit code 2.";

/// Arguments of `ava theorem1`.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct Args {
    /// k1 > 0: local gain (1/s). Near the origin the loop is ξ̇ = −k1·ξ; far from it the window
    /// scales it to k1·E. Paper: k1 in (2a); K1 in Theorem 2.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub k1: f64,

    /// k2 > k3: contraction rate of the window state σ (1/s). Where E > k3/k2 (near the origin)
    /// σ shrinks at a rate up to k2 − k3. Paper: k2 in (2b); K2 in Theorem 2.
    #[arg(long, default_value_t = 4.0, allow_negative_numbers = true)]
    pub k2: f64,

    /// k3 > 0: expansion rate of the window state σ (1/s). Where E < k3/k2, i.e.
    /// V > ln(k2/k3) (far from the origin), σ grows at a rate up to k3, widening the window.
    /// Paper: k3 in (2b); K3 in Theorem 2.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub k3: f64,

    /// σ̄ > 0: base width of the window (unit of ξ). With σ = 0, E = exp(−ξ²/(2σ̄²)), so the
    /// gain is at least k1·e^(−1/2) ≈ 0.61·k1 for |ξ| ≤ σ̄: the size of the neighbourhood
    /// where the local gain acts. Paper: σ̄ in (3).
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub sigma_bar: f64,

    /// ξ(0): initial state of the integrator (the error to remove).
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub xi0: f64,

    /// σ(0) ≥ 0: initial window state. σ = 0 is an equilibrium of (2b): a window that starts
    /// closed never opens, and from far away ξ then hardly moves.
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub sigma0: f64,

    /// Simulated time (s), > 0.
    #[arg(long, default_value_t = 60.0, allow_negative_numbers = true)]
    pub horizon: f64,

    /// Sampling interval of the reported trajectory (s), 0 < dt ≤ horizon. The integrator
    /// (adaptive Dormand–Prince 5(4)) chooses its own steps; the peak, the settling time and
    /// the smallest gain are taken over these samples.
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    pub dt: f64,

    /// Relative and absolute tolerance of the integrator, from 1e-14 to 1e-3. A run whose σ
    /// leaves σ ≥ 0 (which (2b) keeps exactly) is reported as an integration failure.
    #[arg(long, default_value = "1e-10", allow_negative_numbers = true)]
    pub ode_tol: f64,

    /// Settling band on |ξ|, > 0: the settling time is the first sample after which |ξ| stays
    /// below it until the horizon.
    #[arg(long, default_value = "1e-6", allow_negative_numbers = true)]
    pub settling_tol: f64,

    /// Print one JSON object instead of the readable summary.
    #[arg(long)]
    pub json: bool,
}

/// The most samples a run may produce (horizon / dt), so that a typo cannot exhaust memory.
const MAX_SAMPLES: f64 = 1e7;

/// The loosest integrator tolerance: looser ones step over the dynamics (σ ran to −3e15 at 1).
const MAX_ODE_TOL: f64 = 1e-3;
/// The tightest: below about 100 ulp dopri5 cannot meet it.
const MIN_ODE_TOL: f64 = 1e-14;

/// Rows of the table.
const TABLE_ROWS: usize = 12;

/// A finished run: the arguments, the trajectory and the library's summary.
#[derive(Debug, Clone)]
pub struct Report {
    args: Args,
    ava: ScalarAva,
    trajectory: Solution,
    summary: SolutionSummary,
}

/// Runs `ava theorem1` and writes its output.
///
/// # Errors
/// [`CliError::Param`] if a gain violates a hypothesis of Theorem 1 or σ0 is negative,
/// [`CliError::Argument`] if another argument is out of its domain, [`CliError::Computation`]
/// if the integrator gives up, [`CliError::Output`] if writing fails.
pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), CliError> {
    let report = simulate(args)?;
    if args.json {
        writeln!(out, "{}", report.to_json())?;
    } else {
        report.write_text(out)?;
    }
    Ok(())
}

fn check(
    flag: &'static str,
    value: f64,
    ok: bool,
    condition: &'static str,
) -> Result<(), CliError> {
    if ok {
        Ok(())
    } else {
        Err(CliError::Argument {
            flag,
            value,
            condition,
        })
    }
}

/// Validates the arguments and integrates (1)–(3).
///
/// # Errors
/// As [`run`], without [`CliError::Output`].
pub fn simulate(args: &Args) -> Result<Report, CliError> {
    let ava = ScalarAva::new(args.k1, args.k2, args.k3, args.sigma_bar)?;
    check("--xi0", args.xi0, args.xi0.is_finite(), "xi0 finite")?;
    check_window_state(Parameter::InitialSigma, &[args.sigma0], 1)?;
    let positive = |x: f64| x.is_finite() && x > 0.0;
    check(
        "--horizon",
        args.horizon,
        positive(args.horizon),
        "horizon > 0 and finite",
    )?;
    check(
        "--dt",
        args.dt,
        positive(args.dt) && args.dt <= args.horizon,
        "0 < dt <= horizon",
    )?;
    check(
        "--dt",
        args.dt,
        args.horizon / args.dt <= MAX_SAMPLES,
        "horizon / dt <= 1e7 (at most ten million samples)",
    )?;
    check(
        "--ode-tol",
        args.ode_tol,
        positive(args.ode_tol) && (MIN_ODE_TOL..=MAX_ODE_TOL).contains(&args.ode_tol),
        "1e-14 <= ode-tol <= 1e-3",
    )?;
    check(
        "--settling-tol",
        args.settling_tol,
        positive(args.settling_tol),
        "settling-tol > 0 and finite",
    )?;
    let trajectory = ava
        .simulate(args.xi0, args.sigma0, args.horizon, args.dt, args.ode_tol)
        .map_err(|e| CliError::Computation(e.to_string()))?;
    if trajectory.t.is_empty() {
        return Err(CliError::Computation(
            "the integrator returned no samples".into(),
        ));
    }
    let summary = ava.summarize(&trajectory, args.settling_tol);
    Ok(Report {
        args: args.clone(),
        ava,
        trajectory,
        summary,
    })
}

/// Indices of about [`TABLE_ROWS`] samples: the first, the last, and instants in between
/// spaced geometrically from horizon/1000 (or the first sample after 0) to the horizon.
fn table_indices(t: &[f64]) -> Vec<usize> {
    let last = t.len() - 1;
    if t.len() <= TABLE_ROWS {
        return (0..t.len()).collect();
    }
    let (t0, t_end) = (t[0], t[last]);
    let first = (t_end - t0) / 1000.0;
    let first = first.max(t[1] - t0);
    let ratio = ((t_end - t0) / first).powf(1.0 / (TABLE_ROWS - 2) as f64);
    let mut indices = vec![0];
    for i in 0..TABLE_ROWS - 1 {
        let target = t0 + first * ratio.powi(i as i32);
        // The sample nearest to the target (t is increasing).
        let k = t.partition_point(|&x| x < target).min(last);
        let k = if k > 0 && (target - t[k - 1]) < (t[k] - target) {
            k - 1
        } else {
            k
        };
        if k > *indices.last().unwrap_or(&0) {
            indices.push(k);
        }
    }
    if *indices.last().unwrap_or(&0) != last {
        indices.push(last);
    }
    indices
}

impl Report {
    /// ln(k2/k3): σ grows only where V exceeds it.
    fn growth_threshold(&self) -> f64 {
        self.ava.window().growth_threshold()
    }

    /// σ*(ξ0), the ceiling at the initial error.
    fn ceiling_at_start(&self) -> f64 {
        self.ava.window().ceiling(self.summary.xi0)
    }

    /// The table rows (t, ξ, σ, E).
    fn rows(&self) -> Vec<[f64; 4]> {
        let tr = &self.trajectory;
        table_indices(&tr.t)
            .into_iter()
            .map(|k| {
                let (xi, sigma) = (tr.xi[k], tr.sigma[k]);
                [tr.t[k], xi, sigma, self.ava.window().value(xi, sigma)]
            })
            .collect()
    }

    /// The summary as one JSON object.
    pub fn to_json(&self) -> Value {
        let (a, s) = (&self.args, &self.summary);
        let table: Vec<Value> = self
            .rows()
            .iter()
            .map(|[t, xi, sigma, e]| json!({"t": t, "xi": xi, "sigma": sigma, "e": e}))
            .collect();
        json!({
            "command": "theorem1",
            "parameters": {"k1": a.k1, "k2": a.k2, "k3": a.k3, "sigma_bar": a.sigma_bar},
            "initial": {"xi0": s.xi0, "sigma0": s.sigma0},
            "integration": {
                "method": "dopri5",
                "horizon": a.horizon,
                "dt": a.dt,
                "ode_tol": a.ode_tol,
                "samples": self.trajectory.t.len(),
            },
            "growth_threshold": self.growth_threshold(),
            "sigma_ceiling_at_xi0": self.ceiling_at_start(),
            "sigma_peak": s.sigma_peak,
            "sigma_peak_time": s.sigma_peak_time,
            "sigma_bound": s.sigma_bound,
            "sigma_bound_margin": s.sigma_bound - s.sigma_peak,
            "xi_final": s.xi_final,
            "sigma_final": s.sigma_final,
            "min_effective_gain": s.min_effective_gain,
            "settling_time": s.settling_time,
            "settling_tolerance": s.tolerance,
            "table": table,
        })
    }

    /// The readable summary.
    ///
    /// # Errors
    /// If writing fails.
    pub fn write_text(&self, out: &mut dyn Write) -> std::io::Result<()> {
        let (a, s) = (&self.args, &self.summary);
        writeln!(out, "Theorem 1: scalar AVA on the integrator ξ̇ = v")?;
        writeln!(
            out,
            "  v = −k1·E·ξ,  σ̇ = (k3 − k2·E)·σ,  E = exp(−ξ²/(2(σ̄² + σ²)))"
        )?;
        writeln!(
            out,
            "  k1 = {}, k2 = {}, k3 = {}, σ̄ = {};  ξ0 = {}, σ0 = {}",
            a.k1, a.k2, a.k3, a.sigma_bar, s.xi0, s.sigma0
        )?;
        writeln!(
            out,
            "  σ may grow only where V > ln(k2/k3) = {:.6}",
            self.growth_threshold()
        )?;
        writeln!(
            out,
            "  dopri5, rtol = atol = {:e}, {} samples every {} s over {} s",
            a.ode_tol,
            self.trajectory.t.len(),
            a.dt,
            a.horizon
        )?;
        writeln!(out)?;
        writeln!(
            out,
            "  {:>10}  {:>13}  {:>13}  {:>13}",
            "t [s]", "ξ", "σ", "E"
        )?;
        for [t, xi, sigma, e] in self.rows() {
            writeln!(out, "  {t:>10.3}  {xi:>13.6e}  {sigma:>13.6e}  {e:>13.6e}")?;
        }
        writeln!(out)?;
        writeln!(
            out,
            "  peak σ                 {:.6e} at t = {:.3} s",
            s.sigma_peak, s.sigma_peak_time
        )?;
        writeln!(
            out,
            "  bound on σ             {:.6e} = max(|σ0|, σ*(ξ0)), σ*(ξ0) = {:.6e}; margin {:.3e}",
            s.sigma_bound,
            self.ceiling_at_start(),
            s.sigma_bound - s.sigma_peak
        )?;
        writeln!(out, "  final ξ                {:.6e}", s.xi_final)?;
        writeln!(out, "  final σ                {:.6e}", s.sigma_final)?;
        writeln!(
            out,
            "  smallest gain k1·E     {:.6e} (k1 = {})",
            s.min_effective_gain, a.k1
        )?;
        match s.settling_time {
            Some(t) => writeln!(
                out,
                "  settling time          {t:.3} s (|ξ| < {:e} from then on)",
                s.tolerance
            )?,
            None => writeln!(
                out,
                "  settling time          none: |ξ| ≥ {:e} at the horizon",
                s.tolerance
            )?,
        }
        let noise = |x: f64| x != 0.0 && x.abs() < a.ode_tol;
        if noise(s.xi_final) || noise(s.sigma_final) {
            writeln!(
                out,
                "  (values below the integrator's absolute tolerance {:e} are at its noise level)",
                a.ode_tol
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Cli, Command};
    use clap::Parser;

    fn parse(extra: &[&str]) -> Args {
        let argv = ["ava", "theorem1"].iter().chain(extra).copied();
        match Cli::try_parse_from(argv).unwrap().command {
            Command::Theorem1(args) => args,
            other => panic!("parsed as another subcommand: {other:?}"),
        }
    }

    #[test]
    fn defaults_are_the_reference_run() {
        let a = parse(&[]);
        assert_eq!(
            (
                a.k1,
                a.k2,
                a.k3,
                a.sigma_bar,
                a.xi0,
                a.sigma0,
                a.horizon,
                a.dt
            ),
            (2.0, 4.0, 1.0, 0.1, 10.0, 0.1, 60.0, 0.01)
        );
        assert!(!a.json);
        assert_eq!((a.ode_tol, a.settling_tol), (1e-10, 1e-6));
    }

    #[test]
    fn parses_flags_and_negative_numbers() {
        let a = parse(&[
            "--k1",
            "3",
            "--k2=8",
            "--k3",
            "0.5",
            "--sigma-bar",
            "0.2",
            "--xi0",
            "-4",
            "--sigma0",
            "0",
            "--horizon",
            "5",
            "--dt",
            "0.5",
            "--json",
        ]);
        assert_eq!((a.k1, a.k2, a.k3, a.sigma_bar), (3.0, 8.0, 0.5, 0.2));
        assert_eq!((a.xi0, a.sigma0, a.horizon, a.dt), (-4.0, 0.0, 5.0, 0.5));
        assert!(a.json);
        // A negative gain parses, and is then refused by validation, not by clap.
        assert_eq!(parse(&["--k1", "-1"]).k1, -1.0);
        assert!(Cli::try_parse_from(["ava", "theorem1", "--k1", "two"]).is_err());
        assert!(Cli::try_parse_from(["ava", "theorem1", "--gain", "2"]).is_err());
    }

    #[test]
    fn violated_hypotheses_are_parameter_errors_with_exit_code_2() {
        let err = simulate(&parse(&["--k3", "4"])).unwrap_err();
        assert!(matches!(err, CliError::Param(_)), "{err:?}");
        assert_eq!(err.exit_code(), 2);
        let message = err.to_string();
        assert!(
            message.contains("k2 > k3") && message.contains("joint 0"),
            "{message}"
        );

        let err = simulate(&parse(&["--sigma-bar", "0"])).unwrap_err();
        assert!(err.to_string().contains("sigma_bar > 0"), "{err}");
        let err = simulate(&parse(&["--sigma0", "-1"])).unwrap_err();
        assert!(err.to_string().contains("sigma0 >= 0"), "{err}");
        for flags in [
            &["--horizon", "0"][..],
            &["--dt", "-0.1"],
            &["--dt", "100"],
            &["--xi0", "inf"],
            &["--ode-tol", "0"],
            &["--ode-tol", "1"],
            &["--ode-tol", "1e-2"],
            &["--ode-tol", "1e-20"],
            &["--settling-tol", "nan"],
            &["--horizon", "1e6", "--dt", "1e-3"],
        ] {
            let err = simulate(&parse(flags)).unwrap_err();
            assert!(
                matches!(err, CliError::Argument { .. }),
                "{flags:?}: {err:?}"
            );
            assert_eq!(err.exit_code(), 2);
        }
    }

    #[test]
    fn json_is_one_object_of_the_summary() {
        let args = parse(&["--horizon", "20", "--dt", "0.05", "--json"]);
        let mut buf = Vec::new();
        run(&args, &mut buf).unwrap();
        let text = String::from_utf8(buf).unwrap();
        assert_eq!(text.lines().count(), 1, "one line of JSON");
        let v: Value = serde_json::from_str(&text).unwrap();
        let report = simulate(&args).unwrap();
        let s = &report.summary;
        // serde_json parses floats to within one ulp (its `float_roundtrip` feature is off).
        let close = |key: &str, x: f64| {
            let got = v[key].as_f64().unwrap_or(f64::NAN);
            assert!((got - x).abs() <= 1e-15 * x.abs(), "{key}: {got} vs {x}");
        };
        assert_eq!(v["command"], "theorem1");
        assert_eq!(v["parameters"]["k2"], 4.0);
        assert_eq!(v["initial"]["xi0"], 10.0);
        assert_eq!(v["integration"]["samples"], 401);
        close("sigma_peak", s.sigma_peak);
        close("sigma_peak_time", s.sigma_peak_time);
        close("sigma_bound", s.sigma_bound);
        close("xi_final", s.xi_final);
        close("sigma_final", s.sigma_final);
        close("settling_time", s.settling_time.unwrap());
        close("settling_tolerance", 1e-6);
        assert!((v["growth_threshold"].as_f64().unwrap() - 4f64.ln()).abs() < 1e-15);
        // The run shows what Theorem 1 claims: σ opened, stayed below its bound, ξ converged.
        assert!(s.sigma_peak > 10.0 * 0.1 && s.sigma_peak <= s.sigma_bound);
        assert!(s.xi_final.abs() < 1e-6);
        let table = v["table"].as_array().unwrap();
        assert!((10..=TABLE_ROWS).contains(&table.len()), "{}", table.len());
        assert_eq!(table[0]["t"], 0.0);
        assert_eq!(table.last().unwrap()["t"], 20.0);
        assert_eq!(table[0]["xi"], 10.0);
    }

    #[test]
    fn unsettled_runs_report_null() {
        let args = parse(&[
            "--sigma0",
            "0",
            "--xi0",
            "5",
            "--horizon",
            "1",
            "--dt",
            "0.1",
        ]);
        let v = simulate(&args).unwrap().to_json();
        assert!(v["settling_time"].is_null());
        assert_eq!(v["sigma_peak"], 0.0);
        let mut buf = Vec::new();
        simulate(&args).unwrap().write_text(&mut buf).unwrap();
        let text = String::from_utf8(buf).unwrap();
        assert!(text.contains("settling time          none"), "{text}");
        // σ = 0 exactly is the equilibrium, not integration noise.
        assert!(!text.contains("noise level"), "{text}");
    }

    #[test]
    fn text_has_table_and_summary() {
        let mut buf = Vec::new();
        run(&parse(&["--horizon", "10", "--dt", "0.1"]), &mut buf).unwrap();
        let text = String::from_utf8(buf).unwrap();
        for needle in [
            "t [s]",
            "peak σ",
            "bound on σ",
            "final ξ",
            "final σ",
            "settling time",
        ] {
            assert!(text.contains(needle), "missing {needle}:\n{text}");
        }
        // The default run ends with ξ and σ below the integrator's tolerance: say so.
        let mut buf = Vec::new();
        run(&parse(&[]), &mut buf).unwrap();
        assert!(String::from_utf8(buf).unwrap().contains("noise level"));
    }

    #[test]
    fn table_instants_are_increasing_and_span_the_run() {
        let t: Vec<f64> = (0..=6000).map(|k| f64::from(k) * 0.01).collect();
        let idx = table_indices(&t);
        assert_eq!((idx[0], *idx.last().unwrap()), (0, 6000));
        assert!(idx.windows(2).all(|w| w[0] < w[1]));
        assert!((10..=TABLE_ROWS).contains(&idx.len()), "{idx:?}");
        let short: Vec<f64> = (0..5).map(f64::from).collect();
        assert_eq!(table_indices(&short), vec![0, 1, 2, 3, 4]);
    }
}
