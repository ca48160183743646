//! How a check judges: the running worst margin of one obligation with the integrator's slack,
//! and convergence on the grid of the integrator's steps (`proofs/verification.md`, "How the
//! checks judge").

use super::report::{CheckOptions, Outcome};
use crate::obligation::ObligationId;

/// The running worst margin of one obligation.
pub(super) struct Tracker {
    pub(super) outcome: Outcome,
    rel: f64,
    abs: f64,
}

impl Tracker {
    pub(super) fn new(id: ObligationId, options: &CheckOptions) -> Self {
        Self {
            outcome: Outcome {
                id,
                holds: true,
                inconclusive: false,
                margin: f64::INFINITY,
                at: 0.0,
                detail: String::new(),
            },
            rel: options.rel_slack,
            abs: options.abs_slack,
        }
    }

    /// Records `value ≤ bound` at time t.
    pub(super) fn bound(&mut self, t: f64, value: f64, bound: f64, what: impl FnOnce() -> String) {
        // A bound of +∞ (derived where a rate underflowed: no decay, no finite reach) holds
        // for every finite value; ∞/∞ must not make a NaN margin.
        let margin = if value.is_nan() || bound.is_nan() {
            f64::NEG_INFINITY
        } else if bound == f64::INFINITY {
            if value < f64::INFINITY {
                1.0
            } else {
                f64::NEG_INFINITY
            }
        } else {
            (bound - value + self.abs) / (bound.abs() + self.abs)
        };
        self.record(t, margin, || {
            format!("{}: {value:.6e} against {bound:.6e}", what())
        });
    }

    pub(super) fn record(&mut self, t: f64, margin: f64, what: impl FnOnce() -> String) {
        if margin.is_nan() || margin < -self.rel {
            self.outcome.holds = false;
        }
        if margin < self.outcome.margin || margin.is_nan() {
            self.outcome.margin = margin;
            self.outcome.at = t;
            self.outcome.detail = what();
        }
    }

    pub(super) fn fail(&mut self, t: f64, what: String) {
        self.outcome.holds = false;
        self.outcome.margin = f64::NEG_INFINITY;
        self.outcome.at = t;
        self.outcome.detail = what;
    }

    pub(super) fn finish(self) -> Outcome {
        let mut o = self.outcome;
        if o.margin == f64::INFINITY {
            o.margin = 1.0;
        }
        o
    }
}

/// One tracker per obligation of a list, in its order: what a check of several obligations
/// carries, looked up by ID.
pub(super) struct Trackers(Vec<Tracker>);

impl Trackers {
    pub(super) fn new(ids: &[ObligationId], options: &CheckOptions) -> Self {
        Self(ids.iter().map(|id| Tracker::new(*id, options)).collect())
    }

    /// The tracker of `id`.
    ///
    /// # Panics
    /// If `id` is not in the list the set was made from (a harness bug, caught by its tests).
    pub(super) fn get(&mut self, id: ObligationId) -> &mut Tracker {
        self.0
            .iter_mut()
            .find(|t| t.outcome.id == id)
            .unwrap_or_else(|| panic!("{id} is not tracked here"))
    }

    /// The smallest margin recorded so far, over every obligation.
    pub(super) fn worst_margin(&self) -> f64 {
        self.0
            .iter()
            .map(|t| t.outcome.margin)
            .fold(f64::INFINITY, f64::min)
    }

    /// The outcomes, in the list's order.
    pub(super) fn finish(self) -> Vec<Outcome> {
        self.0.into_iter().map(Tracker::finish).collect()
    }
}

/// Which tolerance balls one sample is inside.
#[derive(Clone, Copy)]
pub(super) struct Inside {
    pub(super) all: bool,
    pub(super) upstream: bool,
    pub(super) rho: bool,
}

/// Tracks since when a condition holds (`None` while it does not), and the sample before
/// that (the last one outside, or −∞ if it held from the start).
pub(super) struct Since(pub(super) Option<f64>, f64, f64);

impl Default for Since {
    fn default() -> Self {
        Self(None, f64::NEG_INFINITY, f64::NEG_INFINITY)
    }
}

impl Since {
    pub(super) fn update(&mut self, t: f64, inside: bool) {
        match (inside, self.0) {
            (true, Some(_)) => {}
            (true, None) => {
                self.0 = Some(t);
                self.1 = self.2;
            }
            (false, _) => self.0 = None,
        }
        self.2 = t;
    }

    /// Whether it holds at the first sample at or after `horizon` and from then on: the
    /// samples resolve no finer.
    fn by(&self, horizon: f64) -> bool {
        self.0.is_some() && self.1 < horizon
    }
}

