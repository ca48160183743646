//! Proptest strategies for property tests of one's own: random kinematic trees, inertia
//! matrices, gains, global controllers, initial conditions and desired trajectories, each
//! generating only values that satisfy what its documentation promises (`tests/strategies.rs`
//! checks every promise).
//!
//! Needs the cargo feature `strategies`:
//!
//! ```toml
//! [dev-dependencies]
//! ava-control = { version = "0.1", features = ["strategies"] }
//! proptest = "1"
//! ```
//!
//! ```
//! use ava_control::verification::strategies::{gain_spec, kinematic_tree};
//! use proptest::prelude::*;
//! use proptest::test_runner::TestRunner;
//!
//! let mut runner = TestRunner::deterministic();
//! let strategy = kinematic_tree(1..=6).prop_flat_map(|tree| {
//!     let n = tree.dof();
//!     (Just(tree), gain_spec(n))
//! });
//! runner
//!     .run(&strategy, |(tree, spec)| {
//!         prop_assert!(spec.validate(tree.dof()).is_ok());
//!         Ok(())
//!     })
//!     .unwrap();
//! ```

use super::case::{Case, CaseModel};
pub use super::report::InitialCondition;
use crate::desired::Trajectory;
use crate::dynamics::spatial::Transform;
use crate::dynamics::{JointKind, JointSpec, TreeBuilder, TreeModel};
use crate::global::GlobalSpec;
use crate::model::ConstantInertia;
use crate::params::GainSpec;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use proptest::collection::vec;
use proptest::prelude::*;
use std::f64::consts::PI;
use std::ops::RangeInclusive;

/// Values log-uniform in `[lo, hi]` (`0 < lo ≤ hi`), one per joint.
///
/// # Panics
/// If `lo ≤ 0` or `lo > hi`.
pub fn log_uniform(n: usize, lo: f64, hi: f64) -> impl Strategy<Value = Vec<f64>> {
    vec(log_uniform_scalar(lo, hi), n)
}

fn log_uniform_scalar(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    assert!(lo > 0.0 && lo <= hi, "log_uniform needs 0 < lo <= hi");
    // exp(ln x) may round a hair outside [lo, hi]; the clamp keeps the promise exact.
    (lo.ln()..=hi.ln()).prop_map(move |x| x.exp().clamp(lo, hi))
}

/// A rotation matrix from roll, pitch and yaw drawn over their whole ranges.
fn rotation() -> impl Strategy<Value = Matrix3<f64>> {
    (-PI..PI, -PI / 2.0..PI / 2.0, -PI..PI)
        .prop_map(|(r, p, y)| Transform::from_xyz_rpy([0.0; 3], [r, p, y]).rotation)
}

/// A unit axis: 40 % a coordinate axis (±x, ±y, ±z, which the tree algorithms specialize),
/// otherwise a direction drawn in the cube [−1, 1]³ and normalized.
fn unit_axis() -> impl Strategy<Value = Vector3<f64>> {
    prop_oneof![
        2 => (0usize..3, any::<bool>()).prop_map(|(k, negative)| {
            let mut a = Vector3::zeros();
            a[k] = if negative { -1.0 } else { 1.0 };
            a
        }),
        3 => (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0).prop_map(|(x, y, z)| {
            let a = Vector3::new(x, y, z);
            // A direction too short to normalize accurately becomes z (rare).
            if a.norm() < 1e-3 { Vector3::z() } else { a.normalize() }
        }),
    ]
}

/// The random choices for one joint; the parent is chosen from two uniforms once the joint's
/// index is known.
#[derive(Clone, Debug)]
struct JointDraw {
    parent_kind: f64,
    parent_pick: f64,
    revolute: bool,
    axis: Vector3<f64>,
    placement_rotation: Matrix3<f64>,
    placement_offset: Vector3<f64>,
    mass: f64,
    com: Vector3<f64>,
    box_size: Vector3<f64>,
    principal_axes: Matrix3<f64>,
}

