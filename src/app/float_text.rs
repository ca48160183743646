//! The text of an f64 in `trajectory.csv`: the shortest decimal that reads back to the same
//! bits, in the notation of Rust's `{:?}` (`1.0`, `0.25`, `1e-5`, `1.5e16`, `NaN`, `inf`).
//!
//! Rust's `{:?}` costs about 900 instructions a number (Grisu with a Dragon fallback, through
//! `core::fmt`); a 10 s run of a six-joint arm at 1 kHz writes 600,000 of them, which was a
//! third of `ava simulate`'s time. Ryu finds the same shortest digits in about a quarter of
//! that. The two differ in notation only for 1e-5 ≤ |x| < 1e-4 (Ryu writes `0.00001`, Rust
//! `1e-5`), which is rewritten here; and in digits only where two shortest strings are
//! equally close to the value, where the two may pick different ones: both read back to the
//! same bits, and the text differs from `{:?}` there by one in its last digit
//! (`a_tie_reads_back_to_the_same_bits`).

/// Appends the text of `v` to `out` (see the module documentation); `digits` is scratch.
pub(crate) fn push_shortest(out: &mut Vec<u8>, v: f64, digits: &mut ryu::Buffer) {
    if !v.is_finite() {
        out.extend_from_slice(match v {
            f64::INFINITY => b"inf",
            f64::NEG_INFINITY => b"-inf",
            _ => b"NaN",
        });
        return;
    }
    let text = digits.format_finite(v).as_bytes();
    let magnitude = v.abs();
    if !(1e-5..1e-4).contains(&magnitude) {
        out.extend_from_slice(text);
        return;
    }
    // Ryu wrote `[-]0.0000d…`, d ≠ 0: Rust's `{:?}` writes `[-]d.…e-5`.
    let (sign, rest) = match text.split_first() {
        Some((b'-', rest)) => (&b"-"[..], rest),
        _ => (&b""[..], text),
    };
    let significant = &rest[b"0.0000".len()..];
    out.extend_from_slice(sign);
    out.push(significant[0]);
    if significant.len() > 1 {
        out.push(b'.');
        out.extend_from_slice(&significant[1..]);
    }
    out.extend_from_slice(b"e-5");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix;

    fn text(v: f64) -> String {
        let mut out = Vec::new();
        push_shortest(&mut out, v, &mut ryu::Buffer::new());
        String::from_utf8(out).expect("ASCII")
    }

    /// Where the text is not `{:?}`'s, it must be the tie of the module documentation: as
    /// long, the same up to its last digit, which differs by one, and the same bits read back.
    fn agrees_with_debug(v: f64) -> Result<bool, String> {
        let (ours, debug) = (text(v), format!("{v:?}"));
        if ours == debug {
            return Ok(false);
        }
        let read: f64 = ours.parse().map_err(|e| format!("{ours}: {e}"))?;
        let last = |s: &str| s.bytes().rposition(|b| b.is_ascii_digit());
        let tie = ours.len() == debug.len()
            && read.to_bits() == v.to_bits()
            && last(&ours) == last(&debug)
            && last(&ours).is_some_and(|i| {
                ours[..i] == debug[..i]
                    && ours[i + 1..] == debug[i + 1..]
                    && ours.as_bytes()[i].abs_diff(debug.as_bytes()[i]) == 1
            });
        if tie {
            Ok(true)
        } else {
            Err(format!("{v:e}: ours {ours}, Rust's {{:?}} {debug}"))
        }
    }

    /// The notation's edges, the specials, and the decades around them.
    #[test]
    fn the_edges_of_the_notation_are_rusts() {
        let mut values = vec![
            0.0,
            1.0,
            0.1,
            0.25,
            100.0,
            1e-4,
            1e-5,
            9.999999999999999e-5,
            9.999999999999999e-6,
            1.5e-5,
            1e15,
            1e16,
            9999999999999998.0,
            1e22,
            1.5e300,
            5e-324,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::EPSILON,
        ];
        for e in -30..=30 {
            let p = 10f64.powi(e);
            values.extend([
                p,
                f64::from_bits(p.to_bits() - 1),
                f64::from_bits(p.to_bits() + 1),
            ]);
        }
        for v in values {
            for v in [v, -v] {
                assert_eq!(text(v), format!("{v:?}"), "{v:e}");
            }
        }
        assert_eq!(text(-0.0), "-0.0");
        assert_eq!(text(f64::NAN), "NaN");
        assert_eq!(text(f64::INFINITY), "inf");
        assert_eq!(text(f64::NEG_INFINITY), "-inf");
        assert_eq!(text(3.3e-5), "3.3e-5");
        assert_eq!(text(-1e-5), "-1e-5");
    }

    /// Random bit patterns and random values of every decade from 1e-25 to 1e25: the text of
    /// `{:?}`, or its tie; and the ties are the rare case they are said to be.
    #[test]
    fn random_values_read_back_as_rusts_text_does() {
        let mut rng = SplitMix(0xf10a7);
        let (mut cases, mut ties) = (0u32, 0u32);
        for _ in 0..100_000 {
            let bits = f64::from_bits(rng.next_u64());
            let decade = (rng.unit() - 0.5) * 10f64.powi((rng.next_u64() % 51) as i32 - 25);
            for v in [bits, decade] {
                if v.is_finite() {
                    cases += 1;
                    ties += u32::from(agrees_with_debug(v).unwrap_or_else(|e| panic!("{e}")));
                }
            }
        }
        assert!(ties * 100 < cases, "{ties} ties in {cases}");
    }

    /// A tie found by the comparison that the module documentation describes: ulp 1/8, the
    /// value ends in .25, so .2 and .3 are equally close.
    #[test]
    fn a_tie_reads_back_to_the_same_bits() {
        let v = -(802_868_034_164_149.0_f64 + 0.25); // exact: the ulp is 1/8
        assert_eq!(format!("{v:?}"), "-802868034164149.3");
        assert_eq!(text(v), "-802868034164149.2");
        assert_eq!(text(v).parse::<f64>().unwrap().to_bits(), v.to_bits());
    }
}
