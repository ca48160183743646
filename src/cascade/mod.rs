//! The closed loop (10) as a cascade (12) of two typed subsystems.
//!
//! ```text
//! upstream   z₁ = (s, ρ):   M ṡ = −(C + E_ρ H1) s + (I − E_ρ) v_g2(s)        (10a)
//!                           ρ̇ = (H3 − E_ρ H2) ρ                               (10b)
//! downstream z₂ = (ξ̃, σ):  ξ̃̇ = −E_σ K1 ξ̃ + (I − E_σ) v_g1(ξ̃) + s          (10c)
//!                           σ̇ = (K3 − E_σ K2) σ                               (10d)
//! ```
//!
//! The upstream does not depend on z₂ except through time (M(ξ(t)), C(ξ(t), ξ̇(t))); the
//! downstream is driven by s alone (the selection G of (12b)). The types enforce this wiring:
//! [`Downstream::derivative`] takes a [`SlidingVariable`], which only [`UpstreamState::sliding`]
//! makes, and [`Cascade::new`] takes the upstream first and the downstream second. A slice of
//! numbers is not a sliding variable:
//!
//! ```compile_fail
//! use ava_control::cascade::{Downstream, DownstreamState, SlidingVariable};
//! use ava_control::global::NoGlobal;
//! fn wire(d: &Downstream<NoGlobal>, z2: &DownstreamState, out: &mut DownstreamState) {
//!     // The downstream's own error is not the upstream's s: this does not compile.
//!     let _ = d.derivative(z2, SlidingVariable(&z2.xi_tilde), out);
//! }
//! ```
//!
//! nor can the subsystems be swapped in the composition:
//!
//! ```compile_fail
//! use ava_control::cascade::{Cascade, Downstream, Upstream};
//! use ava_control::global::NoGlobal;
//! fn swap(u: Upstream<NoGlobal>, d: Downstream<NoGlobal>) {
//!     let _ = Cascade::new(d, u); // expected Upstream, found Downstream
//! }
//! ```
//!
//! while the right wiring does:
//!
//! ```
//! use ava_control::cascade::{Downstream, DownstreamState, UpstreamState};
//! use ava_control::global::NoGlobal;
//! fn wire(d: &Downstream<NoGlobal>, z1: &UpstreamState, z2: &DownstreamState,
//!         out: &mut DownstreamState) -> Result<(), ava_control::error::StateError> {
//!     d.derivative(z2, z1.sliding(), out)
//! }
//! ```

mod downstream;
mod upstream;

pub use downstream::{Downstream, DownstreamState, DownstreamTerms};
pub use upstream::{Upstream, UpstreamState, UpstreamTerms};

use crate::error::{DofMismatch, StateError, check_dof};
use crate::global::GlobalController;
use crate::params::UnitingGains;
use nalgebra::DMatrix;
use num_dual::DualNum;

/// The uniting action −E·k·x + (1 − E)·g: the convex combination of a local proportional action
/// −k·x and a global action g with the window E as weight. It is (2a) (with g = 0), the drift of
/// (10c) and (6), and the feedback (9); implemented here once for all of them.
pub fn blend<D: DualNum<Primitive = f64> + Copy>(window: D, gain: f64, x: D, global: D) -> D {
    -(window * x * gain) + (-window + 1.0) * global
}

/// Why a cascade vector field could not be evaluated.
#[derive(Clone, Debug, PartialEq)]
pub enum CascadeError {
    /// A state, matrix or buffer has the wrong size or a non-finite entry.
    State(StateError),
    /// The inertia matrix is not positive definite.
    NotPositiveDefinite,
}

impl std::fmt::Display for CascadeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CascadeError::State(e) => e.fmt(f),
            CascadeError::NotPositiveDefinite => {
                write!(f, "the inertia matrix is not positive definite")
            }
        }
    }
}

impl std::error::Error for CascadeError {}

impl From<StateError> for CascadeError {
    fn from(e: StateError) -> Self {
        CascadeError::State(e)
    }
}

/// The sliding variable s as the input of the downstream subsystem; see the module docs.
#[derive(Clone, Copy, Debug)]
// obligation: T3.cascade
pub struct SlidingVariable<'a>(&'a [f64]);

impl SlidingVariable<'_> {
    /// The values of s.
    pub fn as_slice(&self) -> &[f64] {
        self.0
    }
}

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
    use crate::error::Input;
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
