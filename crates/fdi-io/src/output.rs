//! The outputs of one run, committed together or not at all.
//!
//! An [`OutputSet`] is built before any work: [`OutputSet::protect`] names the inputs, and
//! [`OutputSet::add`] resolves each output target at once, so that a target that is an input, a
//! directory or another output of the same run fails before anything is computed. Then each
//! output's bytes are staged ([`OutputSet::stage`]) and [`OutputSet::commit`] puts them all in
//! place; a set dropped without a commit leaves every target as it was and no temporary file.
//!
//! What a target is decides how it is written:
//!
//! | target | written |
//! | --- | --- |
//! | absent (its directory exists) | a temporary file in its directory, renamed into place |
//! | regular file | the same: replaced atomically |
//! | symbolic link to a regular file | the file it points to is replaced atomically; the link stays |
//! | dangling symbolic link | the file it points to is created |
//! | character device, FIFO, socket | opened for writing and written directly, no rename |
//! | directory | refused: [`WriteErrorKind::IsDirectory`] |
//! | an input of the run | refused: [`WriteErrorKind::IsInput`] |
//! | the same file as another output | refused: [`WriteErrorKind::SameOutput`] |
//!
//! Staging does everything that can fail except the last step: the temporary file is created in
//! the target's directory, written and flushed to disk. Committing first writes the special
//! files (a full disk behind `/dev/full` fails there, before any rename), then renames the
//! temporary files one after the other. The windows left: a rename that fails after an
//! earlier one succeeded (the directory made read-only or removed in between, another file
//! system mounted over it), when the error names the outputs already in place and the others
//! are left as they were; a special file written before another special file failed (what went
//! into a FIFO cannot be taken back); and a signal that ends the process between two renames.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{WriteError, WriteErrorKind};
use crate::temp::{TempFile, sweep_stale};

/// Writes `bytes` to `path` atomically, as an [`OutputSet`] of one file: a temporary file in the
/// same directory (so the rename stays on one file system), flushed to disk, then renamed over
/// `path`. A symbolic link is followed (the file it points to is replaced, the link stays); a
/// character device, FIFO or socket is written directly.
///
/// # Errors
/// [`WriteErrorKind::Io`] naming `path` when the directory does not exist or is not writable,
/// or the write or rename fails; the temporary file is then removed and `path` is unchanged.
/// [`WriteErrorKind::IsDirectory`] when `path` is a directory.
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
    let mut set = OutputSet::new();
    let slot = set.add(path)?;
    set.stage(slot, bytes)?;
    set.commit()
}

/// A handle on one output of an [`OutputSet`], returned by [`OutputSet::add`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Slot(usize);

/// What an output target is, as [`OutputSet::add`] found it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum TargetKind {
    /// Nothing there yet: the file is created.
    New,
    /// A regular file (possibly behind symbolic links): replaced atomically.
    Regular,
    /// A character device, FIFO or socket: written directly.
    Special,
}

/// The identity of a file: device and inode on Unix, else the canonical path.
#[derive(Debug, Clone, PartialEq, Eq)]
enum FileId {
    #[cfg(unix)]
    Inode(u64, u64),
    Path(PathBuf),
}

impl FileId {
    /// The identity of the existing file `path` (symbolic links followed).
    fn of(path: &Path, meta: &std::fs::Metadata) -> FileId {
        #[cfg(unix)]
        {
            let _ = path;
            use std::os::unix::fs::MetadataExt;
            FileId::Inode(meta.dev(), meta.ino())
        }
        #[cfg(not(unix))]
        {
            let _ = meta;
            FileId::Path(std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf()))
        }
    }
}

/// An input the outputs must not overwrite.
#[derive(Debug)]
struct Input {
    path: PathBuf,
    id: Option<FileId>,
}

/// How an output reaches its target.
#[derive(Debug)]
enum Dest {
    /// Through a temporary file in the directory of `path` (symbolic links resolved), renamed
    /// over `path`.
    Replace { path: PathBuf },
    /// Written directly to the special file `path`.
    Direct { path: PathBuf },
}

