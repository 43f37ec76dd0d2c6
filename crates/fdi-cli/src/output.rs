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

/// Writes `bytes` to stdout (an output file given as `-`).
pub(crate) fn stdout_bytes(bytes: &[u8]) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(bytes)?;
    out.flush()?;
    Ok(())
}

/// Writes `text` to stderr (the table, when stdout carries an output file).
pub(crate) fn stderr(text: &str) -> anyhow::Result<()> {
    let mut err = std::io::stderr().lock();
    err.write_all(text.as_bytes())?;
    err.flush()?;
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
