//! The proof obligations by ID, as constants, so that code naming one (a check reporting its
//! outcome, a list of what a harness checks) fails to compile on a typo. The register
//! `proofs/register.toml` is their documentation (statement, tier, proof, code, tests), and
//! `tests/register.rs` checks that the two list the same IDs, in the same order.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

/// An obligation ID (`T2.ugas`, `L4.decrease`): an ID of the form Prefix.name, a key of `proofs/register.toml`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ObligationId(&'static str);

impl ObligationId {
    /// The ID as written in the register.
    pub const fn as_str(self) -> &'static str {
        self.0
    }

    /// The registered obligation with this ID, if any.
    pub fn find(id: &str) -> Option<ObligationId> {
        ALL.iter().copied().find(|o| o.0 == id)
    }
}

impl fmt::Display for ObligationId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // `pad`, not `write_str`: a table's `{:<20}` aligns the IDs.
        f.pad(self.0)
    }
}

impl Serialize for ObligationId {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.0)
    }
}

/// Reads an ID of the register; any other string is an error naming it (a report of another
/// version of the crate).
impl<'de> Deserialize<'de> for ObligationId {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let id = String::deserialize(d)?;
        ObligationId::find(&id)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown obligation ID `{id}`")))
    }
}

impl PartialEq<&str> for ObligationId {
    fn eq(&self, other: &&str) -> bool {
        self.0 == *other
    }
}

