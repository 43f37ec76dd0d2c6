//! Shared helpers of the text readers: line splitting (LF or CRLF, BOM), Fortran-style numbers
//! (`1.0D+03`, `0.123-100`), and the bounds that keep a hostile file from allocating without limit.

use std::borrow::Cow;
use std::path::Path;

use crate::error::{ReadError, ReadErrorKind};

/// Largest DOF index (1-based) any reader accepts: 6 DOFs for each of 100 bodies plus 400
/// generalised modes. A larger index is treated as corrupt rather than allocated.
pub(crate) const MAX_DOFS: usize = 1000;

/// Largest number of values (`n_dofs² × n_freqs`) of one coefficient array a reader allocates:
/// 2²⁴ values, 128 MiB.
pub(crate) const MAX_VALUES: usize = 1 << 24;

/// The text of a file, bytes that are not UTF-8 replaced (so that a Latin-1 ship name in a
/// header does not stop the reader; a corrupt number still fails with its line number).
pub(crate) fn decode(bytes: &[u8]) -> Cow<'_, str> {
    String::from_utf8_lossy(bytes)
}

/// Reads a file's bytes, naming the path on failure.
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>, ReadError> {
    std::fs::read(path).map_err(|e| ReadError::io(path, &e))
}

/// Reads a file as text, naming the path on failure.
pub(crate) fn read_text(path: &Path) -> Result<String, ReadError> {
    Ok(decode(&read_bytes(path)?).into_owned())
}

/// The lines of `text` with their 1-based numbers, a trailing `\r` and a leading byte-order
/// mark removed.
pub(crate) fn lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    text.split('\n')
        .enumerate()
        .map(|(idx, line)| (idx + 1, line.strip_suffix('\r').unwrap_or(line)))
}

/// Parses a Fortran-formatted real: plain Rust syntax plus `D`/`d` exponents (`1.0D+03`) and
/// the exponent without a letter that Fortran prints for three-digit exponents (`0.1234-100`).
/// Returns `None` for anything else (including an empty token).
pub(crate) fn parse_f64(token: &str) -> Option<f64> {
    if let Ok(v) = token.parse::<f64>() {
        return Some(v);
    }
    let mut s: String = token.chars().map(|c| if c == 'D' || c == 'd' { 'E' } else { c }).collect();
    if let Ok(v) = s.parse::<f64>() {
        return Some(v);
    }
    // `0.1234-100`: a sign after a digit or a point, with no exponent letter.
    let bytes = s.as_bytes();
    let pos = (1..bytes.len()).find(|&p| {
        (bytes[p] == b'-' || bytes[p] == b'+')
            && (bytes[p - 1].is_ascii_digit() || bytes[p - 1] == b'.')
    })?;
    if s.contains(['e', 'E']) {
        return None;
    }
    s.insert(pos, 'E');
    s.parse::<f64>().ok()
}

/// Parses a finite number at `line`, naming `what` it is in the error.
pub(crate) fn number(token: &str, line: usize, what: &str) -> Result<f64, ReadError> {
    match parse_f64(token) {
        Some(v) if v.is_finite() => Ok(v),
        Some(_) => Err(ReadError::at(
            line,
            ReadErrorKind::NonFinite { what: what.to_string(), value: token.to_string() },
        )),
        None => Err(ReadError::at(
            line,
            ReadErrorKind::Syntax {
                expected: format!("a number ({what})"),
                found: format!("`{}`", clip(token)),
            },
        )),
    }
}

/// `v` if it is positive, else an `Invalid` error at `line` naming `what`.
pub(crate) fn positive(v: f64, line: usize, what: &str) -> Result<f64, ReadError> {
    if v > 0.0 {
        Ok(v)
    } else {
        Err(ReadError::at(
            line,
            ReadErrorKind::Invalid {
                what: what.into(),
                detail: format!("{} (must be positive)", show(v)),
            },
        ))
    }
}

/// A positive number parsed from `token` (see [`number`] and [`positive`]).
pub(crate) fn positive_number(token: &str, line: usize, what: &str) -> Result<f64, ReadError> {
    positive(number(token, line, what)?, line, what)
}

