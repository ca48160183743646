//! What a run records: the samples ([`Sample`]), the summary over every sample ([`Summary`],
//! the keys of `summary.json`), and the Lyapunov monitors along the run ([`LyapunovSummary`]).

use super::controllers::{Controller, LyapunovSample};
use super::options::SimOptions;
use crate::global::GlobalSpec;
use crate::lyapunov::SampledDecrease;
use crate::params::GainSpec;
use serde::Serialize;

/// Where the recorded samples go while the run goes (the application streams them into
/// `trajectory.csv`), so that a run never keeps every sample in memory.
pub trait SampleSink {
    /// Takes one recorded sample (every `record_every`-th, and the last).
    ///
    /// # Errors
    /// An I/O error, which stops the run with [`SimError::Sink`](super::SimError::Sink).
    fn record(&mut self, sample: &Sample) -> std::io::Result<()>;
}

/// A sink that drops every sample.
#[derive(Clone, Copy, Debug, Default)]
pub struct Discard;

impl SampleSink for Discard {
    fn record(&mut self, _: &Sample) -> std::io::Result<()> {
        Ok(())
    }
}

/// The most values (samples × values per sample) a run keeps in memory in
/// [`SimResult::samples`], for the figures and the claims: 16 MB of numbers.
pub const MAX_KEPT_VALUES: usize = 2_000_000;

/// The most samples a run of `dof` joints keeps in [`SimResult::samples`]: [`MAX_KEPT_VALUES`]
/// over the values of one sample, at least 64.
pub fn kept_samples(dof: usize) -> usize {
    (MAX_KEPT_VALUES / dof.saturating_mul(10).saturating_add(2)).max(64)
}

/// One recorded sample (per-joint vectors; NaN where the controller has no such quantity).
///
/// `clone_from` reuses the target's vectors (a sink that keeps copies allocates nothing once
/// its copies have the right lengths).
#[derive(Debug, PartialEq)]
pub struct Sample {
    /// The time of the sample (s).
    pub t: f64,
    /// q.
    pub q: Vec<f64>,
    /// v.
    pub v: Vec<f64>,
    /// q_d.
    pub q_d: Vec<f64>,
    /// σ.
    pub sigma: Vec<f64>,
    /// ρ.
    pub rho: Vec<f64>,
    /// E_σ.
    pub e_sigma: Vec<f64>,
    /// E_ρ.
    pub e_rho: Vec<f64>,
    /// Commanded torque.
    pub commanded: Vec<f64>,
    /// Applied (saturated) torque.
    pub applied: Vec<f64>,
    /// U = ½ sᵀ M s (NaN without a Lyapunov function).
    pub storage: f64,
}

#[cfg(test)]
impl Sample {
    /// A test sample at time `t`: each per-joint quantity `values(offset)`, the offsets 0.1,
    /// 0.2, …, 0.9 in the order of the fields (q, v, q_d, σ, ρ, E_σ, E_ρ, commanded, applied),
    /// so that every quantity differs.
    pub(crate) fn with_offsets(t: f64, storage: f64, values: impl Fn(f64) -> Vec<f64>) -> Self {
        Self {
            t,
            q: values(0.1),
            v: values(0.2),
            q_d: values(0.3),
            sigma: values(0.4),
            rho: values(0.5),
            e_sigma: values(0.6),
            e_rho: values(0.7),
            commanded: values(0.8),
            applied: values(0.9),
            storage,
        }
    }
}

impl Clone for Sample {
    fn clone(&self) -> Self {
        let mut copy = Self {
            t: 0.0,
            q: Vec::new(),
            v: Vec::new(),
            q_d: Vec::new(),
            sigma: Vec::new(),
            rho: Vec::new(),
            e_sigma: Vec::new(),
            e_rho: Vec::new(),
            commanded: Vec::new(),
            applied: Vec::new(),
            storage: 0.0,
        };
        copy.clone_from(self);
        copy
    }

    fn clone_from(&mut self, x: &Self) {
        self.t = x.t;
        self.q.clone_from(&x.q);
        self.v.clone_from(&x.v);
        self.q_d.clone_from(&x.q_d);
        self.sigma.clone_from(&x.sigma);
        self.rho.clone_from(&x.rho);
        self.e_sigma.clone_from(&x.e_sigma);
        self.e_rho.clone_from(&x.e_rho);
        self.commanded.clone_from(&x.commanded);
        self.applied.clone_from(&x.applied);
        self.storage = x.storage;
    }
}

