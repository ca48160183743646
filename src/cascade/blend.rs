//! The convex combination of a local and a global action that both subsystems and the control
//! law use.

use num_dual::DualNum;

/// The uniting action −E·k·x + (1 − E)·g: the convex combination of a local proportional action
/// −k·x and a global action g with the window E as weight. It is (2a) (with g = 0), the drift of
/// (10c) and (6), and the feedback (9); implemented here once for all of them.
#[inline]
pub fn blend<D: DualNum<Primitive = f64> + Copy>(window: D, gain: f64, x: D, global: D) -> D {
    -(window * x * gain) + (-window + 1.0) * global
}