/// Parses a 1-based DOF index in `1..=MAX_DOFS` at `line`.
pub(crate) fn dof_index(token: &str, line: usize, what: &str) -> Result<usize, ReadError> {
    let value: usize = token.parse().map_err(|_| {
        ReadError::at(
            line,
            ReadErrorKind::Syntax {
                expected: format!("an integer DOF index ({what})"),
                found: format!("`{}`", clip(token)),
            },
        )
    })?;
    if value == 0 {
        return Err(ReadError::at(
            line,
            ReadErrorKind::Invalid {
                what: format!("DOF index {what}"),
                detail: "0 (indices start at 1)".into(),
            },
        ));
    }
    if value > MAX_DOFS {
        return Err(ReadError::at(
            line,
            ReadErrorKind::Invalid {
                what: format!("DOF index {what}"),
                detail: format!("{value} exceeds the supported maximum {MAX_DOFS}"),
            },
        ));
    }
    Ok(value)
}

/// Checks that `n_dofs² × n_freqs` values fit the allocation bound.
pub(crate) fn check_size(n_dofs: usize, n_freqs: usize) -> Result<(), ReadError> {
    let values = n_dofs.checked_mul(n_dofs).and_then(|v| v.checked_mul(n_freqs.max(1)));
    match values {
        Some(v) if v <= MAX_VALUES => Ok(()),
        _ => Err(ReadError::new(ReadErrorKind::Unsupported(format!(
            "{n_dofs} × {n_dofs} couplings × {n_freqs} frequencies exceed the limit of {MAX_VALUES} values"
        )))),
    }
}

/// A token or line shortened to at most 40 characters for an error message.
pub(crate) fn clip(text: &str) -> String {
    let text = text.trim();
    match text.char_indices().nth(40) {
        Some((idx, _)) => format!("{}...", &text[..idx]),
        None => text.to_string(),
    }
}

/// Formats a number for a message: shortest representation that round-trips.
pub(crate) fn show(value: f64) -> String {
    format!("{value}")
}

/// What the `read` of every format does around its parser: the errors of `parsed` attributed
/// to `path` (unless they name another file), and `path` recorded as the database's
/// [`Source::path`](crate::Source::path).
pub(crate) fn attach_path(
    path: &Path,
    parsed: Result<crate::HydroDatabase, ReadError>,
) -> Result<crate::HydroDatabase, ReadError> {
    let mut db = parsed.map_err(|e| e.with_path(path))?;
    db.source.path = Some(path.display().to_string());
    Ok(db)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fortran_numbers() {
        assert_eq!(parse_f64("1.0D+03"), Some(1000.0));
        assert_eq!(parse_f64("-2.5d-1"), Some(-0.25));
        assert_eq!(parse_f64(" 0.1E+01".trim()), Some(1.0));
        assert_eq!(parse_f64("0.15-100"), Some(0.15e-100));
        assert_eq!(parse_f64("-0.15+100"), Some(-0.15e100));
        assert_eq!(parse_f64("1e5-3"), None);
        assert_eq!(parse_f64("abc"), None);
        assert_eq!(parse_f64("-"), None);
        assert_eq!(parse_f64(""), None);
    }

    #[test]
    fn numbers_reject_non_finite_and_text() {
        assert_eq!(
            number("NaN", 4, "A").unwrap_err().to_string(),
            "line 4: non-finite value NaN in A"
        );
        assert_eq!(
            number("inf", 2, "B").unwrap_err().to_string(),
            "line 2: non-finite value inf in B"
        );
        assert_eq!(
            number("1.2.3", 9, "PER").unwrap_err().to_string(),
            "line 9: expected a number (PER), found `1.2.3`"
        );
    }

    #[test]
    fn lines_strip_cr_and_bom() {
        let got: Vec<_> = lines("\u{feff}a\r\nb\n\nc").collect();
        assert_eq!(got, vec![(1, "a"), (2, "b"), (3, ""), (4, "c")]);
    }

    #[test]
    fn dof_indices_are_bounded() {
        assert_eq!(
            dof_index("0", 1, "I").unwrap_err().to_string(),
            "line 1: invalid DOF index I: 0 (indices start at 1)"
        );
        assert_eq!(
            dof_index("1001", 1, "J").unwrap_err().to_string(),
            "line 1: invalid DOF index J: 1001 exceeds the supported maximum 1000"
        );
        assert_eq!(dof_index("12", 1, "J").unwrap(), 12);
        assert!(check_size(1000, 100).is_err());
        assert!(check_size(12, 100).is_ok());
    }
}
