//! The gain design (`ava_control::design`, `ava gains`): the workspace bounds against a dense
//! grid search (`D.sampled-bounds`), the convergence targets of the designed gains on the
//! shipped robots and on random trees with joint limits (a step of 1 rad, or half a joint's
//! range where that is less, on every joint at once, at 1 kHz: below 1e-3 within 5 s, never
//! beyond the effort limits), why the former rule H1 = 20·Mᵢᵢ(0) was replaced, and the
//! `[controller]` table of `ava gains` in a scenario.

use ava_control::app::gains::controller_toml;
use ava_control::app::{Scenario, shipped_robot};
use ava_control::design::{
    DesignTargets, GainDesign, JointRange, SearchOptions, WorkspaceBounds, design_gains,
    workspace_bounds,
};
use ava_control::desired::Trajectory;
use ava_control::dynamics::{JointKind, JointSpec, TreeBuilder, TreeModel};
use ava_control::global::{GlobalRole, GlobalSpec};
use ava_control::params::GainSpec;
use ava_control::rng::SplitMix;
use ava_control::sim::{Plant, SimOptions, UnitingWithMonitors, simulate};
use ava_control::{RobotModel, UnitingController};
use nalgebra::{DMatrix, Matrix3, Rotation3, Vector3};

const ROBOTS: [&str; 3] = ["ur5", "panda", "double_pendulum"];

/// The quantities compared with the grid: per joint min and max Mᵢᵢ, then λ_m and λ_M; each
/// with its sense (true: a maximum).
fn quantities(n: usize) -> Vec<(usize, bool)> {
    let mut q: Vec<(usize, bool)> = (0..n).flat_map(|i| [(i, false), (i, true)]).collect();
    q.push((n, false));
    q.push((n, true));
    q
}

/// The value of quantity (i, max) (as in [`quantities`]) at M: Mᵢᵢ for i < n, else λ_min or
/// λ_max by nalgebra's eigenvalues (not faer's).
fn value(m: &DMatrix<f64>, (i, max): (usize, bool)) -> f64 {
    let n = m.nrows();
    if i < n {
        m[(i, i)]
    } else {
        let e = m.clone().symmetric_eigenvalues();
        if max { e.max() } else { e.min() }
    }
}

/// A dense grid search, independent of the design's sampling: a grid of `points` per joint
/// over the box (root joints, on which M does not depend, held at the middle; prismatic joints
/// at their two limits and the middle), then, about the best grid point of each quantity, grids
/// of 3 per joint zoomed six times by halves. Returns the extreme of each quantity.
fn grid_search(model: &TreeModel, ranges: &[JointRange], points: usize) -> Vec<f64> {
    let n = model.dof();
    let axes: Vec<Vec<f64>> = (0..n)
        .map(|j| {
            let (lo, hi) = ranges[j].interval();
            let root = model.joints()[j].parent().is_none();
            let k = if root || hi == lo {
                1
            } else if model.joints()[j].kind() == JointKind::Prismatic {
                3
            } else {
                points
            };
            if k == 1 {
                vec![0.5 * (lo + hi)]
            } else {
                (0..k)
                    .map(|i| lo + (hi - lo) * i as f64 / (k - 1) as f64)
                    .collect()
            }
        })
        .collect();
    let qs = quantities(n);
    let mut ws = model.workspace();
    let mut m = DMatrix::zeros(n, n);
    let better = |v: f64, best: f64, max: bool| if max { v > best } else { v < best };
    let mut best: Vec<(f64, Vec<f64>)> = qs
        .iter()
        .map(|&(_, max)| {
            (
                if max {
                    f64::NEG_INFINITY
                } else {
                    f64::INFINITY
                },
                vec![],
            )
        })
        .collect();
    let total: usize = axes.iter().map(Vec::len).product();
    let mut q = vec![0.0; n];
    for mut index in 0..total {
        for j in 0..n {
            q[j] = axes[j][index % axes[j].len()];
            index /= axes[j].len();
        }
        model.do_mass_matrix(&mut ws, &q, &mut m);
        let e = m.clone().symmetric_eigenvalues();
        for (k, &(i, max)) in qs.iter().enumerate() {
            let v = if i < n {
                m[(i, i)]
            } else if max {
                e.max()
            } else {
                e.min()
            };
            if better(v, best[k].0, max) {
                best[k] = (v, q.clone());
            }
        }
    }
    // Zoom about each quantity's best point.
    let cell: Vec<f64> = axes
        .iter()
        .map(|a| if a.len() > 1 { a[1] - a[0] } else { 0.0 })
        .collect();
    for (k, &(_, max)) in qs.iter().enumerate() {
        let mut half = cell.clone();
        for _ in 0..6 {
            let centre = best[k].1.clone();
            let active: Vec<usize> = (0..n).filter(|&j| half[j] > 0.0).collect();
            for mut index in 0..3usize.pow(active.len() as u32) {
                let mut p = centre.clone();
                for &j in &active {
                    let (lo, hi) = ranges[j].interval();
                    let step = (index % 3) as f64 - 1.0;
                    index /= 3;
                    p[j] = (centre[j] + step * half[j]).clamp(lo, hi);
                }
                model.do_mass_matrix(&mut ws, &p, &mut m);
                let v = value(&m, qs[k]);
                if better(v, best[k].0, max) {
                    best[k] = (v, p);
                }
            }
            half.iter_mut().for_each(|h| *h *= 0.5);
        }
    }
    best.into_iter().map(|(v, _)| v).collect()
}

