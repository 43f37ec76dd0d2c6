//! Temporary files that become outputs by a rename, and what keeps them from outliving the run.
//!
//! Every temporary file is named `.fdi-<pid>-<random>.tmp` (a MAT-file `.fdi-<pid>-<random>.mat.tmp`)
//! and is recorded, while it exists, in a process-wide registry: a front end's signal handler
//! calls [`remove_temp_files`] so that an interrupted run leaves nothing behind, and a later run
//! that stages into the same directory removes the temporary files of processes that no longer
//! run ([`sweep_stale`]), which covers what even a handler cannot (SIGKILL, a power cut).

use std::io;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};
use std::time::{Duration, SystemTime};

/// How old a dead process's temporary file must be before a later run removes it: a file of a
/// run that has just died is left alone for a while, in case the pid test is wrong (a pid
/// namespace other than the one `/proc` shows).
pub(crate) const STALE_AGE: Duration = Duration::from_secs(300);

/// The temporary files that exist now, and whether a signal handler has closed the registry.
struct Registry {
    /// Set by [`remove_temp_files`]: no temporary file is created after it.
    closed: bool,
    /// The live temporary files.
    paths: Vec<PathBuf>,
}

static REGISTRY: Mutex<Registry> = Mutex::new(Registry { closed: false, paths: Vec::new() });

/// The registry, even after a thread panicked while holding it (it holds only paths).
fn registry() -> MutexGuard<'static, Registry> {
    REGISTRY.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Removes every temporary file this process has created and not yet renamed or removed, and
/// refuses to create new ones from now on; returns how many were removed.
///
/// Meant for a signal handler (SIGINT, SIGTERM) that exits right after: a file renamed into
/// place stays, a temporary file goes, and a write that starts afterwards fails instead of
/// leaving a new one. It takes a lock, so call it from a thread (as `signal-hook`'s iterator
/// runs handlers), not from inside an asynchronous signal handler.
pub fn remove_temp_files() -> usize {
    let mut reg = registry();
    reg.closed = true;
    let paths = std::mem::take(&mut reg.paths);
    paths.iter().filter(|p| std::fs::remove_file(p).is_ok()).count()
}

/// A registered temporary file in the directory of an output: removed when dropped, unless it
/// was renamed into place by [`TempFile::persist`].
#[derive(Debug)]
pub(crate) struct TempFile {
    /// `None` once persisted (or while being dropped).
    file: Option<tempfile::NamedTempFile>,
}

impl TempFile {
    /// A new temporary file in `dir`, `.fdi-<pid>-<random><suffix>`, created with mode 0666 less
    /// the umask on Unix, like any file a program creates (tempfile's default, 0600, would leave
    /// model files unreadable to the rest of a team).
    ///
    /// Created and registered under the registry's lock, so that [`remove_temp_files`] sees
    /// every file that exists.
    pub(crate) fn new_in(dir: &Path, suffix: &str) -> io::Result<TempFile> {
        let mut builder = tempfile::Builder::new();
        let prefix = format!(".fdi-{}-", std::process::id());
        builder.prefix(&prefix).suffix(suffix);
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o666));
        }
        let mut reg = registry();
        if reg.closed {
            return Err(io::Error::new(io::ErrorKind::Interrupted, "interrupted by a signal"));
        }
        let file = builder.tempfile_in(dir)?;
        reg.paths.push(file.path().to_path_buf());
        Ok(TempFile { file: Some(file) })
    }

    /// The temporary file's path.
    pub(crate) fn path(&self) -> &Path {
        self.file.as_ref().map_or(Path::new(""), |f| f.path())
    }

    /// The open file, for writing.
    pub(crate) fn as_file_mut(&mut self) -> io::Result<&mut std::fs::File> {
        self.file.as_mut().map(|f| f.as_file_mut()).ok_or_else(gone)
    }

    /// Renames the file over `dest`; on failure the temporary file is removed.
    pub(crate) fn persist(mut self, dest: &Path) -> io::Result<()> {
        let file = self.file.take().ok_or_else(gone)?;
        let path = file.path().to_path_buf();
        let mut reg = registry();
        let result = match file.persist(dest) {
            Ok(_) => Ok(()),
            // Dropping the returned file removes it.
            Err(e) => Err(e.error),
        };
        reg.paths.retain(|p| *p != path);
        result
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if let Some(file) = self.file.take() {
            let path = file.path().to_path_buf();
            let mut reg = registry();
            drop(file);
            reg.paths.retain(|p| *p != path);
        }
    }
}

fn gone() -> io::Error {
    io::Error::other("the temporary file is gone")
}

/// The pid in a temporary file name `.fdi-<pid>-<random>.tmp` (or `...mat.tmp`), if it is one.
fn temp_pid(name: &str) -> Option<u32> {
    let rest = name.strip_prefix(".fdi-")?.strip_suffix(".tmp")?;
    let (pid, random) = rest.split_once('-')?;
    if random.is_empty() || pid.is_empty() || !pid.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    pid.parse().ok()
}

