//! A catalogue of wrong closed loops, so that the checks can be shown to tell a right
//! controller from a wrong one (`docs/verification.md`, "Discrimination"). Each is a small
//! wrapper in this harness, never a flag of the shipped controller: the claimed controller with
//! wrong parameters (an erratum reverted, a window pinned at 1, a global controller of the
//! wrong sign), the claimed controller on a wrong model of the plant (M off by a factor, a C that
//! is not the Christoffel matrix, gravity missing), or a law composed here from the cascade's
//! parts (the printed (7), K3 ≥ K2 on the unchecked window dynamics). The loop runs the wrong law
//! on the true plant ([`super::ClosedLoop::with_law`]); the checks judge the claimed
//! quantities on the integrated state ([`super::check_fault`]).
//!
//! One fault of the catalogue, [`Fault::LateTorque`] (the torque applied one sample late), is a
//! fault of the sampled loop only; it has no continuous-time law.

use super::closed_loop::Law;
use crate::cascade::{Downstream, Upstream};
use crate::controller::{ControlError, ControlOutput, UnitingController};
use crate::desired::Desired;
use crate::error::{DofMismatch, ParamError};
use crate::global::{Global, GlobalController};
use crate::model::RobotModel;
use crate::params::{GainSpec, UnitingGains};
use crate::sim::{Controller, LyapunovSample, Telemetry};
use crate::window::{AdaptiveWindow, WindowRole};
use nalgebra::DMatrix;
use num_dual::DualNum;

/// A wrong closed loop of the catalogue.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fault {
    /// The printed (7): ξ̇_r = ξ̃̇ − s, and ξ̈_r = ξ̃̈ − ṡ as printed after it (errata `E3`, `E4`
    /// reverted): the torque lacks M ξ̈_d + C ξ̇_d. Only a moving target shows it.
    PrintedReferenceVelocity,
    /// E_σ ≡ 1: the downstream of plain Slotine–Li (the claimed controller with σ̄ = 1e150).
    SigmaWindowOne,
    /// E_ρ ≡ 1: the upstream of plain Slotine–Li, v = −H1 s (ρ̄ = 1e150).
    RhoWindowOne,
    /// V_ρ = s²/(2(ρ̄ + ρ²)), the printed (5) (errata `E1` reverted): the claimed controller with
    /// √ρ̄ for ρ̄.
    RhoBarNotSquared,
    /// v_g1 of the wrong sign (ξ̃ v_g1(ξ̃) ≥ 0).
    FlippedDownstreamGlobal,
    /// v_g2 of the wrong sign (s v_g2(s) ≥ 0).
    FlippedUpstreamGlobal,
    /// σ̇ = (K3′ − K2 E_σ)σ with K3′ = `ratio`·K2 ≥ K2, on the unchecked window dynamics
    /// ([`AdaptiveWindow::with_unchecked_rates`]): the window never contracts.
    ExpansionAboveContraction {
        /// K3′/K2 ≥ 1.
        ratio: f64,
    },
    /// The controller's model has C + αI (not the Christoffel matrix; Ṁ ≠ C + Cᵀ).
    CoriolisPlusIdentity {
        /// α (N·m·s/rad).
        alpha: f64,
    },
    /// The controller's model has C − β(|ξ̇|²I − ξ̇ξ̇ᵀ): the same C(q, ξ̇)ξ̇ (so the same inverse
    /// dynamics), but not the Christoffel matrix, and sᵀ(C′ − C)s ≤ 0 is not skew.
    CoriolisNonSkew {
        /// β (N·m·s³/rad³).
        beta: f64,
    },
    /// The controller's model has `factor`·M (and `factor`·C, its Christoffel matrix).
    InertiaScaled {
        /// The factor (0.8 or 1.2 in the catalogue).
        factor: f64,
    },
    /// The controller's model has no gravity.
    GravityMissing,
    /// The torque computed at a sample is applied over the next period, not this one (the
    /// sampled loop only: [`LateTorque`] wraps a sampled controller).
    LateTorque,
}

impl Fault {
    /// The catalogue, in the order of the discrimination table of `docs/verification.md`.
    pub const CATALOGUE: [Fault; 13] = [
        Fault::PrintedReferenceVelocity,
        Fault::SigmaWindowOne,
        Fault::RhoWindowOne,
        Fault::RhoBarNotSquared,
        Fault::FlippedDownstreamGlobal,
        Fault::FlippedUpstreamGlobal,
        Fault::ExpansionAboveContraction { ratio: 1.5 },
        Fault::CoriolisPlusIdentity { alpha: 1.0 },
        Fault::CoriolisNonSkew { beta: 1.0 },
        Fault::InertiaScaled { factor: 0.8 },
        Fault::InertiaScaled { factor: 1.2 },
        Fault::GravityMissing,
        Fault::LateTorque,
    ];

