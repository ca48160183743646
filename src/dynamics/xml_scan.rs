//! The shape of an XML text, measured before it is handed to a parser: its nesting depth, its
//! number of elements and the form of its qualified names, in one pass over the bytes with
//! constant memory.
//!
//! The URDF reader (urdf-rs over xml-rs and serde-xml-rs) recurses once per level of nesting,
//! so that a few thousand nested elements overflow a thread's stack and abort the process,
//! which no caller can catch. [`measure`] stops at the first element deeper than the limit.
//!
//! The scan over-approximates the depth the parser would see: comments, CDATA sections,
//! processing instructions and declarations (`<!DOCTYPE …>`) open nothing; a quoted attribute
//! value is skipped up to its closing quote or to a `<` (which XML forbids there, so the parser
//! stops at it anyway); an unmatched end tag never takes the depth below 0. On well-formed XML
//! the depth is exact; on malformed XML it is at least the depth the parser reaches before it
//! reports the error.

/// Why a text is refused before parsing.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) enum ShapeError {
    /// An element is nested deeper than the limit.
    TooDeep {
        /// The 1-based line of the first element past the limit.
        line: usize,
    },
    /// More elements than the limit.
    TooManyElements {
        /// The 1-based line of the first element past the limit.
        line: usize,
    },
    /// A qualified name the namespace rules forbid, on which the XML reader under urdf-rs
    /// (RustyXML 0.3) panics instead of reporting an error: an empty prefix or local part
    /// (`:name`, `a:`), more than one colon, or a declaration that rebinds `xmlns` or `xml`
    /// (`xmlns:xmlns`).
    BadName {
        /// The 1-based line of the tag.
        line: usize,
        /// The name.
        name: String,
    },
}

/// The first qualified name in the tag `tag` (the bytes after `<` or `</`, up to its end)
/// that the namespace rules forbid.
fn bad_name(tag: &[u8]) -> Option<String> {
    let is_space = |c: u8| c.is_ascii_whitespace();
    let ends_name = |c: u8| is_space(c) || c == b'/' || c == b'>' || c == b'=';
    let check = |name: &[u8], attribute: bool| -> Option<String> {
        if !name.contains(&b':') {
            return None;
        }
        let text = String::from_utf8_lossy(name).into_owned();
        let mut parts = name.split(|c| *c == b':');
        let (prefix, local) = (parts.next().unwrap_or(&[]), parts.next().unwrap_or(&[]));
        let bad = parts.next().is_some()
            || prefix.is_empty()
            || local.is_empty()
            || (prefix == b"xmlns" && (!attribute || local == b"xmlns" || local == b"xml"));
        bad.then_some(text)
    };
    let mut i = usize::from(tag.first() == Some(&b'/'));
    let start = i;
    while i < tag.len() && !ends_name(tag[i]) {
        i += 1;
    }
    if let Some(bad) = check(&tag[start..i], false) {
        return Some(bad);
    }
    // Attributes: name, `=`, a quoted value.
    loop {
        while i < tag.len() && is_space(tag[i]) {
            i += 1;
        }
        if i >= tag.len() || tag[i] == b'/' || tag[i] == b'>' {
            return None;
        }
        let start = i;
        while i < tag.len() && !ends_name(tag[i]) {
            i += 1;
        }
        if let Some(bad) = check(&tag[start..i], true) {
            return Some(bad);
        }
        while i < tag.len() && (is_space(tag[i]) || tag[i] == b'=') {
            i += 1;
        }
        match tag.get(i) {
            Some(&q) if q == b'"' || q == b'\'' => {
                i += 1;
                while i < tag.len() && tag[i] != q {
                    i += 1;
                }
                i += 1;
            }
            // Not an attribute the parser accepts: it reports the error itself.
            _ => return None,
        }
    }
}

/// The byte offset of `needle` in `hay` at or after `from`, if any.
fn find(hay: &[u8], from: usize, needle: &[u8]) -> Option<usize> {
    hay.get(from..)?
        .windows(needle.len())
        .position(|w| w == needle)
        .map(|k| from + k)
}

fn line_of(text: &[u8], at: usize) -> usize {
    1 + text[..at.min(text.len())]
        .iter()
        .filter(|b| **b == b'\n')
        .count()
}

