//! Tests of [`OutputSet`]: resolution of each kind of target, all-or-nothing commits.

// A check skipped on this machine (no character device, no mkfifo) says so on stderr.
#![allow(clippy::print_stderr)]

use std::path::Path;

use super::*;
use crate::testutil::dir_names;

#[cfg(unix)]
fn char_device(path: &str) -> bool {
    use std::os::unix::fs::FileTypeExt;
    let ok = std::fs::metadata(path).is_ok_and(|m| m.file_type().is_char_device());
    if !ok {
        eprintln!("note: {path} is not a character device here; that check is skipped");
    }
    ok
}

#[test]
fn all_outputs_or_none_when_staging_fails() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut set = OutputSet::new();
    let a = set.add(&d.join("m.json")).unwrap();
    std::fs::create_dir(d.join("sub")).unwrap();
    let b = set.add(&d.join("sub/m.ss")).unwrap();
    set.stage(a, b"model").unwrap();
    // The directory goes away between resolution and staging: nothing is written at all.
    std::fs::remove_dir(d.join("sub")).unwrap();
    let e = set.stage(b, b"ss").unwrap_err();
    assert!(e.to_string().contains("cannot create a temporary file in"), "{e}");
    drop(set);
    assert_eq!(dir_names(d), Vec::<String>::new());
}

#[test]
fn commit_writes_every_output_and_leaves_no_temp() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("old.json"), b"old").unwrap();
    let mut set = OutputSet::new();
    let a = set.add(&d.join("old.json")).unwrap();
    let b = set.add(&d.join("new.ss")).unwrap();
    assert_eq!(set.kind(a), Some(TargetKind::Regular));
    assert_eq!(set.kind(b), Some(TargetKind::New));
    set.stage(a, b"A").unwrap();
    set.stage(b, b"B").unwrap();
    // Staged but not committed: the old content is still there.
    assert_eq!(std::fs::read(d.join("old.json")).unwrap(), b"old");
    set.commit().unwrap();
    assert_eq!(std::fs::read(d.join("old.json")).unwrap(), b"A");
    assert_eq!(std::fs::read(d.join("new.ss")).unwrap(), b"B");
    assert_eq!(dir_names(d), ["new.ss", "old.json"]);
}

#[test]
fn an_unstaged_output_commits_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut set = OutputSet::new();
    let a = set.add(&d.join("a")).unwrap();
    set.add(&d.join("b")).unwrap();
    set.stage(a, b"A").unwrap();
    let e = set.commit().unwrap_err();
    assert_eq!(
        e.to_string(),
        format!("{}: nothing was staged for this output", d.join("b").display())
    );
    assert_eq!(dir_names(d), Vec::<String>::new());
}

#[test]
fn inputs_are_refused_by_path_and_by_identity() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let input = d.join("x.1");
    std::fs::write(&input, b"data").unwrap();
    let mut set = OutputSet::new();
    set.protect(&input).unwrap();
    let e = set.add(&input).unwrap_err();
    assert_eq!(e.to_string(), format!("refusing to overwrite the input {}", input.display()));
    assert!(matches!(e.kind, WriteErrorKind::IsInput { .. }));
    #[cfg(unix)]
    {
        // The same file by another name: a hard link, a symbolic link.
        std::fs::hard_link(&input, d.join("hard")).unwrap();
        std::os::unix::fs::symlink("x.1", d.join("link")).unwrap();
        let e = set.add(&d.join("hard")).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "refusing to overwrite the input {} ({} is the same file)",
                input.display(),
                d.join("hard").display()
            )
        );
        let e = set.add(&d.join("link")).unwrap_err();
        assert!(matches!(e.kind, WriteErrorKind::IsInput { .. }), "{e}");
    }
    // An output added before the input is protected is refused then.
    let mut set = OutputSet::new();
    set.add(&input).unwrap();
    assert!(set.protect(&input).is_err());
    assert_eq!(std::fs::read(&input).unwrap(), b"data");
}

#[test]
fn two_outputs_naming_one_file_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut set = OutputSet::new();
    set.add(&d.join("m")).unwrap();
    let e = set.add(&d.join("./m")).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!("{} and {} are the same file", d.join("m").display(), d.join("./m").display())
    );
    std::fs::write(d.join("f"), b"").unwrap();
    set.add(&d.join("f")).unwrap();
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("f", d.join("to-f")).unwrap();
        assert!(matches!(
            set.add(&d.join("to-f")).unwrap_err().kind,
            WriteErrorKind::SameOutput { .. }
        ));
    }
}

#[test]
fn a_directory_is_refused_and_a_missing_one_named() {
    let dir = tempfile::tempdir().unwrap();
    let mut set = OutputSet::new();
    let e = set.add(dir.path()).unwrap_err();
    assert_eq!(e.to_string(), format!("{}: is a directory", dir.path().display()));
    let path = dir.path().join("nope/m.ss");
    let e = set.add(&path).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}: the directory `{}` does not exist",
            path.display(),
            dir.path().join("nope").display()
        )
    );
}