fn reported(b: &WorkspaceBounds, k: usize) -> (f64, &[f64]) {
    let n = b.diagonal.len();
    let e = if k < 2 * n {
        let d = &b.diagonal[k / 2];
        if k % 2 == 1 { &d.max } else { &d.min }
    } else if k == 2 * n {
        &b.lambda_min
    } else {
        &b.lambda_max
    };
    (e.value, &e.at)
}

/// `D.sampled-bounds`: on every shipped robot, the design's bounds (sampled and refined, faer's
/// eigenvalues) are attained where they are reported, and a dense grid search (nalgebra's
/// eigenvalues) finds no Mᵢᵢ extreme, λ_m or λ_M more than 1 % beyond them (where the design
/// goes beyond the grid, its value is attained, so the grid missed it). The comparison has
/// teeth: the values at one configuration (the middle of the box) miss the grid's by more than
/// 1 % on every robot.
#[test]
fn shipped_robot_bounds_agree_with_a_dense_grid() {
    for (name, points) in [("ur5", 9), ("panda", 6), ("double_pendulum", 721)] {
        let model = shipped_robot(name).unwrap();
        let n = model.dof();
        let b = workspace_bounds(&model, &SearchOptions::default()).unwrap();
        let grid = grid_search(&model, &b.ranges, points);
        let mut ws = model.workspace();
        let mut m = DMatrix::zeros(n, n);
        let middle: Vec<f64> = b.ranges.iter().map(JointRange::middle).collect();
        model.do_mass_matrix(&mut ws, &middle, &mut m);
        let mut one_point_misses = false;
        for (k, &(i, max)) in quantities(n).iter().enumerate() {
            let (v, at) = reported(&b, k);
            let g = grid[k];
            // Attained where reported.
            let mut mk = DMatrix::zeros(n, n);
            model.do_mass_matrix(&mut ws, at, &mut mk);
            let again = value(&mk, (i, max));
            assert!(
                (again - v).abs() <= 1e-9 * v.abs(),
                "{name} quantity {k}: {v} not attained ({again})"
            );
            // The grid finds nothing more than 1 % beyond the design's value (which is attained,
            // so the design may be beyond the grid's: then the grid missed it).
            let beyond = if max { g - v } else { v - g };
            eprintln!("{name} joint {i} max {max}: design {v:.6e} grid {g:.6e}");
            assert!(
                beyond <= 0.01 * g.abs(),
                "{name} quantity {k} (joint {i}, max {max}): design {v}, grid {g}"
            );
            let single = value(&m, (i, max));
            one_point_misses |= (single - g).abs() > 0.01 * g.abs();
        }
        assert!(one_point_misses, "{name}: one configuration would pass");
    }
}

