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
///
/// Valid UTF-8 (nearly every input) is borrowed after one fast validation; only invalid input
/// pays for the lossy copy.
pub(crate) fn decode(bytes: &[u8]) -> Cow<'_, str> {
    match std::str::from_utf8(bytes) {
        Ok(text) => Cow::Borrowed(text),
        Err(_) => String::from_utf8_lossy(bytes),
    }
}

/// [`decode`] for owned bytes: valid UTF-8 becomes the `String` without a copy.
pub(crate) fn decode_owned(bytes: Vec<u8>) -> String {
    match String::from_utf8(bytes) {
        Ok(text) => text,
        Err(e) => String::from_utf8_lossy(e.as_bytes()).into_owned(),
    }
}

/// Largest input of a binary (NetCDF) file, bytes: 1 GiB.
///
/// NetCDF stores the coefficients as binary doubles, so the two radiation arrays at the
/// [`MAX_VALUES`] bound are 256 MiB; 1 GiB leaves room for what Capytaine writes beside them
/// (excitation forces, RAOs, wave directions) while keeping a hostile input (a link to
/// `/dev/zero`, an endless pipe) from exhausting memory.
pub(crate) const MAX_BINARY_BYTES: u64 = 1 << 30;

/// Largest input of a text file (every format but NetCDF), bytes: 256 MiB.
///
/// Lower than [`MAX_BINARY_BYTES`] because a text reader holds the bytes (and a decoded copy
/// when they are not UTF-8) next to the arrays it builds. 256 MiB is about 3.5 million WAMIT
/// rows, e.g. 12 × 12 couplings at 25 000 frequencies, beyond any real BEM run; a larger text
/// file is far more likely an endless stream than data.
pub(crate) const MAX_TEXT_BYTES: u64 = 1 << 28;

/// What names standard input in messages and in [`Source::path`](crate::Source::path).
pub(crate) const STDIN_NAME: &str = "<stdin>";

/// Whether `path` is `-`, standard input.
pub(crate) fn is_stdin(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// The name of `path` in messages: [`STDIN_NAME`] for `-`, else the path itself.
pub(crate) fn display_path(path: &Path) -> std::path::PathBuf {
    if is_stdin(path) { STDIN_NAME.into() } else { path.to_path_buf() }
}

/// Whether `bytes` start like a NetCDF file (`CDF\x01`, `CDF\x02`, `CDF\x05` or the HDF5
/// signature).
pub(crate) fn is_netcdf(bytes: &[u8]) -> bool {
    const HDF5: [u8; 8] = [0x89, b'H', b'D', b'F', 0x0D, 0x0A, 0x1A, 0x0A];
    matches!(bytes, [b'C', b'D', b'F', 1 | 2 | 5, ..]) || bytes.starts_with(&HDF5)
}

/// SHA-256 of `bytes` as lowercase hex.
pub(crate) fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// Which size limit applies to an input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Limit {
    /// [`MAX_TEXT_BYTES`].
    Text,
    /// [`MAX_BINARY_BYTES`].
    Binary,
    /// [`MAX_BINARY_BYTES`] when the input starts with a NetCDF signature, else
    /// [`MAX_TEXT_BYTES`] (for a format not known yet).
    BySignature,
}

/// Reads the bytes of `path` once: a regular file, a pipe or FIFO, a character device, or
/// standard input for `-`, never more than the limit (a larger input is an error, and no more
/// than the limit plus one byte is ever held).
///
/// # Errors
/// [`ReadErrorKind::Io`] when the path cannot be opened or read or is a directory, and
/// [`ReadErrorKind::TooLarge`] when the input exceeds the limit; both name the path.
pub(crate) fn read_input(path: &Path, limit: Limit) -> Result<Vec<u8>, ReadError> {
    let shown = display_path(path);
    let io = |e: std::io::Error| ReadError::io(&shown, &e);
    if is_stdin(path) {
        return read_limited(&mut std::io::stdin().lock(), None, limit).map_err(|e| match e {
            Bounded::Io(e) => io(e),
            Bounded::TooLarge(n) => too_large(&shown, n),
        });
    }
    let (mut file, meta) = open_file(path, &shown)?;
    let known = meta.is_file().then_some(meta.len());
    read_limited(&mut file, known, limit).map_err(|e| match e {
        Bounded::Io(e) => io(e),
        Bounded::TooLarge(n) => too_large(&shown, n),
    })
}

