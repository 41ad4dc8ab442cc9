//! Free text of a model (its `description`) must survive being copied into
//! generated Rust and the reports: refused characters are errors here, at the
//! place they are written (see [`crate::text`] for the rule).

use super::super::diagnostics::{ErrorKind, ModelError};
use super::super::spec::Field;
use super::Validator;
use crate::text::{code_point, first_refused};

/// The text of `field` with CRLF line ends as LF, or an error naming the
/// first refused character (`""` when absent or bad).
pub(super) fn checked_text(v: &mut Validator, field: &Field<String>, key: &str) -> String {
    let Field::Given(raw, span) = field else { return String::new() };
    // A model file saved with Windows line ends is not hostile text.
    let text = raw.replace("\r\n", "\n");
    if let Some((at, c, why)) = first_refused(&text) {
        v.err(
            ModelError::new(
                ErrorKind::Text,
                format!("`{key}` contains {} ({why}) at character {at}", code_point(c)),
            )
            .key(key)
            .span(span)
            .hint("the text is copied into generated code and reports; remove the character (newlines and tabs are fine)"),
        );
    }
    text
}
