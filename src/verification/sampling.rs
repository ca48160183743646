//! The sampling terms of the per-sample checks: what M's eigenvalues and the sliding variable
//! can do between two samples of the integrated path, so that a bound derived for the
//! continuous path is checked against the continuous path and not only at the samples
//! (`proofs/verification.md`, "Bounds over the continuous path (the sampling terms)").

use super::envelope::InertiaRange;

/// M's eigenvalue range over the path between two samples `tau` apart, from the ranges at its
/// ends (`here`, `before`) and the largest |Ṁ| = |C + Cᵀ| at them, `mdot`: |dλ/dt| ≤ |Ṁ|
/// (Weyl), so every eigenvalue stays within ½τ·|Ṁ| of the mean of its end values. Where that
/// lower bound is not positive, half the smaller end minimum stands in for it (M stays
/// positive definite on the path). Never narrower than `here`.
pub(crate) fn path_range(
    here: InertiaRange,
    before: InertiaRange,
    tau: f64,
    mdot: f64,
) -> InertiaRange {
    let widen = 0.5 * tau * mdot;
    let min = 0.5 * (here.min + before.min) - widen;
    InertiaRange {
        min: if min > 0.0 {
            min
        } else {
            0.5 * here.min.min(before.min)
        },
        max: 0.5 * (here.max + before.max) + widen,
    }
    .union(here)
}

/// The range the envelope must be built on once `path` has been seen, if `path` leaves
/// `range` (`None` if it stays inside, edges included: the envelope is then unchanged).
pub(crate) fn widened(range: InertiaRange, path: InertiaRange) -> Option<InertiaRange> {
    (path.min < range.min || path.max > range.max).then(|| range.union(path))
}

/// How far |s| can reach over a step and how fast it can move there: |s| ≤ reach =
/// √(2U(t_{k−1})/λ_m) (U does not grow over the step), and by (10a) |ṡ| ≤ (|C| + slope)|s|/λ_m,
/// with `coriolis` the larger |C| at the step's ends and `slope` the largest of H1ᵢ and v_g2's
/// slopes. Returns (reach, rate).
pub(crate) fn sliding_reach(
    storage_before: f64,
    lambda_min: f64,
    coriolis: f64,
    slope: f64,
) -> (f64, f64) {
    let reach = (2.0 * storage_before / lambda_min).sqrt();
    (reach, (coriolis + slope) * reach / lambda_min)
}

/// The largest |sᵢ| over a step of length `tau` from |sᵢ| at its ends: at most the mean of
/// the end values plus half the step times `rate`, and at most `reach` (`sliding_reach`).
pub(crate) fn step_excursion(now: f64, before: f64, tau: f64, rate: f64, reach: f64) -> f64 {
    (0.5 * (now + before + tau * rate)).min(reach)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn range(min: f64, max: f64) -> InertiaRange {
        InertiaRange { min, max }
    }

    /// The mean of the ends widened by ½τ|Ṁ| on both sides, never narrower than the range
    /// here; the stand-in minimum where the widened one is not positive, at 0 exactly too.
    #[test]
    fn the_path_range_is_the_widened_mean_of_its_ends() {
        // widen = ½·0.1·5 = 0.25: [1.5 − 0.25, 3.5 + 0.25], then the union with [1, 3].
        assert_eq!(
            path_range(range(1.0, 3.0), range(2.0, 4.0), 0.1, 5.0),
            range(1.0, 3.75)
        );
        // Here above before: the widened mean is below here's minimum.
        assert_eq!(
            path_range(range(2.0, 4.0), range(1.0, 3.0), 0.1, 5.0),
            range(1.25, 4.0)
        );
        // No time or no |Ṁ|: the mean, joined with here.
        assert_eq!(
            path_range(range(2.0, 4.0), range(1.0, 3.0), 0.0, 5.0),
            range(1.5, 4.0)
        );
        assert_eq!(
            path_range(range(2.0, 4.0), range(1.0, 3.0), 0.1, 0.0),
            range(1.5, 4.0)
        );
        // widen = ½·1·3 = 1.5 = the mean minimum: 0 is not positive, half of 1 stands in.
        assert_eq!(
            path_range(range(2.0, 4.0), range(1.0, 3.0), 1.0, 3.0),
            range(0.5, 5.0)
        );
        // widen 2.5: negative, the same stand-in, from the smaller end.
        assert_eq!(
            path_range(range(1.0, 4.0), range(2.0, 3.0), 1.0, 5.0),
            range(0.5, 6.0)
        );
        // The stand-in is half the smaller minimum (0.25 here), not its inverse's half: with
        // a minimum of 1, as above, the two agree.
        assert_eq!(
            path_range(range(2.0, 4.0), range(0.5, 3.0), 1.0, 5.0),
            range(0.25, 6.0)
        );
    }

    /// A path inside the range, edges included, leaves the envelope; one leaving it on either
    /// side or both gives the union.
    #[test]
    fn the_range_widens_only_when_the_path_leaves_it() {
        let r = range(1.0, 3.0);
        assert_eq!(widened(r, range(1.5, 2.5)), None);
        assert_eq!(widened(r, r), None);
        assert_eq!(widened(r, range(0.5, 2.0)), Some(range(0.5, 3.0)));
        assert_eq!(widened(r, range(2.0, 3.5)), Some(range(1.0, 3.5)));
        assert_eq!(widened(r, range(0.5, 3.5)), Some(range(0.5, 3.5)));
    }

    /// reach = √(2U/λ_m), rate = (|C| + slope)·reach/λ_m; the excursion is the mean of the
    /// ends plus ½τ·rate, capped at reach.
    #[test]
    fn the_sliding_reach_and_excursion_are_their_formulas() {
        // U = 8, λ_m = 4: reach = 2; rate = (1 + 3)·2/4 = 2.
        assert_eq!(sliding_reach(8.0, 4.0, 1.0, 3.0), (2.0, 2.0));
        assert_eq!(sliding_reach(8.0, 4.0, 0.0, 3.0), (2.0, 1.5));
        assert_eq!(sliding_reach(0.0, 4.0, 1.0, 3.0), (0.0, 0.0));
        // ½(0.4 + 0.2 + 0.1·2) = 0.4 below the reach; capped where it is above.
        assert!((step_excursion(0.4, 0.2, 0.1, 2.0, 2.0) - 0.4).abs() < 1e-15);
        assert_eq!(step_excursion(0.4, 0.2, 0.1, 2.0, 0.35), 0.35);
        assert_eq!(step_excursion(0.4, 0.2, 0.0, 2.0, 2.0), 0.30000000000000004);
    }
}
