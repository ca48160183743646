//! Issue 13: nothing a user types crashes, hangs, exhausts the machine or writes outside the
//! folder it was given. Each case of the issue, through the library: a typed error naming the
//! limit, or a correct result; a failed call leaves the state (and the files) as they were.
//! `docs/reliability.md` lists the limits these tests hold to.

use ava_control::app::output::{MARKER, OutputDir, Replaced};
use ava_control::app::{InvalidValue, Scenario, ScenarioError};
use ava_control::dynamics::{
    BoundedReadError, MAX_DOF, MAX_URDF_BYTES, MAX_XML_DEPTH, TreeModel, UrdfError, UrdfLimit,
    UrdfWarning, read_bounded,
};
use ava_control::sim::{
    Mode, PdGravity, Plant, Sample, SampleSink, SetupError, SimError, SimOptions, kept_samples,
    simulate, simulate_into,
};
use ava_control::theorem1::{IntegrationError, ScalarAva};
use ava_control::verification::campaign::{
    CampaignError, CaseFile, CaseFileError, Family, FamilyError, MAX_CASE_DOF, MAX_CASES, Sampler,
    check_range,
};
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ava-reliability-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A chain of `n` revolute links, with joint names from `name(j)`.
fn chain_urdf(n: usize, name: impl Fn(usize) -> String) -> String {
    let mut s = String::from("<robot name=\"chain\">\n<link name=\"l0\"/>\n");
    for j in 1..=n {
        s += &format!(
            "<link name=\"l{j}\"><inertial><mass value=\"1\"/><origin xyz=\"0 0 0.1\"/>\
             <inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>\
             </inertial></link>\n<joint name=\"{}\" type=\"revolute\"><parent link=\"l{}\"/>\
             <child link=\"l{j}\"/><origin xyz=\"0 0 0.2\"/><axis xyz=\"0 1 0\"/>\
             <limit effort=\"50\" lower=\"-3\" upper=\"3\" velocity=\"2\"/></joint>\n",
            name(j),
            j - 1
        );
    }
    s + "</robot>\n"
}

/// On a thread with a 2 MiB stack (Rust's default for spawned threads), where a few thousand
/// levels of nesting used to overflow the URDF parser's recursion and abort the process.
fn on_small_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(f)
        .unwrap()
        .join()
        .unwrap()
}

#[test]
fn deeply_nested_urdf_is_refused_before_parsing() {
    for levels in [MAX_XML_DEPTH + 1, 5_000, 100_000] {
        let text = format!(
            "<robot name=\"r\">{}{}</robot>",
            "<a>".repeat(levels),
            "</a>".repeat(levels)
        );
        let err = on_small_stack(move || TreeModel::from_urdf_str(&text).unwrap_err());
        assert!(
            matches!(
                err,
                UrdfError::TooLarge {
                    limit: UrdfLimit::Depth,
                    line: Some(1),
                    ..
                }
            ),
            "{err:?}"
        );
        assert!(err.to_string().contains("more than 64 levels"), "{err}");
    }
    // A URDF of ordinary depth still loads on the small stack.
    let ok = chain_urdf(3, |j| format!("j{j}"));
    assert_eq!(
        on_small_stack(move || TreeModel::from_urdf_str(&ok).unwrap().dof()),
        3
    );
}

