//! The marker that ties a code item to an obligation, and what counts as naming an ID.
//!
//! The one accepted marker is a plain line comment on a line of its own, one ID per line:
//!
//! ```text
//! // obligation: ID
//! // obligation: ID (a remark: why this item relies on it)
//! ```
//!
//! that is `// obligation: ` (two slashes, not a doc comment), one obligation ID, then the end
//! of the line or a space and a free remark. Several obligations take several lines, so that
//! `grep -rn 'obligation: ID' src/` finds every marker of ID. Any other line that writes
//! `obligation:` before an ID (a list `ID1, ID2`, a doc comment, a comment after code) is
//! [malformed](malformed_markers), so that a marker cannot silently fail to count.

use super::schema::Id;

/// The text that starts a marker, after the line's indentation.
pub const MARKER: &str = "// obligation: ";

/// The ID of the marker on `line`, if the line is a well-formed marker.
pub fn marker(line: &str) -> Option<Id> {
    let rest = line.trim_start().strip_prefix(MARKER)?;
    let rest = rest.trim_end();
    let id = match rest.split_once(' ') {
        Some((id, _remark)) => id,
        None => rest,
    };
    id.parse().ok()
}

/// The longest prefix of `s` made of the characters an ID is written with.
fn id_like_prefix(s: &str) -> &str {
    let end = s
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '-'))
        .unwrap_or(s.len());
    s[..end].trim_end_matches(['.', '-'])
}

/// The lines (1-based, with their text) of `text` that write `obligation:` before an ID but are
/// not a well-formed [`marker`].
pub fn malformed_markers(text: &str) -> Vec<(usize, &str)> {
    text.lines()
        .enumerate()
        .filter(|(_, line)| {
            let attempts = line
                .match_indices("obligation:")
                .any(|(at, m)| Id::is_valid(id_like_prefix(line[at + m.len()..].trim_start())));
            attempts && marker(line).is_none()
        })
        .map(|(i, line)| (i + 1, line.trim()))
        .collect()
}

/// Whether `text` names `id` as a whole word: not inside a longer ID-like word (no letter,
/// digit, dash or underscore right before or after it, and no dot right before it).
pub fn names(text: &str, id: &str) -> bool {
    let word = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
    text.match_indices(id).any(|(at, _)| {
        let before = text[..at].chars().next_back();
        let after = text[at + id.len()..].chars().next();
        !before.is_some_and(|c| word(c) || c == '.') && !after.is_some_and(word)
    })
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// `sample` with `@` written for `obligation:`: this crate's own sources are scanned for
    /// markers, and its samples must not be markers of the file they are in.
    pub(in crate::verification::register) fn sample(text: &str) -> String {
        text.replace('@', "obligation:")
    }

    #[test]
    fn a_marker_is_one_id_on_a_plain_comment_line() {
        let id = |s: &str| marker(&sample(s)).map(|i| i.to_string());
        assert_eq!(id("// @ L4.decrease").as_deref(), Some("L4.decrease"));
        assert_eq!(
            id("    // @ M.spd (D_i > 0 when M is)").as_deref(),
            Some("M.spd")
        );
        for not_one in [
            "/// @ M.spd",
            "//! @ M.spd",
            "// @ M.spd, M.skew",
            "// @ m.spd",
            "let x = 1; // @ M.spd",
            "// obligations: M.spd",
            "//@ M.spd",
        ] {
            assert_eq!(id(not_one), None, "{not_one}");
        }
    }

    #[test]
    fn every_other_way_of_writing_a_marker_is_malformed() {
        let text = sample(
            "// @ M.spd\n\
             /// E = exp(-V) (@ W.window).\n\
             // @ M.spd, M.skew\n\
             x(); // @ C.law\n\
             /// Status of an @ passed or failed\n\
             const M: &str = \"// @ \";\n",
        );
        let lines: Vec<usize> = malformed_markers(&text).iter().map(|(n, _)| *n).collect();
        assert_eq!(lines, [2, 3, 4]);
    }

    #[test]
    fn names_only_the_whole_id() {
        assert!(names("checks T2.ugas.", "T2.ugas"));
        assert!(names("T2.ugas", "T2.ugas"));
        assert!(!names("T2.ugas-x", "T2.ugas"));
        assert!(!names("XT2.ugas", "T2.ugas"));
        assert!(!names("L4.decreases", "L4.decrease"));
        assert!(!names("T2_UGAS", "T2.ugas"));
    }
}
