//! Text from model files on its way into other formats: which characters
//! validation refuses, and how each output (Rust comments, LaTeX, Markdown,
//! HTML/MathML) escapes what it copies. Every emitter and report goes through
//! here, so one rule covers every format.
//!
//! Refused in model text (validation reports them, located): control
//! characters other than tab and newline (a bare carriage return breaks a
//! Rust doc comment), bidirectional-text controls (rustc denies them in
//! comments and literals: they can make code read differently from how it
//! compiles) and the Unicode line and paragraph separators.

use std::fmt::Write as _;

/// Why `c` may not appear in model text (`None`: allowed).
pub fn refused_char(c: char) -> Option<&'static str> {
    match c {
        '\n' | '\t' => None,
        '\r' => Some("a carriage return"),
        '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}' | '\u{200E}' | '\u{200F}' | '\u{061C}' => {
            Some("a bidirectional-text control")
        }
        '\u{2028}' | '\u{2029}' => Some("a Unicode line or paragraph separator"),
        c if c.is_control() => Some("a control character"),
        _ => None,
    }
}

/// The first refused character of `s`: its position (in characters, from 0),
/// the character and why it is refused.
pub fn first_refused(s: &str) -> Option<(usize, char, &'static str)> {
    s.chars().enumerate().find_map(|(i, c)| refused_char(c).map(|why| (i, c, why)))
}

/// `U+202E`.
pub fn code_point(c: char) -> String {
    format!("U+{:04X}", c as u32)
}

/// `s` as one line that is safe anywhere in Rust source comments and
/// strings, LaTeX comments and terminal output: newlines and tabs become
/// spaces, refused characters `\u{..}` escapes.
pub fn one_line(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '\n' | '\t' => out.push(' '),
            c if refused_char(c).is_some() => {
                let _ = write!(out, "\\u{{{:x}}}", c as u32);
            }
            c => out.push(c),
        }
    }
    out
}

/// The non-empty lines of `s`, trimmed, each through [`one_line`].
pub fn lines(s: &str) -> Vec<String> {
    s.split(['\n', '\r']).map(str::trim).filter(|l| !l.is_empty()).map(one_line).collect()
}

/// `s` as LaTeX text (outside math): the ten special characters escaped,
/// line breaks as spaces (a paragraph break would end the surrounding text).
pub fn latex(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in one_line(s).chars() {
        match c {
            '\\' => out.push_str("\\textbackslash{}"),
            '{' | '}' | '$' | '&' | '#' | '_' | '%' => {
                out.push('\\');
                out.push(c);
            }
            '^' => out.push_str("\\textasciicircum{}"),
            '~' => out.push_str("\\textasciitilde{}"),
            c => out.push(c),
        }
    }
    out
}

/// `s` as the rest of a LaTeX `%` comment: one line, so nothing after a line
/// break becomes live LaTeX.
pub fn latex_comment(s: &str) -> String {
    one_line(s)
}

/// `s` as Markdown inline text: one line, with every character Markdown or
/// HTML could read as markup backslash-escaped or as an entity.
pub fn markdown(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in one_line(s).chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '\\' | '`' | '*' | '_' | '{' | '}' | '[' | ']' | '(' | ')' | '#' | '+' | '-' | '.' | '!' | '|'
            | '$' | '~' | '"' | '\'' | '=' | ':' => {
                out.push('\\');
                out.push(c);
            }
            c => out.push(c),
        }
    }
    out
}

/// `s` as XML/HTML text or a double-quoted attribute value: `& < > "` as
/// entities, the characters XML 1.0 forbids and the refused ones as visible `\u{..}`.
pub fn xml(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\n' | '\t' => out.push(c),
            c if refused_char(c).is_some() || matches!(c, '\u{FFFE}' | '\u{FFFF}') => {
                let _ = write!(out, "\\u{{{:x}}}", c as u32);
            }
            c => out.push(c),
        }
    }
    out
}

/// A number for people: Rust's shortest round-trip digits, in exponent form
/// when that is shorter than a long plain form (`1e300`, not 301 digits).
pub fn number(x: f64) -> String {
    crate::number_format::human(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refused_characters() {
        assert_eq!(first_refused("plain text, with tabs\tand\nlines"), None);
        assert_eq!(first_refused("a\rb").map(|r| (r.0, r.1)), Some((1, '\r')));
        assert_eq!(first_refused("ab\u{202E}c").map(|r| (r.0, r.1)), Some((2, '\u{202E}')));
        assert!(first_refused("\u{2067}").is_some() && first_refused("\u{7}").is_some());
        assert!(first_refused("\u{85}").is_some() && first_refused("\u{2028}").is_some());
        assert_eq!(first_refused("émoji 🚀 ok, \u{200D} joiner"), None);
        assert_eq!(code_point('\u{202E}'), "U+202E");
    }

    #[test]
    fn one_line_is_one_line_without_refused_characters() {
        let s = one_line("a\nb\r\u{202E}c\u{0}");
        assert_eq!(s, "a b\\u{d}\\u{202e}c\\u{0}");
        assert!(first_refused(&s).is_none() && !s.contains('\n'));
        assert_eq!(lines(" first \r\n\n second\u{202E}\r third"), ["first", "second\\u{202e}", "third"]);
    }

    #[test]
    fn latex_markdown_and_xml_escape_their_markup() {
        assert_eq!(latex("50% of $x_1$ & {a}#~^\\"), "50\\% of \\$x\\_1\\$ \\& \\{a\\}\\#\\textasciitilde{}\\textasciicircum{}\\textbackslash{}");
        assert_eq!(latex_comment("one\n\\end{document}"), "one \\end{document}");
        assert_eq!(markdown("# h\n* <b>x</b> | `c`"), "\\# h \\* &lt;b&gt;x&lt;/b&gt; \\| \\`c\\`");
        assert_eq!(xml("<a href=\"x\">&'</a>\u{1}"), "&lt;a href=&quot;x&quot;&gt;&amp;'&lt;/a&gt;\\u{1}");
    }

    #[test]
    fn numbers_are_short() {
        assert_eq!(number(1e300), "1e300");
        assert_eq!(number(-1e-20), "-1e-20");
        assert_eq!(number(500.0), "500");
        assert_eq!(number(0.15), "0.15");
        assert_eq!(number(123456.789), "123456.789");
        assert_eq!(number(1e16), "1e16");
        assert_eq!(number(f64::NAN), "NaN");
    }
}