#[test]
fn oversized_urdf_text_and_files_are_refused() {
    let big = format!("<robot name=\"r\">{}</robot>", " ".repeat(MAX_URDF_BYTES));
    let err = TreeModel::from_urdf_str(&big).unwrap_err();
    assert!(
        matches!(
            err,
            UrdfError::TooLarge {
                limit: UrdfLimit::Bytes,
                ..
            }
        ),
        "{err:?}"
    );
    let dir = scratch("big-urdf");
    let file = dir.join("big.urdf");
    std::fs::write(&file, &big).unwrap();
    let err = TreeModel::from_urdf_file(&file).unwrap_err();
    assert!(
        matches!(
            err,
            UrdfError::TooLarge {
                limit: UrdfLimit::Bytes,
                ..
            }
        ),
        "{err:?}"
    );
    // Devices and folders are not read at all (/dev/zero never ends).
    for path in ["/dev/zero", "/"] {
        if Path::new(path).exists() {
            let err = TreeModel::from_urdf_file(path).unwrap_err();
            assert!(
                matches!(&err, UrdfError::Io { message, .. } if message.contains("not a regular file")),
                "{path}: {err:?}"
            );
            assert!(matches!(
                read_bounded(Path::new(path), 10),
                Err(BoundedReadError::NotAFile)
            ));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn too_many_joints_are_refused() {
    let text = chain_urdf(MAX_DOF + 1, |j| format!("j{j}"));
    let err = TreeModel::from_urdf_str(&text).unwrap_err();
    assert_eq!(
        err,
        UrdfError::TooLarge {
            limit: UrdfLimit::Dof,
            found: MAX_DOF + 1,
            line: None
        }
    );
    // More links than the limit, within the size limit: refused by the link count.
    let err = TreeModel::from_urdf_str(&chain_urdf(1_100, |j| format!("j{j}"))).unwrap_err();
    assert_eq!(
        err,
        UrdfError::TooLarge {
            limit: UrdfLimit::Links,
            found: 1_101,
            line: None
        }
    );
    // The issue's 5,000-joint chain (2 MB here): refused before it is parsed.
    let err = TreeModel::from_urdf_str(&chain_urdf(5_000, |j| format!("j{j}"))).unwrap_err();
    assert!(
        matches!(
            err,
            UrdfError::TooLarge {
                limit: UrdfLimit::Bytes,
                ..
            }
        ),
        "{err:?}"
    );
    assert_eq!(
        TreeModel::from_urdf_str(&chain_urdf(MAX_DOF, |j| format!("j{j}")))
            .unwrap()
            .dof(),
        MAX_DOF
    );
}

#[test]
fn invalid_limits_are_refused_and_mimic_is_a_warning() {
    let base = chain_urdf(2, |j| format!("j{j}"));
    let with = |from: &str, to: &str| base.replacen(from, to, 1);
    let err = TreeModel::from_urdf_str(&with("effort=\"50\"", "effort=\"-10\"")).unwrap_err();
    assert_eq!(
        err,
        UrdfError::InvalidLimit {
            joint: "j1".into(),
            attribute: "effort",
            value: -10.0,
            other: None
        }
    );
    assert!(err.to_string().contains("joint `j1`"), "{err}");
    let err = TreeModel::from_urdf_str(&with("velocity=\"2\"", "velocity=\"-1\"")).unwrap_err();
    assert!(
        matches!(
            err,
            UrdfError::InvalidLimit {
                attribute: "velocity",
                ..
            }
        ),
        "{err:?}"
    );
    let err =
        TreeModel::from_urdf_str(&with("lower=\"-3\" upper=\"3\"", "lower=\"2\" upper=\"1\""))
            .unwrap_err();
    assert_eq!(
        err,
        UrdfError::InvalidLimit {
            joint: "j1".into(),
            attribute: "lower",
            value: 2.0,
            other: Some(1.0)
        }
    );
    let mimic = with(
        "<axis xyz=\"0 1 0\"/>",
        "<axis xyz=\"0 1 0\"/><mimic joint=\"j2\" multiplier=\"1\"/>",
    );
    let (model, warnings) = TreeModel::from_urdf_str_with_warnings(&mimic).unwrap();
    assert_eq!(model.dof(), 2);
    assert_eq!(
        warnings,
        vec![UrdfWarning::MimicIgnored {
            joint: "j1".into(),
            mimics: "j2".into()
        }]
    );
    // The shipped Panda's fingers mimic each other: it loads, with the warning.
    let panda = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/reference/panda.urdf"
    );
    let (_, warnings) = TreeModel::from_urdf_file_with_warnings(panda).unwrap();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
}

fn pendulum() -> TreeModel {
    TreeModel::from_urdf_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/reference/double_pendulum.urdf"
    ))
    .unwrap()
}

