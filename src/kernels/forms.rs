//! Which form of the crate's hot loops runs: the baseline form (x86-64's SSE2, two f64 lanes;
//! NEON elsewhere) or, where the CPU has AVX2, the same source compiled with AVX2 (four lanes,
//! three-operand instructions). The choice is made at run time, per call; both forms give the
//! same bits (no FMA is formed and no operation reordered), so it changes the time only.
//!
//! The forms: the recursions of [`crate::dynamics::wide`] (the fused passivity torque, RNEA,
//! ABA, CRBA) and the control step's law and window update
//! ([`UnitingController::step`](crate::UnitingController::step),
//! [`UnitingController::evaluate`](crate::UnitingController::evaluate)), whose passes take
//! the joints in chunks of four in the AVX2 form and of two in the baseline form (the
//! saturations' tanh in chunks of four in both: at two the compiler leaves it scalar on SSE2).

use std::sync::atomic::{AtomicBool, Ordering};

/// Whether this CPU has AVX2, so that the functions with an AVX2 form run it (the
/// standard library's detection, cached after the first call). False off x86-64.
#[inline]
pub fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Set by [`set_baseline_only`].
static BASELINE_ONLY: AtomicBool = AtomicBool::new(false);

/// Makes every function of the crate that has an AVX2 form run its baseline form instead
/// (`true`), or again its AVX2 form where the CPU has it (`false`, the default): the
/// recursions of [`crate::dynamics::wide`] and the control step's law
/// ([`UnitingController::step`](crate::UnitingController::step) and `evaluate`). Process-wide.
///
/// Both forms give the same bits, so this changes no result; it is there to check that claim
/// on the machine at hand (`tests/law_wide.rs`, `tests/dynamics_wide.rs`) and to time the
/// baseline form where the CPU has AVX2.
pub fn set_baseline_only(baseline_only: bool) {
    BASELINE_ONLY.store(baseline_only, Ordering::Relaxed);
}

/// Whether the functions with an AVX2 form run it: [`has_avx2`] and not
/// [`set_baseline_only`]`(true)`.
#[inline]
pub fn runs_avx2() -> bool {
    has_avx2() && !BASELINE_ONLY.load(Ordering::Relaxed)
}
