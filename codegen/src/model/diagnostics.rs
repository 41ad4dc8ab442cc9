//! Problems found in a model, with their place in the source file.
//!
//! Parsing and validation never stop at the first problem: every problem is
//! collected into [`ModelErrors`], which prints as plain text
//! (`file:line:col: error: message (key) hint: ...`, one line per problem) and
//! implements [`miette::Diagnostic`] with one related diagnostic per problem,
//! so miette's graphical renderer shows each with a source snippet.

use std::fmt;
use std::ops::Range;
use std::sync::Arc;

use miette::{Diagnostic, LabeledSpan, NamedSource, SourceCode};

/// Byte range in the model source; `None` for models built in Rust.
pub type Span = Option<Range<usize>>;

/// What kind of rule a problem breaks (also its miette code `eomgen::model::<kind>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// The model file cannot be read: missing, a directory or device, too large, not UTF-8.
    File,
    /// Not valid TOML.
    Syntax,
    /// A key the format does not have.
    UnknownKey,
    /// A value of the wrong type or length.
    WrongType,
    /// A required key is absent.
    MissingKey,
    /// NaN or infinity (TOML allows `nan` and `inf` literals).
    NonFinite,
    /// A name that is not an identifier, a reserved name, or a non-snake_case model name.
    BadName,
    /// Two bodies, two joints or two loads with one name.
    DuplicateName,
    /// A reference to a body, joint or parameter that does not exist.
    UnknownName,
    /// Mass not > 0.
    Mass,
    /// Inertia not positive definite or violating the triangle inequality.
    Inertia,
    /// A shape size not > 0, or a body with neither inertia nor shape.
    Shape,
    /// A zero axis or direction.
    Axis,
    /// A quaternion that is not unit.
    Orientation,
    /// A key that the joint's or load's kind does not allow (axis on a spherical joint, ...).
    KindMismatch,
    /// A spring with negative stiffness or damping.
    Spring,
    /// The joints do not form a tree rooted at `world`.
    Topology,
    /// `[parameters] symbolic` path naming nothing.
    Parameter,
    /// `[initial]` entry naming no joint or using keys of another joint kind.
    Initial,
    /// Text with a character that generated code or reports cannot carry (control, bidi control).
    Text,
    /// Values so large or small that the equations would overflow or lose them in `f64`.
    Range,
    /// A central field that is not physical (`mu` or the J2 radius not > 0), given
    /// with `uniform`, `j2`/`gradient` without `central`, or an orbit below the central body.
    Gravity,
}

impl ErrorKind {
    /// The snake_case name, as in the diagnostic code `eomgen::model::<name>`.
    pub fn as_str(self) -> &'static str {
        match self {
            ErrorKind::File => "file",
            ErrorKind::Syntax => "syntax",
            ErrorKind::UnknownKey => "unknown_key",
            ErrorKind::WrongType => "wrong_type",
            ErrorKind::MissingKey => "missing_key",
            ErrorKind::NonFinite => "non_finite",
            ErrorKind::BadName => "bad_name",
            ErrorKind::DuplicateName => "duplicate_name",
            ErrorKind::UnknownName => "unknown_name",
            ErrorKind::Mass => "mass",
            ErrorKind::Inertia => "inertia",
            ErrorKind::Shape => "shape",
            ErrorKind::Gravity => "gravity",
            ErrorKind::Axis => "axis",
            ErrorKind::Orientation => "orientation",
            ErrorKind::KindMismatch => "kind_mismatch",
            ErrorKind::Spring => "spring",
            ErrorKind::Topology => "topology",
            ErrorKind::Parameter => "parameter",
            ErrorKind::Initial => "initial",
            ErrorKind::Text => "text",
            ErrorKind::Range => "range",
        }
    }
}