    /// A short name (`printed-7`, `e-sigma-one`, ...).
    pub fn name(&self) -> &'static str {
        match self {
            Fault::PrintedReferenceVelocity => "printed-7",
            Fault::SigmaWindowOne => "e-sigma-one",
            Fault::RhoWindowOne => "e-rho-one",
            Fault::RhoBarNotSquared => "rho-bar-not-squared",
            Fault::FlippedDownstreamGlobal => "flipped-v-g1",
            Fault::FlippedUpstreamGlobal => "flipped-v-g2",
            Fault::ExpansionAboveContraction { .. } => "k3-above-k2",
            Fault::CoriolisPlusIdentity { .. } => "c-plus-alpha-i",
            Fault::CoriolisNonSkew { .. } => "c-non-skew",
            Fault::InertiaScaled { factor } if *factor < 1.0 => "m-low",
            Fault::InertiaScaled { .. } => "m-high",
            Fault::GravityMissing => "no-gravity",
            Fault::LateTorque => "late-torque",
        }
    }

    /// The fault of a name of [`Fault::name`], with the catalogue's parameters.
    pub fn from_name(name: &str) -> Option<Fault> {
        Self::CATALOGUE.into_iter().find(|f| f.name() == name)
    }

    /// The wrong law on `model` (the plant's own model, which the faults of the model wrap)
    /// for the claimed `gains`, `g1`, `g2`; `None` for [`Fault::LateTorque`], which has no
    /// continuous-time law (`super::sampled` runs it).
    ///
    /// The parameters of the model faults (α, β) are in units of the case: multiplied by the
    /// largest eigenvalue of M at q = 0 and by the largest H1, so that the fault is of the size
    /// of the terms it perturbs.
    ///
    /// # Errors
    /// [`FaultError`] if the altered parameters are refused (they are not, for valid claims).
    pub fn law<R: RobotModel + Clone + 'static>(
        &self,
        model: &R,
        gains: &UnitingGains,
        g1: &Global,
        g2: &Global,
    ) -> Result<Option<Box<dyn Law>>, FaultError> {
        let spec = spec_of(gains);
        let n = gains.dof();
        // The claimed controller on gains changed as the fault says.
        let on_gains = |spec: GainSpec| -> Result<Box<dyn Law>, FaultError> {
            let changed = spec.validate(n).map_err(FaultError::Param)?;
            Ok(Box::new(UnitingController::new(
                model.clone(),
                &changed,
                g1.clone(),
                g2.clone(),
            )?))
        };
        let law: Box<dyn Law> = match *self {
            Fault::PrintedReferenceVelocity => Box::new(PrintedReference::new(
                UnitingController::new(model.clone(), gains, g1.clone(), g2.clone())?,
            )),
            Fault::SigmaWindowOne => on_gains(GainSpec {
                sigma_bar: 1e150.into(),
                ..spec
            })?,
            Fault::RhoWindowOne => on_gains(GainSpec {
                rho_bar: 1e150.into(),
                ..spec
            })?,
            Fault::RhoBarNotSquared => on_gains(GainSpec {
                rho_bar: spec.rho_bar.map(f64::sqrt),
                ..spec
            })?,
            Fault::FlippedDownstreamGlobal => Box::new(UnitingController::new(
                model.clone(),
                gains,
                Flipped(g1.clone()),
                g2.clone(),
            )?),
            Fault::FlippedUpstreamGlobal => Box::new(UnitingController::new(
                model.clone(),
                gains,
                g1.clone(),
                Flipped(g2.clone()),
            )?),
            Fault::ExpansionAboveContraction { ratio } => Box::new(ComposedLaw::unchecked(
                model.clone(),
                gains,
                g1.clone(),
                g2.clone(),
                ratio,
            )?),
            Fault::CoriolisPlusIdentity { alpha } => {
                let scale = gains.damping().iter().copied().fold(0.0, f64::max);
                Box::new(UnitingController::new(
                    FaultyModel::new(
                        model.clone(),
                        ModelFault::CoriolisPlusIdentity(alpha * scale),
                    ),
                    gains,
                    g1.clone(),
                    g2.clone(),
                )?)
            }
            Fault::CoriolisNonSkew { beta } => {
                let scale = largest_inertia(model);
                Box::new(UnitingController::new(
                    FaultyModel::new(model.clone(), ModelFault::CoriolisNonSkew(beta * scale)),
                    gains,
                    g1.clone(),
                    g2.clone(),
                )?)
            }
            Fault::InertiaScaled { factor } => Box::new(UnitingController::new(
                FaultyModel::new(model.clone(), ModelFault::InertiaScaled(factor)),
                gains,
                g1.clone(),
                g2.clone(),
            )?),
            Fault::GravityMissing => Box::new(UnitingController::new(
                FaultyModel::new(model.clone(), ModelFault::GravityMissing),
                gains,
                g1.clone(),
                g2.clone(),
            )?),
            Fault::LateTorque => return Ok(None),
        };
        Ok(Some(law))
    }
}

/// Why a wrong law could not be built.
#[derive(Clone, Debug, PartialEq)]
pub enum FaultError {
    /// An altered parameter was refused.
    Param(ParamError),
    /// The controller refused the parts.
    Control(ControlError),
}

impl std::fmt::Display for FaultError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FaultError::Param(e) => write!(f, "wrong law: {e}"),
            FaultError::Control(e) => write!(f, "wrong law: {e}"),
        }
    }
}

impl std::error::Error for FaultError {}

impl From<ControlError> for FaultError {
    fn from(e: ControlError) -> Self {
        FaultError::Control(e)
    }
}

impl From<DofMismatch> for FaultError {
    fn from(e: DofMismatch) -> Self {
        FaultError::Control(ControlError::DofMismatch(e))
    }
}

