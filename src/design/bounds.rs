//! Bounds of the inertia matrix and of the gravity torque over a robot's workspace (the box of
//! its joint limits): the range of every Mᵢᵢ(q), the extreme eigenvalues λ_m = min_q eig M(q)
//! and λ_M = max_q eig M(q) that Theorem 2 assumes (`T2.inertia-bounds`), the largest condition
//! number of M(q), and the largest |gᵢ(q)|, each with the configuration where it is attained.
//!
//! **These are estimates, not certificates** (obligation `D.sampled-bounds`, tier
//! `tested-only`). The search evaluates M(q) (CRBA), g(q) and the eigenvalues (faer) at a
//! seeded Latin-hypercube sample of the box, then refines each extreme by a compass search from
//! its best samples. Every reported value is attained at the configuration reported with it,
//! so a reported minimum is an upper bound of the true minimum and a reported maximum a lower
//! bound of the true maximum; how far the true extreme lies beyond is not bounded.
//! `tests/design.rs` compares the shipped robots' bounds with a dense grid search (1 %).
//!
//! The box: a joint with position limits is searched over them; a revolute joint without limits
//! (URDF `continuous`), or whose limits span a turn or more, over one full turn (M and g depend
//! on a revolute coordinate through its sine and cosine only); a prismatic joint without limits
//! is held at 0 if neither M nor g depends on it (a rail at the base), and is an error
//! otherwise: M and g are polynomial in a prismatic coordinate, so a dependence makes them
//! unbounded and λ_M = ∞ ([`DesignError::Unbounded`]).

use super::eigen::SymmetricEigenvalues;
use super::error::DesignError;
use crate::dynamics::{JointKind, TreeModel};
use crate::model::RobotModel;
use crate::rng::SplitMix;
use nalgebra::DMatrix;
use serde::Serialize;
use std::f64::consts::PI;

/// The interval of one coordinate over which the bounds are searched.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum JointRange {
    /// The joint's position limits (rad or m).
    Limits {
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// One full turn (rad) about the middle of the limits, or [−π, π] without limits: a
    /// revolute joint that is continuous or whose limits span 2π or more.
    FullTurn {
        /// Start of the turn.
        lower: f64,
        /// lower + 2π.
        upper: f64,
    },
    /// A prismatic joint without limits on which neither M nor g depends: held at 0 m.
    Irrelevant,
}

impl JointRange {
    /// The interval searched, `(0, 0)` for [`JointRange::Irrelevant`].
    pub fn interval(&self) -> (f64, f64) {
        match *self {
            JointRange::Limits { lower, upper } | JointRange::FullTurn { lower, upper } => {
                (lower, upper)
            }
            JointRange::Irrelevant => (0.0, 0.0),
        }
    }

    /// upper − lower (0 for [`JointRange::Irrelevant`]).
    pub fn span(&self) -> f64 {
        let (lo, hi) = self.interval();
        hi - lo
    }

    /// The middle of the interval.
    pub fn middle(&self) -> f64 {
        let (lo, hi) = self.interval();
        0.5 * (lo + hi)
    }
}

/// A value and the configuration q (one entry per joint) where it is attained.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Extreme {
    /// The value.
    pub value: f64,
    /// Where: M (or g) at this q has this value.
    pub at: Vec<f64>,
}

/// The smallest and the largest value found, each with where it is attained.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Interval {
    /// The smallest value found (an upper bound of the true minimum).
    pub min: Extreme,
    /// The largest value found (a lower bound of the true maximum).
    pub max: Extreme,
}

/// How the workspace is searched.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SearchOptions {
    /// Latin-hypercube samples of the box (≥ 1).
    pub samples: usize,
    /// The seed of the sample.
    pub seed: u64,
    /// Best samples each extreme is refined from (≥ 1).
    pub starts: usize,
    /// Evaluations one refinement may take (≥ 1).
    pub evaluations_per_start: usize,
}