/// Records a convergence: inside from the first sample at or after `horizon` on, still inside
/// at the end (`end`, where the run stopped), and inside *for good*: either `certified` (the
/// bounds derived from the state at the end keep it inside, [`super::envelope::Envelope::confines`])
/// or the run reached the horizon (from where the envelopes of t = 0 are inside for good).
/// Inconclusive if not inside at an end before the horizon (the budget ran out), or inside but
/// neither certified nor at the horizon. A horizon of +∞ (none derived: a rate underflowed)
/// is never a failure: the case is inconclusive unless certified.
pub(super) fn convergence(
    tracker: &mut Tracker,
    since: &Since,
    horizon: f64,
    end: f64,
    certified: bool,
    what: &str,
) {
    // A check that already failed (a bound, or the integrator) stays failed with its own
    // detail: an inconclusive convergence must not hide it.
    if !tracker.outcome.holds {
        return;
    }
    let inconclusive = |tracker: &mut Tracker, detail: String| {
        tracker.outcome.inconclusive = true;
        tracker.outcome.at = end;
        tracker.outcome.detail = detail;
    };
    match since.0 {
        Some(t) if since.by(horizon) => {
            if !(certified || end >= horizon) {
                return inconclusive(
                    tracker,
                    format!(
                        "{what} inside the tolerance from t = {t} s, not yet certified to stay when the run ended at t = {end} s (derived horizon {horizon} s)"
                    ),
                );
            }
            let slack = if horizon.is_infinite() {
                1.0
            } else if horizon > 0.0 {
                ((horizon - t) / horizon).max(0.0)
            } else {
                1.0
            };
            tracker.record(t, slack, || {
                format!("{what} inside the tolerance from t = {t} s, derived horizon {horizon} s")
            });
        }
        Some(t) => tracker.fail(
            t,
            format!(
                "{what} entered the tolerance at t = {t} s, after the derived horizon {horizon} s"
            ),
        ),
        None if end < horizon => inconclusive(
            tracker,
            format!(
                "{what} not yet inside the tolerance when the budget ended at t = {end} s (derived horizon {horizon} s)"
            ),
        ),
        None => tracker.fail(
            end,
            format!("{what} not inside the tolerance at the derived horizon {horizon} s"),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obligation::{T2_UGAS, T2_UGB};

    /// The outcome of `convergence` on a fresh `T2.ugas` tracker with the default options.
    fn judged(since: &Since, horizon: f64, end: f64, certified: bool) -> Outcome {
        let mut t = Tracker::new(T2_UGAS, &CheckOptions::default());
        convergence(&mut t, since, horizon, end, certified, "x");
        t.finish()
    }

    /// `T2.ugb`: a bound of +∞ (no finite reach derived) holds for every finite value and is
    /// never a NaN margin; a NaN or infinite value fails it; a finite bound judges as before.
    #[test]
    fn an_infinite_bound_holds_for_finite_values() {
        let options = CheckOptions::default();
        let mut t = Tracker::new(T2_UGB, &options);
        t.bound(0.0, 1e300, f64::INFINITY, || "finite".into());
        assert!(t.outcome.holds && t.outcome.margin == 1.0);
        t.bound(0.0, 1.0, 2.0, || "finite bound".into());
        assert!(t.outcome.holds && t.outcome.margin < 1.0);
        for bad in [f64::INFINITY, f64::NAN] {
            let mut t = Tracker::new(T2_UGB, &options);
            t.bound(0.0, bad, f64::INFINITY, || "bad".into());
            assert!(!t.outcome.holds && t.outcome.margin == f64::NEG_INFINITY);
        }
    }

    /// The margin of `value ≤ bound` is (bound − value + abs)/(|bound| + abs), a NaN on either
    /// side is −∞ (never a NaN margin), and the check fails only below −rel: a margin of
    /// exactly −rel is within the slack.
    #[test]
    fn a_bound_is_judged_by_its_relative_margin_and_the_slack() {
        let options = CheckOptions::default();
        let (rel, abs) = (options.rel_slack, options.abs_slack);
        let mut t = Tracker::new(T2_UGB, &options);
        t.bound(0.0, 1.0, 2.0, || "x".into());
        assert_eq!(t.outcome.margin, (1.0 + abs) / (2.0 + abs));
        for (value, bound) in [(f64::NAN, 1.0), (1.0, f64::NAN)] {
            let mut t = Tracker::new(T2_UGB, &options);
            t.bound(0.0, value, bound, || "x".into());
            assert!(!t.outcome.holds && t.outcome.margin == f64::NEG_INFINITY);
        }
        let mut t = Tracker::new(T2_UGB, &options);
        t.record(0.0, -rel, || "on the slack".into());
        assert!(t.outcome.holds, "a margin of -rel is within the slack");
        t.record(0.0, -rel * (1.0 + 1e-9), || "past it".into());
        assert!(!t.outcome.holds);
    }

    /// The worst margin is kept with the first time it is attained and its detail; a tracker
    /// with nothing recorded finishes with margin 1; `fail` is −∞ at its time, with its detail.
    #[test]
    fn the_worst_margin_is_the_first_attained() {
        let options = CheckOptions::default();
        let mut t = Tracker::new(T2_UGB, &options);
        t.record(1.0, 0.5, || "first".into());
        t.record(2.0, 0.5, || "tie".into());
        t.record(3.0, 0.7, || "better".into());
        assert_eq!((t.outcome.at, t.outcome.detail.as_str()), (1.0, "first"));
        assert_eq!(t.finish().margin, 0.5);
        assert_eq!(Tracker::new(T2_UGB, &options).finish().margin, 1.0);
        let mut t = Tracker::new(T2_UGB, &options);
        t.record(1.0, 0.5, || "fine".into());
        t.fail(4.0, "broke".into());
        let o = t.finish();
        assert!(!o.holds && o.margin == f64::NEG_INFINITY);
        assert_eq!((o.at, o.detail.as_str()), (4.0, "broke"));
    }

    /// `Trackers` finds each obligation's own tracker, and its worst margin is the minimum over
    /// all of them.
    #[test]
    fn trackers_are_looked_up_by_id() {
        let options = CheckOptions::default();
        let mut set = Trackers::new(&[T2_UGAS, T2_UGB], &options);
        assert_eq!(set.worst_margin(), f64::INFINITY);
        set.get(T2_UGB).record(0.0, 0.25, || "ugb".into());
        set.get(T2_UGAS).record(0.0, 0.75, || "ugas".into());
        assert_eq!(set.worst_margin(), 0.25);
        let outcomes = set.finish();
        assert_eq!(
            outcomes
                .iter()
                .map(|o| (o.id, o.margin))
                .collect::<Vec<_>>(),
            vec![(T2_UGAS, 0.75), (T2_UGB, 0.25)]
        );
    }

    /// "By the horizon" is on the samples' grid: inside from a sample whose predecessor (the
    /// last one outside) is before the horizon. One outside at the horizon itself, or after,
    /// is late, and a late entry fails the convergence with its time.
    #[test]
    fn by_the_horizon_means_the_last_sample_outside_is_before_it() {
        let mut since = Since::default();
        assert!(!since.by(f64::INFINITY), "never inside");
        since.update(0.0, false);
        since.update(3.0, false);
        since.update(4.0, true);
        assert!(since.by(3.5) && !since.by(3.0) && !since.by(2.0));
        let mut from_start = Since::default();
        from_start.update(0.0, true);
        assert!(from_start.by(0.0));
        let o = judged(&since, 2.0, 10.0, true);
        assert!(!o.holds && o.at == 4.0, "{o:?}");
        assert!(o.detail.contains("after the derived horizon 2 s"), "{o:?}");
        // Inside by the horizon: the slack left, (horizon − t)/horizon.
        let o = judged(&since, 8.0, 10.0, true);
        assert!(o.holds && !o.inconclusive && o.margin == 0.5, "{o:?}");
        // A horizon of 0 (inside from the start): the whole slack, 1.
        let o = judged(&from_start, 0.0, 10.0, true);
        assert!(o.holds && o.margin == 1.0, "{o:?}");
    }

    /// Never inside: inconclusive while the run ended before the horizon, failed once it
    /// reached it (at the horizon itself too: the convergence was due there).
    #[test]
    fn never_inside_fails_from_the_horizon_on() {
        let mut outside = Since::default();
        outside.update(0.0, false);
        outside.update(3.0, false);
        for (end, fails) in [(2.9, false), (3.0, true), (10.0, true)] {
            let o = judged(&outside, 3.0, end, false);
            assert_eq!(
                (o.holds, o.inconclusive),
                (!fails, !fails),
                "end {end}: {o:?}"
            );
            if fails {
                assert!(o.margin == f64::NEG_INFINITY && o.at == end, "{o:?}");
            }
        }
    }

    /// `T2.ugas`: a convergence with no finite horizon is inconclusive unless certified, and
    /// never a NaN margin.
    #[test]
    fn an_infinite_horizon_is_inconclusive_unless_certified() {
        let mut since = Since::default();
        since.update(0.0, false);
        since.update(1.0, true);
        for (certified, inconclusive) in [(false, true), (true, false)] {
            let o = judged(&since, f64::INFINITY, 5.0, certified);
            assert!(
                o.holds && o.inconclusive == inconclusive && !o.margin.is_nan(),
                "{o:?}"
            );
        }
        let o = judged(&Since::default(), f64::INFINITY, 5.0, false);
        assert!(o.holds && o.inconclusive, "{o:?}");
        // Inside before a finite horizon but stopped before it uncertified: inconclusive; at
        // or after the horizon: held.
        for (end, inconclusive) in [(2.0, true), (3.0, false)] {
            let o = judged(&since, 3.0, end, false);
            assert!(o.holds && o.inconclusive == inconclusive, "{o:?}");
        }
    }
}