fn pd(model: &TreeModel) -> PdGravity<TreeModel> {
    PdGravity::new("pd", model.clone(), vec![0.5; 2], vec![0.02; 2], None).unwrap()
}

fn hold() -> ava_control::desired::Trajectory {
    ava_control::desired::Trajectory::Hold {
        position: vec![0.3, -0.2],
    }
}

#[test]
fn simulation_limits_are_typed_errors_before_any_work() {
    let n = 2;
    let check = |mode: Mode, duration: f64, record_every: usize| {
        SimOptions {
            mode,
            duration,
            record_every,
            ..SimOptions::default()
        }
        .check(n)
    };
    let sampled = |substeps| Mode::Sampled { substeps };
    let err = check(sampled(100_000_000_000), 1.0, 1).unwrap_err();
    assert!(
        matches!(
            err,
            SetupError::Option {
                option: "substeps",
                ..
            }
        ),
        "{err:?}"
    );
    assert!(check(sampled(1000), 1.0, 1).is_ok());
    // periods x substeps: 1e7 periods x 1000 substeps.
    let err = check(sampled(1000), 1e4, 1000).unwrap_err();
    assert!(
        matches!(err, SetupError::Option { option: "substeps", condition, .. } if condition.contains("1e9")),
        "{err:?}"
    );
    for (rtol, atol, key) in [
        (1e10, 1e-8, "rtol"),
        (1e-8, 1e10, "atol"),
        (1e10, 1e10, "rtol"),
        (1e-16, 1e-8, "rtol"),
        (1e-3, 0.5, "atol"),
    ] {
        let err = check(Mode::Continuous { rtol, atol }, 1.0, 1).unwrap_err();
        assert!(
            matches!(err, SetupError::Option { option, .. } if option == key),
            "{rtol} {atol}: {err:?}"
        );
    }
    // 200 s at 1 kHz recorded whole: 2e5 rows of 20 values is within the limit; 1e8 periods
    // (the most a run may have) is not, and the error names the record_every that fits.
    assert!(check(sampled(1), 200.0, 1).is_ok());
    let err = check(sampled(1), 1e5, 1).unwrap_err();
    let SetupError::Record {
        least_record_every, ..
    } = err
    else {
        panic!("{err:?}")
    };
    assert!(check(sampled(1), 1e5, least_record_every).is_ok());
    assert!(check(sampled(1), 1e5, least_record_every - 1).is_err());
}

/// Counts what the sink sees.
#[derive(Default)]
struct Count {
    samples: usize,
    last_t: f64,
}

impl SampleSink for Count {
    fn record(&mut self, s: &Sample) -> std::io::Result<()> {
        self.samples += 1;
        self.last_t = s.t;
        Ok(())
    }
}

#[test]
fn a_long_run_streams_every_sample_and_keeps_a_bounded_record() {
    let model = pendulum();
    let plant = Plant::new(model.clone());
    let options = SimOptions {
        duration: 100.0,
        rate: 1000.0,
        ..SimOptions::default()
    };
    let mut sink = Count::default();
    let r = simulate_into(&plant, &mut pd(&model), &hold(), &options, &mut sink).unwrap();
    assert_eq!(sink.samples, 100_001);
    assert_eq!(sink.last_t, 100.0);
    assert_eq!(r.summary.samples, 100_001);
    let cap = kept_samples(2);
    assert!(
        cap < 100_001 && r.samples.len() <= cap + 1,
        "{}",
        r.samples.len()
    );
    assert!(r.samples.len() > cap / 2, "{}", r.samples.len());
    // Thinned evenly: equal steps in time, the first and the last sample kept.
    assert_eq!(r.samples[0].t, 0.0);
    assert_eq!(r.samples.last().unwrap().t, 100.0);
    let step = r.samples[1].t - r.samples[0].t;
    assert!(
        r.samples[..r.samples.len() - 1]
            .windows(2)
            .all(|w| ((w[1].t - w[0].t) - step).abs() < 1e-9)
    );
    // The summary is over every sample, the same as without a sink.
    let plain = simulate(&plant, &mut pd(&model), &hold(), &options).unwrap();
    assert_eq!(plain.summary, r.summary);
}