impl Default for SearchOptions {
    /// 4096 samples, seed 1, 2 starts of at most 2000 evaluations per extreme: on the shipped
    /// robots within 1 % of a dense grid search (`tests/design.rs`).
    fn default() -> Self {
        Self {
            samples: 4096,
            seed: 1,
            starts: 2,
            evaluations_per_start: 2000,
        }
    }
}

impl SearchOptions {
    /// # Errors
    /// [`DesignError::Option`] naming the option that is 0.
    pub fn check(&self) -> Result<(), DesignError> {
        for (option, value) in [
            ("samples", self.samples),
            ("starts", self.starts),
            ("evaluations_per_start", self.evaluations_per_start),
        ] {
            if value == 0 {
                return Err(DesignError::Option {
                    option,
                    value: 0.0,
                    condition: ">= 1",
                });
            }
        }
        Ok(())
    }
}

/// The bounds of M(q) and g(q) over the workspace (see the module documentation): estimates
/// from a sample and its refinement, each attained where it says.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WorkspaceBounds {
    /// The joint names, in the order of the coordinates.
    pub joints: Vec<String>,
    /// The box searched, per joint.
    pub ranges: Vec<JointRange>,
    /// The range of Mᵢᵢ(q), per joint (kg·m² or kg).
    pub diagonal: Vec<Interval>,
    /// λ_m: the smallest eigenvalue of M(q) found.
    pub lambda_min: Extreme,
    /// λ_M: the largest eigenvalue of M(q) found.
    pub lambda_max: Extreme,
    /// The largest condition number λ_max(M(q))/λ_min(M(q)) at one configuration.
    pub condition: Extreme,
    /// The largest |gᵢ(q)|, per joint (N·m or N).
    pub gravity: Vec<Extreme>,
    /// The options of the search.
    pub options: SearchOptions,
    /// Evaluations of M(q) made, samples and refinements.
    pub evaluations: usize,
}

impl WorkspaceBounds {
    /// λ_M/λ_m: the ratio of the workspace's eigenvalue bounds, which Theorem 2's estimates use
    /// (√(λ_M/λ_m) in `proofs/verification.md`); at least [`WorkspaceBounds::condition`].
    pub fn eigenvalue_ratio(&self) -> f64 {
        self.lambda_max.value / self.lambda_min.value
    }
}

/// The box of the workspace: one [`JointRange`] per joint (see the module documentation).
///
/// # Errors
/// [`DesignError::Unbounded`] for a prismatic joint without limits on which M or g depends.
pub fn joint_ranges(model: &TreeModel) -> Result<Vec<JointRange>, DesignError> {
    let ranges: Vec<JointRange> = model
        .joints()
        .iter()
        .map(|j| match (j.kind(), j.limits().position) {
            (JointKind::Revolute, Some((lo, hi))) if hi - lo < 2.0 * PI => JointRange::Limits {
                lower: lo,
                upper: hi,
            },
            (JointKind::Revolute, Some((lo, hi))) => {
                let mid = 0.5 * (lo + hi);
                JointRange::FullTurn {
                    lower: mid - PI,
                    upper: mid + PI,
                }
            }
            (JointKind::Revolute, None) => JointRange::FullTurn {
                lower: -PI,
                upper: PI,
            },
            (JointKind::Prismatic, Some((lo, hi))) => JointRange::Limits {
                lower: lo,
                upper: hi,
            },
            (JointKind::Prismatic, None) => JointRange::Irrelevant,
        })
        .collect();
    // An unlimited prismatic joint: does M or g change when it moves, at a few configurations of
    // the others? M and g are polynomials in it, so any change makes them unbounded.
    let unlimited: Vec<usize> = (0..ranges.len())
        .filter(|&j| ranges[j] == JointRange::Irrelevant)
        .collect();
    if unlimited.is_empty() {
        return Ok(ranges);
    }
    let n = model.dof();
    let mut ws = model.workspace();
    let (mut m0, mut m1) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
    let (mut g0, mut g1) = (vec![0.0; n], vec![0.0; n]);
    let mut rng = SplitMix(0x5eed);
    for _ in 0..3 {
        let q: Vec<f64> = ranges
            .iter()
            .map(|r| {
                let (lo, hi) = r.interval();
                lo + rng.unit() * (hi - lo)
            })
            .collect();
        model.do_mass_matrix(&mut ws, &q, &mut m0);
        model.do_gravity(&mut ws, &q, &mut g0);
        let m_scale = m0.amax().max(f64::MIN_POSITIVE);
        let g_scale = g0.iter().fold(1e-9f64, |a, x| a.max(x.abs()));
        for &j in &unlimited {
            for step in [1.0, -1.0] {
                let mut p = q.clone();
                p[j] += step;
                model.do_mass_matrix(&mut ws, &p, &mut m1);
                model.do_gravity(&mut ws, &p, &mut g1);
                let dm = (&m1 - &m0).amax() / m_scale;
                let dg = g1
                    .iter()
                    .zip(&g0)
                    .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
                let name = model.joints()[j].name().to_owned();
                if dm > 1e-9 {
                    return Err(DesignError::Unbounded {
                        joint: name,
                        quantity: "M",
                    });
                }
                if dg > 1e-9 * g_scale {
                    return Err(DesignError::Unbounded {
                        joint: name,
                        quantity: "g",
                    });
                }
            }
        }
    }
    // Neither depends on them: they stay Irrelevant, held at 0.
    Ok(ranges)
}

