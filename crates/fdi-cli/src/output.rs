//! Everything the tool writes to stdout and stderr goes through here.
// The workspace forbids printing in libraries; this module is the binary's one place for it.
#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::io::Write;

/// Writes `text` to stdout (a closed pipe surfaces as an `io::Error` the caller maps to success).
pub(crate) fn stdout(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())?;
    out.flush()?;
    Ok(())
}

/// Writes a one-line note to stderr.
pub(crate) fn note(text: &str) {
    eprintln!("{text}");
}

/// Prints `error: ...` with the whole context chain.
pub(crate) fn error(err: &anyhow::Error) {
    eprintln!("error: {err:#}");
}