#[test]
fn a_failing_sink_stops_the_run_with_a_typed_error() {
    struct Full(usize);
    impl SampleSink for Full {
        fn record(&mut self, _: &Sample) -> std::io::Result<()> {
            self.0 += 1;
            if self.0 > 10 {
                Err(std::io::Error::new(
                    std::io::ErrorKind::StorageFull,
                    "disk full",
                ))
            } else {
                Ok(())
            }
        }
    }
    let model = pendulum();
    let plant = Plant::new(model.clone());
    for mode in [
        Mode::Sampled { substeps: 1 },
        Mode::Continuous {
            rtol: 1e-8,
            atol: 1e-8,
        },
    ] {
        let options = SimOptions {
            mode,
            duration: 1.0,
            ..SimOptions::default()
        };
        let err =
            simulate_into(&plant, &mut pd(&model), &hold(), &options, &mut Full(0)).unwrap_err();
        assert!(
            matches!(err, SimError::Sink { t, kind: std::io::ErrorKind::StorageFull, .. } if (t - 0.01).abs() < 1e-12),
            "{mode:?}: {err:?}"
        );
    }
}

#[test]
fn continuous_mode_streams_and_agrees_with_the_solver_grid() {
    let model = pendulum();
    let plant = Plant::new(model.clone());
    let options = SimOptions {
        mode: Mode::Continuous {
            rtol: 1e-9,
            atol: 1e-9,
        },
        duration: 2.0,
        rate: 100.0,
        ..SimOptions::default()
    };
    let mut sink = Count::default();
    let r = simulate_into(&plant, &mut pd(&model), &hold(), &options, &mut sink).unwrap();
    assert_eq!(sink.samples, 201);
    assert_eq!(r.samples.len(), 201);
    assert!(
        r.samples
            .iter()
            .enumerate()
            .all(|(k, s)| (s.t - k as f64 * 0.01).abs() < 1e-9)
    );
    assert!(r.summary.converged, "{:?}", r.summary);
}

#[test]
fn a_stiff_continuous_run_stops_at_its_step_budget() {
    // The issue's case: H1 = 1e6 in continuous mode ran for minutes; the budget of 4,000
    // steps per simulated second (and 10,000 more) stops it.
    let text = r#"
        name = "stiff"
        [robot]
        name = "double_pendulum"
        [controller]
        kind = "ava"
        [controller.gains]
        k1 = 4.0
        k2 = 8.0
        k3 = 2.0
        h1 = 1e6
        h2 = 10.0
        h3 = 2.0
        sigma_bar = 0.1
        rho_bar = 1.0
        [trajectory]
        kind = "hold"
        position = [0.5, -0.5]
        [simulation]
        duration = 1.0
        mode = "continuous"
        rtol = 1e-8
        atol = 1e-8
    "#;
    let scenario = Scenario::from_toml(text, ".").unwrap();
    let err = scenario.run(None).unwrap_err();
    assert!(
        matches!(
            err,
            ScenarioError::Run(SimError::StepBudget { steps: 14_000, .. })
        ),
        "{err:?}"
    );
    assert!(err.to_string().contains("too stiff"), "{err}");
}