fn vector3(lo: f64, hi: f64) -> impl Strategy<Value = Vector3<f64>> {
    (lo..hi, lo..hi, lo..hi).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

fn joint_draw() -> impl Strategy<Value = JointDraw> {
    (
        (0.0f64..1.0, 0.0f64..1.0),
        prop::bool::weighted(0.7),
        unit_axis(),
        (rotation(), vector3(-0.4, 0.4)),
        0.3f64..3.0,
        vector3(-0.2, 0.2),
        vector3(0.05, 0.5),
        rotation(),
    )
        .prop_map(
            |(
                (parent_kind, parent_pick),
                revolute,
                axis,
                (placement_rotation, placement_offset),
                mass,
                com,
                box_size,
                principal_axes,
            )| JointDraw {
                parent_kind,
                parent_pick,
                revolute,
                axis,
                placement_rotation,
                placement_offset,
                mass,
                com,
                box_size,
                principal_axes,
            },
        )
}

/// Random fixed-base kinematic trees with a number of joints in `dof`, built by the public
/// [`TreeBuilder`] and [`JointSpec`]:
///
/// - parents: joint 0 on the base; each later joint on the base (15 %), on the previous joint
///   (51 %) or on a uniformly chosen earlier joint (34 %), so branches and several roots occur;
/// - joints: revolute (70 %) or prismatic (30 %), unit axes (40 % ±x, ±y or ±z, otherwise a
///   random direction);
/// - placements: a random rotation (roll, pitch, yaw over their whole ranges) and an offset in
///   [−0.4, 0.4]³ m;
/// - bodies: mass in [0.3, 3] kg, centre of mass in [−0.2, 0.2]³ m, and the rotational inertia
///   of a solid box with sides in [0.05, 0.5] m about random principal axes: principal moments
///   m(b² + c²)/12, ... are positive and satisfy the triangle inequality, so the inertia is
///   physically consistent and M(q) is positive definite at every q;
/// - gravity (0, 0, −9.81) m/s².
///
/// # Panics
/// If `dof` contains 0 or is empty.
pub fn kinematic_tree(dof: RangeInclusive<usize>) -> impl Strategy<Value = TreeModel> {
    assert!(
        *dof.start() >= 1 && dof.start() <= dof.end(),
        "kinematic_tree needs at least one joint"
    );
    vec(joint_draw(), dof).prop_map(|draws| {
        let n = draws.len();
        let mut builder = TreeBuilder::new(format!("random-tree-{n}"));
        for (i, d) in draws.into_iter().enumerate() {
            let parent = if i == 0 || d.parent_kind < 0.15 {
                None
            } else if d.parent_kind < 0.6 {
                Some(i - 1)
            } else {
                Some(((d.parent_pick * i as f64) as usize).min(i - 1))
            };
            let kind = if d.revolute {
                JointKind::Revolute
            } else {
                JointKind::Prismatic
            };
            let mut spec = JointSpec::new(format!("j{i}"), kind, parent);
            spec.axis = d.axis;
            spec.placement = Transform::new(d.placement_rotation, d.placement_offset);
            spec.mass = d.mass;
            spec.com = d.com;
            let (m, s) = (d.mass, d.box_size);
            let principal = Matrix3::from_diagonal(&Vector3::new(
                m * (s.y * s.y + s.z * s.z) / 12.0,
                m * (s.x * s.x + s.z * s.z) / 12.0,
                m * (s.x * s.x + s.y * s.y) / 12.0,
            ));
            let r = d.principal_axes;
            let inertia = r * principal * r.transpose();
            // Symmetric to the last bit, as the builder checks symmetry.
            spec.inertia_com = (inertia + inertia.transpose()) * 0.5;
            builder
                .add_joint(spec)
                .expect("a random joint satisfies every check of TreeBuilder::add_joint");
        }
        builder
            .build()
            .expect("every random body has positive mass and inertia")
    })
}

/// Random symmetric positive definite n×n matrices with condition number at most
/// `max_condition` (≥ 1, up to 1e4 and beyond): Q diag(λ) Qᵀ, Q orthogonal from the QR
/// factorization of a random matrix. The condition number κ is drawn log-uniform in
/// [1, `max_condition`]; for n ≥ 2 the smallest eigenvalue is a scale c in [0.1, 10], the
/// largest c·κ and the others c·κ^u with u uniform in [0, 1]. So the condition numbers spread
/// over the whole range, the bound included, and are exact up to the rounding of the product
/// (relative 1e-12 at κ = 1e4). For n = 1 the matrix is (c).
///
/// # Panics
/// If `max_condition` is not finite or below 1.
pub fn spd_matrix(n: usize, max_condition: f64) -> impl Strategy<Value = DMatrix<f64>> {
    assert!(
        max_condition.is_finite() && max_condition >= 1.0,
        "spd_matrix needs a finite max_condition >= 1"
    );
    (
        vec(-1.0f64..1.0, n * n),
        vec(0.0f64..=1.0, n),
        0.1f64..=10.0,
        0.0f64..=1.0,
    )
        .prop_map(move |(entries, mut spread, scale, exponent)| {
            let a = DMatrix::from_column_slice(n, n, &entries) + DMatrix::identity(n, n) * 1e-3;
            let q = a.qr().q();
            if n >= 2 {
                spread[0] = 0.0;
                spread[n - 1] = 1.0;
            } else if n == 1 {
                spread[0] = 0.0;
            }
            let condition = max_condition.powf(exponent).min(max_condition);
            let lambdas: Vec<f64> = spread.iter().map(|u| scale * condition.powf(*u)).collect();
            let d = DMatrix::from_diagonal(&DVector::from_vec(lambdas));
            let m = &q * d * q.transpose();
            (&m + m.transpose()) * 0.5
        })
}

/// Random [`ConstantInertia`] plants: M from [`spd_matrix`]`(n, max_condition)` and a constant
/// gravity torque with entries in [−10, 10] N·m.
///
/// # Panics
/// As [`spd_matrix`].
pub fn constant_inertia(n: usize, max_condition: f64) -> impl Strategy<Value = ConstantInertia> {
    (spd_matrix(n, max_condition), vec(-10.0f64..10.0, n)).prop_map(|(m, g)| {
        ConstantInertia::new(m, g).expect("symmetric positive definite by construction")
    })
}

/// Random initial conditions for `n` joints:
///
/// - errors ξ̃(0) with log-uniform magnitudes in [1e-6, 10] (from near the equilibrium to
///   beyond ±3π) and random signs;
/// - velocities uniform in [−5, 5];
/// - σ(0) exactly 0 with probability 1/4 (the window never opens: a valid, non-adaptive
///   configuration), otherwise log-uniform in [1e-3, 2];
/// - ρ(0) exactly 0 with probability 1/4, otherwise log-uniform in [1e-3, 5].
pub fn initial_condition(n: usize) -> impl Strategy<Value = InitialCondition> {
    let signed = (log_uniform_scalar(1e-6, 10.0), any::<bool>())
        .prop_map(|(m, negative)| if negative { -m } else { m });
    let sigma = prop_oneof![1 => Just(0.0), 3 => log_uniform_scalar(1e-3, 2.0)];
    let rho = prop_oneof![1 => Just(0.0), 3 => log_uniform_scalar(1e-3, 5.0)];
    (
        vec(signed, n),
        vec(-5.0f64..=5.0, n),
        vec(sigma, n),
        vec(rho, n),
    )
        .prop_map(|(error, velocity, sigma, rho)| InitialCondition {
            error,
            velocity,
            sigma,
            rho,
        })
}

/// Random global-controller specs for `n` joints: a smooth saturation
/// ([`GlobalSpec::Tanh`], bound b and slope k each log-uniform in [0.1, 100], three decades,
/// per joint) or a linear low gain ([`GlobalSpec::Linear`], k log-uniform in [0.1, 10]), each
/// with probability 2/5, or none ([`GlobalSpec::None`], v ≡ 0, sector floor β = 0) with
/// probability 1/5. All satisfy the sector condition x·v(x) ≤ 0. With none, a closed window
/// (σ(0) = 0, or a rate that underflows far away) leaves no finite derived horizon: such cases
/// are inconclusive, never failed.
pub fn global_spec(n: usize) -> impl Strategy<Value = GlobalSpec> {
    prop_oneof![
        2 => (log_uniform(n, 0.1, 100.0), log_uniform(n, 0.1, 100.0)).prop_map(|(b, k)| {
            GlobalSpec::Tanh {
                bound: b.into(),
                gain: k.into(),
            }
        }),
        2 => log_uniform(n, 0.1, 10.0).prop_map(|k| GlobalSpec::Linear { gain: k.into() }),
        1 => Just(GlobalSpec::None),
    ]
}

/// Random gains for `n` joints satisfying Theorem 2's inequalities (so that
/// [`GainSpec::validate`] accepts them), one value per joint, each log-uniform unless said:
///
/// - K1 and H1 in [0.5, 50];
/// - K3 and H3 in [0.5, 20], K2 = r·K3 and H2 = r'·H3 with ratios r, r' uniform in [1.05, 20],
///   so K2 > K3 > 0 and H2 > H3 > 0;
/// - σ̄ in [0.01, 1] rad, ρ̄ in [0.05, 5] rad/s.
pub fn gain_spec(n: usize) -> impl Strategy<Value = GainSpec> {
    (
        log_uniform(n, 0.5, 50.0),
        log_uniform(n, 0.5, 20.0),
        vec(1.05f64..20.0, n),
        log_uniform(n, 0.5, 50.0),
        log_uniform(n, 0.5, 20.0),
        vec(1.05f64..20.0, n),
        log_uniform(n, 0.01, 1.0),
        log_uniform(n, 0.05, 5.0),
    )
        .prop_map(|(k1, k3, k_ratio, h1, h3, h_ratio, sigma_bar, rho_bar)| {
            let k2: Vec<f64> = k3.iter().zip(&k_ratio).map(|(a, r)| a * r).collect();
            let h2: Vec<f64> = h3.iter().zip(&h_ratio).map(|(a, r)| a * r).collect();
            GainSpec {
                k1: k1.into(),
                k2: k2.into(),
                k3: k3.into(),
                h1: h1.into(),
                h2: h2.into(),
                h3: h3.into(),
                sigma_bar: sigma_bar.into(),
                rho_bar: rho_bar.into(),
            }
        })
}

/// Random sinusoids for `n` joints, as [`Trajectory::Sinusoid`]:
/// ξ_d,i = c_i + a_i sin(2π f_i t + φ_i) with centre c in [−2, 2] rad, amplitude a in [0, 1]
/// rad, angular frequency 2πf in [0, 5] rad/s and phase φ in [0, 2π). Smooth, with
/// |ξ̇_d| ≤ 5 rad/s and |ξ̈_d| ≤ 25 rad/s².
pub fn sinusoid(n: usize) -> impl Strategy<Value = Trajectory> {
    (
        vec(-2.0f64..2.0, n),
        vec(0.0f64..1.0, n),
        vec(0.0f64..5.0, n),
        vec(0.0f64..2.0 * PI, n),
    )
        .prop_map(|(center, amplitude, omega, phase)| Trajectory::Sinusoid {
            center,
            amplitude,
            frequency: omega.iter().map(|w| w / (2.0 * PI)).collect(),
            phase: Some(phase),
        })
}

/// Random desired trajectories for `n` joints, as a [`Trajectory`] (its
/// [`sample`](Trajectory::sample)`(t, q, v, a)` writes ξ_d, ξ̇_d, ξ̈_d): with probability 1/4 a
/// constant ([`Trajectory::Hold`], position in [−2, 2] rad), otherwise a [`sinusoid`].
pub fn desired_trajectory(n: usize) -> impl Strategy<Value = Trajectory> {
    prop_oneof![
        1 => vec(-2.0f64..2.0, n).prop_map(|position| Trajectory::Hold { position }),
        3 => sinusoid(n),
    ]
}

/// Random closed-loop cases on constant inertias, scaled so that their time constants stay
/// within about three decades (a campaign must finish): n joints; M = Q diag(λ) Qᵀ with the
/// smallest eigenvalue λ_m log-uniform in [0.1, 1] and condition number log-uniform in
/// [1, `max_condition`] (as [`spd_matrix`]); the gains of [`gain_spec`] and global controllers
/// of [`global_spec`], with the torque-side ones (H1 and v_g2's bound and slope) multiplied
/// by λ_M, as a designer tunes the damping to the arm's inertia; the initial condition of
/// [`initial_condition`] and ξ_d of [`desired_trajectory`].
///
/// # Panics
/// As [`spd_matrix`].
pub fn constant_inertia_case(n: usize, max_condition: f64) -> impl Strategy<Value = Case> {
    (
        spd_matrix(n, max_condition),
        log_uniform_scalar(0.1, 1.0),
        vec(-10.0f64..=10.0, n),
        case_parts(n),
    )
        .prop_map(|(m, lambda_min, g, parts)| {
            let low = m.clone().symmetric_eigenvalues().min();
            let m = m * (lambda_min / low);
            let scale = m.clone().symmetric_eigenvalues().max();
            let model = ConstantInertia::new(m, g).expect("symmetric positive definite");
            parts.scaled(scale).into_case(CaseModel::Constant(model))
        })
}

/// Random closed-loop cases on random kinematic trees ([`kinematic_tree`]`(dof)`), drawn as
/// [`constant_inertia_case`] with λ_M the largest eigenvalue of M(0).
///
/// # Panics
/// As [`kinematic_tree`].
pub fn tree_case(dof: RangeInclusive<usize>) -> impl Strategy<Value = Case> {
    kinematic_tree(dof).prop_flat_map(|tree| {
        let n = tree.dof();
        (Just(tree), case_parts(n)).prop_map(|(tree, parts)| {
            let scale = largest_inertia(&tree);
            parts.scaled(scale).into_case(CaseModel::Tree(tree))
        })
    })
}

/// Random closed-loop cases on a given model (a URDF robot, say), drawn as
/// [`constant_inertia_case`] with λ_M the largest eigenvalue of M(0).
pub fn case_on(model: CaseModel) -> impl Strategy<Value = Case> {
    let n = model.dof();
    let scale = match &model {
        CaseModel::Constant(m) => m.mass().clone().symmetric_eigenvalues().max(),
        CaseModel::Tree(t) => largest_inertia(t),
    };
    case_parts(n).prop_map(move |parts| parts.scaled(scale).into_case(model.clone()))
}

fn largest_inertia(tree: &TreeModel) -> f64 {
    let n = tree.dof();
    let mut m = DMatrix::zeros(n, n);
    let mut ws = tree.new_workspace();
    crate::dynamics::algorithms::crba(tree, &mut ws, &vec![0.0; n], &mut m);
    m.symmetric_eigenvalues().max()
}

/// Everything of a case but the model.
#[derive(Clone, Debug)]
struct CaseParts {
    gains: GainSpec,
    g1: GlobalSpec,
    g2: GlobalSpec,
    initial: InitialCondition,
    trajectory: Trajectory,
}

impl CaseParts {
    /// Multiplies the torque-side gains (H1, v_g2's bound and slope) by `scale`.
    fn scaled(mut self, scale: f64) -> Self {
        let times = |p: &crate::params::PerJoint| p.map(|x| x * scale);
        self.gains.h1 = times(&self.gains.h1);
        self.g2 = match &self.g2 {
            GlobalSpec::Tanh { bound, gain } => GlobalSpec::Tanh {
                bound: times(bound),
                gain: times(gain),
            },
            GlobalSpec::Linear { gain } => GlobalSpec::Linear { gain: times(gain) },
            GlobalSpec::None => GlobalSpec::None,
        };
        self
    }

    fn into_case(self, model: CaseModel) -> Case {
        Case {
            model,
            gains: self.gains,
            downstream_global: self.g1,
            upstream_global: self.g2,
            initial: self.initial,
            trajectory: self.trajectory,
        }
    }
}

fn case_parts(n: usize) -> impl Strategy<Value = CaseParts> {
    (
        gain_spec(n),
        global_spec(n),
        global_spec(n),
        initial_condition(n),
        desired_trajectory(n),
    )
        .prop_map(|(gains, g1, g2, initial, trajectory)| CaseParts {
            gains,
            g1,
            g2,
            initial,
            trajectory,
        })
}