/// The spec of validated gains (every value per joint).
pub fn spec_of(gains: &UnitingGains) -> GainSpec {
    let down = gains.downstream_windows();
    let up = gains.upstream_windows();
    let per = |w: &[AdaptiveWindow], f: fn(&AdaptiveWindow) -> f64| -> crate::params::PerJoint {
        w.iter().map(f).collect::<Vec<f64>>().into()
    };
    GainSpec {
        k1: gains.local_gain().to_vec().into(),
        k2: per(down, AdaptiveWindow::contraction_rate),
        k3: per(down, AdaptiveWindow::expansion_rate),
        h1: gains.damping().to_vec().into(),
        h2: per(up, AdaptiveWindow::contraction_rate),
        h3: per(up, AdaptiveWindow::expansion_rate),
        sigma_bar: per(down, AdaptiveWindow::width),
        rho_bar: per(up, AdaptiveWindow::width),
    }
}

fn largest_inertia<R: RobotModel>(model: &R) -> f64 {
    let n = model.dof();
    let mut ws = model.workspace();
    let mut m = DMatrix::zeros(n, n);
    model.do_mass_matrix(&mut ws, &vec![0.0; n], &mut m);
    m.symmetric_eigenvalues().max()
}

/// A global controller of the wrong sign: −v(x), so x·(−v(x)) ≥ 0 breaks the sector
/// condition.
#[derive(Clone, Debug, PartialEq)]
pub struct Flipped<G>(pub G);

impl<G: GlobalController> GlobalController for Flipped<G> {
    fn value<D: DualNum<Primitive = f64> + Copy>(&self, joint: usize, x: D) -> D {
        -self.0.value(joint, x)
    }

    fn slope(&self, joint: usize, x: f64) -> f64 {
        -self.0.slope(joint, x)
    }

    fn dof(&self) -> Option<usize> {
        self.0.dof()
    }
}

/// What is wrong with a [`FaultyModel`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ModelFault {
    /// M and C times the factor.
    InertiaScaled(f64),
    /// C + αI.
    CoriolisPlusIdentity(f64),
    /// C − β(|v|²I − vvᵀ).
    CoriolisNonSkew(f64),
    /// g = 0.
    GravityMissing,
}

/// A wrong model of the plant: `M` with one [`ModelFault`]; its passivity torque is formed
/// from its (wrong) matrices.
#[derive(Clone, Debug, PartialEq)]
pub struct FaultyModel<M> {
    inner: M,
    fault: ModelFault,
}

impl<M> FaultyModel<M> {
    /// `inner` with `fault`.
    pub fn new(inner: M, fault: ModelFault) -> Self {
        Self { inner, fault }
    }
}

/// The workspace of a [`FaultyModel`]: the model's and the matrices of one evaluation.
pub struct FaultyWorkspace<W> {
    inner: W,
    mass: DMatrix<f64>,
    coriolis: DMatrix<f64>,
    gravity: Vec<f64>,
}

impl<M: RobotModel> RobotModel for FaultyModel<M> {
    type Workspace = FaultyWorkspace<M::Workspace>;

    fn dof(&self) -> usize {
        self.inner.dof()
    }

    fn workspace(&self) -> Self::Workspace {
        let n = self.dof();
        FaultyWorkspace {
            inner: self.inner.workspace(),
            mass: DMatrix::zeros(n, n),
            coriolis: DMatrix::zeros(n, n),
            gravity: vec![0.0; n],
        }
    }

    fn do_mass_matrix(&self, ws: &mut Self::Workspace, q: &[f64], mass: &mut DMatrix<f64>) {
        self.inner.do_mass_matrix(&mut ws.inner, q, mass);
        if let ModelFault::InertiaScaled(f) = self.fault {
            *mass *= f;
        }
    }

    fn do_coriolis_matrix(
        &self,
        ws: &mut Self::Workspace,
        q: &[f64],
        v: &[f64],
        coriolis: &mut DMatrix<f64>,
    ) {
        self.inner.do_coriolis_matrix(&mut ws.inner, q, v, coriolis);
        let n = self.dof();
        match self.fault {
            ModelFault::InertiaScaled(f) => *coriolis *= f,
            ModelFault::CoriolisPlusIdentity(alpha) => {
                for i in 0..n {
                    coriolis[(i, i)] += alpha;
                }
            }
            ModelFault::CoriolisNonSkew(beta) => {
                let speed2: f64 = v.iter().map(|x| x * x).sum();
                for i in 0..n {
                    for j in 0..n {
                        let identity = if i == j { speed2 } else { 0.0 };
                        coriolis[(i, j)] -= beta * (identity - v[i] * v[j]);
                    }
                }
            }
            ModelFault::GravityMissing => {}
        }
    }

    fn do_gravity(&self, ws: &mut Self::Workspace, q: &[f64], gravity: &mut [f64]) {
        if self.fault == ModelFault::GravityMissing {
            gravity.fill(0.0);
        } else {
            self.inner.do_gravity(&mut ws.inner, q, gravity);
        }
    }

    fn do_passivity_torque(
        &self,
        ws: &mut Self::Workspace,
        q: &[f64],
        v: &[f64],
        v_r: &[f64],
        a_r: &[f64],
        torque: &mut [f64],
    ) {
        let (mut mass, mut coriolis, mut gravity) = (
            std::mem::take(&mut ws.mass),
            std::mem::take(&mut ws.coriolis),
            std::mem::take(&mut ws.gravity),
        );
        self.do_mass_matrix(ws, q, &mut mass);
        self.do_coriolis_matrix(ws, q, v, &mut coriolis);
        self.do_gravity(ws, q, &mut gravity);
        let n = self.dof();
        for i in 0..n {
            torque[i] = gravity[i]
                + (0..n)
                    .map(|j| mass[(i, j)] * a_r[j] + coriolis[(i, j)] * v_r[j])
                    .sum::<f64>();
        }
        (ws.mass, ws.coriolis, ws.gravity) = (mass, coriolis, gravity);
    }
}