#[test]
fn theorem1_refuses_a_solution_that_breaks_the_sign_of_sigma() {
    let ava = ScalarAva::new(2.0, 4.0, 1.0, 0.1).unwrap();
    let err = ava.simulate(10.0, 0.1, 60.0, 0.01, 1.0).unwrap_err();
    assert!(
        matches!(err, IntegrationError::Inaccurate { sigma, .. } if sigma < 0.0),
        "{err:?}"
    );
    // At the reference tolerance the run holds the bound on |σ| with a positive margin.
    let run = ava.simulate(10.0, 0.1, 60.0, 0.01, 1e-10).unwrap();
    let s = ava.summarize(&run, 1e-6);
    assert!(s.sigma_peak <= s.sigma_bound && s.sigma_peak > 1.0, "{s:?}");
}

#[test]
fn campaign_sizes_and_indices_are_checked() {
    assert_eq!(
        check_range(u64::MAX, 1),
        Err(CampaignError::IndexOverflow {
            first: u64::MAX,
            cases: 1
        })
    );
    assert_eq!(
        check_range(0, 1_000_000_000),
        Err(CampaignError::Cases {
            cases: 1_000_000_000
        })
    );
    assert_eq!(check_range(0, 0), Err(CampaignError::Cases { cases: 0 }));
    assert!(check_range(u64::MAX - MAX_CASES, MAX_CASES).is_ok());
    let err = Sampler::new(
        Family::Trees {
            dof_min: 1,
            dof_max: 1_000_000,
        },
        None,
    )
    .unwrap_err();
    assert_eq!(
        err,
        FamilyError::Joints {
            dof_min: 1,
            dof_max: 1_000_000
        }
    );
    assert!(
        Sampler::new(
            Family::Constant {
                dof_min: MAX_CASE_DOF,
                dof_max: MAX_CASE_DOF,
                max_condition: 10.0
            },
            None
        )
        .is_ok()
    );
}

#[test]
fn a_case_file_carries_its_budget() {
    let sampler = Sampler::new(
        Family::Constant {
            dof_min: 1,
            dof_max: 2,
            max_condition: 10.0,
        },
        None,
    )
    .unwrap();
    let file = CaseFile::new(&sampler, 4, 2).with_budget(0.01);
    let text = toml::to_string(&file).unwrap();
    assert!(text.contains("budget = 0.01"), "{text}");
    assert_eq!(CaseFile::from_toml(&text).unwrap(), file);
    // A file from before the budget was recorded replays with the default.
    let old: String = text
        .lines()
        .filter(|l| !l.starts_with("budget"))
        .collect::<Vec<_>>()
        .join("\n");
    assert_eq!(CaseFile::from_toml(&old).unwrap().budget, 100.0);
    for bad in [
        "budget = 0.0",
        "budget = -1.0",
        "budget = nan",
        "budget = 1e9",
    ] {
        let edited = text.replace("budget = 0.01", bad);
        assert!(
            matches!(CaseFile::from_toml(&edited), Err(CaseFileError::Budget(_))),
            "{bad}"
        );
    }
    let huge = text.replace("dof_max = 2", "dof_max = 1000000");
    assert!(matches!(
        CaseFile::from_toml(&huge),
        Err(CaseFileError::Family(FamilyError::Joints { .. }))
    ));
    let edited = text.replace("seed = 4", "seed = 5");
    assert_eq!(
        CaseFile::from_toml(&edited),
        Err(CaseFileError::Drawn { seed: 5, index: 2 })
    );
}

fn scenario_with(head: &str) -> String {
    format!(
        "{head}\n[robot]\nname = \"double_pendulum\"\n[controller]\nkind = \"pd\"\nkp = 0.5\n\
         kd = 0.02\n[trajectory]\nkind = \"hold\"\nposition = [0.3, -0.2]\n[simulation]\n\
         duration = 0.05\n"
    )
}

