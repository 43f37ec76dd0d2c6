//! Checks on the repository itself: layering of the crates, module docs, forbidden patterns,
//! unused dependencies, and cycles between the modules of a library crate.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

mod source;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("workspace root").to_path_buf()
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("readable directory") {
        let path = entry.expect("directory entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The `[dependencies]` section of a crate manifest: the names of the fdi crates it uses.
fn fdi_dependencies(manifest: &str) -> Vec<String> {
    let mut in_deps = false;
    let mut out = Vec::new();
    for line in manifest.lines() {
        let line = line.trim();
        if line.starts_with('[') {
            in_deps = line == "[dependencies]";
            continue;
        }
        if in_deps && line.starts_with("fdi-") {
            out.push(line.split(['.', ' ', '=']).next().unwrap_or_default().to_string());
        }
    }
    out
}

#[test]
fn crates_depend_only_downwards() {
    // ──▶ means "may depend on"; ARCHITECTURE.md draws the same picture.
    let allowed: &[(&str, &[&str])] = &[
        ("fdi-poly", &[]),
        ("fdi-testkit", &["fdi-poly"]),
        ("fdi-fit", &["fdi-poly"]),
        ("fdi-radiation", &["fdi-poly", "fdi-fit"]),
        ("fdi-io", &["fdi-poly", "fdi-fit", "fdi-radiation"]),
        ("fdi-cli", &["fdi-poly", "fdi-fit", "fdi-radiation", "fdi-io"]),
    ];
    for (name, ok) in allowed {
        let manifest = std::fs::read_to_string(root().join("crates").join(name).join("Cargo.toml"))
            .expect("manifest");
        for dep in fdi_dependencies(&manifest) {
            assert!(
                ok.contains(&dep.as_str()),
                "{name} depends on {dep}, which the layering forbids"
            );
        }
    }
}

#[test]
fn every_module_starts_with_a_doc_comment() {
    let mut files = Vec::new();
    rust_files(&root().join("crates"), &mut files);
    let mut missing = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).expect("source file");
        let first = text.lines().find(|l| !l.trim().is_empty()).unwrap_or_default();
        if !first.starts_with("//!") {
            missing.push(f.strip_prefix(root()).unwrap_or(&f).display().to_string());
        }
    }
    assert!(missing.is_empty(), "modules without a `//!` doc comment: {missing:#?}");
}

#[test]
fn no_process_exit_or_dbg_in_sources() {
    let mut files = Vec::new();
    rust_files(&root().join("crates"), &mut files);
    for f in files {
        let text = std::fs::read_to_string(&f).expect("source file");
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or_default();
            assert!(
                !code.contains("process::exit("),
                "{}:{}: return an ExitCode instead",
                f.display(),
                n + 1
            );
            assert!(!code.contains("dbg!("), "{}:{}: leftover dbg!", f.display(), n + 1);
        }
    }
}

#[test]
fn readme_starts_with_the_two_commands() {
    let readme = std::fs::read_to_string(root().join("README.md")).expect("README.md");
    let block: Vec<&str> = readme
        .split("```")
        .nth(1)
        .expect("a code block")
        .lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .collect();
    assert_eq!(block, ["cargo run --release -p fdi-cli -- demo", "cargo test --workspace"]);
    let ci = std::fs::read_to_string(root().join(".ci/run")).expect(".ci/run");
    assert!(ci.contains("cargo test --workspace"), ".ci/run must run the README's test command");
}

/// The keys of the `[dependencies]` table of a manifest (`fdi-poly`, `serde_json`, ...).
fn dependency_keys(manifest: &str) -> Vec<String> {
    let mut in_deps = false;
    let mut open = 0i32; // brackets and braces of a value spanning lines
    let mut out = Vec::new();
    for line in manifest.lines() {
        let line = line.split('#').next().unwrap_or_default().trim();
        if open == 0 && line.starts_with('[') {
            in_deps = line == "[dependencies]";
            continue;
        }
        let starts_entry = open == 0;
        for c in line.chars() {
            match c {
                '[' | '{' => open += 1,
                ']' | '}' => open -= 1,
                _ => {}
            }
        }
        if in_deps && starts_entry && !line.is_empty() {
            out.push(line.split(['.', ' ', '=']).next().unwrap_or_default().to_string());
        }
    }
    out
}