/// What was staged for an output.
#[derive(Debug)]
enum Staged {
    Temp(TempFile),
    Bytes(Vec<u8>),
}

/// One output: the path asked for, how it is written, its identity and what was staged.
#[derive(Debug)]
struct Entry {
    requested: PathBuf,
    kind: TargetKind,
    dest: Dest,
    id: FileId,
    staged: Option<Staged>,
}

/// The outputs of one run, resolved before any work and committed together.
///
/// # Examples
/// ```
/// use fdi_io::output::OutputSet;
///
/// let dir = tempfile::tempdir()?;
/// let input = dir.path().join("vessel.1");
/// std::fs::write(&input, "0.0 3 3 1.0\n")?;
/// let mut set = OutputSet::new();
/// set.protect(&input)?;
/// // An input is never a target.
/// assert!(set.add(&input).is_err());
/// let model = set.add(&dir.path().join("model.json"))?;
/// let ss = set.add(&dir.path().join("model.ss"))?;
/// set.stage(model, b"{}\n")?;
/// set.stage(ss, b"...\n")?;
/// set.commit()?;
/// assert_eq!(std::fs::read(dir.path().join("model.json"))?, b"{}\n");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Default)]
pub struct OutputSet {
    inputs: Vec<Input>,
    entries: Vec<Entry>,
    /// Directories already swept of stale temporary files.
    swept: Vec<PathBuf>,
}

impl OutputSet {
    /// An empty set.
    pub fn new() -> Self {
        OutputSet::default()
    }

    /// Records `input` as an input of the run: no output may be the same file (same device and
    /// inode, or the same path). An input that does not exist protects nothing: reading it
    /// fails, and that is the error to report.
    ///
    /// # Errors
    /// [`WriteErrorKind::IsInput`] when an output already added is this file.
    pub fn protect(&mut self, input: &Path) -> Result<(), WriteError> {
        let id = std::fs::metadata(input).ok().map(|m| FileId::of(input, &m));
        let new = Input { path: input.to_path_buf(), id };
        if let Some(e) = self.entries.iter().find(|e| new.is(&e.requested, &e.id)) {
            return Err(is_input(&new.path, &e.requested));
        }
        self.inputs.push(new);
        Ok(())
    }

    /// Resolves the output target `path` and adds it to the set (see the module docs for what
    /// each kind of target becomes).
    ///
    /// # Errors
    /// With `path` attached: [`WriteErrorKind::IsDirectory`]; [`WriteErrorKind::IsInput`] when
    /// it is an input given to [`protect`](Self::protect); [`WriteErrorKind::SameOutput`] when
    /// an output already added is the same file (except character devices, which two outputs
    /// may share, `/dev/null` for instance); [`WriteErrorKind::Io`] when its directory does not
    /// exist or it cannot be examined.
    pub fn add(&mut self, path: &Path) -> Result<Slot, WriteError> {
        let entry = resolve(path).map_err(|e| e.with_path(path))?;
        if let Some(input) = self.inputs.iter().find(|i| i.is(path, &entry.id)) {
            return Err(is_input(&input.path, path));
        }
        let shareable = entry.kind == TargetKind::Special && is_char_device(path);
        if let Some(other) = self.entries.iter().find(|e| e.id == entry.id && !shareable) {
            return Err(WriteError::new(WriteErrorKind::SameOutput {
                first: other.requested.clone(),
                second: path.to_path_buf(),
            }));
        }
        self.entries.push(entry);
        Ok(Slot(self.entries.len() - 1))
    }

    /// What the target of `slot` is.
    pub fn kind(&self, slot: Slot) -> Option<TargetKind> {
        self.entries.get(slot.0).map(|e| e.kind)
    }

