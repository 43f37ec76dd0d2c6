//! Atomic file output: write a temporary file in the destination directory, then rename it over
//! the destination, so a failed or interrupted write never leaves a partial file.

use std::io::Write;
use std::path::Path;

use crate::error::{WriteError, WriteErrorKind};

/// Writes `bytes` to `path` atomically: a temporary file in the same directory (so the rename
/// stays on one file system), flushed to disk, then renamed over `path`.
///
/// # Errors
/// [`WriteErrorKind::Io`] naming `path` when the directory does not exist or is not writable, or
/// the write or rename fails; the temporary file is then removed and `path` is unchanged.
///
/// # Examples
/// ```
/// let dir = tempfile::tempdir()?;
/// let path = dir.path().join("out.json");
/// fdi_io::write_atomic(&path, b"{}\n")?;
/// assert_eq!(std::fs::read(&path)?, b"{}\n");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let fail = |what: &str, err: &std::io::Error| {
        WriteError::new(WriteErrorKind::Io(format!("{what}: {err}"))).with_path(path)
    };
    let mut tmp = temp_file_in(dir, ".tmp")
        .map_err(|e| fail(&format!("cannot create a temporary file in `{}`", dir.display()), &e))?;
    tmp.write_all(bytes).map_err(|e| fail("cannot write", &e))?;
    tmp.as_file().sync_all().map_err(|e| fail("cannot flush to disk", &e))?;
    tmp.persist(path).map_err(|e| fail("cannot rename the temporary file into place", &e.error))?;
    Ok(())
}

/// A temporary file in `dir` that becomes an ordinary output file when renamed: created with
/// mode 0666 less the umask on Unix, like any file a program creates (tempfile's default, 0600,
/// would leave model files unreadable to the rest of a team).
pub(crate) fn temp_file_in(dir: &Path, suffix: &str) -> std::io::Result<tempfile::NamedTempFile> {
    let mut builder = tempfile::Builder::new();
    builder.prefix(".fdi-").suffix(suffix);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    builder.tempfile_in(dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn output_files_get_the_usual_permissions() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("model.json");
        write_atomic(&path, b"{}").unwrap();
        let mode = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
        // 0666 less the umask: readable by everyone unless the umask says otherwise, and never
        // the 0600 of a private temporary file when the umask allows more.
        let umask = {
            let probe = dir.path().join("probe");
            std::fs::write(&probe, b"").unwrap();
            0o666 & !(std::fs::metadata(&probe).unwrap().permissions().mode() & 0o777)
        };
        assert_eq!(mode, 0o666 & !umask, "mode {mode:o}, umask {umask:o}");
    }

    #[test]
    fn writes_and_replaces_without_leftovers() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("db.json");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        let names: Vec<_> =
            std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, [std::ffi::OsString::from("db.json")]);
    }

    #[test]
    fn missing_directory_names_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("no-such-dir").join("db.json");
        let e = write_atomic(&path, b"x").unwrap_err();
        let shown = e.to_string();
        let want = format!(
            "{}: cannot create a temporary file in `{}`: ",
            path.display(),
            path.parent().unwrap().display()
        );
        assert!(shown.starts_with(&want), "{shown}");
        assert!(!path.exists());
    }

    #[test]
    fn failed_write_keeps_the_old_file() {
        // A directory in the way of the rename: the old content (none) stays, no temp file left.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("taken");
        std::fs::create_dir(&path).unwrap();
        std::fs::write(path.join("inside"), b"keep").unwrap();
        let e = write_atomic(&path, b"x").unwrap_err();
        assert!(e.to_string().contains("cannot rename the temporary file into place"), "{e}");
        assert_eq!(std::fs::read(path.join("inside")).unwrap(), b"keep");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
