//! The cascade (12): the upstream subsystem (s, ρ) feeding its s into the downstream (ξ̃, σ).

use super::downstream::{Downstream, DownstreamState};
use super::error::CascadeError;
use super::upstream::{Upstream, UpstreamState};
use crate::error::{DofMismatch, check_dof};
use crate::global::GlobalController;
use crate::params::UnitingGains;
use nalgebra::DMatrix;

/// The state (z₁, z₂) of the cascade.
#[derive(Clone, Debug, PartialEq)]
pub struct CascadeState {
    /// z₁ = (s, ρ).
    pub upstream: UpstreamState,
    /// z₂ = (ξ̃, σ).
    pub downstream: DownstreamState,
}

impl CascadeState {
    /// A zero state for `dof` joints (also a buffer for derivatives).
    pub fn zeros(dof: usize) -> Self {
        Self {
            upstream: UpstreamState::zeros(dof),
            downstream: DownstreamState::zeros(dof),
        }
    }
}

/// The cascade (12): an upstream subsystem feeding its s into a downstream subsystem.
#[derive(Clone, Debug, PartialEq)]
pub struct Cascade<G1, G2> {
    upstream: Upstream<G2>,
    downstream: Downstream<G1>,
}

impl<G1: GlobalController, G2: GlobalController> Cascade<G1, G2> {
    /// Composes the two subsystems, upstream first.
    ///
    /// # Errors
    /// [`DofMismatch`] if the subsystems have different numbers of joints.
    // obligation: T3.cascade
    pub fn new(upstream: Upstream<G2>, downstream: Downstream<G1>) -> Result<Self, DofMismatch> {
        check_dof(
            "downstream subsystem",
            upstream.dof(),
            Some(downstream.dof()),
        )?;
        Ok(Self {
            upstream,
            downstream,
        })
    }

    /// The cascade of validated `gains` with the global controllers v_g1 and v_g2.
    ///
    /// # Errors
    /// [`DofMismatch`] if a global controller was made for another number of joints.
    pub fn from_gains(gains: &UnitingGains, g1: G1, g2: G2) -> Result<Self, DofMismatch> {
        Self::new(Upstream::new(gains, g2)?, Downstream::new(gains, g1)?)
    }

    /// The upstream subsystem.
    pub fn upstream(&self) -> &Upstream<G2> {
        &self.upstream
    }

    /// The downstream subsystem.
    pub fn downstream(&self) -> &Downstream<G1> {
        &self.downstream
    }

