//! Identifiers: the one list of Rust keywords and every rule that turns a
//! name into a Rust identifier.
//!
//! - model validation: [`is_identifier`], [`is_snake_case`], [`is_keyword`];
//! - the importers: [`to_identifier`], [`to_snake_case`] (foreign names such as
//!   URDF links become model-file names) and [`Namer::take`];
//! - CSE: [`sanitize_ident`] (temporary names from node names);
//! - the emitters: [`snake_ident`], [`camel_ident`], [`Namer::fresh`].

use rustc_hash::FxHashSet as HashSet;

/// Strict and reserved keywords of Rust 2024, and `_`: none of them can name
/// a variable, field, function or module.
pub const KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern", "false", "fn",
    "for", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "self", "Self",
    "static", "struct", "super", "trait", "true", "type", "unsafe", "use", "where", "while", "abstract", "become",
    "box", "do", "final", "gen", "macro", "override", "priv", "try", "typeof", "unsized", "virtual", "yield", "_",
];

/// `s` is a Rust keyword (or `_`).
pub fn is_keyword(s: &str) -> bool {
    // No keyword has a digit: most generated names (`t12`, `m_3_4`) skip the list.
    s.len() <= 8 && !s.bytes().any(|b| b.is_ascii_digit()) && KEYWORDS.contains(&s)
}

/// `[a-z_][a-z0-9_]*`, and not a Rust keyword (model names become Rust identifiers).
pub fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some('a'..='z' | '_'))
        && chars.all(|c| matches!(c, 'a'..='z' | '0'..='9' | '_'))
        && !is_keyword(s)
}

/// snake_case: `[a-z][a-z0-9]*(_[a-z0-9]+)*`, not a keyword (so its CamelCase is a clean type name).
pub fn is_snake_case(s: &str) -> bool {
    // Words between single `_`s, none empty: no `__` and no `_` at the end.
    // One pass over the bytes (every temporary's name is checked).
    let mut after_underscore = false;
    let words = s.bytes().all(|c| {
        let ok = matches!(c, b'a'..=b'z' | b'0'..=b'9') || (c == b'_' && !after_underscore);
        after_underscore = c == b'_';
        ok
    });
    s.starts_with(|c: char| c.is_ascii_lowercase()) && words && !s.ends_with('_') && !is_keyword(s)
}

/// A foreign name (e.g. a URDF link) as an identifier `[a-z_][a-z0-9_]*`
/// (CamelCase split at lower-to-upper changes; other characters become `_`);
/// `fallback` when nothing is left, `<fallback>_` before a leading digit,
/// `_<fallback>` after a Rust keyword.
pub fn to_identifier(raw: &str, fallback: &str) -> String {
    let mut s = String::with_capacity(raw.len());
    let mut prev_lower = false;
    for c in raw.chars() {
        if c.is_ascii_uppercase() {
            if prev_lower {
                s.push('_');
            }
            s.push(c.to_ascii_lowercase());
            prev_lower = false;
        } else if c.is_ascii_lowercase() || c.is_ascii_digit() {
            s.push(c);
            prev_lower = true;
        } else {
            s.push('_');
            prev_lower = false;
        }
    }
    if s.chars().all(|c| c == '_') {
        return fallback.to_string();
    }
    if s.starts_with(|c: char| c.is_ascii_digit()) {
        s = format!("{fallback}_{s}");
    }
    if !is_identifier(&s) {
        s = format!("{s}_{fallback}");
    }
    s
}

/// A foreign name as snake_case ([`is_snake_case`]): lowercase words joined by single underscores.
pub fn to_snake_case(raw: &str, fallback: &str) -> String {
    let id = to_identifier(raw, fallback);
    let words: Vec<&str> = id.split('_').filter(|w| !w.is_empty()).collect();
    let mut s = words.join("_");
    if s.is_empty() {
        s = fallback.to_string();
    }
    if s.starts_with(|c: char| c.is_ascii_digit()) {
        s = format!("{fallback}_{s}");
    }
    if !is_snake_case(&s) {
        s = format!("{s}_{fallback}");
    }
    s
}

/// `raw` made a valid Rust identifier, case kept (`omega bus.x` -> `omega_bus_x`):
/// the names CSE gives temporaries.
pub fn sanitize_ident(raw: &str) -> String {
    let kept = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    if raw.bytes().all(kept)
        && raw.bytes().any(|c| c != b'_')
        && !raw.starts_with(|c: char| c.is_ascii_digit())
        && !is_keyword(raw)
    {
        return raw.to_owned();
    }
    let mut s: String = raw.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert(0, '_');
    }
    if s.chars().all(|c| c == '_') {
        s.push('t');
    }
    if is_keyword(&s) {
        s.push('_');
    }
    s
}

/// `name` as a snake_case identifier: lowercase ASCII letters, digits and
/// single underscores, not starting with a digit, not a keyword.
pub fn snake_ident(name: &str) -> String {
    if is_snake_case(name) {
        return name.to_owned();
    }
    let mut out = String::with_capacity(name.len());
    for ch in name.chars() {
        let c = if ch.is_ascii_alphanumeric() { ch.to_ascii_lowercase() } else { '_' };
        if c == '_' && (out.is_empty() || out.ends_with('_')) {
            continue;
        }
        out.push(c);
    }
    while out.ends_with('_') {
        out.pop();
    }
    if out.is_empty() {
        out.push('x');
    }
    if out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert_str(0, "n_");
    }
    if is_keyword(&out) {
        out.push('_');
    }
    out
}