#[test]
fn a_scenario_cannot_write_outside_the_working_directory() {
    for name in ["../../x", "/tmp/x", "", ".", "..", "a/b", "a\\b", "x\ny"] {
        let text = scenario_with(&format!("name = {name:?}"));
        let err = Scenario::from_toml(&text, ".").unwrap_err();
        assert!(
            matches!(&err, ScenarioError::Invalid { key, reason: InvalidValue::Path { .. } } if key == "name"),
            "{name:?}: {err:?}"
        );
    }
    for output in ["/tmp/x", "../x", "out/../../x", "", ".", "C:\\x"] {
        let text = scenario_with(&format!("output = {output:?}"));
        let err = Scenario::from_toml(&text, ".").unwrap_err();
        assert!(
            matches!(&err, ScenarioError::Invalid { key, .. } if key == "output"),
            "{output:?}: {err:?}"
        );
    }
    let ok = Scenario::from_toml(&scenario_with("name = \"run-1\""), ".").unwrap();
    assert_eq!(ok.output_dir(None).unwrap(), Path::new("out/run-1"));
    // The user's own --out is taken as given.
    assert_eq!(
        ok.output_dir(Some(Path::new("/somewhere/else"))).unwrap(),
        Path::new("/somewhere/else")
    );
}

fn run_into(dir: &Path, force: bool) -> Result<Option<Replaced>, ScenarioError> {
    let s = Scenario::from_toml(&scenario_with("name = \"contract\""), ".").unwrap();
    s.run_with(Some(dir), force).map(|(_, r)| r)
}

#[test]
fn output_folders_are_replaced_whole_or_refused() {
    let root = scratch("contract");
    let out = root.join("run");
    assert_eq!(run_into(&out, false).unwrap(), Some(Replaced::Created));
    assert!(out.join(MARKER).is_file() && out.join("trajectory.csv").is_file());
    // A stray file in an earlier run's folder goes with the folder: replaced as a whole.
    std::fs::write(out.join("stale.txt"), "old").unwrap();
    assert_eq!(run_into(&out, false).unwrap(), Some(Replaced::EarlierRun));
    assert!(!out.join("stale.txt").exists());
    // A folder no ava run wrote is refused, and left alone, unless forced.
    let foreign = root.join("mine");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("notes.txt"), "keep").unwrap();
    let err = run_into(&foreign, false).unwrap_err();
    assert!(
        matches!(&err, ScenarioError::Output(o) if o.kind == std::io::ErrorKind::AlreadyExists),
        "{err:?}"
    );
    assert!(err.to_string().contains("--force"), "{err}");
    assert_eq!(
        std::fs::read_to_string(foreign.join("notes.txt")).unwrap(),
        "keep"
    );
    assert_eq!(run_into(&foreign, true).unwrap(), Some(Replaced::Forced));
    assert!(!foreign.join("notes.txt").exists());
    // A file, or a symbolic link, where the folder should be: refused before the run.
    let file = root.join("file");
    std::fs::write(&file, "x").unwrap();
    let err = run_into(&file, true).unwrap_err();
    assert!(
        matches!(&err, ScenarioError::Output(o) if o.kind == std::io::ErrorKind::NotADirectory),
        "{err:?}"
    );
    #[cfg(unix)]
    {
        let link = root.join("link");
        std::os::unix::fs::symlink(&out, &link).unwrap();
        let err = run_into(&link, true).unwrap_err();
        assert!(
            matches!(&err, ScenarioError::Output(o) if o.kind == std::io::ErrorKind::InvalidInput),
            "{err:?}"
        );
    }
    // Nothing is left behind by the staging.
    let left: Vec<_> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("ava-tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_failed_run_leaves_the_previous_results_intact() {
    let root = scratch("failed");
    let out = root.join("run");
    run_into(&out, false).unwrap();
    let before = std::fs::read(out.join("trajectory.csv")).unwrap();
    // The same folder, a scenario that fails in the middle of the run (diverges).
    let bad = scenario_with("name = \"contract\"")
        .replace("kp = 0.5\nkd = 0.02", "kp = 1e300\nkd = 1e300");
    let s = Scenario::from_toml(&bad, ".").unwrap();
    let err = s.run_with(Some(&out), false).unwrap_err();
    assert!(
        matches!(err, ScenarioError::Run(SimError::Diverged { .. })),
        "{err:?}"
    );
    assert_eq!(std::fs::read(out.join("trajectory.csv")).unwrap(), before);
    // A staged folder dropped without commit leaves no trace either.
    let staged = OutputDir::prepare(&out, "test", false).unwrap();
    let staging = staged.path().to_owned();
    staged.write("summary.json", b"{}").unwrap();
    drop(staged);
    assert!(!staging.exists());
    assert_eq!(std::fs::read(out.join("trajectory.csv")).unwrap(), before);
    let _ = std::fs::remove_dir_all(&root);
}