/// A step of dᵢ on every joint from `q0` (up, or down where up leaves the range), at 1 kHz for
/// 5 s with the plant saturated at the design's torque limits. Returns the largest |ξ̃| over
/// the last 0.5 s, the largest commanded torque as a fraction of its limit, and the saturated
/// time.
fn step_run(model: &TreeModel, design: &GainDesign, q0: &[f64]) -> (f64, f64, f64) {
    let n = model.dof();
    let target: Vec<f64> = design
        .joints
        .iter()
        .zip(q0)
        .map(|(j, q)| {
            let (_, hi) = j.range.interval();
            if j.range == JointRange::Irrelevant || q + j.step <= hi {
                q + j.step
            } else {
                q - j.step
            }
        })
        .collect();
    let limits: Vec<Option<f64>> = design.joints.iter().map(|j| j.torque_limit).collect();
    let gains = design.gains.validate(n).unwrap();
    let g1 = design
        .downstream_global
        .build(GlobalRole::Downstream, n)
        .unwrap();
    let g2 = design
        .upstream_global
        .build(GlobalRole::Upstream, n)
        .unwrap();
    let mut c = UnitingWithMonitors::new(
        "ava",
        UnitingController::new(model.clone(), &gains, g1, g2).unwrap(),
    );
    let plant = Plant::new(model.clone())
        .with_torque_limit(
            limits
                .iter()
                .all(Option::is_some)
                .then(|| limits.iter().map(|l| l.unwrap()).collect()),
        )
        .unwrap();
    let trajectory = Trajectory::Step {
        initial: q0.to_vec(),
        target,
        at: 0.0,
    };
    let options = SimOptions {
        duration: 5.0,
        initial_position: Some(q0.to_vec()),
        ..SimOptions::default()
    };
    let r = simulate(&plant, &mut c, &trajectory, &options).unwrap();
    let late = r
        .samples
        .iter()
        .filter(|s| s.t >= 4.5)
        .flat_map(|s| s.q.iter().zip(&s.q_d).map(|(q, d)| (q - d).abs()))
        .fold(0.0f64, f64::max);
    let torque = r
        .summary
        .max_abs_torque
        .iter()
        .zip(&limits)
        .map(|(u, l)| l.map_or(0.0, |l| u / l))
        .fold(0.0f64, f64::max);
    (late, torque, r.summary.saturation_time)
}

/// A configuration inside the box with room for the step: the middle, or a seeded random one.
fn start(design: &GainDesign, rng: Option<&mut SplitMix>) -> Vec<f64> {
    match rng {
        None => design.joints.iter().map(|j| j.range.middle()).collect(),
        Some(rng) => design
            .joints
            .iter()
            .map(|j| {
                let (lo, hi) = j.range.interval();
                let room = (hi - lo - 2.0 * j.step).max(0.0);
                lo + j.step.min(0.5 * (hi - lo)) + rng.unit() * room
            })
            .collect(),
    }
}

/// The convergence target on the shipped robots: with the designed gains (default targets:
/// 3 Hz, the URDF effort limits, 1 kHz), the step on every joint from the middle of the box and
/// from a random configuration is below 1e-3 over the last 0.5 s of 5 s, and the commanded
/// torque never reaches an effort limit (so the plant never saturates).
#[test]
fn designed_gains_meet_the_step_target_on_the_shipped_robots() {
    let mut rng = SplitMix(14);
    for name in ROBOTS {
        let model = shipped_robot(name).unwrap();
        let design = design_gains(&model, &DesignTargets::default()).unwrap();
        for random in [false, true] {
            let q0 = start(&design, random.then_some(&mut rng));
            let (late, torque, saturated) = step_run(&model, &design, &q0);
            eprintln!(
                "{name} ({}): max |xi~| over [4.5, 5] s {late:.3e} rad, peak torque {:.1} % of its limit",
                if random { "random start" } else { "middle" },
                100.0 * torque
            );
            assert!(
                late < 1e-3,
                "{name} from {q0:?}: error {late:e} after 4.5 s"
            );
            assert!(
                torque < 1.0,
                "{name} from {q0:?}: torque at {torque} of a limit"
            );
            assert_eq!(saturated, 0.0, "{name}");
        }
    }
}

