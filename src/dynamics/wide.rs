//! The f64 recursions compiled a second time for AVX2, and the one to run chosen at run time.
//!
//! The crate is built for the x86-64 baseline (SSE2: two f64 lanes). Where the CPU has AVX2,
//! the same source compiled with it runs faster (wider vectors, three-operand instructions):
//! the fused passivity torque of the control step, RNEA, ABA (the simulated plant) and CRBA
//! (the monitors). The results are the same bits. Neither form contracts a multiplication and
//! an addition into an FMA (Rust never does so unasked), and vectorizing does not reorder a
//! floating-point operation, so both compute every value by the same IEEE operations in the
//! same order (`tests/dynamics_wide.rs` compares them bit for bit).
//!
//! [`TreeModel`]'s f64 entry points (the [`RobotModel`](crate::model::RobotModel) and
//! [`ForwardDynamics`](crate::model::ForwardDynamics) methods, `inverse_dynamics`,
//! `forward_dynamics`) call these; [`super::algorithms`] stays the baseline form, generic over
//! the scalar. The control step's law has an AVX2 form too, chosen the same way
//! ([`crate::kernels::forms`], re-exported here).

use super::algorithms;
use super::{TreeModel, TreeWorkspace};
use nalgebra::DMatrix;

pub use crate::kernels::forms::{has_avx2, runs_avx2, set_baseline_only};

/// One recursion twice: `$name` runs `$avx2` where [`runs_avx2`], else the baseline `$body`.
macro_rules! dispatched {
    ($(#[$doc:meta])* $name:ident, $avx2:ident, $body:path, ($($arg:ident: $ty:ty),*)) => {
        $(#[$doc])*
        #[inline]
        pub fn $name(model: &TreeModel<f64>, ws: &mut TreeWorkspace<f64>, $($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            if runs_avx2() {
                // SAFETY: the function's one requirement is a CPU with AVX2, detected here.
                unsafe { $avx2(model, ws, $($arg),*) };
                return;
            }
            $body(model, ws, $($arg),*);
        }

        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2")]
        fn $avx2(model: &TreeModel<f64>, ws: &mut TreeWorkspace<f64>, $($arg: $ty),*) {
            $body(model, ws, $($arg),*);
        }
    };
}

/// [`super::algorithms::passivity_torque`] on f64, the same bits, with AVX2 where the CPU has
/// it.
///
/// # Panics
/// As `algorithms::passivity_torque`: if a slice is shorter than `model.dof()` or the
/// workspace is too small.
#[inline]
pub fn passivity_torque(
    model: &TreeModel<f64>,
    ws: &mut TreeWorkspace<f64>,
    q: &[f64],
    v: &[f64],
    v_r: &[f64],
    a_r: &[f64],
    tau: &mut [f64],
) {
    #[cfg(target_arch = "x86_64")]
    if runs_avx2() {
        // SAFETY: the function's one requirement is a CPU with AVX2, detected here.
        unsafe {
            match model.joints.len() {
                1 => passivity_torque_avx2::<1>(model, ws, q, v, v_r, a_r, tau),
                2 => passivity_torque_avx2::<2>(model, ws, q, v, v_r, a_r, tau),
                _ => passivity_torque_avx2::<RUN_TIME_COUNT>(model, ws, q, v, v_r, a_r, tau),
            }
        }
        return;
    }
    algorithms::passivity_torque(model, ws, q, v, v_r, a_r, tau);
}

/// The `N` of [`passivity_torque_avx2`] that reads the joint count at run time.
#[cfg(target_arch = "x86_64")]
const RUN_TIME_COUNT: usize = 0;

/// The fused torque in AVX2, over `N` joints, or over `model.dof()` for [`RUN_TIME_COUNT`].
///
/// One and two joints run with the count a literal: the loops over the bodies unrolled, 116
/// fewer instructions a control step on one joint and 73 on two (`docs/performance.md`). Each
/// `N` is a function of its own, so that the general form compiles as it did: with a match on
/// the count inside it, the ur5's torque took 74 more instructions. At three joints a literal
/// count took 19 more.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn passivity_torque_avx2<const N: usize>(
    model: &TreeModel<f64>,
    ws: &mut TreeWorkspace<f64>,
    q: &[f64],
    v: &[f64],
    v_r: &[f64],
    a_r: &[f64],
    tau: &mut [f64],
) {
    let n = if N == RUN_TIME_COUNT {
        model.joints.len()
    } else {
        N
    };
    algorithms::passivity_torque_with_count(model, ws, n, q, v, v_r, a_r, tau);
}

dispatched!(
    /// [`super::algorithms::rnea`] on f64, the same bits, with AVX2 where the CPU has it.
    ///
    /// # Panics
    /// As `algorithms::rnea`.
    rnea,
    rnea_avx2,
    algorithms::rnea,
    (q: &[f64], v: &[f64], a: &[f64], tau: &mut [f64])
);

dispatched!(
    /// [`super::algorithms::aba`] on f64, the same bits, with AVX2 where the CPU has it.
    ///
    /// # Panics
    /// As `algorithms::aba`.
    aba,
    aba_avx2,
    algorithms::aba,
    (q: &[f64], v: &[f64], tau: &[f64], a: &mut [f64])
);

dispatched!(
    /// [`super::algorithms::crba`] on f64, the same bits, with AVX2 where the CPU has it.
    ///
    /// # Panics
    /// As `algorithms::crba`.
    crba,
    crba_avx2,
    algorithms::crba,
    (q: &[f64], mass: &mut DMatrix<f64>)
);
