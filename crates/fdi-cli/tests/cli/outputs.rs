//! Output targets that never lie: inputs and special files are never replaced, `-` is stdout
//! for every output, the outputs of a run are written together or not at all, and an
//! interrupted run leaves no temporary file.
//!
//! See: the issue "Hostile and degenerate input: ... outputs that never lie".

// A check skipped on this machine (no character device, no mkfifo, no /proc) says so on stderr.
#![allow(clippy::print_stderr)]

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime};

use crate::{fdi, listing, stderr, stdout, tmp, write};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../fdi-io/tests/data");
const DEMO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/demo/demo.nc");

/// Asserts that no temporary file of fdi is left in `dir`.
fn no_temp_files(dir: &Path) {
    let left: Vec<String> = listing(dir).into_iter().filter(|n| n.starts_with(".fdi-")).collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

/// `x.1` and `x.out` (WAMIT, two bodies) copied into `dir`.
fn wamit_input(dir: &Path) {
    std::fs::copy(format!("{DATA}/wamit/twobody.1"), dir.join("x.1")).unwrap();
    std::fs::copy(format!("{DATA}/wamit/twobody.out"), dir.join("x.out")).unwrap();
}

/// Whether `path` is a character device here (a note is printed when it is not).
#[cfg(unix)]
fn char_device(path: &str) -> bool {
    use std::os::unix::fs::FileTypeExt;
    let ok = std::fs::metadata(path).is_ok_and(|m| m.file_type().is_char_device());
    if !ok {
        eprintln!("note: {path} is not a character device on this machine; its check is skipped");
    }
    ok
}

/// Makes a FIFO at `path`, or says why not.
#[cfg(unix)]
fn mkfifo(path: &Path) -> bool {
    let ok = Command::new("mkfifo").arg(path).status().is_ok_and(|s| s.success());
    if !ok {
        eprintln!("note: mkfifo failed; the FIFO check is skipped");
    }
    ok
}

fn exit_and_err(o: &std::process::Output) -> (Option<i32>, String) {
    (o.status.code(), stderr(o))
}

#[test]
fn an_input_is_never_an_output() {
    let dir = tmp();
    let d = dir.path();
    wamit_input(d);
    let before = std::fs::read(d.join("x.1")).unwrap();
    let o = fdi(d, &["fit", "x.1", "-o", "x.1"]);
    assert_eq!(exit_and_err(&o), (Some(2), "error: refusing to overwrite the input x.1\n".into()));
    // WAMIT's files beside the `.1` are inputs too, and so is the configuration.
    let o = fdi(d, &["fit", "x.1", "--hydrodyn", "x.out"]);
    assert_eq!(
        exit_and_err(&o),
        (Some(2), "error: refusing to overwrite the input x.out\n".into())
    );
    write(d, "c.toml", "max_order = 6\n");
    let o = fdi(d, &["fit", "x.1", "--config", "c.toml", "--report", "c.toml"]);
    assert_eq!(
        exit_and_err(&o),
        (Some(2), "error: refusing to overwrite the input c.toml\n".into())
    );
    let o = fdi(d, &["convert", "x.1", "-o", "x.1"]);
    assert_eq!(exit_and_err(&o), (Some(2), "error: refusing to overwrite the input x.1\n".into()));
    #[cfg(unix)]
    {
        // The same file by another name: a hard link, a symbolic link.
        std::fs::hard_link(d.join("x.1"), d.join("same.json")).unwrap();
        std::os::unix::fs::symlink("x.1", d.join("link.json")).unwrap();
        for name in ["same.json", "link.json"] {
            let o = fdi(d, &["fit", "x.1", "-o", name]);
            assert_eq!(
                exit_and_err(&o),
                (
                    Some(2),
                    format!(
                        "error: refusing to overwrite the input x.1 ({name} is the same file)\n"
                    )
                )
            );
        }
    }
    assert_eq!(std::fs::read(d.join("x.1")).unwrap(), before);
    assert_eq!(std::fs::read_to_string(d.join("c.toml")).unwrap(), "max_order = 6\n");
    no_temp_files(d);
}

#[test]
fn two_outputs_naming_one_file_are_refused() {
    let dir = tmp();
    let d = dir.path();
    let o = fdi(d, &["fit", DEMO, "-o", "x", "--hydrodyn", "x"]);
    assert_eq!(
        exit_and_err(&o),
        (Some(2), "error: -o x and --hydrodyn x name the same file\n".into())
    );
    let o = fdi(d, &["fit", DEMO, "--hydrodyn", "m.ss", "--report", "./m.ss"]);
    assert_eq!(
        exit_and_err(&o),
        (Some(2), "error: --hydrodyn m.ss and --report ./m.ss name the same file\n".into())
    );
    assert_eq!(listing(d), Vec::<String>::new());
}

#[test]
fn a_directory_target_is_named() {
    let dir = tmp();
    let d = dir.path();
    std::fs::create_dir(d.join("sub")).unwrap();
    let o = fdi(d, &["fit", DEMO, "-o", "m.json", "--report", "sub"]);
    assert_eq!(exit_and_err(&o), (Some(2), "error: writing sub: is a directory\n".into()));
    let o = fdi(d, &["convert", DEMO, "-o", "sub"]);
    assert_eq!(exit_and_err(&o), (Some(2), "error: writing sub: is a directory\n".into()));
    assert_eq!(listing(d), ["sub"]);
    assert_eq!(listing(&d.join("sub")), Vec::<String>::new());
}

#[test]
fn dash_is_stdout_for_every_output() {
    let dir = tmp();
    let d = dir.path();
    let o = fdi(d, &["fit", DEMO, "-o", "-", "--hydrodyn", "m.ss"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let model: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("the model on stdout");
    assert_eq!(model["schema"], "fdi-model");
    // The table goes to stderr, so stdout is the model file alone.
    assert!(stderr(&o).contains("couplings identified"), "{}", stderr(&o));
    assert_eq!(listing(d), ["m.ss"]);
    let o = fdi(d, &["fit", DEMO, "--hydrodyn", "-"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).starts_with("fdi 0.1.0 radiation state space of "), "{}", stdout(&o));
    assert_eq!(listing(d), ["m.ss"]);
    let o = fdi(d, &["fit", DEMO, "-o", "-", "--report", "-"]);
    assert_eq!(
        exit_and_err(&o),
        (Some(2), "error: only one output can be `-` (stdout): -o and --report both are\n".into())
    );
    let o = fdi(d, &["fit", DEMO, "-o", "-", "--json"]);
    assert_eq!(exit_and_err(&o), (Some(2), "error: --json and -o - both write to stdout\n".into()));
    assert!(stdout(&o).is_empty());
    assert_eq!(listing(d), ["m.ss"]);
}

#[cfg(unix)]
#[test]
fn special_files_are_written_directly_and_stay_special() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tmp();
    let d = dir.path();
    if char_device("/dev/null") {
        let o = fdi(d, &["fit", DEMO, "-o", "/dev/null", "--hydrodyn", "/dev/null"]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
        let o = fdi(d, &["convert", DEMO, "-o", "/dev/null"]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
    }
    if char_device("/dev/full") {
        // A full disk is reported, and the other outputs are not written either.
        std::fs::write(d.join("m.json"), "old").unwrap();
        let o = fdi(d, &["fit", DEMO, "-o", "m.json", "--hydrodyn", "/dev/full"]);
        assert_eq!(
            exit_and_err(&o),
            (
                Some(1),
                "error: writing /dev/full: cannot write: no space left on device (os error 28)\n"
                    .into()
            )
        );
        assert_eq!(std::fs::read_to_string(d.join("m.json")).unwrap(), "old");
        assert!(std::fs::metadata("/dev/full").unwrap().file_type().is_char_device());
        std::fs::remove_file(d.join("m.json")).unwrap();
    }
    let fifo = d.join("pipe.ss");
    if mkfifo(&fifo) {
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
        };
        let o = fdi(d, &["fit", DEMO, "--hydrodyn", "pipe.ss", "-o", "m.json"]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let text = reader.join().unwrap();
        assert!(text.starts_with("fdi 0.1.0 radiation state space of "), "{text}");
        assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
        assert_eq!(listing(d), ["m.json", "pipe.ss"]);
    }
    no_temp_files(d);
}

#[cfg(unix)]
#[test]
fn a_symlink_target_replaces_the_file_it_points_to() {
    let dir = tmp();
    let d = dir.path();
    std::fs::create_dir(d.join("real")).unwrap();
    std::fs::write(d.join("real/m.json"), "old").unwrap();
    std::os::unix::fs::symlink("real/m.json", d.join("m.json")).unwrap();
    let o = fdi(d, &["fit", DEMO, "-o", "m.json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(d.join("m.json")).unwrap().file_type().is_symlink());
    let text = std::fs::read_to_string(d.join("real/m.json")).unwrap();
    assert!(text.contains("\"fdi-model\""), "{text}");
    assert_eq!(listing(&d.join("real")), ["m.json"]);
    // `/dev/stdout` is stdout, whatever it is a link to.
    let o = fdi(d, &["fit", DEMO, "--hydrodyn", "/dev/stdout"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).starts_with("fdi 0.1.0 radiation state space of "), "{}", stdout(&o));
    no_temp_files(d);
}

#[test]
fn the_outputs_of_a_run_are_written_together_or_not_at_all() {
    let dir = tmp();
    let d = dir.path();
    let o = fdi(d, &["fit", DEMO, "-o", "m.json", "--hydrodyn", "nope/m.ss"]);
    assert_eq!(
        exit_and_err(&o),
        (Some(1), "error: writing nope/m.ss: the directory `nope` does not exist\n".into())
    );
    let o = fdi(d, &["fit", DEMO, "-o", "m.json", "--hydrodyn", "m.ss", "--report", "nope/r.html"]);
    assert_eq!(
        exit_and_err(&o),
        (Some(1), "error: writing nope/r.html: the directory `nope` does not exist\n".into())
    );
    assert_eq!(listing(d), Vec::<String>::new());
    // HydroDyn takes rigid bodies only: a 1-DOF or 4-DOF file fails at the `.ss`, and the
    // model file is not written either (nor is an old one replaced).
    write(d, "m.json", "old");
    for dof in [1, 4] {
        let mut csv =
            format!("# rho = 1025\nomega,i,k,added_mass,damping\ninf,{dof},{dof},1.6e5,\n");
        for w in [0.2, 0.3, 0.5, 0.7, 1.0, 1.4, 2.0, 3.0, 4.0f64] {
            let a = 1.6e5 + 1.3e5 / (1.0 + w * w);
            let b = 4e4 * w * w / (1.0 + w.powi(4));
            csv.push_str(&format!("{w},{dof},{dof},{a:e},{b:e}\n"));
        }
        write(d, "in.csv", &csv);
        let o = fdi(d, &["fit", "in.csv", "-o", "m.json", "--hydrodyn", "m.ss"]);
        assert_eq!(
            exit_and_err(&o),
            (
                Some(1),
                format!(
                    "error: writing m.ss: invalid number of DOFs: {dof} is not 6 per body \
                     (HydroDyn's state-space radiation takes rigid bodies only)\n"
                )
            )
        );
        assert_eq!(std::fs::read_to_string(d.join("m.json")).unwrap(), "old");
        assert_eq!(listing(d), ["in.csv", "m.json"]);
    }
}

#[cfg(unix)]
#[test]
fn stale_temp_files_of_dead_runs_are_removed_by_the_next_run() {
    if !Path::new("/proc/self").exists() {
        eprintln!("note: no /proc here; the sweep of stale temporary files is skipped");
        return;
    }
    let dir = tmp();
    let d = dir.path();
    let old = SystemTime::now() - Duration::from_secs(3600);
    // pid 4999999 is above Linux's PID_MAX_LIMIT: that process is dead.
    for (name, when) in [
        (".fdi-4999999-Ab3dE1.tmp", old),
        (".fdi-4999999-fresh0.tmp", SystemTime::now()),
        (".fdi-Zq81xw.tmp", old),
        ("keep.txt", old),
    ] {
        std::fs::File::create(d.join(name)).unwrap().set_modified(when).unwrap();
    }
    let o = fdi(d, &["fit", DEMO, "-o", "m.json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(listing(d), [".fdi-4999999-fresh0.tmp", ".fdi-Zq81xw.tmp", "keep.txt", "m.json"]);
}

/// Sends `signal` (`TERM`, `INT`) to `pid` with the `kill` command.
#[cfg(unix)]
fn kill(signal: &str, pid: u32) {
    let _ = Command::new("kill").args([format!("-{signal}"), pid.to_string()]).status();
}

#[cfg(unix)]
#[test]
fn sigterm_while_committing_removes_the_temporary_files_and_exits_143() {
    let dir = tmp();
    let d = dir.path();
    if !mkfifo(&d.join("pipe.ss")) {
        return;
    }
    // Nobody reads the FIFO: the commit blocks in opening it, after the model and the report
    // were staged in temporary files and before any of them is renamed into place.
    let mut child = Command::new(env!("CARGO_BIN_EXE_fdi"))
        .args(["fit", DEMO, "-o", "m.json", "--report", "r.html", "--hydrodyn", "pipe.ss"])
        .current_dir(d)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the binary runs");
    let started = Instant::now();
    let staged = loop {
        let temps = listing(d).iter().filter(|n| n.starts_with(".fdi-")).count();
        if temps == 2 || started.elapsed() > Duration::from_secs(120) {
            break temps;
        }
        if let Ok(Some(status)) = child.try_wait() {
            panic!("fdi ended before blocking on the FIFO: {status}");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    kill("TERM", child.id());
    let status = wait_or_kill(&mut child);
    assert_eq!(staged, 2, "the two temporary files were staged");
    assert_eq!(status, Some(143));
    assert_eq!(listing(d), ["pipe.ss"]);
}

#[cfg(unix)]
#[test]
fn sigint_during_a_fit_exits_130_and_leaves_no_temporary_file() {
    let dir = tmp();
    let d = dir.path();
    let mut child = Command::new(env!("CARGO_BIN_EXE_fdi"))
        .args(["fit", DEMO, "--max-order", "20", "-o", "m.json", "--report", "r.html"])
        .args(["--hydrodyn", "m.ss", "--single-thread"])
        .current_dir(d)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the binary runs");
    // The handler is installed (its thread runs) before the signal is sent, and the signal
    // usually lands inside the fit; a run that finished first must have written everything.
    wait_for_handler(child.id());
    std::thread::sleep(Duration::from_millis(50));
    kill("INT", child.id());
    match wait_or_kill(&mut child) {
        Some(0) => assert_eq!(listing(d), ["m.json", "m.ss", "r.html"]),
        status => {
            assert_eq!(status, Some(130));
            no_temp_files(d);
        }
    }
}

/// Waits until process `pid` runs its signal thread (named `signals`), for at most ten seconds;
/// without `/proc`, a fixed half second.
#[cfg(unix)]
fn wait_for_handler(pid: u32) {
    let tasks = format!("/proc/{pid}/task");
    if !Path::new("/proc/self/task").exists() {
        std::thread::sleep(Duration::from_millis(500));
        return;
    }
    let started = Instant::now();
    while started.elapsed() < Duration::from_secs(10) {
        let running = std::fs::read_dir(&tasks).into_iter().flatten().flatten().any(|t| {
            std::fs::read_to_string(t.path().join("comm")).is_ok_and(|c| c.trim() == "signals")
        });
        if running {
            return;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// The exit code of `child`, killed after two minutes if it has not ended by then.
#[cfg(unix)]
fn wait_or_kill(child: &mut std::process::Child) -> Option<i32> {
    let started = Instant::now();
    while started.elapsed() < Duration::from_secs(120) {
        if let Ok(Some(status)) = child.try_wait() {
            return status.code();
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    panic!("fdi did not end after the signal");
}