macro_rules! obligations {
    ($($(#[$doc:meta])* $name:ident = $id:literal;)*) => {
        $($(#[$doc])* pub const $name: ObligationId = ObligationId($id);)*
        /// Every obligation, in the order of the register.
        pub const ALL: &[ObligationId] = &[$($name),*];
    };
}

obligations! {
    /// Theorem 1.
    T1_GAINS = "T1.gains";
    /// Theorem 1 (proof deferred to \[10\]).
    T1_ERROR_MONOTONE = "T1.error-monotone";
    /// Theorem 1 (proof deferred to \[10\]).
    T1_SIGMA_BOUND = "T1.sigma-bound";
    /// Theorem 1.
    T1_GAS = "T1.gas";
    /// Theorem 1, Section II.
    T1_NECESSITY = "T1.necessity";
    /// (2b), (10b), (10d); a convention of this crate (docs/guide.md, Conventions).
    W_ZERO_EQUILIBRIUM = "W.zero-equilibrium";
    /// (3), (5).
    W_WINDOW = "W.window";
    /// (3), (5).
    W_PARTIALS = "W.partials";
    /// (2b), (10b), (10d).
    W_UPDATE = "W.update";
    /// Section IV-A.
    G_SLOPE = "G.slope";
    /// Theorem 2.
    T2_GAINS = "T2.gains";
    /// Theorem 2, (3), (5).
    T2_WIDTHS = "T2.widths";
    /// Theorem 2.
    T2_SECTOR_G1 = "T2.sector-g1";
    /// Theorem 2, (17).
    T2_SECTOR_G2 = "T2.sector-g2";
    /// Appendix I, Theorem 2.
    T2_LIPSCHITZ = "T2.lipschitz";
    /// Lemma 4, (16), footnote 2.
    T2_INERTIA_BOUNDS = "T2.inertia-bounds";
    /// Section III, (4).
    M_SPD = "M.spd";
    /// Section III, (4), (17).
    M_PASSIVITY = "M.passivity";
    /// (6)-(9).
    C_LAW = "C.law";
    /// (7) and the sentence after it.
    C_REFERENCE_ACCELERATION = "C.reference-acceleration";
    /// (10).
    C_CLOSED_LOOP = "C.closed-loop";
    /// a requirement of this crate (README, docs/guide.md: the control loop).
    C_NO_ALLOC = "C.no-alloc";
    /// a requirement of this crate (docs/guide.md: the control loop).
    C_CHECKED_DOOR = "C.checked-door";
    /// Theorem 3 \[16\], (12).
    T3_CASCADE = "T3.cascade";
    /// Lemma 1 (replaced, errata E7).
    L1_ERROR_BOUND = "L1.error-bound";
    /// Lemma 1 (replaced, errata E7).
    L1_SIGMA_CEILING = "L1.sigma-ceiling";
    /// Lemma 2.
    L2_ZERO_GAS = "L2.zero-gas";
    /// Lemma 3.
    L3_RHO_CEILING = "L3.rho-ceiling";
    /// Lemma 3.
    L3_CONVERGING_INPUT = "L3.converging-input";
    /// Lemma 3.
    L3_NECESSITY = "L3.necessity";
    /// Lemma 4, (16), (17).
    L4_DECREASE = "L4.decrease";
    /// Lemma 4, (18).
    L4_UNIFORM_C = "L4.uniform-c";
    /// Proof of Theorem 2, (14).
    T2_UPSTREAM_UGAS = "T2.upstream-ugas";
    /// Proof of Theorem 2.
    T2_UGB = "T2.ugb";
    /// Theorem 2.
    T2_UGAS = "T2.ugas";
    /// Lemma 4, (17) (passivity property).
    M_SKEW = "M.skew";
    /// Section III, (4).
    M_CHRISTOFFEL = "M.christoffel";
    /// Lemma 4, (16), footnote 2.
    M_EIGEN_BOUNDS = "M.eigen-bounds";
    /// Theorem 1 (proof deferred to \[10\]).
    T1_STABILITY = "T1.stability";
    /// (2b), (10b), (10d).
    W_RATE = "W.rate";
    /// Section III, footnote 1.
    M_JOINT_SPACE = "M.joint-space";
    /// Appendix I, (10), (12).
    T3_ORIGIN_EQUILIBRIUM = "T3.origin-equilibrium";
    /// Lemma 3.
    L3_ASYMPTOTIC_GAIN = "L3.asymptotic-gain";
    /// Lemma 3.
    L3_ISS = "L3.iss";
    /// Lemma 4, (16), (17).
    L4_UGB = "L4.ugb";
    /// Lemma 4, (18) ([20, Theorem 4.9]).
    L4_EXPONENTIAL = "L4.exponential";
    /// Lemma 4; used in place of Lemma 1's bounded input (errata E7).
    L4_INTEGRABLE = "L4.integrable";
    /// (5); errata E1.
    E1_RHO_BAR_SQUARED = "E1.rho-bar-squared";
    /// Section IV-A; errata E2.
    E2_TANH_SATURATION = "E2.tanh-saturation";
    /// (7); errata E3.
    E3_REFERENCE_VELOCITY = "E3.reference-velocity";
    /// after (7); errata E4.
    E4_REFERENCE_ACCELERATION = "E4.reference-acceleration";
    /// Section IV-A; errata E5.
    E5_SEPARATE_BOUNDS = "E5.separate-bounds";
    /// Theorem 2, (3), (5), Appendix I; errata E6.
    E6_IMPLICIT_HYPOTHESES = "E6.implicit-hypotheses";
    /// Lemma 1, proof of Theorem 2; errata E7.
    E7_EXPLICIT_BOUNDS = "E7.explicit-bounds";
    /// Lemma 2, Theorem 3; errata E8.
    E8_AUTONOMOUS_UGAS = "E8.autonomous-ugas";
    /// Lemma 4, (18); errata E9.
    E9_EXPLICIT_C = "E9.explicit-c";
    /// Lemma 4, (16)-(18).
    T2_RATE_BOUND = "T2.rate-bound";
    /// Lemma 1, (10c).
    L1_ERROR_ENVELOPE = "L1.error-envelope";
    /// Theorem 2 (uniform attractivity, made explicit).
    T2_HORIZON = "T2.horizon";
    /// A requirement of this crate: the windows E = exp(−V) (3), (5) and the exact update.
    F_EXP = "F.exp";
    /// Section IV-A, the smooth saturation (erratum E2).
    F_TANH = "F.tanh";
    /// A requirement of this crate: the joint transforms X_J(q) of every recursion.
    F_SINCOS = "F.sincos";
    /// (3), (5).
    F_WINDOW_ENERGY = "F.window-energy";
    /// (17); a requirement of this crate (the monitors' verdicts are statements about the reals).
    F_MONITOR_ROUNDING = "F.monitor-rounding";
    /// Lemma 4, (16), footnote 2: the constants of `T2.inertia-bounds`, estimated.
    D_SAMPLED_BOUNDS = "D.sampled-bounds";
    /// (17) on the law's output; a check of the code.
    C_FEEDBACK_SECTOR = "C.feedback-sector";
    /// The zero-order-hold loop a robot runs.
    C_SAMPLED_LOOP = "C.sampled-loop";
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_are_unique_and_found_by_name() {
        let mut seen = std::collections::BTreeSet::new();
        for id in ALL {
            assert!(seen.insert(id.as_str()), "{id} twice");
            assert_eq!(ObligationId::find(id.as_str()), Some(*id));
        }
        assert_eq!(ObligationId::find("T2.nonexistent"), None);
        assert_eq!(T2_UGAS, "T2.ugas");
        assert_eq!(
            serde_json::to_string(&L4_DECREASE).unwrap(),
            "\"L4.decrease\""
        );
    }

    #[test]
    fn ids_take_the_width_of_a_table_column() {
        assert_eq!(format!("[{:<12}]", T2_UGAS), "[T2.ugas     ]");
        assert_eq!(format!("[{:>9}]", T2_UGAS), "[  T2.ugas]");
    }

    #[test]
    fn ids_read_back_and_unknown_ones_are_refused() {
        for id in ALL {
            let text = serde_json::to_string(id).unwrap();
            assert_eq!(serde_json::from_str::<ObligationId>(&text).unwrap(), *id);
        }
        let e = serde_json::from_str::<ObligationId>("\"no-such-id\"").unwrap_err();
        assert!(
            e.to_string().contains("unknown obligation ID `no-such-id`"),
            "{e}"
        );
    }
}