/// Opens the file at `path` for reading, refusing a directory; errors name `shown`.
fn open_file(path: &Path, shown: &Path) -> Result<(std::fs::File, std::fs::Metadata), ReadError> {
    let io = |e: std::io::Error| ReadError::io(shown, &e);
    let meta = std::fs::metadata(path).map_err(io)?;
    if meta.is_dir() {
        return Err(ReadError::new(ReadErrorKind::Io("is a directory, expected a file".into()))
            .with_path(shown));
    }
    Ok((std::fs::File::open(path).map_err(io)?, meta))
}

/// Why [`read_limited`] stopped.
enum Bounded {
    Io(std::io::Error),
    /// The limit exceeded, in bytes.
    TooLarge(u64),
}

fn too_large(path: &Path, limit: u64) -> ReadError {
    ReadError::new(ReadErrorKind::TooLarge { limit }).with_path(path)
}

/// Reads `source` to its end, at most the bytes `limit` allows (see [`Limit`]); `size` is the
/// length the file system reports for a regular file.
fn read_limited(
    source: &mut dyn std::io::Read,
    size: Option<u64>,
    limit: Limit,
) -> Result<Vec<u8>, Bounded> {
    const CHUNK: usize = 1 << 16;
    // The signature decides the limit, so the head is read first.
    let mut head = [0u8; 8];
    let n_head = read_some(source, &mut head).map_err(Bounded::Io)?;
    let max = match limit {
        Limit::Text => MAX_TEXT_BYTES,
        Limit::Binary => MAX_BINARY_BYTES,
        Limit::BySignature if is_netcdf(&head[..n_head]) => MAX_BINARY_BYTES,
        Limit::BySignature => MAX_TEXT_BYTES,
    };
    if size.is_some_and(|s| s > max) {
        // A regular file says its size: a too-large one fails unread.
        return Err(Bounded::TooLarge(max));
    }
    let initial = size.map_or(CHUNK as u64, |s| s.saturating_add(1)).min(max + 1);
    let mut buf: Vec<u8> = Vec::with_capacity(usize::try_from(initial).unwrap_or(CHUNK));
    buf.extend_from_slice(&head[..n_head]);
    if n_head < head.len() {
        return Ok(buf);
    }
    if size.is_some() {
        // A regular file: read straight into the buffer sized for it, never past its capacity.
        let room = (buf.capacity() - buf.len()) as u64;
        std::io::Read::read_to_end(&mut std::io::Read::take(&mut *source, room), &mut buf)
            .map_err(Bounded::Io)?;
        if buf.len() as u64 > max {
            return Err(Bounded::TooLarge(max));
        }
        if buf.len() < buf.capacity() {
            return Ok(buf);
        }
        // The file grew while it was read: the rest is read as from a stream.
    }
    let mut chunk = vec![0u8; CHUNK];
    loop {
        let n = match source.read(&mut chunk) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(Bounded::Io(e)),
        };
        let len = buf.len() as u64 + n as u64;
        if len > max {
            return Err(Bounded::TooLarge(max));
        }
        if buf.capacity() < buf.len() + n {
            // Doubling, but never beyond the limit: a stream at the limit is held once.
            let target = (buf.capacity() as u64).saturating_mul(2).min(max + 1).max(len);
            let extra = usize::try_from(target).unwrap_or(usize::MAX) - buf.len();
            buf.reserve_exact(extra);
        }
        buf.extend_from_slice(&chunk[..n]);
    }
    Ok(buf)
}