/// What one search maximizes (after the sign), evaluated at a configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Objective {
    /// −Mᵢᵢ.
    DiagonalMin(usize),
    /// Mᵢᵢ.
    DiagonalMax(usize),
    /// −λ_min(M).
    EigenMin,
    /// λ_max(M).
    EigenMax,
    /// λ_max/λ_min of M.
    Condition,
    /// |gᵢ|.
    Gravity(usize),
    /// −λ_min(D^{-1/2} M D^{-1/2}) with D the given diagonal: its inverse is the largest rate
    /// of ṡ = −M⁻¹D s.
    ScaledEigenMin,
}

/// M(q), g(q) and the eigenvalues at one configuration, in preallocated buffers.
pub(crate) struct Evaluator<'a> {
    model: &'a TreeModel,
    ws: crate::dynamics::TreeWorkspace,
    mass: DMatrix<f64>,
    scaled: DMatrix<f64>,
    gravity: Vec<f64>,
    eigen: SymmetricEigenvalues,
    /// 1/√dᵢ for [`Objective::ScaledEigenMin`].
    inv_sqrt_scale: Vec<f64>,
    pub(crate) evaluations: usize,
}

impl<'a> Evaluator<'a> {
    pub(crate) fn new(model: &'a TreeModel, scale: Option<&[f64]>) -> Self {
        let n = model.dof();
        Self {
            model,
            ws: model.workspace(),
            mass: DMatrix::zeros(n, n),
            scaled: DMatrix::zeros(n, n),
            gravity: vec![0.0; n],
            eigen: SymmetricEigenvalues::new(n),
            inv_sqrt_scale: scale
                .map(|d| d.iter().map(|x| 1.0 / x.sqrt()).collect())
                .unwrap_or_else(|| vec![1.0; n]),
            evaluations: 0,
        }
    }

    /// The value of every objective in `objectives` at `q`, into `out`.
    fn values(
        &mut self,
        q: &[f64],
        objectives: &[Objective],
        out: &mut [f64],
    ) -> Result<(), DesignError> {
        self.evaluations += 1;
        let needs = |f: fn(&Objective) -> bool| objectives.iter().any(f);
        // A refinement of |gᵢ| alone needs no M.
        if needs(|o| !matches!(o, Objective::Gravity(_))) {
            self.model.do_mass_matrix(&mut self.ws, q, &mut self.mass);
        }
        if needs(|o| matches!(o, Objective::Gravity(_))) {
            self.model.do_gravity(&mut self.ws, q, &mut self.gravity);
        }
        let mut eig = (f64::NAN, f64::NAN);
        if needs(|o| {
            matches!(
                o,
                Objective::EigenMin | Objective::EigenMax | Objective::Condition
            )
        }) {
            eig = self.extremes(q, false)?;
        }
        let mut scaled = f64::NAN;
        if needs(|o| matches!(o, Objective::ScaledEigenMin)) {
            scaled = self.extremes(q, true)?.0;
        }
        for (o, v) in objectives.iter().zip(out.iter_mut()) {
            *v = match *o {
                Objective::DiagonalMin(i) => -self.mass[(i, i)],
                Objective::DiagonalMax(i) => self.mass[(i, i)],
                Objective::EigenMin => -eig.0,
                Objective::EigenMax => eig.1,
                Objective::Condition => eig.1 / eig.0,
                Objective::Gravity(i) => self.gravity[i].abs(),
                Objective::ScaledEigenMin => -scaled,
            };
        }
        Ok(())
    }