/// Dependencies declared in `[dependencies]` that the crate's `src/` does not use today, each
/// with the reason it stays. The check fails when an entry here becomes used (remove it) or a
/// new unused dependency appears (remove the dependency).
const UNUSED_DEPENDENCIES: &[(&str, &str, &str)] = &[];

/// The `.rs` files under `dir` with their paths relative to it (`/`-separated) and texts.
fn sources(dir: &Path) -> Vec<(String, String)> {
    let mut files = Vec::new();
    rust_files(dir, &mut files);
    files.sort();
    files
        .iter()
        .map(|f| {
            let rel = f.strip_prefix(dir).expect("under dir");
            let rel: Vec<String> =
                rel.components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect();
            (rel.join("/"), std::fs::read_to_string(f).expect("source file"))
        })
        .collect()
}

fn crate_dirs() -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root().join("crates"))
        .expect("crates/")
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.join("Cargo.toml").is_file())
        .collect();
    dirs.sort();
    dirs
}

#[test]
fn every_declared_dependency_is_used() {
    let mut unused = Vec::new();
    let mut checked = 0;
    for dir in crate_dirs() {
        let name = dir.file_name().expect("crate dir name").to_string_lossy().into_owned();
        let manifest = std::fs::read_to_string(dir.join("Cargo.toml")).expect("manifest");
        let used: BTreeSet<String> = sources(&dir.join("src"))
            .iter()
            .flat_map(|(_, text)| source::path_roots(text))
            .collect();
        for dep in dependency_keys(&manifest) {
            checked += 1;
            if !used.contains(&dep.replace('-', "_")) {
                unused.push((name.clone(), dep));
            }
        }
    }
    assert!(checked > 30, "only {checked} dependencies found: is the manifest parser broken?");
    let allowed =
        |c: &str, d: &str| UNUSED_DEPENDENCIES.iter().any(|&(ac, ad, _)| ac == c && ad == d);
    let new: Vec<String> = unused
        .iter()
        .filter(|(c, d)| !allowed(c, d))
        .map(|(c, d)| {
            format!("{c} declares {d} but its src/ never names `{}`", d.replace('-', "_"))
        })
        .collect();
    let stale: Vec<String> = UNUSED_DEPENDENCIES
        .iter()
        .filter(|&&(c, d, _)| !unused.iter().any(|(uc, ud)| uc == c && ud == d))
        .map(|&(c, d, why)| {
            format!("{c} -> {d} ({why}) is used now or gone: remove it from UNUSED_DEPENDENCIES")
        })
        .collect();
    assert!(
        new.is_empty(),
        "unused dependencies (remove them from Cargo.toml):\n{}",
        new.join("\n")
    );
    assert!(stale.is_empty(), "{}", stale.join("\n"));
}

/// The library crates: those with a `src/lib.rs`.
fn library_sources() -> Vec<(String, Vec<(String, String)>)> {
    crate_dirs()
        .into_iter()
        .filter(|d| d.join("src/lib.rs").is_file())
        .map(|d| {
            let name = d.file_name().expect("crate dir name").to_string_lossy().into_owned();
            (name, sources(&d.join("src")))
        })
        .collect()
}

/// `a -> b -> a` with, for each edge, the line that makes it.
fn describe_cycle(cycle: &[String], edges: &source::Evidence) -> String {
    let mut s = cycle.join(" -> ");
    for pair in cycle.windows(2) {
        let why = &edges[&(pair[0].clone(), pair[1].clone())];
        s.push_str(&format!("\n    {} -> {}: {why}", pair[0], pair[1]));
    }
    s
}