/// The Lyapunov monitors along the run.
///
/// Two checks per sample on a controller with a Lyapunov function: the pointwise inequality
/// (17) of Lemma 4 on the controller's output (which holds whenever the global controller
/// satisfies the sector condition), and its sampled counterpart on the *actual* trajectory of
/// the plant, U(t_k) − U(t_{k−1}) ≤ ∫ −sᵀ E_ρ H1 s dt (trapezoid), within `lyapunov_rel_tol`
/// times the size of the terms: this one fails where the plant differs from the controller's
/// model (payload, friction) or the torque is saturated. The downstream bounds of Lemma 1 are
/// checked too. A violation counts one per failing check.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct LyapunovSummary {
    /// Samples checked.
    pub checked: usize,
    /// Failed checks, all kinds.
    pub violations: usize,
    /// The smallest margin seen (negative: a violation), `null` if nothing was checked.
    pub worst_margin: Option<f64>,
    /// Failures of the pointwise (17).
    pub pointwise_violations: usize,
    /// Failures of the sampled decrease of U along the plant's trajectory.
    pub decrease_violations: usize,
    /// Failures of the downstream bounds.
    pub downstream_violations: usize,
}

/// Which gains a uniting (or local) controller of the run used, and where they came from: set
/// by whoever built the controller (the scenario runner), empty otherwise.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GainsUsed {
    /// The controller's key (`controller`, `switch.controller`).
    pub controller: String,
    /// Where each part came from, in words (the scenario file, or the gain design and its
    /// targets).
    pub source: String,
    /// K1 … ρ̄.
    pub gains: GainSpec,
    /// v_g1 (`None` for a controller without one).
    pub downstream_global: Option<GlobalSpec>,
    /// v_g2 (`None` for a controller without one).
    pub upstream_global: Option<GlobalSpec>,
}

/// The summary of a run (the keys of `summary.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// The controller's name.
    pub controller: String,
    /// Simulated time (s).
    pub duration: f64,
    /// Samples simulated.
    pub samples: usize,
    /// max_i |ξ̃_i| at the end (rad).
    pub final_error_max: f64,
    /// |ξ̃_i| at the end, per joint.
    pub final_error: Vec<f64>,
    /// The tolerance of `converged` (rad).
    pub convergence_tolerance: f64,
    /// `final_error_max < convergence_tolerance`.
    pub converged: bool,
    /// max |commanded torque| per joint (N·m).
    pub max_abs_torque: Vec<f64>,
    /// max |applied torque| per joint (N·m).
    pub max_abs_applied_torque: Vec<f64>,
    /// Torque limits per joint, `null` if unsaturated.
    pub torque_limit: Option<Vec<f64>>,
    /// Time during which at least one joint was saturated (s).
    pub saturation_time: f64,
    /// Time each joint was saturated (s).
    pub saturation_time_per_joint: Vec<f64>,
    /// max σ_i over the run (NaN → null without σ).
    pub sigma_max: Vec<Option<f64>>,
    /// max ρ_i.
    pub rho_max: Vec<Option<f64>>,
    /// σ_i at the end.
    pub sigma_final: Vec<Option<f64>>,
    /// ρ_i at the end.
    pub rho_final: Vec<Option<f64>>,
    /// min E_ρ,i over the run.
    pub e_rho_min: Vec<Option<f64>>,
    /// The Lyapunov monitors.
    pub lyapunov: LyapunovSummary,
    /// The gains used and where they came from (not written when empty).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub gains: Vec<GainsUsed>,
}

/// A finished run: the kept samples and the summary.
#[derive(Clone, Debug)]
pub struct SimResult {
    /// Every `record_every`-th sample and the last, thinned evenly to at most
    /// [`kept_samples`] (every second one dropped, as often as needed, when the buffer fills):
    /// for figures and claims. The sink saw every recorded sample.
    pub samples: Vec<Sample>,
    /// The summary over every sample.
    pub summary: Summary,
}

/// Accumulates the record and the summary sample by sample.
pub(super) struct Recorder {
    n: usize,
    options: SimOptions,
    period: f64,
    samples: Vec<Sample>,
    /// The most samples kept.
    capacity: usize,
    /// Keep every `stride`-th recorded sample (doubles when the buffer fills).
    stride: usize,
    /// Recorded samples so far (every `record_every`-th).
    recorded: usize,
    /// Whether the sink has seen the last sample pushed.
    last_recorded: bool,
    count: usize,
    max_cmd: Vec<f64>,
    max_applied: Vec<f64>,
    sat_time: f64,
    sat_joint: Vec<f64>,
    sigma_max: Vec<f64>,
    rho_max: Vec<f64>,
    e_rho_min: Vec<f64>,
    last: Option<Sample>,
    lyap: LyapunovSummary,
    worst: f64,
    decrease: SampledDecrease,
    /// Whether any joint was saturated at the previous sample, whose torque acted over the
    /// period since, and which joints.
    held_any: bool,
    held_clipped: Vec<bool>,
}

fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() {
        b
    } else if b.is_nan() {
        a
    } else {
        a.max(b)
    }
}

fn nan_min(a: f64, b: f64) -> f64 {
    if a.is_nan() {
        b
    } else if b.is_nan() {
        a
    } else {
        a.min(b)
    }
}

impl Recorder {
    pub(super) fn new(n: usize, options: &SimOptions) -> Self {
        let nan = || vec![f64::NAN; n];
        Self {
            n,
            options: options.clone(),
            period: 1.0 / options.rate,
            samples: Vec::new(),
            capacity: kept_samples(n),
            stride: 1,
            recorded: 0,
            last_recorded: false,
            count: 0,
            max_cmd: vec![0.0; n],
            max_applied: vec![0.0; n],
            sat_time: 0.0,
            sat_joint: vec![0.0; n],
            sigma_max: nan(),
            rho_max: nan(),
            e_rho_min: nan(),
            last: None,
            lyap: LyapunovSummary::default(),
            worst: f64::INFINITY,
            decrease: match options.mode {
                super::options::Mode::Sampled { .. } => {
                    SampledDecrease::new(n, options.lyapunov_rel_tol)
                }
                super::options::Mode::Continuous { .. } => {
                    SampledDecrease::continuous(n, options.lyapunov_rel_tol)
                }
            },
            held_any: false,
            held_clipped: vec![false; n],
        }
    }