/// Whether process `pid` certainly no longer runs: `/proc/<pid>` is absent while `/proc/self`
/// is there (Linux). Elsewhere nothing is certain, and nothing is removed.
fn is_dead(pid: u32) -> bool {
    let proc = Path::new("/proc");
    proc.join("self").exists() && !proc.join(pid.to_string()).exists()
}

/// Removes the temporary files of dead processes from `dir`: regular files named
/// `.fdi-<pid>-<random>.tmp` whose pid is not this process and no longer runs, last modified at
/// least [`STALE_AGE`] ago. Nothing else is touched; failures are ignored (the directory is only
/// being tidied). Returns the files removed.
pub(crate) fn sweep_stale(dir: &Path) -> Vec<PathBuf> {
    sweep_stale_at(dir, SystemTime::now(), STALE_AGE, is_dead)
}

/// [`sweep_stale`] with the clock, the age and the pid test given (for tests).
fn sweep_stale_at(
    dir: &Path,
    now: SystemTime,
    age: Duration,
    dead: impl Fn(u32) -> bool,
) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Vec::new() };
    let own = std::process::id();
    let mut removed = Vec::new();
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(temp_pid) else { continue };
        if pid == own || !dead(pid) {
            continue;
        }
        // `DirEntry::metadata` does not follow a symbolic link: only regular files go.
        let Ok(meta) = entry.metadata() else { continue };
        let old = meta
            .modified()
            .ok()
            .and_then(|m| now.duration_since(m).ok())
            .is_some_and(|elapsed| elapsed >= age);
        if meta.is_file() && old && std::fs::remove_file(entry.path()).is_ok() {
            removed.push(entry.path());
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::dir_names;

    #[test]
    fn temp_files_carry_the_pid_and_are_removed_when_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let tmp = TempFile::new_in(dir.path(), ".tmp").unwrap();
        let name = tmp.path().file_name().unwrap().to_str().unwrap().to_string();
        assert_eq!(temp_pid(&name), Some(std::process::id()), "{name}");
        assert!(registry().paths.iter().any(|p| p == tmp.path()));
        let path = tmp.path().to_path_buf();
        drop(tmp);
        assert!(!path.exists());
        assert!(!registry().paths.contains(&path));
    }

    #[test]
    fn temp_names_are_recognised_and_nothing_else() {
        assert_eq!(temp_pid(".fdi-123-abcDEF.tmp"), Some(123));
        assert_eq!(temp_pid(".fdi-123-abcDEF.mat.tmp"), Some(123));
        for other in [".fdi-abcdef.tmp", ".fdi--x.tmp", ".fdi-12-.tmp", "fdi-1-a.tmp", ".fdi-1-a"] {
            assert_eq!(temp_pid(other), None, "{other}");
        }
    }

    #[test]
    // Skipped without /proc, and says so on stderr.
    #[allow(clippy::print_stderr)]
    fn stale_temp_files_of_dead_processes_are_removed_and_nothing_else() {
        if !Path::new("/proc/self").exists() {
            eprintln!("note: no /proc here: dead processes cannot be told; the sweep is skipped");
            return;
        }
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        // pid 4999999 is above Linux's PID_MAX_LIMIT (2²²): no process has it.
        let dead = 4_999_999u32;
        let old = SystemTime::now() - Duration::from_secs(3600);
        let touch = |name: &str, when: SystemTime| {
            let f = std::fs::File::create(d.join(name)).unwrap();
            f.set_modified(when).unwrap();
        };
        touch(&format!(".fdi-{dead}-aB3xYz.tmp"), old);
        touch(&format!(".fdi-{dead}-q9.mat.tmp"), old);
        // A dead process's fresh file, this process's old file, files of other names.
        touch(&format!(".fdi-{dead}-fresh1.tmp"), SystemTime::now());
        touch(&format!(".fdi-{}-mine12.tmp", std::process::id()), old);
        touch(".fdi-Ab12Cd.tmp", old);
        touch("model.json", old);
        touch(&format!(".fdi-{dead}-aB3xYz.tmp.bak"), old);
        std::fs::create_dir(d.join(format!(".fdi-{dead}-dir.tmp"))).unwrap();
        let removed = sweep_stale(d);
        assert_eq!(removed.len(), 2, "{removed:?}");
        let mut kept = vec![
            format!(".fdi-{dead}-aB3xYz.tmp.bak"),
            format!(".fdi-{dead}-dir.tmp"),
            format!(".fdi-{dead}-fresh1.tmp"),
            format!(".fdi-{}-mine12.tmp", std::process::id()),
            ".fdi-Ab12Cd.tmp".to_string(),
            "model.json".to_string(),
        ];
        kept.sort();
        assert_eq!(dir_names(d), kept);
        // A live pid is never swept, however old its file.
        touch(".fdi-1-init00.tmp", old);
        sweep_stale_at(d, SystemTime::now(), STALE_AGE, |_| false);
        assert!(d.join(".fdi-1-init00.tmp").exists());
    }
}