    /// The vector field (10a)–(10d) at M = `mass`, C = `coriolis`.
    ///
    /// # Errors
    /// As [`Upstream::derivative`] and [`Downstream::derivative`]; `out` may then be partly
    /// written.
    // obligation: C.closed-loop
    // obligation: T3.origin-equilibrium
    pub fn derivative(
        &self,
        mass: &DMatrix<f64>,
        coriolis: &DMatrix<f64>,
        state: &CascadeState,
        out: &mut CascadeState,
    ) -> Result<(), CascadeError> {
        self.upstream
            .derivative(mass, coriolis, &state.upstream, &mut out.upstream)?;
        self.downstream.derivative(
            &state.downstream,
            state.upstream.sliding(),
            &mut out.downstream,
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::{Input, StateError};
    use crate::global::NoGlobal;
    use crate::params::GainSpec;

    fn gains(dof: usize) -> crate::params::UnitingGains {
        GainSpec {
            k1: 1.0.into(),
            k2: 2.0.into(),
            k3: 1.0.into(),
            h1: 1.0.into(),
            h2: 2.0.into(),
            h3: 1.0.into(),
            sigma_bar: 1.0.into(),
            rho_bar: 1.0.into(),
        }
        .validate(dof)
        .unwrap()
    }

    fn cascade() -> Cascade<NoGlobal, NoGlobal> {
        Cascade::from_gains(&gains(2), NoGlobal, NoGlobal).unwrap()
    }

    /// `T2.gains`: the subsystems carry exactly the validated K1, H1 and windows, per joint.
    #[test]
    fn subsystems_keep_the_validated_gains() {
        let gains = GainSpec {
            k1: [3.0, 4.0].into(),
            k2: 2.0.into(),
            k3: 1.0.into(),
            h1: [5.0, 6.0].into(),
            h2: 2.0.into(),
            h3: 1.0.into(),
            sigma_bar: [0.1, 0.2].into(),
            rho_bar: [0.3, 0.4].into(),
        }
        .validate(2)
        .unwrap();
        let c = Cascade::from_gains(&gains, NoGlobal, NoGlobal).unwrap();
        assert_eq!(c.downstream().local_gain(), &[3.0, 4.0]);
        assert_eq!(c.downstream().windows(), gains.downstream_windows());
        assert_eq!(c.upstream().damping(), &[5.0, 6.0]);
        assert_eq!(c.upstream().windows(), gains.upstream_windows());
        assert_eq!((c.upstream().dof(), c.downstream().dof()), (2, 2));
    }

    /// `T3.cascade`: the sliding variable handed to the downstream (12b) is the upstream's s,
    /// and (10c) adds it to the downstream drift.
    #[test]
    fn the_downstream_is_driven_by_the_upstream_s() {
        let c = cascade();
        let mut z = CascadeState::zeros(2);
        z.upstream.s = vec![0.3, -0.2];
        z.downstream.xi_tilde = vec![0.5, 0.1];
        z.downstream.sigma = vec![1.0, 1.0];
        assert_eq!(z.upstream.sliding().as_slice(), &[0.3, -0.2]);
        let mut dz = CascadeState::zeros(2);
        let eye = DMatrix::identity(2, 2);
        c.derivative(&eye, &DMatrix::zeros(2, 2), &z, &mut dz)
            .unwrap();
        for j in 0..2 {
            let (e, sigma) = (z.downstream.xi_tilde[j], z.downstream.sigma[j]);
            let drift: f64 = c.downstream().drift(j, e, sigma);
            assert_eq!(dz.downstream.xi_tilde[j], drift + z.upstream.s[j]);
        }
    }

    #[test]
    fn global_controllers_for_other_joints_are_refused() {
        let gains = gains(3);
        let two = crate::global::GlobalSpec::Linear { gain: 1.0.into() }
            .build(crate::global::GlobalRole::Upstream, 2)
            .unwrap();
        let err = Cascade::from_gains(&gains, NoGlobal, two).unwrap_err();
        assert_eq!(
            err,
            DofMismatch {
                what: "upstream global controller",
                expected: 3,
                found: 2
            }
        );
    }

    #[test]
    fn bad_sizes_and_matrices_are_errors() {
        let c = cascade();
        let z = CascadeState::zeros(2);
        let mut dz = CascadeState::zeros(2);
        let eye = DMatrix::identity(2, 2);
        assert!(
            c.derivative(&eye, &DMatrix::zeros(2, 2), &z, &mut dz)
                .is_ok()
        );
        let err = c
            .derivative(&DMatrix::identity(3, 3), &DMatrix::zeros(2, 2), &z, &mut dz)
            .unwrap_err();
        assert!(matches!(
            err,
            CascadeError::State(StateError::WrongLength {
                input: Input::MassMatrix,
                ..
            })
        ));
        let err = c
            .derivative(&(-eye.clone()), &DMatrix::zeros(2, 2), &z, &mut dz)
            .unwrap_err();
        assert_eq!(err, CascadeError::NotPositiveDefinite);
        let mut bad = CascadeState::zeros(2);
        bad.downstream.sigma = vec![0.0];
        let err = c
            .derivative(&eye, &DMatrix::zeros(2, 2), &bad, &mut dz)
            .unwrap_err();
        assert!(err.to_string().contains("sigma"), "{err}");
    }
}
