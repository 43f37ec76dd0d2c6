//! The hostile-input corpus (`tests/hostile/cases.toml`): every case run in an empty
//! directory, its exit class, its message, the file named in a data error, and nothing left
//! behind by a failed run. The large inputs are generated here, in slow tests that also bound
//! each run's time (a watchdog kills a run that outlives [`TIME_LIMIT`]) and the peak memory
//! of the runs (`getrusage` of the children).

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde::Deserialize;

use crate::listing;

/// A run of the corpus that takes longer is a failure: no input may make fdi work without end.
const TIME_LIMIT: Duration = Duration::from_secs(120);

/// The most memory one run of the large cases may take (peak resident set).
const MEMORY_LIMIT_KB: i64 = 1 << 20;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Corpus {
    case: Vec<Case>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    name: String,
    item: u32,
    files: Vec<String>,
    args: Vec<String>,
    exit: i32,
    #[serde(default)]
    stderr: Option<String>,
    #[serde(default)]
    stdout: Option<String>,
    #[serde(default)]
    names: Option<String>,
    #[serde(default)]
    writes: Vec<String>,
}

fn corpus_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/hostile")
}

/// What one run gave.
struct Ran {
    code: i32,
    stdout: String,
    stderr: String,
}

/// Runs `fdi args` in `dir` under the watchdog.
fn run(dir: &Path, args: &[String]) -> Ran {
    let mut child = Command::new(env!("CARGO_BIN_EXE_fdi"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    // Drain the pipes on threads so that a chatty run cannot block on a full pipe.
    let mut out = child.stdout.take().expect("piped");
    let mut err = child.stderr.take().expect("piped");
    let out = std::thread::spawn(move || {
        let mut s = Vec::new();
        std::io::Read::read_to_end(&mut out, &mut s).ok();
        s
    });
    let err = std::thread::spawn(move || {
        let mut s = Vec::new();
        std::io::Read::read_to_end(&mut err, &mut s).ok();
        s
    });
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break status;
        }
        if started.elapsed() > TIME_LIMIT {
            child.kill().ok();
            child.wait().ok();
            panic!("`fdi {}` ran past {TIME_LIMIT:?} and was killed", args.join(" "));
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let text = |h: std::thread::JoinHandle<Vec<u8>>| {
        String::from_utf8_lossy(&h.join().expect("reader thread")).into_owned()
    };
    // A signal (no code) is a crash: report it as -1.
    Ran { code: status.code().unwrap_or(-1), stdout: text(out), stderr: text(err) }
}

/// Runs `case` in a fresh directory holding `files` (already there) and checks every promise;
/// returns the problems found.
fn check(case: &Case, dir: &Path) -> Vec<String> {
    let before = listing(dir);
    let ran = run(dir, &case.args);
    let mut problems = Vec::new();
    let mut problem =
        |what: String| problems.push(format!("{} (item {}): {what}", case.name, case.item));
    if ran.code != case.exit {
        problem(format!(
            "exit {} where {} was expected; stderr: {}",
            ran.code, case.exit, ran.stderr
        ));
    }
    if ran.stderr.contains("panicked") || ran.stderr.contains("RUST_BACKTRACE") {
        problem(format!("panicked: {}", ran.stderr));
    }
    if let Some(want) = case.stderr.as_deref().filter(|w| !ran.stderr.contains(w)) {
        problem(format!("stderr lacks {want:?}: {}", ran.stderr));
    }
    if let Some(want) = case.stdout.as_deref().filter(|w| !ran.stdout.contains(w)) {
        problem(format!("stdout lacks {want:?}"));
    }
    if ran.code == 1 {
        let file = case.names.as_deref().or(case.files.first().map(String::as_str)).unwrap_or("");
        if !ran.stderr.contains(file) {
            problem(format!("the data error does not name {file}: {}", ran.stderr));
        }
    }
    let after = listing(dir);
    if matches!(ran.code, 1 | 2) && after != before {
        problem(format!(
            "the failed run left {:?}",
            after.iter().filter(|n| !before.contains(n)).collect::<Vec<_>>()
        ));
    }
    if matches!(ran.code, 0 | 3) {
        for w in &case.writes {
            if !dir.join(w).is_file() {
                problem(format!("{w} was not written"));
            }
        }
        if let Some(t) = after.iter().find(|n| n.starts_with(".fdi-")) {
            problem(format!("temporary file {t} left"));
        }
    }
    problems
}

#[test]
fn every_case_of_the_corpus_keeps_its_promises() {
    let root = corpus_dir();
    let text = std::fs::read_to_string(root.join("cases.toml")).expect("cases.toml");
    let corpus: Corpus = toml::from_str(&text).expect("cases.toml parses");
    assert!(corpus.case.len() >= 48, "the corpus shrank to {} cases", corpus.case.len());
    let mut names: Vec<&str> = corpus.case.iter().map(|c| c.name.as_str()).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), corpus.case.len(), "case names are unique");
    let mut problems = Vec::new();
    for case in &corpus.case {
        let dir = tempfile::tempdir().expect("temp dir");
        for f in &case.files {
            std::fs::copy(root.join("files").join(f), dir.path().join(f))
                .unwrap_or_else(|e| panic!("{}: copying {f}: {e}", case.name));
        }
        problems.extend(check(case, dir.path()));
    }
    assert!(problems.is_empty(), "{} problem(s):\n{}", problems.len(), problems.join("\n"));
}