/// A random tree whose joints all have position limits (revolute ones sometimes none: a full
/// turn), and effort limits of 3·max|gᵢ| + 5 N·m (or N), an actuator sized for its load.
fn random_tree(rng: &mut SplitMix, n: usize) -> TreeModel {
    let build = |efforts: Option<&[f64]>, rng: &mut SplitMix| {
        let mut b = TreeBuilder::new(format!("random-{n}"));
        for i in 0..n {
            let parent = (i > 0).then(|| {
                if rng.unit() < 0.7 {
                    i - 1
                } else {
                    (rng.unit() * i as f64) as usize
                }
            });
            let revolute = rng.unit() < 0.75;
            let kind = if revolute {
                JointKind::Revolute
            } else {
                JointKind::Prismatic
            };
            let mut s = JointSpec::new(format!("j{i}"), kind, parent);
            s.axis = match (rng.unit() * 4.0) as usize {
                0 => Vector3::x(),
                1 => Vector3::y(),
                2 => Vector3::z(),
                _ => Vector3::new(rng.symmetric(), rng.symmetric(), rng.symmetric() + 2.0),
            };
            let rot = Rotation3::from_euler_angles(
                rng.symmetric() * 3.1,
                rng.symmetric() * 1.5,
                rng.symmetric() * 3.1,
            );
            s.placement = ava_control::dynamics::spatial::Transform::new(
                *rot.matrix(),
                Vector3::new(rng.symmetric(), rng.symmetric(), rng.symmetric()) * 0.3,
            );
            s.mass = 0.3 + 2.7 * rng.unit();
            s.com = Vector3::new(rng.symmetric(), rng.symmetric(), rng.symmetric()) * 0.2;
            let side =
                Vector3::new(rng.unit(), rng.unit(), rng.unit()) * 0.4 + Vector3::repeat(0.05);
            let m = s.mass;
            s.inertia_com = Matrix3::from_diagonal(&Vector3::new(
                m * (side.y * side.y + side.z * side.z) / 12.0,
                m * (side.x * side.x + side.z * side.z) / 12.0,
                m * (side.x * side.x + side.y * side.y) / 12.0,
            ));
            s.limits.position = if revolute {
                (rng.unit() < 0.7).then(|| (-1.0 - 2.0 * rng.unit(), 1.0 + 2.0 * rng.unit()))
            } else {
                let r = 0.2 + 0.3 * rng.unit();
                Some((-r, r))
            };
            s.limits.effort = efforts.map(|e| e[i]);
            b.add_joint(s).unwrap();
        }
        b.build().unwrap()
    };
    let mut probe = rng.clone();
    let unloaded = build(None, &mut probe);
    let g = workspace_bounds(&unloaded, &SearchOptions::default()).unwrap();
    let efforts: Vec<f64> = g.gravity.iter().map(|x| 3.0 * x.value + 5.0).collect();
    build(Some(&efforts), rng)
}

/// The convergence target on random trees with joint limits (seeded: 6 trees of 2 to 5 joints,
/// branches, revolute and prismatic joints): as on the shipped robots, from the middle of the
/// box.
#[test]
fn designed_gains_meet_the_step_target_on_random_trees() {
    let mut rng = SplitMix(2024);
    for k in 0..6 {
        let n = 2 + k % 4;
        let model = random_tree(&mut rng, n);
        let design = design_gains(&model, &DesignTargets::default()).unwrap();
        let q0 = start(&design, None);
        let (late, torque, saturated) = step_run(&model, &design, &q0);
        eprintln!(
            "tree {k} ({n} joints): max |xi~| over [4.5, 5] s {late:.3e} rad, peak torque {:.1} % of its limit",
            100.0 * torque
        );
        assert!(
            late < 1e-3,
            "tree {k} ({n} joints): error {late:e} after 4.5 s; upstream omega {}",
            design.upstream_omega
        );
        assert!(torque < 1.0, "tree {k}: torque at {torque} of a limit");
        assert_eq!(saturated, 0.0, "tree {k}");
    }
}

/// Why H1 = 20·Mᵢᵢ(q = 0) was replaced: on an arm whose base-axis inertia at q = 0 (upright) is
/// far below its inertia reaching out, the former rule leaves a 1 rad step of the base joint,
/// made with the arm reaching out, far from converged after 5 s, while the design converges.
#[test]
fn the_former_rule_is_slow_where_the_arm_reaches_out() {
    let mut b = TreeBuilder::new("reach");
    let mut base = JointSpec::new("base", JointKind::Revolute, None);
    base.axis = Vector3::z();
    base.mass = 1.0;
    base.com = Vector3::zeros();
    base.inertia_com = Matrix3::identity() * 1e-3;
    base.limits.effort = Some(100.0);
    let p = b.add_joint(base).unwrap();
    let mut arm = JointSpec::new("shoulder", JointKind::Revolute, Some(p));
    arm.axis = Vector3::y();
    arm.mass = 2.0;
    arm.com = Vector3::new(0.0, 0.0, 0.5); // upright at q = 0
    arm.inertia_com = Matrix3::from_diagonal(&Vector3::new(1e-3, 1e-3, 1e-4));
    arm.limits.position = Some((-2.0, 2.0));
    arm.limits.effort = Some(100.0);
    b.add_joint(arm).unwrap();
    let model = b.build().unwrap();
    let mut design = design_gains(&model, &DesignTargets::default()).unwrap();
    // Reaching out: the shoulder horizontal, the base stepped by 1 rad, the shoulder held.
    let q0 = [0.0, 1.5];
    let run = |d: &GainDesign| {
        let mut d = d.clone();
        d.joints[1].step = 0.0;
        step_run(&model, &d, &q0).0
    };
    let designed = run(&design);
    assert!(designed < 1e-3, "designed: {designed:e}");
    // The former rule: H1 = 20 M(0), v_g2 = −τ tanh(H1 s/τ), the fixed K1 … ρ̄.
    let mut ws = model.workspace();
    let mut m = DMatrix::zeros(2, 2);
    model.do_mass_matrix(&mut ws, &[0.0, 0.0], &mut m);
    let h1 = vec![20.0 * m[(0, 0)], 20.0 * m[(1, 1)]];
    design.gains = GainSpec {
        k1: 10.0.into(),
        k2: 20.0.into(),
        k3: 5.0.into(),
        h1: h1.clone().into(),
        h2: 10.0.into(),
        h3: 2.0.into(),
        sigma_bar: 0.1.into(),
        rho_bar: 0.5.into(),
    };
    design.downstream_global = GlobalSpec::Tanh {
        bound: 1.0.into(),
        gain: 2.0.into(),
    };
    design.upstream_global = GlobalSpec::Tanh {
        bound: 100.0.into(),
        gain: h1.into(),
    };
    let former = run(&design);
    assert!(former > 1e-2, "former rule: {former:e}");
}