    /// Stages `bytes` for `slot`: into a temporary file in the target's directory, written and
    /// flushed to disk (after removing the stale temporary files of dead processes there), or,
    /// for a special file, kept in memory for [`commit`](Self::commit). Staging a slot again
    /// replaces what was staged.
    ///
    /// # Errors
    /// [`WriteErrorKind::Io`] naming the target when the temporary file cannot be created,
    /// written or flushed (nothing is left behind then), or the slot is not of this set.
    pub fn stage(&mut self, slot: Slot, bytes: &[u8]) -> Result<(), WriteError> {
        let Some(entry) = self.entries.get_mut(slot.0) else {
            return Err(io_error("this output is not of the set"));
        };
        let fail = |what: &str, e: &std::io::Error| {
            io_error(format!("{what}: {}", lower(e))).with_path(&entry.requested)
        };
        let staged = match &entry.dest {
            Dest::Direct { .. } => Staged::Bytes(bytes.to_vec()),
            Dest::Replace { path } => {
                let dir = parent(path);
                if !self.swept.iter().any(|d| d == dir) {
                    sweep_stale(dir);
                    self.swept.push(dir.to_path_buf());
                }
                let mut tmp = TempFile::new_in(dir, ".tmp").map_err(|e| {
                    fail(&format!("cannot create a temporary file in `{}`", dir.display()), &e)
                })?;
                let file = tmp.as_file_mut().map_err(|e| fail("cannot write", &e))?;
                if entry.kind == TargetKind::Regular {
                    // A file replaced keeps its permissions, as when it is rewritten in place.
                    if let Ok(meta) = std::fs::metadata(path) {
                        file.set_permissions(meta.permissions())
                            .map_err(|e| fail("cannot set the permissions", &e))?;
                    }
                }
                file.write_all(bytes).map_err(|e| fail("cannot write", &e))?;
                file.sync_all().map_err(|e| fail("cannot flush to disk", &e))?;
                Staged::Temp(tmp)
            }
        };
        entry.staged = Some(staged);
        Ok(())
    }

    /// Puts every staged output in place: first the special files are written, then the
    /// temporary files renamed over their targets.
    ///
    /// # Errors
    /// [`WriteErrorKind::Io`] naming the target: an output never staged (nothing is written
    /// then), a special file that cannot be opened or written (`/dev/full`: no space left on
    /// device; nothing is renamed then), or a failed rename (the outputs renamed before it are
    /// named in the message; the rest are left as they were). No temporary file is left.
    pub fn commit(mut self) -> Result<(), WriteError> {
        if let Some(e) = self.entries.iter().find(|e| e.staged.is_none()) {
            return Err(io_error("nothing was staged for this output").with_path(&e.requested));
        }
        for e in &self.entries {
            if let (Dest::Direct { path }, Some(Staged::Bytes(bytes))) = (&e.dest, &e.staged) {
                write_direct(path, bytes).map_err(|err| {
                    io_error(format!("cannot write: {}", lower(&err))).with_path(&e.requested)
                })?;
            }
        }
        let mut done: Vec<PathBuf> = Vec::new();
        let mut synced: Vec<PathBuf> = Vec::new();
        for e in &mut self.entries {
            if let (Dest::Replace { path }, Some(Staged::Temp(_))) = (&e.dest, &e.staged) {
                let path = path.clone();
                let Some(Staged::Temp(tmp)) = e.staged.take() else { continue };
                tmp.persist(&path).map_err(|err| {
                    let mut msg =
                        format!("cannot rename the temporary file into place: {}", lower(&err));
                    if !done.is_empty() {
                        let names: Vec<String> =
                            done.iter().map(|p| p.display().to_string()).collect();
                        msg.push_str(&format!(" (already written: {})", names.join(", ")));
                    }
                    io_error(msg).with_path(&e.requested)
                })?;
                done.push(e.requested.clone());
                if !synced.iter().any(|d| d == parent(&path)) {
                    synced.push(parent(&path).to_path_buf());
                }
            }
        }
        // The renames themselves reach the disk with their directories. Some file systems
        // cannot sync a directory; the files are in place all the same.
        for dir in synced {
            let _ = std::fs::File::open(dir).and_then(|d| d.sync_all());
        }
        Ok(())
    }
}

impl Input {
    /// Whether the output `path` with identity `id` is this input.
    fn is(&self, path: &Path, id: &FileId) -> bool {
        self.id.as_ref().is_some_and(|own| own == id || self.path == path)
    }
}

