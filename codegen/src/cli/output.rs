//! Standard output and error of the subcommands. A failed write to stdout (a
//! closed pipe, `> /dev/full`) is an error with exit status 1, never a panic
//! or a silent success; stderr failures are ignored (nowhere is left to
//! report them, and the exit status already says what happened).

use std::io::Write;
use std::process::ExitCode;

/// Writes `text` to stdout and flushes it: `SUCCESS`, or a message on
/// stderr and `FAILURE`.
pub fn stdout(text: &str) -> ExitCode {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            stderr(&format!("error: cannot write to standard output: {e}\n"));
            ExitCode::FAILURE
        }
    }
}

/// Writes `text` to stderr, ignoring failure.
pub fn stderr(text: &str) {
    let _ = std::io::stderr().lock().write_all(text.as_bytes());
}

/// `error: {message}` on stderr; `FAILURE`.
pub fn error(message: impl std::fmt::Display) -> ExitCode {
    stderr(&format!("error: {message}\n"));
    ExitCode::FAILURE
}

/// A model's problems, rendered as `eomgen check` shows them, on stderr; `FAILURE`.
pub fn model_errors(errors: &crate::model::ModelErrors) -> ExitCode {
    stderr(&super::render_diagnostic(&errors.report()));
    ExitCode::FAILURE
}