/// One problem in a model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct ModelError {
    /// What kind of problem.
    pub kind: ErrorKind,
    /// The message, naming the entry and key.
    pub message: String,
    /// Key path at fault, e.g. `bodies[0].mass`, `joints[2].parent`, `initial.base.rate`.
    pub key: Option<String>,
    /// What to do about it.
    pub hint: Option<String>,
    /// Where the problem is in the source.
    pub span: Span,
    /// Further places that explain the problem (e.g. the first of two duplicate names).
    pub related_spans: Vec<(Range<usize>, String)>,
}

impl ModelError {
    /// A problem without a key, hint or place yet.
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> Self {
        ModelError {
            kind,
            message: message.into(),
            key: None,
            hint: None,
            span: None,
            related_spans: Vec::new(),
        }
    }
    /// The key path at fault.
    pub fn key(mut self, key: impl Into<String>) -> Self {
        self.key = Some(key.into());
        self
    }
    /// What to do about it.
    pub fn hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }
    /// [`ModelError::hint`] if there is one.
    pub fn hint_opt(mut self, hint: Option<String>) -> Self {
        self.hint = hint;
        self
    }
    /// Where the problem is in the source.
    pub fn span(mut self, span: &Span) -> Self {
        self.span = span.clone();
        self
    }
    /// A further labelled place (ignored when `span` is `None`).
    pub fn also(mut self, span: &Span, label: impl Into<String>) -> Self {
        if let Some(s) = span {
            self.related_spans.push((s.clone(), label.into()));
        }
        self
    }
}

impl Diagnostic for ModelError {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        Some(Box::new(format!("eomgen::model::{}", self.kind.as_str())))
    }
    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.hint.as_ref().map(|h| Box::new(h) as Box<dyn fmt::Display>)
    }
    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        let primary = self.span.as_ref().map(|s| {
            let label = self.key.clone().unwrap_or_else(|| "here".to_string());
            LabeledSpan::new_primary_with_span(Some(label), s.clone())
        });
        let others = self
            .related_spans
            .iter()
            .map(|(s, l)| LabeledSpan::new_with_span(Some(l.clone()), s.clone()));
        let all: Vec<LabeledSpan> = primary.into_iter().chain(others).collect();
        if all.is_empty() { None } else { Some(Box::new(all.into_iter())) }
    }
}

/// Every problem found in one model (never empty).
#[derive(Debug, Clone)]
pub struct ModelErrors {
    /// File name as given (e.g. `models/four_body.toml`), or `<builder>`.
    pub file: String,
    source: Option<NamedSource<Arc<String>>>,
    text: Option<Arc<String>>,
    /// The problems, in source order.
    pub errors: Vec<ModelError>,
}

impl ModelErrors {
    pub(crate) fn new(file: &str, text: Option<&str>, mut errors: Vec<ModelError>) -> Self {
        // Report in source order; errors without a place (builder) keep their order.
        errors.sort_by_key(|e| e.span.as_ref().map_or(usize::MAX, |s| s.start));
        let text = text.map(|t| Arc::new(t.to_string()));
        let source = text.as_ref().map(|t| NamedSource::new(file, t.clone()).with_language("toml"));
        ModelErrors { file: file.to_string(), source, text, errors }
    }

    /// Number of problems.
    pub fn len(&self) -> usize {
        self.errors.len()
    }

    /// True if there are none (never, for errors returned by this crate).
    pub fn is_empty(&self) -> bool {
        self.errors.is_empty()
    }

    /// The problems, in source order.
    pub fn iter(&self) -> impl Iterator<Item = &ModelError> {
        self.errors.iter()
    }

    /// 1-based line and column (in characters) of a byte offset in the source.
    pub fn line_col(&self, offset: usize) -> Option<(usize, usize)> {
        let text = self.text.as_ref()?;
        let mut at = offset.min(text.len());
        while !text.is_char_boundary(at) {
            at -= 1;
        }
        let before = &text[..at];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let col = before[line_start..].chars().count() + 1;
        Some((line, col))
    }

    /// `file:line:col` of one problem (`file` alone when it has no place).
    pub fn location(&self, error: &ModelError) -> String {
        match error.span.as_ref().and_then(|s| self.line_col(s.start)) {
            Some((line, col)) => format!("{}:{line}:{col}", self.file),
            None => self.file.clone(),
        }
    }