fn is_input(input: &Path, output: &Path) -> WriteError {
    WriteError::new(WriteErrorKind::IsInput {
        input: input.to_path_buf(),
        output: output.to_path_buf(),
    })
}

fn io_error(msg: impl Into<String>) -> WriteError {
    WriteError::new(WriteErrorKind::Io(msg.into()))
}

/// An I/O error's message with a lower-case first letter (`no space left on device (os error
/// 28)`), as every message of fdi reads.
fn lower(e: &std::io::Error) -> String {
    let s = e.to_string();
    let mut chars = s.chars();
    match chars.next() {
        Some(c) if c.is_uppercase() && !chars.next().is_some_and(char::is_uppercase) => {
            c.to_lowercase().chain(s.chars().skip(1)).collect()
        }
        _ => s,
    }
}

/// The directory of `path` (`.` for a bare file name).
fn parent(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

#[cfg(unix)]
fn is_char_device(path: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::metadata(path).is_ok_and(|m| m.file_type().is_char_device())
}

#[cfg(not(unix))]
fn is_char_device(_path: &Path) -> bool {
    false
}

/// Writes `bytes` to the special file `path` (opened for writing only: never created, never
/// renamed); a FIFO blocks here until a reader opens it.
fn write_direct(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = std::fs::OpenOptions::new().write(true).open(path)?;
    f.write_all(bytes)?;
    f.flush()
}

/// How many symbolic links are followed before giving up (Linux's limit).
const MAX_LINKS: usize = 40;

/// Finds what `path` is and how it is to be written.
fn resolve(path: &Path) -> Result<Entry, WriteError> {
    let examine = |e: std::io::Error| io_error(format!("cannot examine the target: {}", lower(&e)));
    match std::fs::symlink_metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return new_file(path, path),
        Err(e) => return Err(examine(e)),
        Ok(_) => {}
    }
    // Followed by the kernel, which also knows the links of `/proc/self/fd` (`/dev/stdout`).
    let meta = match std::fs::metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return new_file(path, &follow_dangling(path)?);
        }
        Err(e) => return Err(examine(e)),
    };
    if meta.is_dir() {
        return Err(WriteError::new(WriteErrorKind::IsDirectory));
    }
    let id = FileId::of(path, &meta);
    let requested = path.to_path_buf();
    let (kind, dest) = if meta.is_file() {
        let real = std::fs::canonicalize(path).map_err(examine)?;
        (TargetKind::Regular, Dest::Replace { path: real })
    } else {
        (TargetKind::Special, Dest::Direct { path: requested.clone() })
    };
    Ok(Entry { requested, kind, dest, id, staged: None })
}

/// The path a dangling symbolic link `path` names at the end of its chain.
fn follow_dangling(path: &Path) -> Result<PathBuf, WriteError> {
    let mut target = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match std::fs::symlink_metadata(&target) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&target)
                    .map_err(|e| io_error(format!("cannot read the link: {}", lower(&e))))?;
                target = parent(&target).join(link);
            }
            _ => return Ok(target),
        }
    }
    Err(io_error("too many levels of symbolic links"))
}

/// A target that does not exist yet, `target` once symbolic links are followed: its directory
/// must exist.
fn new_file(path: &Path, target: &Path) -> Result<Entry, WriteError> {
    let dir = parent(target);
    let dir_meta = std::fs::metadata(dir);
    if !dir_meta.as_ref().is_ok_and(std::fs::Metadata::is_dir) {
        let what = if dir_meta.is_ok() { "is not a directory" } else { "does not exist" };
        return Err(io_error(format!("the directory `{}` {what}", dir.display())));
    }
    let canonical_dir = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
    let id = FileId::Path(match target.file_name() {
        Some(name) => canonical_dir.join(name),
        None => target.to_path_buf(),
    });
    Ok(Entry {
        requested: path.to_path_buf(),
        kind: TargetKind::New,
        dest: Dest::Replace { path: target.to_path_buf() },
        id,
        staged: None,
    })
}

#[cfg(test)]
mod tests;