/// Checks that no element of `text` is nested deeper than `max_depth` (the root element is at
/// depth 1) and that it has at most `max_elements` elements.
pub(super) fn measure(text: &str, max_depth: usize, max_elements: usize) -> Result<(), ShapeError> {
    let b = text.as_bytes();
    let mut depth = 0usize;
    let mut elements = 0usize;
    let mut i = 0usize;
    while let Some(k) = b[i..].iter().position(|c| *c == b'<') {
        let at = i + k;
        let rest = &b[at..];
        // Markup that opens no element: skip it whole (unterminated: the parser fails there).
        let skip = |open: &[u8], close: &[u8]| -> Option<usize> {
            rest.starts_with(open)
                .then(|| find(b, at + open.len(), close).map_or(b.len(), |e| e + close.len()))
        };
        if let Some(next) = skip(b"<!--", b"-->")
            .or_else(|| skip(b"<![CDATA[", b"]]>"))
            .or_else(|| skip(b"<?", b"?>"))
            .or_else(|| skip(b"<!", b">"))
        {
            i = next;
            continue;
        }
        let closing = rest.starts_with(b"</");
        // The end of the tag, skipping quoted attribute values.
        let mut j = at + 1;
        let mut quote: Option<u8> = None;
        let mut end = b.len();
        while j < b.len() {
            let c = b[j];
            match quote {
                Some(q) if c == q => quote = None,
                Some(_) if c == b'<' => {
                    // Not allowed in an attribute value: the tag ends here for the parser.
                    end = j;
                    break;
                }
                Some(_) => {}
                None if c == b'"' || c == b'\'' => quote = Some(c),
                None if c == b'>' => {
                    end = j + 1;
                    break;
                }
                None if c == b'<' => {
                    end = j;
                    break;
                }
                None => {}
            }
            j += 1;
        }
        let self_closing = end >= 2 && end <= b.len() && b[end - 1] == b'>' && b[end - 2] == b'/';
        if let Some(name) = bad_name(&b[at + 1..end]) {
            return Err(ShapeError::BadName {
                line: line_of(b, at),
                name,
            });
        }
        if closing {
            depth = depth.saturating_sub(1);
        } else {
            elements += 1;
            if elements > max_elements {
                return Err(ShapeError::TooManyElements {
                    line: line_of(b, at),
                });
            }
            if !self_closing {
                depth += 1;
                if depth > max_depth {
                    return Err(ShapeError::TooDeep {
                        line: line_of(b, at),
                    });
                }
            }
        }
        i = end.max(at + 1);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nested(levels: usize) -> String {
        "<a>".repeat(levels) + &"</a>".repeat(levels)
    }

    #[test]
    fn depth_is_exact_on_well_formed_xml() {
        assert_eq!(measure(&nested(64), 64, 1000), Ok(()));
        assert_eq!(
            measure(&nested(65), 64, 1000),
            Err(ShapeError::TooDeep { line: 1 })
        );
        // Siblings and self-closing elements do not add depth.
        let flat = "<r>".to_owned() + &"<x/><y a='1'></y>".repeat(100) + "</r>";
        assert_eq!(measure(&flat, 2, 1000), Ok(()));
        assert_eq!(
            measure(&flat, 1, 1000),
            Err(ShapeError::TooDeep { line: 1 })
        );
    }

    #[test]
    fn markup_that_opens_nothing_is_skipped() {
        let text = "<?xml version='1.0'?>\n<!DOCTYPE robot>\n<!-- <a><a><a> -->\n\
                    <r attr=\"<not a tag\"><![CDATA[<a><a><a>]]><s b='>'/></r>";
        // The `<` inside the attribute ends the tag for the parser (which refuses it); the
        // scan counts what follows as markup, over-approximating.
        assert!(measure(text, 3, 100).is_ok());
        let clean =
            "<?xml version='1.0'?>\n<!-- <a><a><a> -->\n<r><![CDATA[<a><a>]]><s b='>'/></r>";
        assert_eq!(measure(clean, 1, 100), Ok(()));
    }

    #[test]
    fn element_count_is_limited_and_the_line_named() {
        let text = "<r>\n<x/>\n<x/>\n<x/>\n</r>";
        assert_eq!(measure(text, 8, 4), Ok(()));
        assert_eq!(
            measure(text, 8, 3),
            Err(ShapeError::TooManyElements { line: 4 })
        );
    }

    #[test]
    fn names_the_xml_reader_would_panic_on_are_refused() {
        // Found by the `urdf` fuzz target: RustyXML panics formatting these.
        for text in [
            "<robot :name=\"p\" xmlns=\"2.1\"/>",
            "<robot name=\"r\" xmlns:xmlns=\"u\"/>",
            "<r>\n<a b:=\"1\"/></r>",
            "<r><a:b:c/></r>",
            "<xmlns:r/>",
        ] {
            assert!(
                matches!(measure(text, 8, 100), Err(ShapeError::BadName { .. })),
                "{text}"
            );
        }
        assert_eq!(
            measure("<r>\n<x :y='1'/></r>", 8, 100),
            Err(ShapeError::BadName {
                line: 2,
                name: ":y".into()
            })
        );
        // Namespaces as URDFs in the wild use them are accepted.
        for text in [
            "<robot name=\"r\" xmlns:xacro=\"http://ros.org/wiki/xacro\"><xacro:p a=\"1\"/></robot>",
            "<robot name=\"r\" xml:lang=\"en\"/>",
            "<robot name=\"r\" a = '1' b=\"2\"></robot>",
        ] {
            assert_eq!(measure(text, 8, 100), Ok(()), "{text}");
        }
    }

    #[test]
    fn malformed_text_never_underestimates() {
        // Unterminated tags, stray end tags and quotes: the scan terminates and counts every
        // start tag it sees as a level.
        assert_eq!(
            measure("</a></a><a><a", 1, 10),
            Err(ShapeError::TooDeep { line: 1 })
        );
        assert!(measure("<a b='", 1, 10).is_ok());
        assert!(measure("<<<<", 10, 10).is_ok());
        assert_eq!(measure("<<<<", 3, 10), Err(ShapeError::TooDeep { line: 1 }));
        assert!(measure("", 1, 1).is_ok());
        assert!(measure("<!--", 1, 1).is_ok());
    }
}