#[test]
fn library_module_graphs_have_no_cycle() {
    let libs = library_sources();
    assert!(libs.len() >= 5, "library crates found: {}", libs.len());
    let mut found = Vec::new();
    for (name, files) in &libs {
        let edges = source::module_graph(files);
        if name == "fdi-radiation" {
            // The graph is really there: identify uses the model types.
            assert!(edges.contains_key(&("identify".into(), "model".into())), "{edges:#?}");
        }
        for cycle in source::cycles(&edges) {
            found.push(format!("{name}: module cycle {}", describe_cycle(&cycle, &edges)));
        }
    }
    assert!(found.is_empty(), "{}", found.join("\n"));
}

/// Synthetic sources for the checker's own test: `a` uses `b` through a root re-export and
/// `super`, `b` uses `c` in an expression, `c` closes the cycle with a grouped `use`. Test code,
/// comments and strings that name other modules must not add edges.
#[test]
fn the_cycle_check_finds_a_cycle_through_reexports_and_ignores_tests() {
    let file = |p: &str, t: &str| (p.to_string(), t.to_string());
    let files = vec![
        file(
            "lib.rs",
            "//! Root.\nmod a;\nmod b;\nmod c;\nmod d;\n#[cfg(test)]\nmod helpers;\npub use b::{Thing as Renamed, other};\n",
        ),
        file("a.rs", "//! A.\nuse super::Renamed;\nfn f() -> Renamed { todo!() }\n"),
        file("b.rs", "//! B.\npub struct Thing;\npub fn other() { let _ = crate::c::g(); }\n"),
        file("b/inner.rs", "//! B's child.\nuse super::Thing;\n"),
        file(
            "c.rs",
            "//! C: [`d`](crate::d) in a doc link is no edge.\nuse crate::{a::{self}, b::inner};\n\
             pub fn g() -> &'static str { \"crate::d::x\" }\n\
             #[cfg(test)]\nmod tests { use crate::d::Y; }\n",
        ),
        file(
            "d.rs",
            "//! D.\nuse crate::helpers::H;\n/* crate::a::f() */\nfn h(c: char) -> bool { c == '{' }\n",
        ),
        file("helpers.rs", "//! Test helpers.\nuse crate::d;\n"),
        file("d/tests.rs", "//! D's tests.\nuse crate::a::f;\n"),
    ];
    let edges = source::module_graph(&files);
    let keys: Vec<(&str, &str)> = edges.keys().map(|(x, y)| (x.as_str(), y.as_str())).collect();
    assert_eq!(keys, [("a", "b"), ("b", "c"), ("c", "a"), ("c", "b")]);
    assert_eq!(edges[&("a".to_string(), "b".to_string())], "src/a.rs:2 `super::Renamed`");
    let cycles = source::cycles(&edges);
    assert_eq!(cycles, [["a", "b", "c", "a"]]);
    assert!(describe_cycle(&cycles[0], &edges).contains("c -> a: src/c.rs:2 `crate::a::self`"));
    // Breaking c -> a leaves c <-> b.
    let mut broken = edges.clone();
    broken.remove(&("c".to_string(), "a".to_string()));
    assert_eq!(source::cycles(&broken), [["b", "c", "b"]]);
}

#[test]
fn path_roots_skip_comments_and_literals() {
    let text = "//! Uses [`serde::Serialize`].\nuse rayon::prelude::*;\nextern crate alloc;\n\
                fn f() { let s = \"toml::from_str\"; let r = r#\"sha2::x\"#; faer::Mat::<f64>::zeros(1, 1); }\n";
    let roots: Vec<String> = source::path_roots(text).into_iter().collect();
    assert_eq!(roots, ["alloc", "faer", "rayon"]);
    let toml = "[package]\nname = \"x\"\n[dependencies]\na.workspace = true\nb = { version = \"1\",\n  features = [\"c\"] }\n# d = \"1\"\ne = \"1\"\n[dev-dependencies]\nf = \"1\"\n";
    assert_eq!(dependency_keys(toml), ["a", "b", "e"]);
}