/// `snake_case` to `CamelCase` (the generated type of a model).
pub fn camel_ident(name: &str) -> String {
    let mut out = String::new();
    for part in snake_ident(name).split('_').filter(|p| !p.is_empty()) {
        let mut cs = part.chars();
        if let Some(first) = cs.next() {
            out.push(first.to_ascii_uppercase());
            out.extend(cs);
        }
    }
    if out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, 'N');
    }
    out
}

/// Hands out unique names: `name`, else `name_2`, `name_3`, ...
#[derive(Debug, Clone, Default)]
pub struct Namer {
    used: HashSet<String>,
}

impl Namer {
    /// A namer with no names handed out.
    pub fn new() -> Self {
        Namer::default()
    }

    /// Reserve an exact identifier (arguments, outputs).
    pub fn reserve(&mut self, name: &str) {
        self.used.insert(name.to_string());
    }

    /// `name` as it is, made unique with a `_2`, `_3`, ... suffix.
    pub fn take(&mut self, name: &str) -> String {
        self.take_owned(name.to_string())
    }

    fn take_owned(&mut self, name: String) -> String {
        if !self.used.contains(&name) {
            self.used.insert(name.clone());
            return name;
        }
        let mut k = 2;
        let mut candidate = format!("{name}_{k}");
        while self.used.contains(&candidate) {
            k += 1;
            candidate = format!("{name}_{k}");
        }
        self.used.insert(candidate.clone());
        candidate
    }

    /// A new snake_case identifier from `hint` ([`snake_ident`]), made unique as by [`Namer::take`].
    pub fn fresh(&mut self, hint: &str) -> String {
        self.take_owned(snake_ident(hint))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_rules() {
        assert!(is_identifier("wheel_x") && is_identifier("_hidden") && is_identifier("a1"));
        assert!(!is_identifier("Wheel") && !is_identifier("1a") && !is_identifier("a-b"));
        assert!(!is_identifier("") && !is_identifier("type") && !is_identifier("_"));
        assert!(is_snake_case("four_body") && is_snake_case("sat2"));
        assert!(!is_snake_case("_x") && !is_snake_case("a__b") && !is_snake_case("a_") && !is_snake_case("A"));
        assert!(!is_snake_case("box") && !is_identifier("self") && is_keyword("gen") && !is_keyword("union"));
    }

    #[test]
    fn emitted_identifiers_are_valid_and_unique() {
        assert_eq!(snake_ident("omega_Bus.x"), "omega_bus_x");
        assert_eq!(snake_ident("3d"), "n_3d");
        assert_eq!(snake_ident("type"), "type_");
        assert_eq!(snake_ident("__"), "x");
        assert_eq!(camel_ident("satellite_three_wheels"), "SatelliteThreeWheels");
        assert_eq!(camel_ident("arm_2dof"), "Arm2dof");
        let mut n = Namer::new();
        n.reserve("q");
        assert_eq!(n.fresh("q"), "q_2");
        assert_eq!(n.fresh("q"), "q_3");
        assert_eq!(n.fresh("s_q3"), "s_q3");
        assert_eq!(n.take("Q x"), "Q x", "take keeps the name as it is");
        assert_eq!(n.take("Q x"), "Q x_2");
    }

    #[test]
    fn temporaries_are_sanitized() {
        assert_eq!(sanitize_ident("omega bus.x"), "omega_bus_x");
        assert_eq!(sanitize_ident("3d"), "_3d");
        assert_eq!(sanitize_ident("fn"), "fn_");
        assert_eq!(sanitize_ident(""), "_t");
        assert_eq!(sanitize_ident("Self"), "Self_");
    }

    #[test]
    fn foreign_names_become_identifiers() {
        assert_eq!(to_identifier("Link1", "link"), "link1");
        assert_eq!(to_identifier("shoulderPan-joint", "joint"), "shoulder_pan_joint");
        assert_eq!(to_identifier("2nd", "link"), "link_2nd");
        assert_eq!(to_identifier("type", "joint"), "type_joint");
        assert_eq!(to_identifier("---", "link"), "link");
        assert_eq!(to_identifier("Ωmega", "link"), "_mega");
        assert_eq!(to_snake_case("My Robot__v2_", "robot"), "my_robot_v2");
        assert_eq!(to_snake_case("_", "robot"), "robot");
        assert_eq!(to_snake_case("UR5e", "robot"), "ur5e");
        for s in ["Link1", "2nd", "type", "a.b/c", "Ωmega", "_", "self"] {
            assert!(is_identifier(&to_identifier(s, "link")), "{s}");
            assert!(is_snake_case(&to_snake_case(s, "robot")), "{s}");
        }
        let mut n = Namer::default();
        assert_eq!(n.take("a"), "a");
        assert_eq!(n.take("a"), "a_2");
        assert_eq!(n.take("a"), "a_3");
    }
}
