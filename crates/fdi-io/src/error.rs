//! The error types of the readers ([`ReadError`]) and of the writers ([`WriteError`]): what
//! went wrong, and where.

use std::fmt;
use std::path::PathBuf;

/// A read failure, naming the file and the line when known.
///
/// `parse_*` functions fill in the line; `read_*` wrappers add the path. Displayed as
/// `path:line: message`, e.g. `fpso.1:1043: expected 5 columns \`PER I J A B\`, found 3`.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadError {
    /// File concerned, when reading from a file.
    pub path: Option<PathBuf>,
    /// 1-based line number, when one line is concerned.
    pub line: Option<usize>,
    /// What went wrong.
    pub kind: ReadErrorKind,
}

/// What went wrong while reading.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ReadErrorKind {
    /// The operating system refused (missing file, permission, ...).
    #[error("{0}")]
    Io(String),
    /// The file is empty.
    #[error("the file is empty")]
    Empty,
    /// The input is larger than the reader accepts (a hostile or endless input is not read
    /// to its end).
    #[error("larger than the limit of {limit} bytes")]
    TooLarge {
        /// The limit, bytes.
        limit: u64,
    },
    /// The database holds no sample at a finite positive frequency (only ω = 0 or ω = ∞, or
    /// rows of nothing).
    #[error("no frequency samples (added mass and damping at a finite frequency)")]
    NoFrequencies,
    /// The content is not what the format expects at this place.
    #[error("expected {expected}, found {found}")]
    Syntax {
        /// What the format requires here.
        expected: String,
        /// What was found instead.
        found: String,
    },
    /// A number is NaN or infinite where a finite value is required.
    #[error("non-finite value {value} in {what}")]
    NonFinite {
        /// The quantity concerned.
        what: String,
        /// The text or value found.
        value: String,
    },
    /// A value is out of its valid range (negative period other than -1, index 0, ...).
    #[error("invalid {what}: {detail}")]
    Invalid {
        /// The quantity concerned.
        what: String,
        /// Why it is invalid.
        detail: String,
    },
    /// Two parts of the file contradict each other (duplicate rows with different values, ...).
    #[error("inconsistent data: {0}")]
    Inconsistent(String),
    /// Something the reader needs is missing (a variable, a section, a frequency).
    #[error("missing {0}")]
    Missing(String),
    /// The JSON text is malformed or does not match the schema (serde_json's message; the
    /// line is in [`ReadError::line`]).
    #[error("{message} (column {column})")]
    Json {
        /// What serde_json reported, without its position.
        message: String,
        /// 1-based column in the line.
        column: usize,
    },
    /// The format could not be recognised.
    #[error("unrecognised format: {0}")]
    UnknownFormat(String),
    /// The file uses a feature this reader does not support.
    #[error("unsupported: {0}")]
    Unsupported(String),
}

impl ReadError {
    /// An error at a line, without a path yet.
    pub fn at(line: usize, kind: ReadErrorKind) -> Self {
        ReadError { path: None, line: Some(line), kind }
    }

    /// An error concerning the whole input.
    pub fn new(kind: ReadErrorKind) -> Self {
        ReadError { path: None, line: None, kind }
    }

    /// The same error, attributed to `path` (kept if already set).
    pub fn with_path(mut self, path: impl Into<PathBuf>) -> Self {
        if self.path.is_none() {
            self.path = Some(path.into());
        }
        self
    }

    /// A serde_json error, at its line, with its column and message (the position serde_json
    /// appends to its message is moved into the structured fields).
    pub fn json(err: &serde_json::Error) -> Self {
        let text = err.to_string();
        let message = match text.rfind(" at line ") {
            Some(pos) if err.line() > 0 => text[..pos].to_string(),
            _ => text,
        };
        let kind = ReadErrorKind::Json { message, column: err.column() };
        ReadError { path: None, line: (err.line() > 0).then_some(err.line()), kind }
    }

    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, err: &std::io::Error) -> Self {
        ReadError { path: Some(path.into()), line: None, kind: ReadErrorKind::Io(err.to_string()) }
    }
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.path, self.line) {
            (Some(p), Some(l)) => write!(f, "{}:{l}: {}", p.display(), self.kind),
            (Some(p), None) => write!(f, "{}: {}", p.display(), self.kind),
            (None, Some(l)) => write!(f, "line {l}: {}", self.kind),
            (None, None) => write!(f, "{}", self.kind),
        }
    }
}

impl std::error::Error for ReadError {}

/// A write failure (of a model, a state-space file, a MAT-file, a CSV or JSON document),
/// naming the file when known.
///
/// `to_*` functions (text or bytes in memory) leave the path empty; `write_*` functions add it.
/// Displayed as `path: message`, e.g. `model.json: invalid couplings[0].den: not monic: leading
/// coefficient 2`.
#[derive(Debug, Clone, PartialEq)]
pub struct WriteError {
    /// File concerned, when writing to a file.
    pub path: Option<PathBuf>,
    /// What went wrong.
    pub kind: WriteErrorKind,
}

