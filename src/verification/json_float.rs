//! A float in a JSON report that survives the round trip: JSON has no number for ±∞ or NaN,
//! and serde_json writes them as `null`, which reads back as neither. A finite value is
//! written as a number; +∞, −∞ and NaN as the strings `"inf"`, `"-inf"` and `"NaN"`. Used
//! with `#[serde(with = "json_float")]` on the margins and horizons of the reports, where a
//! diverging wrong loop gives −∞, a case never judged +∞ and a case that could not be set up
//! NaN, and a merge of shards must tell them apart.

use serde::{Deserialize, Deserializer, Serializer, de};

/// Writes `x`: a number if finite, else `"inf"`, `"-inf"` or `"NaN"`.
pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    if x.is_finite() {
        s.serialize_f64(*x)
    } else if x.is_nan() {
        s.serialize_str("NaN")
    } else if *x > 0.0 {
        s.serialize_str("inf")
    } else {
        s.serialize_str("-inf")
    }
}

#[derive(Deserialize)]
#[serde(untagged)]
enum Written {
    Number(f64),
    Text(String),
}

/// Reads what [`serialize`] writes; any other string is an error.
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    match Written::deserialize(d)? {
        Written::Number(x) => Ok(x),
        Written::Text(t) => match t.as_str() {
            "inf" => Ok(f64::INFINITY),
            "-inf" => Ok(f64::NEG_INFINITY),
            "NaN" => Ok(f64::NAN),
            _ => Err(de::Error::custom(format!(
                "`{t}` is not a number, \"inf\", \"-inf\" or \"NaN\""
            ))),
        },
    }
}

#[cfg(test)]
mod tests {
    use serde::{Deserialize, Serialize};

    #[derive(Serialize, Deserialize)]
    struct Holder(#[serde(with = "super")] f64);

    fn round_trip(x: f64) -> (String, f64) {
        let text = serde_json::to_string(&Holder(x)).unwrap();
        let back: Holder = serde_json::from_str(&text).unwrap();
        (text, back.0)
    }

    #[test]
    fn every_float_survives_the_round_trip() {
        for x in [
            0.0,
            -0.0,
            1.5,
            -2.25e-300,
            f64::MAX,
            f64::MIN_POSITIVE / 4.0,
        ] {
            let (text, back) = round_trip(x);
            assert_eq!(back.to_bits(), x.to_bits(), "{x} as {text}");
        }
        assert_eq!(round_trip(f64::INFINITY), ("\"inf\"".into(), f64::INFINITY));
        assert_eq!(
            round_trip(f64::NEG_INFINITY),
            ("\"-inf\"".into(), f64::NEG_INFINITY)
        );
        let (text, back) = round_trip(f64::NAN);
        assert_eq!(text, "\"NaN\"");
        assert!(back.is_nan());
    }

    #[test]
    fn other_strings_and_null_are_refused() {
        assert!(serde_json::from_str::<Holder>("\"Infinity\"").is_err());
        assert!(serde_json::from_str::<Holder>("null").is_err());
    }
}