    /// Lyapunov bookkeeping of one sample (`s`: the controller's sliding variable): the
    /// pointwise (17), the downstream bounds, and the sampled decrease of U along the plant.
    fn lyapunov(
        &mut self,
        sample: Option<LyapunovSample>,
        s: Option<&[f64]>,
        commanded: &[f64],
        clipped: &[bool],
        dt: f64,
    ) {
        let (Some(now), Some(s)) = (sample, s) else {
            self.decrease.restart();
            return;
        };
        self.lyap.checked += 1;
        let up = now.upstream;
        self.worst = self.worst.min(up.margin);
        if !up.holds() {
            self.lyap.pointwise_violations += 1;
        }
        if !now.downstream_holds {
            self.lyap.downstream_violations += 1;
        }
        self.worst = self.worst.min(now.downstream_margin);
        // Sizes agree by construction (the recorder's n is the plant's): an error here would
        // be a non-finite s or torque, which the loop reports as divergence before this.
        if let Ok(Some(r)) =
            self.decrease
                .check_with_window(&up, s, commanded, clipped, now.window_hold, dt)
        {
            self.worst = self.worst.min(r.margin);
        }
        self.lyap.decrease_violations = self.decrease.violations;
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn push(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        qd: &[f64],
        ctrl: &dyn Controller,
        commanded: &[f64],
        applied: &[f64],
        clipped: &[bool],
        lyap: Option<LyapunovSample>,
        sink: &mut dyn SampleSink,
    ) -> std::io::Result<()> {
        let n = self.n;
        let tel = ctrl.telemetry();
        let storage = lyap.map_or(f64::NAN, |l| l.upstream.value);
        self.lyapunov(lyap, tel.s, commanded, clipped, self.period);
        // A period counts as saturated when the torque held over it, the previous sample's, was
        // clipped: the last sample's torque acts over no period and is not counted.
        for j in 0..n {
            self.max_cmd[j] = self.max_cmd[j].max(commanded[j].abs());
            self.max_applied[j] = self.max_applied[j].max(applied[j].abs());
            if self.held_clipped[j] {
                self.sat_joint[j] += self.period;
            }
        }
        if self.held_any {
            self.sat_time += self.period;
        }
        self.held_clipped.copy_from_slice(clipped);
        self.held_any = clipped.iter().any(|c| *c);
        // The previous sample's vectors are refilled: no allocation per sample.
        let mut sample = self.last.take().unwrap_or_else(|| Sample {
            t,
            q: Vec::with_capacity(n),
            v: Vec::with_capacity(n),
            q_d: Vec::with_capacity(n),
            sigma: Vec::with_capacity(n),
            rho: Vec::with_capacity(n),
            e_sigma: Vec::with_capacity(n),
            e_rho: Vec::with_capacity(n),
            commanded: Vec::with_capacity(n),
            applied: Vec::with_capacity(n),
            storage,
        });
        let fill = |to: &mut Vec<f64>, from: Option<&[f64]>| {
            to.clear();
            match from {
                Some(x) => to.extend_from_slice(x),
                None => to.resize(n, f64::NAN),
            }
        };
        sample.t = t;
        fill(&mut sample.q, Some(q));
        fill(&mut sample.v, Some(v));
        fill(&mut sample.q_d, Some(qd));
        fill(&mut sample.sigma, tel.sigma);
        fill(&mut sample.rho, tel.rho);
        fill(&mut sample.e_sigma, tel.e_sigma);
        fill(&mut sample.e_rho, tel.e_rho);
        fill(&mut sample.commanded, Some(commanded));
        fill(&mut sample.applied, Some(applied));
        sample.storage = storage;
        for j in 0..n {
            self.sigma_max[j] = nan_max(self.sigma_max[j], sample.sigma[j]);
            self.rho_max[j] = nan_max(self.rho_max[j], sample.rho[j]);
            self.e_rho_min[j] = nan_min(self.e_rho_min[j], sample.e_rho[j]);
        }
        self.last_recorded = self.count.is_multiple_of(self.options.record_every.max(1));
        if self.last_recorded {
            if let Err(e) = sink.record(&sample) {
                // The record stays whole: the sample is the last one pushed.
                self.last = Some(sample);
                return Err(e);
            }
            if self.recorded.is_multiple_of(self.stride) {
                if self.samples.len() >= self.capacity {
                    // Thin evenly: keep every second sample, and from now on every 2·stride-th.
                    let mut k = 0;
                    self.samples.retain(|_| {
                        k += 1;
                        k % 2 == 1
                    });
                    self.stride *= 2;
                }
                if self.recorded.is_multiple_of(self.stride) {
                    self.samples.push(sample.clone());
                }
            }
            self.recorded += 1;
        }
        self.count += 1;
        self.last = Some(sample);
        Ok(())
    }

    /// The time of the last sample pushed.
    pub(super) fn last_time(&self) -> f64 {
        self.last.as_ref().map_or(0.0, |s| s.t)
    }

    /// Ends the record: the last sample goes to the sink if it has not, and is kept.
    ///
    /// # Errors
    /// The sink's.
    pub(super) fn finish(
        mut self,
        name: &str,
        torque_limit: Option<&[f64]>,
        sink: &mut dyn SampleSink,
    ) -> std::io::Result<SimResult> {
        let last = self.last.take().expect("at least one sample");
        if !self.last_recorded {
            sink.record(&last)?;
        }
        if self.samples.last().map(|s| s.t) != Some(last.t) {
            self.samples.push(last.clone());
        }
        let opt = |x: &[f64]| -> Vec<Option<f64>> {
            x.iter().map(|v| (!v.is_nan()).then_some(*v)).collect()
        };
        let final_error: Vec<f64> = (0..self.n)
            .map(|j| (last.q[j] - last.q_d[j]).abs())
            .collect();
        let final_error_max = final_error.iter().copied().fold(0.0, f64::max);
        self.lyap.violations = self.lyap.pointwise_violations
            + self.lyap.decrease_violations
            + self.lyap.downstream_violations;
        self.lyap.worst_margin = (self.lyap.checked > 0).then_some(self.worst);
        let summary = Summary {
            controller: name.to_owned(),
            duration: self.options.duration,
            samples: self.count,
            final_error_max,
            final_error,
            convergence_tolerance: self.options.convergence_tolerance,
            converged: final_error_max < self.options.convergence_tolerance,
            max_abs_torque: self.max_cmd,
            max_abs_applied_torque: self.max_applied,
            torque_limit: torque_limit.map(<[f64]>::to_vec),
            saturation_time: self.sat_time,
            saturation_time_per_joint: self.sat_joint,
            sigma_max: opt(&self.sigma_max),
            rho_max: opt(&self.rho_max),
            sigma_final: opt(&last.sigma),
            rho_final: opt(&last.rho),
            e_rho_min: opt(&self.e_rho_min),
            lyapunov: self.lyap,
            gains: Vec::new(),
        };
        Ok(SimResult {
            samples: self.samples,
            summary,
        })
    }
}