/// A large generated input: its name, the file's bytes written by `write`, the arguments and
/// the expected exit code and message.
struct Large {
    name: &'static str,
    file: &'static str,
    write: fn(&mut dyn std::io::Write) -> std::io::Result<()>,
    args: &'static [&'static str],
    exit: i32,
    stderr: &'static str,
    stdout: &'static str,
}

/// `K(s) = 1e3 s / (s² + 0.8 s + 1)` sampled at `w`: `(A, B)` with A∞ = 1e3.
fn kernel_sample(w: f64) -> (f64, f64) {
    let s = num_complex::Complex64::new(0.0, w);
    let k = 1e3 * s / (s * s + 0.8 * s + 1.0);
    (1e3 + k.im / w, k.re)
}

fn csv_million_frequencies(out: &mut dyn std::io::Write) -> std::io::Result<()> {
    writeln!(out, "omega,i,k,added_mass,damping\ninf,1,1,1000,")?;
    for j in 0..1_000_000 {
        let w = 0.05 + f64::from(j) * 5e-6;
        let (a, b) = kernel_sample(w);
        writeln!(out, "{w},1,1,{a},{b}")?;
    }
    Ok(())
}

fn csv_thousand_dofs(out: &mut dyn std::io::Write) -> std::io::Result<()> {
    writeln!(out, "omega,i,k,added_mass,damping")?;
    for d in 1..=1000 {
        writeln!(out, "inf,{d},{d},1000,")?;
    }
    for j in 0..30 {
        let w = 0.2 + 0.1 * f64::from(j);
        let (a, b) = kernel_sample(w);
        for d in 1..=1000 {
            writeln!(out, "{w},{d},{d},{a},{b}")?;
        }
    }
    Ok(())
}

fn wamit_100k_periods(out: &mut dyn std::io::Write) -> std::io::Result<()> {
    // Heave of a 1025 kg/m³, ULEN = 1 body: Abar = A/ρ, Bbar = B/(ρω).
    writeln!(out, " 0.000000E+00     3     3  {:.6E}", 1e3 / 1025.0)?;
    for j in (0..100_000).rev() {
        let w = 0.05 + f64::from(j) * 5e-5;
        let (a, b) = kernel_sample(w);
        writeln!(
            out,
            " {:.9E}     3     3  {:.9E}  {:.9E}",
            2.0 * std::f64::consts::PI / w,
            a / 1025.0,
            b / (1025.0 * w)
        )?;
    }
    Ok(())
}

const LARGE: &[Large] = &[
    Large {
        name: "a million frequencies are thinned",
        file: "wide.csv",
        write: csv_million_frequencies,
        args: &["fit", "wide.csv", "-o", "m.json"],
        exit: 0,
        stderr: "",
        stdout: "wide.csv has 1000000 frequencies: every coupling is fitted to 1998 of them",
    },
    Large {
        name: "a thousand DOFs at 30 frequencies exceed the value limit",
        file: "dofs.csv",
        write: csv_thousand_dofs,
        args: &["fit", "dofs.csv", "-o", "m.json"],
        exit: 1,
        stderr: "dofs.csv: unsupported: 1000 × 1000 couplings × 30 frequencies exceed the limit of 16777216 values",
        stdout: "",
    },
    Large {
        name: "a hundred thousand periods in a .1",
        file: "long.1",
        write: wamit_100k_periods,
        args: &["fit", "long.1", "-o", "m.json"],
        exit: 0,
        stderr: "",
        stdout: "long.1 has 100000 frequencies: every coupling is fitted to",
    },
];

#[test]
fn large_inputs_run_in_bounded_time_and_memory() {
    // Slow (a 34 MB CSV among them): only with FDI_SLOW_TESTS, as CI runs them.
    if std::env::var_os("FDI_SLOW_TESTS").is_none() {
        return;
    }
    let mut problems = Vec::new();
    for large in LARGE {
        let dir = tempfile::tempdir().expect("temp dir");
        let file = std::fs::File::create(dir.path().join(large.file)).expect("create");
        let mut out = std::io::BufWriter::new(file);
        (large.write)(&mut out).expect("write input");
        out.flush().expect("flush");
        drop(out);
        let args: Vec<String> = large.args.iter().map(|s| s.to_string()).collect();
        let ran = run(dir.path(), &args);
        if ran.code != large.exit
            || !ran.stderr.contains(large.stderr)
            || !ran.stdout.contains(large.stdout)
        {
            problems.push(format!(
                "{}: exit {} (want {}), stderr {:?}, stdout {:?}",
                large.name,
                ran.code,
                large.exit,
                ran.stderr,
                ran.stdout.lines().last()
            ));
        }
        if ran.code == 1 && dir.path().join("m.json").exists() {
            problems.push(format!("{}: the failed run left m.json", large.name));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    #[cfg(unix)]
    {
        // The largest resident set of any child this test process has waited for: every run
        // above (and any other test's) stayed below it.
        let usage = nix::sys::resource::getrusage(nix::sys::resource::UsageWho::RUSAGE_CHILDREN)
            .expect("getrusage");
        let peak_kb = usage.max_rss();
        assert!(
            peak_kb < MEMORY_LIMIT_KB,
            "a run peaked at {peak_kb} kB (limit {MEMORY_LIMIT_KB} kB)"
        );
    }
}