    /// The extreme eigenvalues of M(q) (or of the scaled M), checking positive definiteness.
    fn extremes(&mut self, q: &[f64], scaled: bool) -> Result<(f64, f64), DesignError> {
        let m = if scaled {
            let d = &self.inv_sqrt_scale;
            let n = d.len();
            for c in 0..n {
                for r in 0..n {
                    self.scaled[(r, c)] = self.mass[(r, c)] * d[r] * d[c];
                }
            }
            &self.scaled
        } else {
            &self.mass
        };
        let (lo, hi) = self
            .eigen
            .extremes(m)
            .map_err(|_| DesignError::Eigen { at: q.to_vec() })?;
        if lo.is_nan() || lo <= 0.0 {
            return Err(DesignError::NotPositiveDefinite {
                min_eigenvalue: lo,
                at: q.to_vec(),
            });
        }
        Ok((lo, hi))
    }

    fn value(&mut self, q: &[f64], objective: Objective) -> Result<f64, DesignError> {
        let mut v = [0.0];
        self.values(q, &[objective], &mut v)?;
        Ok(v[0])
    }
}

/// A Latin-hypercube sample of the box: `samples` points; in each active coordinate every one
/// of `samples` equal strata holds exactly one point, at a uniform place in it.
pub(crate) fn latin_hypercube(ranges: &[JointRange], samples: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = SplitMix(seed);
    let mut points = vec![vec![0.0; ranges.len()]; samples];
    let mut perm: Vec<usize> = (0..samples).collect();
    for (j, r) in ranges.iter().enumerate() {
        let (lo, hi) = r.interval();
        // Fisher–Yates.
        for k in (1..samples).rev() {
            let pick = (rng.next_u64() % (k as u64 + 1)) as usize;
            perm.swap(k, pick);
        }
        for (k, p) in points.iter_mut().enumerate() {
            let u = (perm[k] as f64 + rng.unit()) / samples as f64;
            p[j] = lo + u * (hi - lo);
        }
    }
    points
}