/// What went wrong while writing.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WriteErrorKind {
    /// The operating system refused (missing directory, permission, failed rename, ...).
    #[error("{0}")]
    Io(String),
    /// A value is out of its valid range, or a shape does not match.
    #[error("invalid {what}: {detail}")]
    Invalid {
        /// The quantity concerned (a field path such as `couplings[2].den`, a matrix name).
        what: String,
        /// Why it is invalid.
        detail: String,
    },
    /// A number is NaN or infinite where a finite value is required.
    #[error("non-finite value {value} in {what}")]
    NonFinite {
        /// The quantity concerned (a field path, a matrix entry such as `C[3][2]`).
        what: String,
        /// The value found.
        value: f64,
    },
    /// Two parts of what is written contradict each other (a state grouped under a DOF whose
    /// velocity does not drive it, ...).
    #[error("inconsistent data: {0}")]
    Inconsistent(String),
    /// A model names another schema than `fdi-model`.
    #[error("unrecognised format: {0}")]
    UnknownSchema(String),
    /// A model has a schema version this build does not write.
    #[error("unsupported: {0}")]
    Unsupported(String),
    /// The encoder failed (serde_json, rmp-serde, matrw).
    #[error("invalid {what}: {detail}")]
    Serialize {
        /// What was being encoded (`model`, `matrix`, `cell array`, ...).
        what: String,
        /// The encoder's message.
        detail: String,
    },
    /// An output target is an input of the same run (the same path, or the same file through
    /// a link).
    #[error("refusing to overwrite the input {}{}", .input.display(), same_file_note(.input, .output))]
    IsInput {
        /// The input, as given.
        input: PathBuf,
        /// The output target, as given.
        output: PathBuf,
    },
    /// Two outputs of one run are the same file.
    #[error("{} and {} are the same file", .first.display(), .second.display())]
    SameOutput {
        /// The output named first.
        first: PathBuf,
        /// The output named second.
        second: PathBuf,
    },
    /// An output target is a directory.
    #[error("is a directory")]
    IsDirectory,
}

/// ` (out.json is the same file)` when the output names the input by another path.
fn same_file_note(input: &std::path::Path, output: &std::path::Path) -> String {
    if input == output {
        String::new()
    } else {
        format!(" ({} is the same file)", output.display())
    }
}

impl WriteError {
    /// An error without a path yet.
    pub fn new(kind: WriteErrorKind) -> Self {
        WriteError { path: None, kind }
    }

    /// A [`WriteErrorKind::Invalid`] without a path yet.
    pub fn invalid(what: impl Into<String>, detail: impl Into<String>) -> Self {
        WriteError::new(WriteErrorKind::Invalid { what: what.into(), detail: detail.into() })
    }

    /// A [`WriteErrorKind::NonFinite`] without a path yet.
    pub fn non_finite(what: impl Into<String>, value: f64) -> Self {
        WriteError::new(WriteErrorKind::NonFinite { what: what.into(), value })
    }

    /// A [`WriteErrorKind::Serialize`] without a path yet.
    pub fn serialize(what: impl Into<String>, detail: impl fmt::Display) -> Self {
        WriteError::new(WriteErrorKind::Serialize { what: what.into(), detail: detail.to_string() })
    }

    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, err: &std::io::Error) -> Self {
        WriteError { path: Some(path.into()), kind: WriteErrorKind::Io(err.to_string()) }
    }

    /// The same error, attributed to `path` (kept if already set).
    pub fn with_path(mut self, path: impl Into<PathBuf>) -> Self {
        if self.path.is_none() {
            self.path = Some(path.into());
        }
        self
    }
}

impl fmt::Display for WriteError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.path {
            Some(p) => write!(f, "{}: {}", p.display(), self.kind),
            None => write!(f, "{}", self.kind),
        }
    }
}

impl std::error::Error for WriteError {}

/// A model file read back is checked by the same
/// [`ModelFile::validate`](crate::model::ModelFile::validate) as one about to be written; its
/// findings become read errors with the same message.
impl From<WriteError> for ReadError {
    fn from(e: WriteError) -> Self {
        let kind = match e.kind {
            WriteErrorKind::Io(m) => ReadErrorKind::Io(m),
            WriteErrorKind::Invalid { what, detail }
            | WriteErrorKind::Serialize { what, detail } => ReadErrorKind::Invalid { what, detail },
            WriteErrorKind::NonFinite { what, value } => {
                ReadErrorKind::NonFinite { what, value: value.to_string() }
            }
            WriteErrorKind::Inconsistent(m) => ReadErrorKind::Inconsistent(m),
            WriteErrorKind::UnknownSchema(m) => ReadErrorKind::UnknownFormat(m),
            WriteErrorKind::Unsupported(m) => ReadErrorKind::Unsupported(m),
            k @ (WriteErrorKind::IsInput { .. }
            | WriteErrorKind::SameOutput { .. }
            | WriteErrorKind::IsDirectory) => ReadErrorKind::Io(k.to_string()),
        };
        ReadError { path: e.path, line: None, kind }
    }
}
