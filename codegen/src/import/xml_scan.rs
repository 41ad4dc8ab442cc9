//! A light scan of the URDF text before it is parsed: the element nesting
//! depth is bounded (the XML parser recurses once per level, so 30000 nested
//! elements would overflow the stack), and the line of a named element is
//! found for messages (the parser keeps no positions).

/// Deeper nesting than any robot description needs (URDF nests 4 or 5 levels).
pub const MAX_DEPTH: usize = 100;

/// Line (1-based) of byte offset `at`.
fn line_at(text: &str, at: usize) -> usize {
    text.as_bytes()[..at.min(text.len())].iter().filter(|&&b| b == b'\n').count() + 1
}

/// Byte offset just past the first `end` at or after `from`, or the text's end.
fn skip_past(bytes: &[u8], from: usize, end: &[u8]) -> usize {
    bytes[from.min(bytes.len())..]
        .windows(end.len())
        .position(|w| w == end)
        .map_or(bytes.len(), |p| from + p + end.len())
}

/// End of the tag starting at `from` (`<` at `from`): the offset after its `>`,
/// skipping quoted attribute values; and whether it closes itself (`/>`).
fn tag_end(bytes: &[u8], from: usize) -> (usize, bool) {
    let mut quote = None;
    let mut i = from + 1;
    while i < bytes.len() {
        let b = bytes[i];
        match quote {
            Some(q) if b == q => quote = None,
            Some(_) => {}
            None if b == b'"' || b == b'\'' => quote = Some(b),
            None if b == b'>' => return (i + 1, bytes[i - 1] == b'/'),
            None => {}
        }
        i += 1;
    }
    (bytes.len(), false)
}

/// `Err((line, depth))` at the first element nested deeper than `max_depth`.
pub fn check_depth(text: &str, max_depth: usize) -> Result<(), (usize, usize)> {
    let bytes = text.as_bytes();
    let (mut depth, mut i) = (0usize, 0usize);
    while i < bytes.len() {
        if bytes[i] != b'<' {
            i += 1;
            continue;
        }
        let rest = &bytes[i..];
        if rest.starts_with(b"<!--") {
            i = skip_past(bytes, i + 4, b"-->");
        } else if rest.starts_with(b"<![CDATA[") {
            i = skip_past(bytes, i + 9, b"]]>");
        } else if rest.starts_with(b"<?") {
            i = skip_past(bytes, i + 2, b"?>");
        } else if rest.starts_with(b"<!") {
            // DOCTYPE, possibly with an internal subset `[...]`.
            let close = if rest.contains(&b'[') { b"]>".as_slice() } else { b">".as_slice() };
            i = skip_past(bytes, i + 2, close);
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            i = skip_past(bytes, i + 2, b">");
        } else {
            let (end, self_closing) = tag_end(bytes, i);
            if !self_closing {
                depth += 1;
                if depth > max_depth {
                    return Err((line_at(text, i), depth));
                }
            }
            i = end;
        }
    }
    Ok(())
}

/// Line of the first `<tag ... name="NAME"` element (either quote), if any.
pub fn line_of(text: &str, tag: &str, name: &str) -> Option<usize> {
    let open = format!("<{tag}");
    let mut from = 0;
    while let Some(p) = text[from..].find(&open) {
        let start = from + p;
        let after = start + open.len();
        from = after;
        if !text[after..].starts_with(|c: char| c.is_whitespace()) {
            continue;
        }
        let (end, _) = tag_end(text.as_bytes(), start);
        let head = &text[start..end];
        if [format!("name=\"{name}\""), format!("name='{name}'")].iter().any(|n| head.contains(n.as_str())) {
            return Some(line_at(text, start));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_is_bounded_and_comments_do_not_count() {
        let deep = format!("<robot>{}{}</robot>", "<a>".repeat(30_000), "</a>".repeat(30_000));
        assert_eq!(check_depth(&deep, MAX_DEPTH), Err((1, MAX_DEPTH + 1)));
        let fine = "<?xml version=\"1.0\"?>\n<!-- <a><a><a> -->\n<robot name=\"a>b\"><link name=\"x\"/><link><inertial/></link></robot>";
        assert_eq!(check_depth(fine, 2), Ok(()));
        assert_eq!(check_depth(fine, 1), Err((3, 2)));
    }

    #[test]
    fn named_elements_are_located() {
        let text = "<robot>\n  <link name=\"a\"/>\n  <joint name='j' type=\"fixed\">\n  <link  name=\"b\">";
        assert_eq!(line_of(text, "link", "a"), Some(2));
        assert_eq!(line_of(text, "joint", "j"), Some(3));
        assert_eq!(line_of(text, "link", "b"), Some(4));
        assert_eq!(line_of(text, "link", "c"), None);
    }
}