/// Compass search for a maximum of `objective` inside the box from `start`: steps of a quarter
/// of each span along each coordinate, kept where they improve, halved when none does, until
/// the steps are below 1e-9 of the spans or the budget is spent.
fn refine(
    eval: &mut Evaluator<'_>,
    ranges: &[JointRange],
    objective: Objective,
    start: &[f64],
    start_value: f64,
    budget: usize,
) -> Result<(Vec<f64>, f64), DesignError> {
    let active: Vec<usize> = (0..ranges.len())
        .filter(|&j| ranges[j].span() > 0.0)
        .collect();
    let mut q = start.to_vec();
    let mut best = start_value;
    let mut step = 0.25;
    let mut used = 0;
    while step > 1e-9 && used < budget {
        let mut improved = false;
        for &j in &active {
            let (lo, hi) = ranges[j].interval();
            for dir in [1.0, -1.0] {
                let old = q[j];
                let candidate = (old + dir * step * (hi - lo)).clamp(lo, hi);
                if candidate == old {
                    continue;
                }
                q[j] = candidate;
                let v = eval.value(&q, objective)?;
                used += 1;
                if v > best {
                    best = v;
                    improved = true;
                    break;
                }
                q[j] = old;
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    Ok((q, best))
}

/// Per objective the largest value found and where, then the evaluations made.
pub(crate) type Searched = (Vec<(f64, Vec<f64>)>, usize);

/// The sample's points evaluated by one job: few enough jobs that an evaluator per job costs
/// nothing, enough that two threads share the work evenly.
const POINTS_PER_JOB: usize = 256;

/// The maxima of `objectives` over the box: the best of a Latin-hypercube sample, each refined
/// from its `starts` best samples. Returns (value, where) per objective and the evaluations
/// made. The sample's evaluations and the refinements are independent jobs, run on `threads`
/// threads; the result is the same for any number (`search_is_the_same_on_any_number_of_threads`).
pub(crate) fn search(
    model: &TreeModel,
    scale: Option<&[f64]>,
    ranges: &[JointRange],
    objectives: &[Objective],
    options: &SearchOptions,
    threads: usize,
) -> Result<Searched, DesignError> {
    let points = latin_hypercube(ranges, options.samples, options.seed);
    let k = objectives.len();
    let parts: Vec<&[Vec<f64>]> = points.chunks(POINTS_PER_JOB).collect();
    let sampled = crate::parallel::in_order(parts.len(), threads, |j| {
        let mut eval = Evaluator::new(model, scale);
        let mut values = vec![0.0; parts[j].len() * k];
        for (p, row) in parts[j].iter().zip(values.chunks_mut(k)) {
            eval.values(p, objectives, row)?;
        }
        Ok::<_, DesignError>((values, eval.evaluations))
    });
    let mut values = Vec::with_capacity(points.len() * k);
    let mut evaluations = 0;
    for part in sampled {
        let (v, e) = part?;
        values.extend(v);
        evaluations += e;
    }
    // The starts of each objective, in the order the sequential search chose them: each sort
    // is stable and starts from the previous objective's order, which breaks the ties.
    let mut order: Vec<usize> = (0..points.len()).collect();
    let starts: Vec<Vec<usize>> = (0..k)
        .map(|o| {
            order.sort_by(|&a, &b| values[b * k + o].total_cmp(&values[a * k + o]));
            order.iter().take(options.starts).copied().collect()
        })
        .collect();
    // One job per refinement (objective, start), not per objective: a search of one objective
    // (`largest_damped_rate`) then uses both cores, and an expensive objective's starts are
    // shared out. Each refinement is a function of its start alone, so the result is the same.
    let jobs: Vec<(usize, usize)> = (0..k)
        .flat_map(|o| starts[o].iter().map(move |&s| (o, s)))
        .collect();
    let refined = crate::parallel::in_order(jobs.len(), threads, |i| {
        let (o, s) = jobs[i];
        let mut eval = Evaluator::new(model, scale);
        let (q, v) = refine(
            &mut eval,
            ranges,
            objectives[o],
            &points[s],
            values[s * k + o],
            options.evaluations_per_start,
        )?;
        Ok::<_, DesignError>((v, q, eval.evaluations))
    });
    // Per objective, the best of its starts in their order (the first wins a tie), from the
    // best sampled value: the first error in the order of the jobs is the search's.
    let mut out: Vec<(f64, Vec<f64>)> = starts
        .iter()
        .enumerate()
        .map(|(o, st)| (values[st[0] * k + o], points[st[0]].clone()))
        .collect();
    for (&(o, _), r) in jobs.iter().zip(refined) {
        let (v, q, e) = r?;
        if v > out[o].0 {
            out[o] = (v, q);
        }
        evaluations += e;
    }
    Ok((out, evaluations))
}

/// The bounds of M(q) and g(q) over the box of the joint limits (see the module
/// documentation): sampled, refined, each attained where it says. Estimates, not certificates.
///
/// # Errors
/// [`DesignError::Option`] for a zero option, [`DesignError::Unbounded`] for a prismatic joint
/// without limits that M or g depends on, [`DesignError::NotPositiveDefinite`] if M(q) is not
/// positive definite at a configuration visited, [`DesignError::Eigen`] if faer's
/// eigendecomposition fails.
// obligation: D.sampled-bounds
pub fn workspace_bounds(
    model: &TreeModel,
    options: &SearchOptions,
) -> Result<WorkspaceBounds, DesignError> {
    options.check()?;
    let ranges = joint_ranges(model)?;
    let n = model.dof();
    let mut objectives = Vec::with_capacity(3 * n + 3);
    objectives.extend((0..n).map(Objective::DiagonalMin));
    objectives.extend((0..n).map(Objective::DiagonalMax));
    objectives.extend([
        Objective::EigenMin,
        Objective::EigenMax,
        Objective::Condition,
    ]);
    objectives.extend((0..n).map(Objective::Gravity));
    let (found, evaluations) = search(
        model,
        None,
        &ranges,
        &objectives,
        options,
        crate::parallel::available_threads(),
    )?;
    let extreme = |k: usize, sign: f64| Extreme {
        value: sign * found[k].0,
        at: found[k].1.clone(),
    };
    Ok(WorkspaceBounds {
        joints: model.joint_names().map(str::to_owned).collect(),
        diagonal: (0..n)
            .map(|i| Interval {
                min: extreme(i, -1.0),
                max: extreme(n + i, 1.0),
            })
            .collect(),
        lambda_min: extreme(2 * n, -1.0),
        lambda_max: extreme(2 * n + 1, 1.0),
        condition: extreme(2 * n + 2, 1.0),
        gravity: (0..n).map(|i| extreme(2 * n + 3 + i, 1.0)).collect(),
        ranges,
        options: *options,
        evaluations,
    })
}

/// The largest rate of the damped upstream ṡ = −M(q)⁻¹ D s over the box, max_q λ_max(M⁻¹D) =
/// 1/min_q λ_min(D^{-1/2} M D^{-1/2}), with the configuration where it is attained: how stiff
/// the upstream loop with damping D = H1 is where the arm is lightest, which a sampled loop
/// must resolve (an estimate, searched as [`workspace_bounds`]).
///
/// # Errors
/// As [`workspace_bounds`]; [`DesignError::Option`] if `damping` has the wrong length or an
/// entry that is not finite and > 0.
pub fn largest_damped_rate(
    model: &TreeModel,
    ranges: &[JointRange],
    damping: &[f64],
    options: &SearchOptions,
) -> Result<Extreme, DesignError> {
    options.check()?;
    if damping.len() != model.dof() || ranges.len() != model.dof() {
        return Err(DesignError::Option {
            option: "damping",
            value: damping.len() as f64,
            condition: "one entry per joint",
        });
    }
    if let Some(&d) = damping.iter().find(|d| !(d.is_finite() && **d > 0.0)) {
        return Err(DesignError::Option {
            option: "damping",
            value: d,
            condition: "finite and > 0",
        });
    }
    let (found, _) = search(
        model,
        Some(damping),
        ranges,
        &[Objective::ScaledEigenMin],
        options,
        crate::parallel::available_threads(),
    )?;
    let (v, at) = found.into_iter().next().expect("one objective");
    Ok(Extreme {
        value: 1.0 / (-v),
        at,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::{JointSpec, TreeBuilder};
    use nalgebra::Vector3;

    /// The Latin hypercube puts exactly one point in each stratum of each coordinate.
    #[test]
    fn latin_hypercube_fills_every_stratum() {
        let ranges = [
            JointRange::Limits {
                lower: -1.0,
                upper: 3.0,
            },
            JointRange::FullTurn {
                lower: -PI,
                upper: PI,
            },
            JointRange::Irrelevant,
        ];
        let n = 64;
        let pts = latin_hypercube(&ranges, n, 9);
        for j in 0..2 {
            let (lo, hi) = ranges[j].interval();
            let mut seen = vec![false; n];
            for p in &pts {
                let k = ((p[j] - lo) / (hi - lo) * n as f64) as usize;
                assert!(!seen[k], "stratum {k} of coordinate {j} twice");
                seen[k] = true;
            }
        }
        assert!(pts.iter().all(|p| p[2] == 0.0));
    }

    /// `D.sampled-bounds`: an RP arm (a revolute joint, then a prismatic one along the arm)
    /// has M = diag(I + m q₂², m) in closed form: the bounds are found at the limits of q₂, and
    /// without limits on q₂ the prismatic joint is reported as making M unbounded.
    #[test]
    fn polar_arm_bounds_match_the_closed_form_and_unlimited_slide_is_unbounded() {
        let build = |limits: Option<(f64, f64)>| {
            let mut b = TreeBuilder::new("polar");
            let mut base = JointSpec::new("turn", JointKind::Revolute, None);
            base.axis = Vector3::z();
            base.mass = 0.0;
            base.inertia_com = nalgebra::Matrix3::identity() * 0.5;
            let t = b.add_joint(base).unwrap();
            let mut slide = JointSpec::new("slide", JointKind::Prismatic, Some(t));
            slide.axis = Vector3::x();
            slide.mass = 2.0;
            slide.com = Vector3::zeros();
            slide.inertia_com = nalgebra::Matrix3::zeros();
            slide.limits.position = limits;
            b.add_joint(slide).unwrap();
            b.build().unwrap()
        };
        let model = build(Some((0.5, 1.5)));
        let options = SearchOptions {
            samples: 64,
            ..SearchOptions::default()
        };
        let b = workspace_bounds(&model, &options).unwrap();
        // M11 = 0.5 + 2 q2², in [1, 5]; M22 = 2.
        assert!(
            (b.diagonal[0].min.value - 1.0).abs() < 1e-9,
            "{:?}",
            b.diagonal[0]
        );
        assert!((b.diagonal[0].max.value - 5.0).abs() < 1e-9);
        assert!((b.diagonal[0].max.at[1] - 1.5).abs() < 1e-9);
        assert!((b.lambda_min.value - 1.0).abs() < 1e-9);
        assert!((b.lambda_max.value - 5.0).abs() < 1e-9);
        assert!((b.condition.value - 2.5).abs() < 1e-9);
        assert_eq!(
            b.ranges[0],
            JointRange::FullTurn {
                lower: -PI,
                upper: PI
            }
        );
        let err = workspace_bounds(&build(None), &options).unwrap_err();
        assert_eq!(
            err,
            DesignError::Unbounded {
                joint: "slide".into(),
                quantity: "M"
            }
        );
    }

    /// A prismatic rail at the base without limits changes neither M nor g: it is held at 0.
    #[test]
    fn an_unlimited_rail_at_the_base_is_irrelevant() {
        let mut b = TreeBuilder::new("rail");
        let mut rail = JointSpec::new("rail", JointKind::Prismatic, None);
        rail.axis = Vector3::x();
        let r = b.add_joint(rail).unwrap();
        let mut arm = JointSpec::new("arm", JointKind::Revolute, Some(r));
        arm.axis = Vector3::y();
        arm.com = Vector3::new(0.3, 0.0, 0.0);
        b.add_joint(arm).unwrap();
        let model = b.build().unwrap();
        let ranges = joint_ranges(&model).unwrap();
        assert_eq!(ranges[0], JointRange::Irrelevant);
        let options = SearchOptions {
            samples: 32,
            ..SearchOptions::default()
        };
        let bounds = workspace_bounds(&model, &options).unwrap();
        assert!(bounds.lambda_min.value > 0.0);
        // g of the arm: m g r |cos q| ≤ 9.81 · 0.3.
        assert!((bounds.gravity[1].value - 9.81 * 0.3).abs() < 1e-6);
    }

    #[test]
    fn zero_options_are_refused_by_name() {
        let options = SearchOptions {
            starts: 0,
            ..SearchOptions::default()
        };
        assert!(matches!(
            options.check(),
            Err(DesignError::Option {
                option: "starts",
                ..
            })
        ));
    }

    /// The reference ur5 and the box of its joint limits.
    fn ur5() -> (TreeModel, Vec<JointRange>) {
        let model = TreeModel::from_urdf_file(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/reference/ur5_robot.urdf"
        ))
        .unwrap();
        let ranges = joint_ranges(&model).unwrap();
        (model, ranges)
    }

    /// One job per (objective, start) gives what the sequential search gave: per objective,
    /// the best sampled value refined from each start in turn, kept where a start improves on
    /// it strictly. The oracle is that sequence written out (one evaluator per objective, the
    /// starts in order), on the ur5 with three starts, bit for bit, with the same evaluations.
    #[test]
    fn refinements_as_jobs_are_the_sequential_search() {
        let (model, ranges) = ur5();
        let n = model.dof();
        let options = SearchOptions {
            samples: 500,
            starts: 3,
            evaluations_per_start: 120,
            ..SearchOptions::default()
        };
        let mut objectives: Vec<Objective> = (0..n).map(Objective::DiagonalMax).collect();
        objectives.extend([
            Objective::EigenMin,
            Objective::EigenMax,
            Objective::Condition,
        ]);
        let k = objectives.len();
        // The sequential search.
        let points = latin_hypercube(&ranges, options.samples, options.seed);
        let mut eval = Evaluator::new(&model, None);
        let mut values = vec![0.0; points.len() * k];
        for (p, row) in points.iter().zip(values.chunks_mut(k)) {
            eval.values(p, &objectives, row).unwrap();
        }
        let mut evaluations = eval.evaluations;
        let mut order: Vec<usize> = (0..points.len()).collect();
        let mut expected = Vec::new();
        for (o, &objective) in objectives.iter().enumerate() {
            order.sort_by(|&a, &b| values[b * k + o].total_cmp(&values[a * k + o]));
            let starts = &order[..options.starts];
            let mut eval = Evaluator::new(&model, None);
            let mut best = (values[starts[0] * k + o], points[starts[0]].clone());
            for &s in starts {
                let (q, v) = refine(
                    &mut eval,
                    &ranges,
                    objective,
                    &points[s],
                    values[s * k + o],
                    options.evaluations_per_start,
                )
                .unwrap();
                if v > best.0 {
                    best = (v, q);
                }
            }
            evaluations += eval.evaluations;
            expected.push(best);
        }
        for threads in [1, 2] {
            let (found, count) =
                search(&model, None, &ranges, &objectives, &options, threads).unwrap();
            assert_eq!(count, evaluations, "{threads} threads");
            for ((a, qa), (b, qb)) in found.iter().zip(&expected) {
                assert_eq!(a.to_bits(), b.to_bits(), "{threads} threads");
                assert!(qa.iter().zip(qb).all(|(x, y)| x.to_bits() == y.to_bits()));
            }
        }
    }

    /// The search's jobs are independent: one thread or several give the same extremes, the
    /// same configurations and the same count of evaluations, bit for bit (the ur5, all
    /// objectives of `workspace_bounds` and the scaled one of `largest_damped_rate`).
    #[test]
    fn search_is_the_same_on_any_number_of_threads() {
        let (model, ranges) = ur5();
        let n = model.dof();
        let options = SearchOptions {
            samples: 700,
            evaluations_per_start: 150,
            ..SearchOptions::default()
        };
        let mut objectives: Vec<Objective> = (0..n).map(Objective::DiagonalMin).collect();
        objectives.extend([Objective::EigenMin, Objective::Condition]);
        objectives.extend((0..n).map(Objective::Gravity));
        let damping: Vec<f64> = (1..=n).map(|i| i as f64).collect();
        for (scale, objectives) in [
            (None, &objectives[..]),
            (Some(&damping[..]), &[Objective::ScaledEigenMin][..]),
        ] {
            let one = search(&model, scale, &ranges, objectives, &options, 1).unwrap();
            for threads in [2, 3, 5] {
                let many = search(&model, scale, &ranges, objectives, &options, threads).unwrap();
                assert_eq!(one.1, many.1, "evaluations, {threads} threads");
                for ((a, qa), (b, qb)) in one.0.iter().zip(&many.0) {
                    assert_eq!(a.to_bits(), b.to_bits(), "{threads} threads");
                    assert!(qa.iter().zip(qb).all(|(x, y)| x.to_bits() == y.to_bits()));
                }
            }
        }
    }
}