fn scenario_with(table: &str) -> String {
    format!(
        "name = \"t\"\n[robot]\nname = \"double_pendulum\"\n\n{table}\n[trajectory]\nkind = \"hold\"\n\
         position = [0.1, 0.2]\n[simulation]\nduration = 0.05\n"
    )
}

/// `ava gains --out FILE` writes a `[controller]` table that a scenario includes as it is: the
/// scenario loads, runs with exactly the design's gains, and its summary says they came from
/// the scenario file.
#[test]
fn the_gains_table_loads_in_a_scenario() {
    let dir = std::env::temp_dir().join(format!("ava-gains-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("controller.toml");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ava"))
        .args(["gains", "--robot", "double_pendulum", "--out"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let printed = String::from_utf8(out.stdout).unwrap();
    assert!(printed.contains("lambda_m") && printed.contains("upstream rate floor"));
    let table = std::fs::read_to_string(&file).unwrap();
    let design = design_gains(
        &shipped_robot("double_pendulum").unwrap(),
        &DesignTargets::default(),
    )
    .unwrap();
    assert_eq!(table, controller_toml(&design));
    let r = Scenario::from_toml(&scenario_with(&table), ".")
        .unwrap()
        .run(None)
        .unwrap();
    let used = &r.summary.gains[0];
    assert_eq!(used.source, "the scenario file");
    assert_eq!(used.gains, design.gains);
    assert_eq!(used.upstream_global.as_ref(), Some(&design.upstream_global));
    std::fs::remove_dir_all(&dir).unwrap();
    // A robot without a design is refused with exit code 2, naming the joint.
    let bad = dir.with_extension("urdf");
    std::fs::write(
        &bad,
        r#"<robot name="slide"><link name="base"/><link name="a"><inertial><mass value="1"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
        <link name="b"><inertial><origin xyz="0.3 0 0"/><mass value="1"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
        <joint name="turn" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
        <joint name="reach" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="1 0 0"/></joint>
        </robot>"#,
    )
    .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ava"))
        .args(["gains", "--urdf"])
        .arg(&bad)
        .output()
        .unwrap();
    std::fs::remove_file(&bad).unwrap();
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("`reach`") && e.contains("unbounded"), "{e}");
}

/// A scenario without gains runs with the design aimed at its plant and rate, and its summary
/// says so.
#[test]
fn a_scenario_without_gains_runs_with_the_design_and_says_so() {
    let r = Scenario::from_toml(&scenario_with("[controller]\nkind = \"ava\""), ".")
        .unwrap()
        .run(None)
        .unwrap();
    let used = &r.summary.gains[0];
    assert_eq!(used.controller, "controller");
    assert!(used.source.contains("gain design"), "{}", used.source);
    let design = design_gains(
        &shipped_robot("double_pendulum").unwrap(),
        &DesignTargets::default(),
    )
    .unwrap();
    assert_eq!(used.gains, design.gains);
    let json = serde_json::to_string(&r.summary).unwrap();
    assert!(json.contains("\"gains\"") && json.contains("gain design"));
}
