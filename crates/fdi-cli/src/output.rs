//! Everything the tool writes to stdout and stderr goes through here.
//!
//! Text from an input file (a JSON database's warnings and labels, a token quoted in an error)
//! reaches the terminal through these functions, so they show control characters escaped
//! (`\u{1b}`): a hostile file cannot move the cursor, clear the screen or rewrite what was
//! printed before. Line feeds and tabs, which the tool itself writes, pass unchanged.
// The workspace forbids printing in libraries; this module is the binary's one place for it.
#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::borrow::Cow;
use std::io::Write;

/// Writes `text` to stdout (a closed pipe surfaces as an `io::Error` the caller maps to success).
pub(crate) fn stdout(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(sanitise(text).as_bytes())?;
    out.flush()?;
    Ok(())
}

/// Writes a one-line note to stderr.
pub(crate) fn note(text: &str) {
    eprintln!("{}", sanitise(text));
}

/// Prints `error: ...` with the whole context chain.
pub(crate) fn error(err: &anyhow::Error) {
    eprintln!("error: {}", sanitise(&format!("{err:#}")));
}

/// Whether `c` must not reach a terminal raw: control characters other than line feed and
/// tab (escape sequences, carriage return, backspace, ...), and the bidirectional overrides
/// and isolates that make a line read differently from what it holds.
fn unsafe_char(c: char) -> bool {
    (c.is_control() && c != '\n' && c != '\t')
        || matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

/// `text` with every [`unsafe_char`] written as its Rust escape (`\u{1b}`).
pub(crate) fn sanitise(text: &str) -> Cow<'_, str> {
    if !text.chars().any(unsafe_char) {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if unsafe_char(c) {
            out.extend(c.escape_unicode());
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

#[cfg(test)]
mod tests {
    use super::sanitise;

    #[test]
    fn control_characters_are_escaped() {
        // See: "Hostile and degenerate input", JSON warnings printed raw.
        assert_eq!(sanitise("a\u{1b}[2Jb"), "a\\u{1b}[2Jb");
        assert_eq!(sanitise("x\ry\u{8}"), "x\\u{d}y\\u{8}");
        assert_eq!(sanitise("\u{202e}abc"), "\\u{202e}abc");
        assert_eq!(sanitise("line 1\n\tline 2 ρ ∞"), "line 1\n\tline 2 ρ ∞");
    }
}
