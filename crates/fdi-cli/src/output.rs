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

/// Writes the JSON document `json` to stdout, every [`unsafe_char`] as a JSON escape
/// (`\u001b`, `\u202e`): serde_json escapes only C0 controls, and those characters occur
/// only inside strings, so the document stays valid and means the same.
pub(crate) fn stdout_json(json: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(
        escape(json, |c, out| out.push_str(&format!("\\u{:04x}", u32::from(c)))).as_bytes(),
    )?;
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
    err.write_all(sanitise(text).as_bytes())?;
    err.flush()?;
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
    escape(text, |c, out| out.extend(c.escape_unicode()))
}

/// `text` with every [`unsafe_char`] written by `write`.
fn escape(text: &str, write: impl Fn(char, &mut String)) -> Cow<'_, str> {
    if !text.chars().any(unsafe_char) {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if unsafe_char(c) {
            write(c, &mut out);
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

    #[test]
    fn json_keeps_valid_with_json_escapes() {
        let json = serde_json::to_string(&["a\u{1b}b\u{85}\u{202e}c"]).unwrap();
        let escaped =
            super::escape(&json, |c, out| out.push_str(&format!("\\u{:04x}", u32::from(c))));
        assert_eq!(escaped, "[\"a\\u001bb\\u0085\\u202ec\"]");
        let back: Vec<String> = serde_json::from_str(&escaped).unwrap();
        assert_eq!(back, ["a\u{1b}b\u{85}\u{202e}c"]);
    }
}
