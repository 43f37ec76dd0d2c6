//! Checks on the repository itself: layering of the crates, module docs, forbidden patterns.

use std::path::{Path, PathBuf};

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