/// The printed (7): the claimed controller's output with ξ̇_r − ξ̇_d, ξ̈_r − ξ̈_d in place of
/// ξ̇_r, ξ̈_r, and the torque without M ξ̈_d + C ξ̇_d (the passivity torque is linear in the
/// reference: M(ξ̈_r − ξ̈_d) + C(ξ̇_r − ξ̇_d) + g = u − v − (M ξ̈_d + C ξ̇_d + g) + g).
pub struct PrintedReference<R: RobotModel> {
    controller: UnitingController<R, Global, Global>,
    workspace: R::Workspace,
    feedforward: Vec<f64>,
    gravity: Vec<f64>,
    out: ControlOutput,
}

impl<R: RobotModel> PrintedReference<R> {
    /// Wraps the claimed controller.
    pub fn new(controller: UnitingController<R, Global, Global>) -> Self {
        let n = controller.dof();
        Self {
            workspace: controller.model().workspace(),
            controller,
            feedforward: vec![0.0; n],
            gravity: vec![0.0; n],
            out: ControlOutput::zeros(n),
        }
    }
}

impl<R: RobotModel> Law for PrintedReference<R> {
    fn dof(&self) -> usize {
        self.controller.dof()
    }

    fn output(
        &mut self,
        q: &[f64],
        v: &[f64],
        sigma: &[f64],
        rho: &[f64],
        desired: Desired<'_>,
    ) -> Result<&ControlOutput, ControlError> {
        self.controller.set_state(sigma, rho)?;
        let out = self.controller.evaluate(q, v, desired)?;
        self.out.clone_from(out);
        let model = self.controller.model();
        model.do_passivity_torque(
            &mut self.workspace,
            q,
            v,
            desired.velocity,
            desired.acceleration,
            &mut self.feedforward,
        );
        model.do_gravity(&mut self.workspace, q, &mut self.gravity);
        for j in 0..self.dof() {
            self.out.v_r[j] -= desired.velocity[j];
            self.out.a_r[j] -= desired.acceleration[j];
            let ff = self.feedforward[j] - self.gravity[j];
            self.out.model_torque[j] -= ff;
            self.out.torque[j] -= ff;
        }
        Ok(&self.out)
    }
}

/// The law (6)–(9) composed here from the cascade's parts, for a downstream the shipped
/// controller cannot hold: windows on the unchecked dynamics (K3 ≥ K2). The same terms as
/// [`UnitingController::evaluate`] (`Downstream::terms`, `Upstream::terms`, the model's
/// passivity torque), only the windows differ.
pub struct ComposedLaw<R: RobotModel> {
    model: R,
    workspace: R::Workspace,
    downstream: Downstream<Global>,
    upstream: Upstream<Global>,
    out: ControlOutput,
}