    /// A diagnostic for miette's renderer: a one-line header, then every
    /// problem with its snippet.
    pub fn report(&self) -> ModelReport<'_> {
        ModelReport(self)
    }
}

impl fmt::Display for ModelErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.errors.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{}: error: {}", self.location(e), e.message)?;
            if let Some(k) = &e.key {
                write!(f, " ({k})")?;
            }
            if let Some(h) = &e.hint {
                write!(f, " hint: {h}")?;
            }
        }
        Ok(())
    }
}

impl std::error::Error for ModelErrors {}

impl Diagnostic for ModelErrors {
    fn source_code(&self) -> Option<&dyn SourceCode> {
        self.source.as_ref().map(|s| s as &dyn SourceCode)
    }
    fn related<'a>(&'a self) -> Option<Box<dyn Iterator<Item = &'a dyn Diagnostic> + 'a>> {
        Some(Box::new(self.errors.iter().map(|e| e as &dyn Diagnostic)))
    }
}

/// [`ModelErrors`] with a short header, for graphical rendering.
#[derive(Debug)]
pub struct ModelReport<'a>(&'a ModelErrors);

impl fmt::Display for ModelReport<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.0.errors.len();
        let s = if n == 1 { "" } else { "s" };
        write!(f, "{} has {n} problem{s}", self.0.file)
    }
}

impl std::error::Error for ModelReport<'_> {}

impl Diagnostic for ModelReport<'_> {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        Some(Box::new("eomgen::model"))
    }
    fn source_code(&self) -> Option<&dyn SourceCode> {
        self.0.source_code()
    }
    fn related<'a>(&'a self) -> Option<Box<dyn Iterator<Item = &'a dyn Diagnostic> + 'a>> {
        self.0.related()
    }
}

/// Levenshtein distance (for "did you mean").
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let above = row[j + 1];
            row[j + 1] = (above + 1).min(row[j] + 1).min(diag + usize::from(ca != *cb));
            diag = above;
        }
    }
    row[b.len()]
}

/// The candidate closest to `word`, if it is close enough to be a likely typo.
pub fn closest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (word.chars().count() / 3).max(1) + 1;
    candidates
        .into_iter()
        .map(|c| (edit_distance(word, c), c))
        .filter(|(d, _)| *d <= limit && *d < word.chars().count())
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// "did you mean `x`?" or a list of what is allowed.
pub fn did_you_mean(word: &str, candidates: &[&str]) -> String {
    match closest(word, candidates.iter().copied()) {
        Some(c) => format!("did you mean `{c}`?"),
        None if candidates.is_empty() => "there is nothing to refer to here".to_string(),
        None => format!("expected one of {}", list(candidates)),
    }
}

/// `` `a`, `b`, `c` `` for messages.
pub fn list(items: &[&str]) -> String {
    items.iter().map(|i| format!("`{i}`")).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_counts_insertions_deletions_substitutions() {
        assert_eq!(edit_distance("mass", "mass"), 0);
        assert_eq!(edit_distance("mas", "mass"), 1);
        assert_eq!(edit_distance("masss", "mass"), 1);
        assert_eq!(edit_distance("mast", "mass"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }

    #[test]
    fn closest_finds_typos_only() {
        assert_eq!(closest("intertia", ["inertia", "mass", "com"]), Some("inertia"));
        assert_eq!(closest("colour", ["inertia", "mass", "com"]), None);
        assert_eq!(closest("x", ["y"]), None);
    }

    #[test]
    fn line_col_counts_characters() {
        let e = ModelErrors::new("f.toml", Some("a = 1\nbé = 2\n"), vec![]);
        assert_eq!(e.line_col(0), Some((1, 1)));
        assert_eq!(e.line_col(6), Some((2, 1)));
        assert_eq!(e.line_col(9), Some((2, 3)));
    }
}