#[cfg(unix)]
#[test]
fn a_symlink_to_a_file_replaces_the_file_and_keeps_the_link() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("real")).unwrap();
    std::fs::write(d.join("real/m.json"), b"old").unwrap();
    std::os::unix::fs::symlink("real/m.json", d.join("m.json")).unwrap();
    // And a dangling link: the file it names is created.
    std::os::unix::fs::symlink("real/new.ss", d.join("new.ss")).unwrap();
    let mut set = OutputSet::new();
    let a = set.add(&d.join("m.json")).unwrap();
    let b = set.add(&d.join("new.ss")).unwrap();
    assert_eq!(set.kind(a), Some(TargetKind::Regular));
    assert_eq!(set.kind(b), Some(TargetKind::New));
    set.stage(a, b"new").unwrap();
    set.stage(b, b"ss").unwrap();
    set.commit().unwrap();
    assert!(std::fs::symlink_metadata(d.join("m.json")).unwrap().file_type().is_symlink());
    assert!(std::fs::symlink_metadata(d.join("new.ss")).unwrap().file_type().is_symlink());
    assert_eq!(std::fs::read(d.join("real/m.json")).unwrap(), b"new");
    assert_eq!(std::fs::read(d.join("real/new.ss")).unwrap(), b"ss");
    assert_eq!(dir_names(&d.join("real")), ["m.json", "new.ss"]);
}

#[cfg(unix)]
#[test]
fn dev_null_stays_a_device_and_may_be_shared() {
    use std::os::unix::fs::FileTypeExt;
    if !char_device("/dev/null") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mut set = OutputSet::new();
    let a = set.add(Path::new("/dev/null")).unwrap();
    let b = set.add(Path::new("/dev/null")).unwrap();
    let c = set.add(&dir.path().join("m.json")).unwrap();
    assert_eq!(set.kind(a), Some(TargetKind::Special));
    set.stage(a, b"x").unwrap();
    set.stage(b, b"y").unwrap();
    set.stage(c, b"z").unwrap();
    set.commit().unwrap();
    let meta = std::fs::metadata("/dev/null").unwrap();
    assert!(meta.file_type().is_char_device());
    assert_eq!(std::fs::read(dir.path().join("m.json")).unwrap(), b"z");
}

#[cfg(unix)]
#[test]
fn dev_full_fails_before_any_rename() {
    use std::os::unix::fs::FileTypeExt;
    if !char_device("/dev/full") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mut set = OutputSet::new();
    let model = set.add(&dir.path().join("m.json")).unwrap();
    let full = set.add(Path::new("/dev/full")).unwrap();
    set.stage(model, b"model").unwrap();
    set.stage(full, b"ss").unwrap();
    let e = set.commit().unwrap_err();
    assert!(e.to_string().starts_with("/dev/full: cannot write: no space left on device"), "{e}");
    assert!(std::fs::metadata("/dev/full").unwrap().file_type().is_char_device());
    assert_eq!(dir_names(dir.path()), Vec::<String>::new());
}

#[cfg(unix)]
#[test]
fn a_fifo_is_written_directly() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("note: mkfifo is not available; the FIFO check is skipped");
        return;
    }
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    let mut set = OutputSet::new();
    let slot = set.add(&fifo).unwrap();
    assert_eq!(set.kind(slot), Some(TargetKind::Special));
    set.stage(slot, b"through the pipe").unwrap();
    set.commit().unwrap();
    assert_eq!(reader.join().unwrap(), b"through the pipe");
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    assert_eq!(dir_names(dir.path()), ["pipe"]);
}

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
    assert_eq!(dir_names(dir.path()), ["db.json"]);
}

#[test]
fn missing_directory_names_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("no-such-dir").join("db.json");
    let e = write_atomic(&path, b"x").unwrap_err();
    let want = format!(
        "{}: the directory `{}` does not exist",
        path.display(),
        path.parent().unwrap().display()
    );
    assert_eq!(e.to_string(), want);
    assert!(!path.exists());
}

#[test]
fn a_directory_in_the_way_is_named_and_kept() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("taken");
    std::fs::create_dir(&path).unwrap();
    std::fs::write(path.join("inside"), b"keep").unwrap();
    let e = write_atomic(&path, b"x").unwrap_err();
    assert_eq!(e.to_string(), format!("{}: is a directory", path.display()));
    assert_eq!(std::fs::read(path.join("inside")).unwrap(), b"keep");
    assert_eq!(dir_names(dir.path()), ["taken"]);
}

#[test]
fn a_failed_rename_names_what_was_already_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut set = OutputSet::new();
    let a = set.add(&d.join("a")).unwrap();
    let b = set.add(&d.join("b")).unwrap();
    set.stage(a, b"A").unwrap();
    set.stage(b, b"B").unwrap();
    // Between staging and committing, a directory takes the place of `b`: its rename fails.
    std::fs::create_dir(d.join("b")).unwrap();
    std::fs::write(d.join("b/inside"), b"keep").unwrap();
    let e = set.commit().unwrap_err();
    let shown = e.to_string();
    let want = format!("{}: cannot rename the temporary file into place: ", d.join("b").display());
    assert!(shown.starts_with(&want), "{shown}");
    assert!(shown.ends_with(&format!("(already written: {})", d.join("a").display())), "{shown}");
    assert_eq!(std::fs::read(d.join("a")).unwrap(), b"A");
    assert_eq!(std::fs::read(d.join("b/inside")).unwrap(), b"keep");
    assert_eq!(dir_names(d), ["a", "b"]);
}

#[cfg(unix)]
#[test]
fn a_replaced_file_keeps_its_permissions() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.json");
    std::fs::write(&path, b"old").unwrap();
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o640)).unwrap();
    write_atomic(&path, b"new").unwrap();
    assert_eq!(std::fs::metadata(&path).unwrap().permissions().mode() & 0o777, 0o640);
    assert_eq!(std::fs::read(&path).unwrap(), b"new");
}
