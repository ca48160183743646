//! What prose and comments cite: obligation IDs, errata headings, the paper's numbered results.
//! `tests/register.rs` uses these to check that everything cited is registered, that every
//! erratum has an obligation, and that every result the proofs use has one.

use super::schema::Id;

/// Obligation IDs cited in `text`: after `obligation:` (a marker), and in backticks on comment
/// lines and on lines that mention obligations (code and tests), or in any backticks
/// (`any_backticks`, for the proofs' Markdown). Comment lines count whole: an ID continued
/// from a line that says "obligations" is still cited.
pub fn cited_ids(text: &str, any_backticks: bool) -> Vec<String> {
    let mut ids = Vec::new();
    for line in text.lines() {
        if let Some((_, tail)) = line.split_once("obligation: ") {
            ids.extend(
                tail.split([',', ' '])
                    .map(str::trim)
                    .filter(|s| Id::is_valid(s))
                    .map(String::from),
            );
        }
        if any_backticks || line.contains("bligation") || line.trim_start().starts_with("//") {
            ids.extend(
                line.split('`')
                    .skip(1)
                    .step_by(2)
                    .filter(|s| Id::is_valid(s))
                    .map(String::from),
            );
        }
    }
    ids
}

/// The numbers k of the errata headings `## E<k> ...` of errata.md.
pub fn errata_entries(text: &str) -> Vec<u32> {
    text.lines()
        .filter_map(|l| l.strip_prefix("## E"))
        .filter_map(|rest| {
            let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
            digits.parse().ok()
        })
        .collect()
}

/// The paper's results that `text` names, in order: `Theorem N` as ("T", N), `Lemma N` as
/// ("L", N); a numbered result of a cited reference (`Theorem 4.9` of \[20\]) is not one of them.
pub fn cited_results(text: &str) -> Vec<(&'static str, u32)> {
    let mut found = Vec::new();
    for (word, prefix) in [("Theorem ", "T"), ("Lemma ", "L")] {
        for (at, _) in text.match_indices(word) {
            let rest = &text[at + word.len()..];
            let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
            let after = &rest[digits.len()..];
            let dotted =
                after.starts_with('.') && after[1..].starts_with(|c: char| c.is_ascii_digit());
            if let (Ok(n), false) = (digits.parse(), dotted) {
                found.push((at, prefix, n));
            }
        }
    }
    found.sort();
    found.into_iter().map(|(_, p, n)| (p, n)).collect()
}

#[cfg(test)]
mod tests {
    use super::super::marker::tests::sample;
    use super::*;

    #[test]
    fn citations_markers_errata_and_results() {
        assert_eq!(
            cited_ids(
                &sample("// @ L4.decrease\n/// obligations `T2.gains`, `W.update`"),
                false
            ),
            ["L4.decrease", "T2.gains", "W.update"]
        );
        assert_eq!(
            cited_ids(
                "//! obligations: see\n//! `W.rate` too\nlet x = `T2.gains`;",
                false
            ),
            ["W.rate"]
        );
        assert_eq!(cited_ids("see `T2.gains`", true), ["T2.gains"]);
        assert_eq!(
            errata_entries("# Errata\n## E1 — (5)\ntext\n## E12 — x\n### E3 not a heading"),
            [1, 12]
        );
        assert_eq!(
            cited_results("Theorem 3 ([16]) and Lemma 4, [20, Theorem 4.9], Theorem 12."),
            [("T", 3), ("L", 4), ("T", 12)]
        );
    }
}