impl<R: RobotModel> ComposedLaw<R> {
    /// The claimed law with K3′ = `ratio`·K2 on every σ window.
    ///
    /// # Errors
    /// [`FaultError`] if the windows or parts are refused.
    pub fn unchecked(
        model: R,
        gains: &UnitingGains,
        g1: Global,
        g2: Global,
        ratio: f64,
    ) -> Result<Self, FaultError> {
        let windows = gains
            .downstream_windows()
            .iter()
            .enumerate()
            .map(|(j, w)| {
                AdaptiveWindow::with_unchecked_rates(
                    WindowRole::Downstream,
                    j,
                    w.width(),
                    w.contraction_rate(),
                    ratio * w.contraction_rate(),
                )
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(FaultError::Param)?;
        let downstream = Downstream::from_parts(gains.local_gain().to_vec(), windows, g1);
        let upstream = Upstream::new(gains, g2)?;
        let n = model.dof();
        Ok(Self {
            workspace: model.workspace(),
            model,
            downstream,
            upstream,
            out: ControlOutput::zeros(n),
        })
    }
}

impl<R: RobotModel> Law for ComposedLaw<R> {
    fn dof(&self) -> usize {
        self.model.dof()
    }

    fn output(
        &mut self,
        q: &[f64],
        v: &[f64],
        sigma: &[f64],
        rho: &[f64],
        desired: Desired<'_>,
    ) -> Result<&ControlOutput, ControlError> {
        let out = &mut self.out;
        for j in 0..q.len() {
            let down = self.downstream.terms(
                j,
                q[j] - desired.position[j],
                v[j] - desired.velocity[j],
                sigma[j],
                desired.velocity[j],
                desired.acceleration[j],
            );
            let up = self.upstream.terms(j, down.sliding, rho[j]);
            out.xi_tilde[j] = q[j] - desired.position[j];
            out.e_sigma[j] = down.window;
            out.v_g1[j] = down.global;
            out.s[j] = down.sliding;
            out.v_r[j] = down.reference_velocity;
            out.a_r[j] = down.reference_acceleration;
            out.sigma_dot[j] = down.sigma_rate;
            out.e_rho[j] = up.window;
            out.v_g2[j] = up.global;
            out.feedback[j] = up.feedback;
            out.rho_dot[j] = up.rho_rate;
        }
        self.model.do_passivity_torque(
            &mut self.workspace,
            q,
            v,
            &out.v_r,
            &out.a_r,
            &mut out.model_torque,
        );
        for j in 0..q.len() {
            out.torque[j] = out.model_torque[j] + out.feedback[j];
        }
        Ok(&self.out)
    }
}

/// The sampled loop's wrong loop of the catalogue ([`Fault::LateTorque`]): `inner`'s torque
/// computed at sample k is applied over period k + 1 (zero over the first period), as a
/// controller whose output misses its deadline by one period. The monitors are `inner`'s, on
/// the torque it computed; the commanded torque the recorder sees is the late one, which the
/// plant receives. A harness wrapper for `crate::sim::simulate`, never part of a controller.
pub struct LateTorque {
    inner: Box<dyn Controller>,
    pending: Vec<f64>,
}

impl LateTorque {
    /// `inner`, one sample late.
    pub fn new(inner: Box<dyn Controller>) -> Self {
        let n = inner.dof();
        Self {
            inner,
            pending: vec![0.0; n],
        }
    }
}

impl Controller for LateTorque {
    fn name(&self) -> &str {
        "late-torque"
    }

    fn dof(&self) -> usize {
        self.inner.dof()
    }

    fn state_len(&self) -> usize {
        self.inner.state_len()
    }

    fn state(&self, x: &mut [f64]) {
        self.inner.state(x);
    }

    fn set_state(&mut self, x: &[f64]) -> Result<(), ControlError> {
        self.inner.set_state(x)
    }

    /// The continuous loop has no sample to be late by: `inner`'s law.
    fn evaluate(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        desired: Desired<'_>,
        torque: &mut [f64],
        state_rate: &mut [f64],
    ) -> Result<(), ControlError> {
        self.inner.evaluate(t, q, v, desired, torque, state_rate)
    }

    fn step(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        desired: Desired<'_>,
        dt: f64,
        torque: &mut [f64],
    ) -> Result<(), ControlError> {
        self.inner.step(t, q, v, desired, dt, torque)?;
        for (now, late) in torque.iter_mut().zip(self.pending.iter_mut()) {
            std::mem::swap(now, late);
        }
        Ok(())
    }

    fn telemetry(&self) -> Telemetry<'_> {
        self.inner.telemetry()
    }

    fn lyapunov(&mut self, q: &[f64], dt: f64) -> Option<LyapunovSample> {
        self.inner.lyapunov(q, dt)
    }

    fn restart_monitors(&mut self) {
        self.inner.restart_monitors();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::global::{GlobalRole, GlobalSpec};
    use crate::model::ConstantInertia;

    fn parts() -> (ConstantInertia, UnitingGains, Global, Global) {
        crate::verification::fixtures::two_joint_parts()
    }

    /// Every wrong law differs from the claimed one where it must (each is the fault it
    /// names), and the composed law with K3′ = K3 is the claimed law exactly.
    #[test]
    fn each_wrong_law_is_the_fault_it_names() {
        let (model, gains, g1, g2) = parts();
        let mut claimed =
            UnitingController::new(model.clone(), &gains, g1.clone(), g2.clone()).unwrap();
        let (q, v) = ([0.7, -0.4], [0.3, 0.5]);
        let (qd, vd, ad) = ([0.1, 0.2], [0.4, -0.3], [1.0, 2.0]);
        let (sigma, rho) = ([0.05, 0.3], [0.2, 0.1]);
        let right = Law::output(
            &mut claimed,
            &q,
            &v,
            &sigma,
            &rho,
            Desired::new(&qd, &vd, &ad),
        )
        .unwrap()
        .clone();
        for fault in Fault::CATALOGUE {
            let Some(mut law) = fault.law(&model, &gains, &g1, &g2).unwrap() else {
                assert_eq!(fault, Fault::LateTorque);
                continue;
            };
            let out = law
                .output(&q, &v, &sigma, &rho, Desired::new(&qd, &vd, &ad))
                .unwrap();
            assert!(
                out.torque
                    .iter()
                    .zip(&right.torque)
                    .any(|(a, b)| (a - b).abs() > 1e-6),
                "{}: the same torque",
                fault.name()
            );
            match fault {
                Fault::SigmaWindowOne => assert!(out.e_sigma.iter().all(|e| *e == 1.0)),
                Fault::RhoWindowOne => assert!(out.e_rho.iter().all(|e| *e == 1.0)),
                Fault::ExpansionAboveContraction { ratio } => {
                    for (j, sj) in sigma.iter().enumerate() {
                        let expected = (ratio * 20.0 - 20.0 * out.e_sigma[j]) * sj;
                        assert!((out.sigma_dot[j] - expected).abs() < 1e-12);
                    }
                }
                Fault::PrintedReferenceVelocity => {
                    for (j, vdj) in vd.iter().enumerate() {
                        assert!((out.v_r[j] - (right.v_r[j] - vdj)).abs() < 1e-15);
                    }
                }
                Fault::FlippedUpstreamGlobal => {
                    assert!((0..2).all(|j| out.s[j] * out.v_g2[j] >= 0.0));
                }
                _ => {}
            }
            assert_eq!(Fault::from_name(fault.name()), Some(fault));
        }
        let mut same = ComposedLaw::unchecked(model, &gains, g1, g2, 0.25).unwrap();
        let out = same
            .output(&q, &v, &sigma, &rho, Desired::new(&qd, &vd, &ad))
            .unwrap();
        for j in 0..2 {
            assert!((out.torque[j] - right.torque[j]).abs() <= 1e-12 * right.torque[j].abs());
            assert!((out.a_r[j] - right.a_r[j]).abs() <= 1e-12 * right.a_r[j].abs().max(1.0));
        }
        // The composed law's other outputs are the claimed law's too (ξ̃ = q − q_d first: the
        // checks read it for the error envelope).
        for (what, a, b) in [
            ("xi_tilde", &out.xi_tilde, &right.xi_tilde),
            ("e_sigma", &out.e_sigma, &right.e_sigma),
            ("v_g1", &out.v_g1, &right.v_g1),
            ("s", &out.s, &right.s),
            ("v_r", &out.v_r, &right.v_r),
            ("sigma_dot", &out.sigma_dot, &right.sigma_dot),
            ("e_rho", &out.e_rho, &right.e_rho),
            ("v_g2", &out.v_g2, &right.v_g2),
            ("feedback", &out.feedback, &right.feedback),
            ("rho_dot", &out.rho_dot, &right.rho_dot),
            ("model_torque", &out.model_torque, &right.model_torque),
        ] {
            for j in 0..2 {
                assert!(
                    (a[j] - b[j]).abs() <= 1e-12 * b[j].abs().max(1.0),
                    "{what}[{j}]: {} against {}",
                    a[j],
                    b[j]
                );
            }
        }
        assert_eq!(out.xi_tilde.as_slice(), &[q[0] - qd[0], q[1] - qd[1]]);
    }

    /// The non-skew Coriolis fault keeps C(q, v)v (the inverse dynamics) but not the matrix.
    #[test]
    fn non_skew_coriolis_keeps_the_coriolis_torque() {
        let (model, ..) = parts();
        let faulty = FaultyModel::new(model.clone(), ModelFault::CoriolisNonSkew(2.0));
        let mut ws = faulty.workspace();
        let mut c = DMatrix::zeros(2, 2);
        let v = [0.7, -1.1];
        faulty.do_coriolis_matrix(&mut ws, &[0.0; 2], &v, &mut c);
        let cv = &c * nalgebra::DVector::from_column_slice(&v);
        assert!(cv.norm() < 1e-14);
        let s = nalgebra::DVector::from_column_slice(&[1.1, 0.7]);
        assert!((s.transpose() * &c * &s)[0] < -1.0);
    }

    fn ur5() -> crate::dynamics::TreeModel {
        crate::dynamics::TreeModel::from_urdf_file(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/reference/ur5_robot.urdf"
        ))
        .unwrap()
    }

    fn same_bits(a: &[f64], b: &[f64]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
    }

    /// Each wrong model is its formula on a tree (the ur5, where C and g are not zero): M and C
    /// times the factor, C + αI, C − β(|v|²I − vvᵀ), g = 0, the rest the plant's bit for bit,
    /// and the passivity torque g′ + M′a_r + C′v_r of the wrong matrices.
    #[test]
    fn each_faulty_model_is_its_formula() {
        let model = ur5();
        let n = model.dof();
        let mut ws = model.workspace();
        let q = [0.3, -1.1, 0.8, -0.4, 1.9, 0.2];
        let v = [0.5, -0.7, 1.3, 0.2, -0.9, 0.4];
        let (v_r, a_r) = (
            [0.1, 0.6, -0.3, 0.8, 0.2, -0.5],
            [1.5, -0.4, 0.9, -1.2, 0.3, 0.7],
        );
        let (mut m, mut c, mut g) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n), vec![0.0; n]);
        model.do_mass_matrix(&mut ws, &q, &mut m);
        model.do_coriolis_matrix(&mut ws, &q, &v, &mut c);
        model.do_gravity(&mut ws, &q, &mut g);
        let speed2: f64 = v.iter().map(|x| x * x).sum();
        let vv = nalgebra::DVector::from_column_slice(&v);
        let non_skew =
            |beta: f64| &c - (DMatrix::identity(n, n) * speed2 - &vv * vv.transpose()) * beta;
        // (the fault, its M, its C, its g)
        let faults = [
            (
                ModelFault::InertiaScaled(1.2),
                &m * 1.2,
                &c * 1.2,
                g.clone(),
            ),
            (
                ModelFault::InertiaScaled(0.8),
                &m * 0.8,
                &c * 0.8,
                g.clone(),
            ),
            (
                ModelFault::CoriolisPlusIdentity(0.7),
                m.clone(),
                &c + DMatrix::identity(n, n) * 0.7,
                g.clone(),
            ),
            (
                ModelFault::CoriolisNonSkew(0.3),
                m.clone(),
                non_skew(0.3),
                g.clone(),
            ),
            (
                ModelFault::GravityMissing,
                m.clone(),
                c.clone(),
                vec![0.0; n],
            ),
        ];
        for (fault, m2, c2, g2) in faults {
            let wrong = FaultyModel::new(model.clone(), fault);
            let mut ws2 = wrong.workspace();
            let (mut m3, mut c3, mut g3) =
                (DMatrix::zeros(n, n), DMatrix::zeros(n, n), vec![0.0; n]);
            wrong.do_mass_matrix(&mut ws2, &q, &mut m3);
            wrong.do_coriolis_matrix(&mut ws2, &q, &v, &mut c3);
            wrong.do_gravity(&mut ws2, &q, &mut g3);
            assert!(same_bits(m3.as_slice(), m2.as_slice()), "{fault:?}: M");
            assert!(
                (&c3 - &c2).amax() <= 1e-15 * c2.amax().max(1.0),
                "{fault:?}: C"
            );
            assert!(same_bits(&g3, &g2), "{fault:?}: g");
            let expected = &m2 * nalgebra::DVector::from_column_slice(&a_r)
                + &c2 * nalgebra::DVector::from_column_slice(&v_r)
                + nalgebra::DVector::from_column_slice(&g2);
            let mut torque = vec![0.0; n];
            wrong.do_passivity_torque(&mut ws2, &q, &v, &v_r, &a_r, &mut torque);
            for i in 0..n {
                assert!(
                    (torque[i] - expected[i]).abs() <= 1e-12 * expected.amax().max(1.0),
                    "{fault:?}: torque {i}: {} against {}",
                    torque[i],
                    expected[i]
                );
            }
        }
    }

    /// The catalogue's model faults are of the size of the case: α times the largest H1, β
    /// times the largest eigenvalue of M(0): the law of `Fault::law` is the controller on
    /// that faulty model, bit for bit. The printed (7) on a tree: v_r − ξ̇_d, a_r − ξ̈_d, and
    /// the torque without M ξ̈_d + C ξ̇_d.
    #[test]
    fn the_catalogue_scales_its_faults_and_the_printed_7_drops_the_feedforward() {
        let model = ur5();
        let n = model.dof();
        // H1 differs per joint, so that "the largest H1" is not any H1.
        let gains = GainSpec {
            k1: 10.0.into(),
            k2: 20.0.into(),
            k3: 5.0.into(),
            h1: [30.0, 25.0, 12.0, 4.0, 4.0, 0.5].into(),
            h2: 10.0.into(),
            h3: 2.0.into(),
            sigma_bar: 0.1.into(),
            rho_bar: 0.5.into(),
        }
        .validate(n)
        .unwrap();
        let g = |role, b: f64, k: f64| {
            GlobalSpec::Tanh {
                bound: b.into(),
                gain: k.into(),
            }
            .build(role, n)
            .unwrap()
        };
        let (g1, g2) = (
            g(GlobalRole::Downstream, 1.0, 2.0),
            g(GlobalRole::Upstream, 40.0, 30.0),
        );
        let q = [0.3, -1.1, 0.8, -0.4, 1.9, 0.2];
        let v = [0.5, -0.7, 1.3, 0.2, -0.9, 0.4];
        let (qd, vd, ad) = (
            [0.1; 6],
            [0.4, -0.3, 0.2, 0.6, -0.5, 0.1],
            [1.0, 2.0, -1.0, 0.5, 0.3, -2.0],
        );
        let (sigma, rho) = ([0.05; 6], [0.2; 6]);
        let desired = Desired::new(&qd, &vd, &ad);
        let mut m0 = DMatrix::zeros(n, n);
        model.do_mass_matrix(&mut model.workspace(), &[0.0; 6], &mut m0);
        let largest = m0.symmetric_eigenvalues().max();
        for (fault, by_hand) in [
            (
                Fault::CoriolisPlusIdentity { alpha: 1.0 },
                ModelFault::CoriolisPlusIdentity(30.0),
            ),
            (
                Fault::CoriolisNonSkew { beta: 1.0 },
                ModelFault::CoriolisNonSkew(largest),
            ),
        ] {
            let mut law = fault.law(&model, &gains, &g1, &g2).unwrap().unwrap();
            let mut hand = UnitingController::new(
                FaultyModel::new(model.clone(), by_hand),
                &gains,
                g1.clone(),
                g2.clone(),
            )
            .unwrap();
            let a = law.output(&q, &v, &sigma, &rho, desired).unwrap().clone();
            let b = Law::output(&mut hand, &q, &v, &sigma, &rho, desired).unwrap();
            assert!(same_bits(&a.torque, &b.torque), "{}", fault.name());
        }
        let mut claimed =
            UnitingController::new(model.clone(), &gains, g1.clone(), g2.clone()).unwrap();
        let right = Law::output(&mut claimed, &q, &v, &sigma, &rho, desired)
            .unwrap()
            .clone();
        let mut printed = Fault::PrintedReferenceVelocity
            .law(&model, &gains, &g1, &g2)
            .unwrap()
            .unwrap();
        let out = printed.output(&q, &v, &sigma, &rho, desired).unwrap();
        let mut ws = model.workspace();
        let (mut m, mut c) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
        model.do_mass_matrix(&mut ws, &q, &mut m);
        model.do_coriolis_matrix(&mut ws, &q, &v, &mut c);
        let feedforward = &m * nalgebra::DVector::from_column_slice(&ad)
            + &c * nalgebra::DVector::from_column_slice(&vd);
        for j in 0..n {
            assert!((out.v_r[j] - (right.v_r[j] - vd[j])).abs() <= 1e-14);
            assert!((out.a_r[j] - (right.a_r[j] - ad[j])).abs() <= 1e-13);
            let expected = right.torque[j] - feedforward[j];
            assert!(
                (out.torque[j] - expected).abs() <= 1e-11 * right.torque[j].abs().max(1.0),
                "joint {j}: {} against {expected}",
                out.torque[j]
            );
            // The model's part alone drops the same feedforward (the feedback is unchanged).
            let model_part = right.model_torque[j] - feedforward[j];
            assert!(
                (out.model_torque[j] - model_part).abs()
                    <= 1e-11 * right.model_torque[j].abs().max(1.0),
                "joint {j}: model torque {} against {model_part}",
                out.model_torque[j]
            );
        }
    }

    /// The flipped global controller is −v with slope −v′ and the inner one's size; the
    /// names tell the two inertia faults apart; a fault's error says what failed.
    #[test]
    fn flipped_names_and_errors_are_what_they_say() {
        let (_, _, g1, _) = parts();
        let flipped = Flipped(g1.clone());
        for x in [-2.0, -0.3, 0.0, 0.7, 5.0] {
            let (value, slope) = flipped.value_and_slope(1, x);
            let (inner_value, inner_slope) = g1.value_and_slope(1, x);
            assert_eq!(value.to_bits(), (-inner_value).to_bits());
            assert_eq!(slope.to_bits(), (-inner_slope).to_bits());
            assert_eq!(flipped.slope(0, x).to_bits(), (-g1.slope(0, x)).to_bits());
        }
        assert_eq!(flipped.dof(), Some(2));
        assert_eq!(Fault::InertiaScaled { factor: 0.8 }.name(), "m-low");
        assert_eq!(Fault::InertiaScaled { factor: 1.2 }.name(), "m-high");
        let refused = GainSpec {
            k1: (-1.0).into(),
            ..spec_of(&parts().1)
        }
        .validate(2)
        .unwrap_err();
        let e = FaultError::Param(refused.clone());
        assert_eq!(e.to_string(), format!("wrong law: {refused}"));
    }

    /// `LateTorque` is its inner controller in everything (name aside) but the sampled torque,
    /// which is the inner one's of the previous period (zero over the first).
    #[test]
    fn late_torque_is_its_inner_controller_one_sample_late() {
        use std::cell::Cell;
        use std::rc::Rc;
        /// A controller whose every answer says which call produced it.
        struct Spy {
            state: [f64; 3],
            steps: f64,
            restarts: Rc<Cell<usize>>,
        }
        impl Controller for Spy {
            fn name(&self) -> &str {
                "spy"
            }
            fn dof(&self) -> usize {
                2
            }
            fn state_len(&self) -> usize {
                3
            }
            fn state(&self, x: &mut [f64]) {
                x.copy_from_slice(&self.state);
            }
            fn set_state(&mut self, x: &[f64]) -> Result<(), ControlError> {
                if x.len() != 3 {
                    return Err(ControlError::DofMismatch(DofMismatch {
                        what: "state",
                        expected: 3,
                        found: x.len(),
                    }));
                }
                self.state.copy_from_slice(x);
                Ok(())
            }
            fn evaluate(
                &mut self,
                t: f64,
                q: &[f64],
                v: &[f64],
                _: Desired<'_>,
                torque: &mut [f64],
                state_rate: &mut [f64],
            ) -> Result<(), ControlError> {
                torque.copy_from_slice(&[t + q[0], v[1]]);
                state_rate.copy_from_slice(&[1.0, 2.0, 3.0]);
                Ok(())
            }
            fn step(
                &mut self,
                _: f64,
                _: &[f64],
                _: &[f64],
                _: Desired<'_>,
                _: f64,
                torque: &mut [f64],
            ) -> Result<(), ControlError> {
                self.steps += 1.0;
                torque.copy_from_slice(&[self.steps, -self.steps]);
                Ok(())
            }
            fn restart_monitors(&mut self) {
                self.restarts.set(self.restarts.get() + 1);
            }
        }
        let restarts = Rc::new(Cell::new(0));
        let mut late = LateTorque::new(Box::new(Spy {
            state: [0.0; 3],
            steps: 0.0,
            restarts: Rc::clone(&restarts),
        }));
        assert_eq!(late.name(), "late-torque");
        assert_eq!((late.dof(), late.state_len()), (2, 3));
        late.set_state(&[0.5, 0.25, 4.0]).unwrap();
        let mut x = [0.0; 3];
        late.state(&mut x);
        assert_eq!(x, [0.5, 0.25, 4.0]);
        assert!(matches!(
            late.set_state(&[1.0]),
            Err(ControlError::DofMismatch(DofMismatch { found: 1, .. }))
        ));
        let (qd, vd, ad) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        let desired = Desired::new(&qd, &vd, &ad);
        let (mut torque, mut rate) = ([9.0; 2], [0.0; 3]);
        late.evaluate(
            2.0,
            &[0.5, 1.0],
            &[3.0, -7.0],
            desired,
            &mut torque,
            &mut rate,
        )
        .unwrap();
        assert_eq!((torque, rate), ([2.5, -7.0], [1.0, 2.0, 3.0]));
        let mut seen = Vec::new();
        for k in 0..3 {
            late.step(k as f64, &[0.0; 2], &[0.0; 2], desired, 1e-3, &mut torque)
                .unwrap();
            seen.push(torque);
        }
        assert_eq!(seen, [[0.0, 0.0], [1.0, -1.0], [2.0, -2.0]]);
        late.restart_monitors();
        assert_eq!(restarts.get(), 1);
    }
}
