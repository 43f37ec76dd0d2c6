//! Classification of failures into exit codes.

use std::fmt;

/// A failure caused by the command line itself (a missing input file, an unknown format name,
/// an option value that does not parse): exit code 2. Everything else is a data error (1).
#[derive(Debug)]
pub(crate) struct UsageError(pub(crate) String);

impl fmt::Display for UsageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// Shorthand to build an `anyhow::Error` carrying a [`UsageError`].
pub(crate) fn usage(msg: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(UsageError(msg.into()))
}

/// Exit code of `fdi fit` when the models were written but at least one coupling's verdict is
/// `fail` (not 1 or 2, so that batch scripts can tell it from an error).
pub(crate) const EXIT_FAILED_MODELS: u8 = 3;

/// 2 for usage errors, 1 otherwise.
pub(crate) fn exit_code(err: &anyhow::Error) -> u8 {
    if err.chain().any(|e| e.downcast_ref::<UsageError>().is_some()) { 2 } else { 1 }
}

/// Whether the failure is a closed stdout (`fdi ... | head`), which is not an error.
pub(crate) fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|e| {
        e.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
