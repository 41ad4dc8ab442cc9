//! Equations for people: readable symbol names ([`names`]), the sections of
//! equations `eomgen show` prints ([`equations`]), MathML ([`mathml`]) and the
//! self-contained HTML report of `eomgen report` ([`html`]).
#![warn(missing_docs)]

pub mod equations;
pub mod html;
pub mod mathml;
pub mod names;