#[cfg(unix)]
#[test]
fn symbolic_links_inside_the_folder_are_never_followed() {
    let root = scratch("symlink");
    let out = root.join("run");
    run_into(&out, false).unwrap();
    let victim = root.join("victim.txt");
    std::fs::write(&victim, "precious").unwrap();
    std::fs::remove_file(out.join("summary.json")).unwrap();
    std::os::unix::fs::symlink(&victim, out.join("summary.json")).unwrap();
    assert_eq!(run_into(&out, false).unwrap(), Some(Replaced::EarlierRun));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    let meta = std::fs::symlink_metadata(out.join("summary.json")).unwrap();
    assert!(meta.is_file(), "summary.json is a new file, not the link");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn hostile_joint_names_keep_the_csv_aligned() {
    let root = scratch("csv");
    // A comma, a quote and a line break (an XML character reference) in joint names.
    let names = ["a,b", "q&quot;uote", "new&#10;line"];
    let urdf = chain_urdf(3, |j| names[j - 1].to_owned());
    std::fs::write(root.join("hostile.urdf"), &urdf).unwrap();
    let text = "name = \"hostile\"\n[robot]\nurdf = \"hostile.urdf\"\n[controller]\nkind = \"pd\"\n\
         kp = 50.0\nkd = 10.0\n[trajectory]\nkind = \"hold\"\nposition = [0.1, 0.2, 0.3]\n\
         [simulation]\nduration = 0.01\n";
    let s = Scenario::from_toml(text, &root).unwrap();
    let out = root.join("out");
    s.run_with(Some(&out), false).unwrap();
    let mut reader = csv::Reader::from_path(out.join("trajectory.csv")).unwrap();
    let header: Vec<String> = reader
        .headers()
        .unwrap()
        .iter()
        .map(str::to_owned)
        .collect();
    let decoded = ["a,b", "q\"uote", "new\nline"];
    assert_eq!(header.len(), 2 + 9 * 3);
    assert_eq!(header[1], format!("q_{}", decoded[0]));
    assert_eq!(header[2], format!("q_{}", decoded[1]));
    assert_eq!(header[3], format!("q_{}", decoded[2]));
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 11);
    assert!(rows.iter().all(|r| r.len() == header.len()));
    assert!(rows.iter().all(|r| r[0].parse::<f64>().is_ok()));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn names_that_crashed_the_xml_reader_are_parse_errors() {
    // Found by the `urdf` fuzz target (tests/data/fuzz/crashes/urdf/): RustyXML, under
    // urdf-rs, panicked formatting these names. They are refused before parsing, by name.
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz/crashes/urdf");
    let mut seen = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let text = std::fs::read_to_string(entry.unwrap().path()).unwrap();
        let err = TreeModel::from_urdf_str(&text).unwrap_err();
        assert!(
            matches!(&err, UrdfError::Parse { message } if message.contains("not a valid XML name")),
            "{text:?}: {err:?}"
        );
        seen += 1;
    }
    assert!(seen >= 2);
}