/// Fills `buf` as far as the source allows (short only at its end).
fn read_some(source: &mut dyn std::io::Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut filled = 0;
    while filled < buf.len() {
        match source.read(&mut buf[filled..]) {
            Ok(0) => break,
            Ok(n) => filled += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(filled)
}

/// Reads a file's bytes (see [`read_input`]), naming the path on failure.
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>, ReadError> {
    read_input(path, Limit::BySignature)
}

/// Reads a text file as far as `head_end` needs: given the bytes read so far, it says where the
/// head that answers the caller ends, if it does. The file is read in growing chunks until it
/// does, and the text up to there is returned; when it never does, the whole file (within the
/// text limit, see [`read_input`]). A long log whose few header values are all that is wanted
/// is then read only as far as its header, and any file only once.
///
/// # Errors
/// As [`read_input`], naming the path.
pub(crate) fn read_text_head(
    path: &Path,
    head_end: impl Fn(&[u8]) -> Option<usize>,
) -> Result<String, ReadError> {
    const FIRST: usize = 1 << 16;
    let shown = display_path(path);
    let io = |e: std::io::Error| ReadError::io(&shown, &e);
    let (mut file, _) = open_file(path, &shown)?;
    let mut buf: Vec<u8> = Vec::new();
    let mut want = FIRST;
    loop {
        // Each round doubles what has been read, so the head is searched O(log n) times.
        let before = buf.len();
        std::io::Read::read_to_end(
            &mut std::io::Read::take(&mut file, (want - before) as u64),
            &mut buf,
        )
        .map_err(io)?;
        if let Some(end) = head_end(&buf) {
            buf.truncate(end);
            return Ok(decode_owned(buf));
        }
        if buf.len() < want {
            return Ok(decode_owned(buf));
        }
        if buf.len() as u64 > MAX_TEXT_BYTES {
            return Err(too_large(&shown, MAX_TEXT_BYTES));
        }
        want =
            want.saturating_mul(2).min(usize::try_from(MAX_TEXT_BYTES + 1).unwrap_or(usize::MAX));
    }
}

/// Reads a file as text (see [`read_input`]), naming the path on failure.
pub(crate) fn read_text(path: &Path) -> Result<String, ReadError> {
    Ok(decode_owned(read_input(path, Limit::Text)?))
}

/// The lines of `text` with their 1-based numbers, a trailing `\r` and a leading byte-order
/// mark removed.
pub(crate) fn lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    text.split('\n')
        .enumerate()
        .map(|(idx, line)| (idx + 1, line.strip_suffix('\r').unwrap_or(line)))
}

/// The whitespace-separated tokens of `line`, exactly as [`str::split_whitespace`] gives them.
///
/// An ASCII line without a vertical tab (the one ASCII character that Unicode counts as
/// whitespace and [`u8::is_ascii_whitespace`] does not), which is every line of a real data
/// file, is split byte by byte, without decoding characters.
pub(crate) fn tokens(line: &str) -> Tokens<'_> {
    if line.is_ascii() && memchr::memchr(0x0B, line.as_bytes()).is_none() {
        Tokens::Ascii(line.split_ascii_whitespace())
    } else {
        Tokens::Unicode(line.split_whitespace())
    }
}

/// The iterator of [`tokens`].
pub(crate) enum Tokens<'a> {
    /// An ASCII line.
    Ascii(std::str::SplitAsciiWhitespace<'a>),
    /// Any other line.
    Unicode(std::str::SplitWhitespace<'a>),
}

impl<'a> Iterator for Tokens<'a> {
    type Item = &'a str;

    fn next(&mut self) -> Option<&'a str> {
        match self {
            Tokens::Ascii(it) => it.next(),
            Tokens::Unicode(it) => it.next(),
        }
    }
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
    checked_number(token, parse_f64(token), line, what)
}

/// [`number`] for a token already parsed with [`parse_f64`] (`parsed`).
pub(crate) fn checked_number(
    token: &str,
    parsed: Option<f64>,
    line: usize,
    what: &str,
) -> Result<f64, ReadError> {
    match parsed {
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

/// A token or line shortened to at most 40 characters for an error message, control
/// characters shown escaped (`\u{1b}`): the message quotes the file, and a front end may print
/// it to a terminal.
pub(crate) fn clip(text: &str) -> String {
    let text = text.trim();
    let shown = match text.char_indices().nth(40) {
        Some((idx, _)) => format!("{}...", &text[..idx]),
        None => text.to_string(),
    };
    if !shown.chars().any(char::is_control) {
        return shown;
    }
    let mut escaped = String::with_capacity(shown.len() + 8);
    for c in shown.chars() {
        if c.is_control() {
            escaped.extend(c.escape_unicode());
        } else {
            escaped.push(c);
        }
    }
    escaped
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
    let path = display_path(path);
    let mut db = parsed.map_err(|e| e.with_path(&path))?;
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
    fn clipped_tokens_show_control_characters_escaped() {
        assert_eq!(clip("a\u{1b}[2Jb"), "a\\u{1b}[2Jb");
        assert_eq!(clip("  plain  "), "plain");
        assert_eq!(clip(&"x".repeat(50)), format!("{}...", "x".repeat(40)));
    }

    #[test]
    fn tokens_split_as_split_whitespace() {
        for line in
            ["  -0.1E+01  1 \t 3  7.7E+03\r", "a\x0Bb\x0Cc", "1\u{a0}2 \u{2003}3 é", "", "   "]
        {
            let want: Vec<_> = line.split_whitespace().collect();
            assert_eq!(tokens(line).collect::<Vec<_>>(), want, "{line:?}");
        }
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
