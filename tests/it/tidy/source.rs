//! Just enough of a Rust lexer and of `use`-tree parsing for the tidy checks: the module graph of
//! a library crate (which top-level module refers to which) and the crates a source tree names.
//!
//! Comments, string and character literals are dropped, so a path in a doc link or a message
//! does not count as a dependency. Test code is left out: files named `tests.rs` or under a
//! `tests/` directory, modules declared `#[cfg(test)] mod x;` (their file and its submodules),
//! and inline `mod tests { .. }` / `#[cfg(test)] mod x { .. }` blocks.

use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::path::{Component, Path};

/// A token of Rust source, with its 1-based line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) enum Tok {
    /// An identifier or keyword (raw identifiers without their `r#`).
    Ident(String),
    /// The path separator `::`.
    PathSep,
    /// Any other punctuation character.
    Punct(char),
}

/// Splits `src` into tokens, dropping whitespace, comments, literals and lifetimes.
pub(super) fn lex(src: &str) -> Vec<(Tok, usize)> {
    let c: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    // Advances over `c[i]`, counting lines.
    let step = |i: &mut usize, line: &mut usize| {
        if c[*i] == '\n' {
            *line += 1;
        }
        *i += 1;
    };
    while i < c.len() {
        let ch = c[i];
        let next = c.get(i + 1).copied();
        if ch == '/' && next == Some('/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && next == Some('*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    step(&mut i, &mut line);
                }
            }
        } else if let Some(hashes) = raw_string_start(&c, i) {
            // r"..", r#".."#, br".." : skip to the quote followed by as many hashes.
            while c[i] != '"' {
                i += 1;
            }
            i += 1;
            while i < c.len() {
                if c[i] == '"' && (0..hashes).all(|h| c.get(i + 1 + h) == Some(&'#')) {
                    i += 1 + hashes;
                    break;
                }
                step(&mut i, &mut line);
            }
        } else if ch == '"' || (ch == 'b' && next == Some('"')) {
            i += if ch == 'b' { 2 } else { 1 };
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    i += 1;
                }
                if i < c.len() {
                    step(&mut i, &mut line);
                }
            }
            i += 1;
        } else if ch == '\'' {
            // A character literal ('x', '\n', '\u{..}') or a lifetime ('a).
            if next == Some('\\') {
                i += 2;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
            } else if c.get(i + 2) == Some(&'\'') {
                i += 3;
            } else {
                i += 1;
                while i < c.len() && is_ident_char(c[i]) {
                    i += 1;
                }
            }
        } else if ch == 'b' && next == Some('\'') {
            i += 1; // the byte literal b'x' is then skipped as a character literal
        } else if ch.is_ascii_digit() {
            while i < c.len() && (is_ident_char(c[i]) || c[i] == '.') {
                if c[i] == '.' && !c.get(i + 1).is_some_and(char::is_ascii_digit) {
                    break;
                }
                i += 1;
            }
        } else if is_ident_start(ch) {
            let mut start = i;
            if ch == 'r' && next == Some('#') && c.get(i + 2).is_some_and(|&x| is_ident_start(x)) {
                start += 2;
                i += 2;
            }
            while i < c.len() && is_ident_char(c[i]) {
                i += 1;
            }
            out.push((Tok::Ident(c[start..i].iter().collect()), line));
        } else if ch == ':' && next == Some(':') {
            out.push((Tok::PathSep, line));
            i += 2;
        } else {
            if !ch.is_whitespace() {
                out.push((Tok::Punct(ch), line));
            }
            step(&mut i, &mut line);
        }
    }
    out
}

fn is_ident_start(c: char) -> bool {
    c == '_' || c.is_alphabetic()
}

fn is_ident_char(c: char) -> bool {
    c == '_' || c.is_alphanumeric()
}

/// The number of `#` of a raw string starting at `i`, if one does.
fn raw_string_start(c: &[char], i: usize) -> Option<usize> {
    if i > 0 && is_ident_char(c[i - 1]) {
        return None;
    }
    let mut j = i;
    if c.get(j) == Some(&'b') {
        j += 1;
    }
    if c.get(j) != Some(&'r') {
        return None;
    }
    j += 1;
    let hashes = c[j..].iter().take_while(|&&x| x == '#').count();
    (c.get(j + hashes) == Some(&'"')).then_some(hashes)
}

/// One path of a `use` tree and the name it is imported as when renamed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct UsePath {
    /// The segments, e.g. `["crate", "a", "X"]`.
    pub(super) path: Vec<String>,
    /// `Z` of `Y as Z`.
    pub(super) alias: Option<String>,
}

/// The paths of one `use` tree (the tokens between `use` and `;`):
/// `crate::{a::{self, X}, Y as Z}` gives `crate::a::self`, `crate::a::X`, `crate::Y` (as `Z`).
pub(super) fn flatten_use(toks: &[Tok]) -> Vec<UsePath> {
    fn tree(toks: &[Tok], i: &mut usize, prefix: &[String], out: &mut Vec<UsePath>) {
        let mut path = prefix.to_vec();
        let mut alias = None;
        while *i < toks.len() {
            match &toks[*i] {
                Tok::Ident(s) if s == "as" => {
                    if let Some(Tok::Ident(new)) = toks.get(*i + 1) {
                        alias = Some(new.clone());
                    }
                    *i += 2;
                }
                Tok::Ident(s) => {
                    path.push(s.clone());
                    *i += 1;
                }
                Tok::Punct('*') => {
                    path.push("*".to_string());
                    *i += 1;
                }
                Tok::PathSep => *i += 1,
                Tok::Punct('{') => {
                    *i += 1;
                    loop {
                        tree(toks, i, &path, out);
                        match toks.get(*i) {
                            Some(Tok::Punct(',')) => *i += 1,
                            _ => break,
                        }
                        if toks.get(*i) == Some(&Tok::Punct('}')) {
                            break;
                        }
                    }
                    *i += 1; // the closing brace
                    return;
                }
                _ => break,
            }
        }
        if path.len() > prefix.len() {
            out.push(UsePath { path, alias });
        }
    }
    let mut out = Vec::new();
    let mut i = 0;
    tree(toks, &mut i, &[], &mut out);
    out
}

/// The names a source file uses as the first segment of a path (`name::..`, `use name`,
/// `extern crate name`): the crates it may refer to. Comments and literals do not count.
pub(super) fn path_roots(src: &str) -> BTreeSet<String> {
    let toks: Vec<Tok> = lex(src).into_iter().map(|t| t.0).collect();
    let mut out = BTreeSet::new();
    for (i, t) in toks.iter().enumerate() {
        let Tok::Ident(name) = t else { continue };
        let prev = i.checked_sub(1).map(|k| &toks[k]);
        let sep_after = toks.get(i + 1) == Some(&Tok::PathSep);
        let after_use_or_extern = matches!(prev, Some(Tok::Ident(p)) if p == "use" || p == "crate");
        if (sep_after && prev != Some(&Tok::PathSep)) || after_use_or_extern {
            out.insert(name.clone());
        }
    }
    out
}

/// A path (`use` item or path expression) found in a file, with where it was.
#[derive(Debug, Clone)]
pub(super) struct PathRef {
    /// The module the path occurs in (file module plus enclosing inline modules).
    pub(super) module: Vec<String>,
    /// The segments, e.g. `["crate", "passivity", "log_points"]`.
    pub(super) path: Vec<String>,
    /// 1-based line.
    pub(super) line: usize,
}

/// What one file contributes: the paths it uses and the child modules it declares for tests.
#[derive(Debug, Default)]
pub(super) struct FileScan {
    /// Paths starting with `crate`, `super` or `self`, outside test code.
    pub(super) paths: Vec<PathRef>,
    /// Child modules declared `mod x;` (name, whether under `#[cfg(test)]`).
    pub(super) child_mods: Vec<(String, bool)>,
    /// `pub use` paths (for the crate root's re-exports).
    pub(super) pub_uses: Vec<UsePath>,
}

/// Whether the tokens just before `end` (an index of `mod`) are `#[cfg(test)]` (a visibility
/// such as `pub(crate)` in between allowed).
fn cfg_test_before(toks: &[(Tok, usize)], end: usize) -> bool {
    let mut j = end;
    // Skip `pub`, `pub(crate)`, `pub(super)`.
    if j >= 4 && toks[j - 1].0 == Tok::Punct(')') && toks[j - 4].0 == Tok::Ident("pub".into()) {
        j -= 4;
    } else if j >= 1 && toks[j - 1].0 == Tok::Ident("pub".into()) {
        j -= 1;
    }
    let want = [
        Tok::Punct('#'),
        Tok::Punct('['),
        Tok::Ident("cfg".into()),
        Tok::Punct('('),
        Tok::Ident("test".into()),
        Tok::Punct(')'),
        Tok::Punct(']'),
    ];
    j >= want.len() && toks[j - want.len()..j].iter().map(|t| &t.0).eq(want.iter())
}

/// Scans the tokens of a file whose module path is `module`.
pub(super) fn scan(src: &str, module: &[String]) -> FileScan {
    let toks = lex(src);
    let mut out = FileScan::default();
    let mut cur: Vec<String> = module.to_vec();
    // Inline modules open: brace depth at which each closes.
    let mut open: Vec<usize> = Vec::new();
    let mut depth = 0usize;
    let mut i = 0;
    let ident = |k: usize| match toks.get(k) {
        Some((Tok::Ident(s), _)) => Some(s.as_str()),
        _ => None,
    };
    while i < toks.len() {
        let (tok, line) = &toks[i];
        match tok {
            Tok::Punct('{') => depth += 1,
            Tok::Punct('}') => {
                depth = depth.saturating_sub(1);
                if open.last() == Some(&depth) {
                    open.pop();
                    cur.pop();
                }
            }
            Tok::Ident(kw) if kw == "mod" => {
                if let Some(name) = ident(i + 1) {
                    let test = cfg_test_before(&toks, i) || name == "tests";
                    match toks.get(i + 2).map(|t| &t.0) {
                        Some(Tok::Punct(';')) => out.child_mods.push((name.to_string(), test)),
                        Some(Tok::Punct('{')) if test => {
                            // Skip the whole block.
                            let mut d = 0usize;
                            let mut k = i + 2;
                            while k < toks.len() {
                                match toks[k].0 {
                                    Tok::Punct('{') => d += 1,
                                    Tok::Punct('}') => {
                                        d -= 1;
                                        if d == 0 {
                                            break;
                                        }
                                    }
                                    _ => {}
                                }
                                k += 1;
                            }
                            i = k + 1;
                            continue;
                        }
                        Some(Tok::Punct('{')) => {
                            cur.push(name.to_string());
                            open.push(depth);
                            depth += 1;
                            i += 3;
                            continue;
                        }
                        _ => {}
                    }
                }
            }
            // `use` items; not the `use<'a>` bound of an `impl Trait`.
            Tok::Ident(kw)
                if kw == "use"
                    && matches!(
                        toks.get(i + 1).map(|t| &t.0),
                        Some(Tok::Ident(_) | Tok::PathSep | Tok::Punct('{'))
                    ) =>
            {
                let is_pub = i > 0 && toks[i - 1].0 == Tok::Ident("pub".into())
                    || i > 3
                        && toks[i - 1].0 == Tok::Punct(')')
                        && toks[i - 4].0 == Tok::Ident("pub".into());
                let end =
                    (i..toks.len()).find(|&k| toks[k].0 == Tok::Punct(';')).unwrap_or(toks.len());
                let body: Vec<Tok> = toks[i + 1..end].iter().map(|t| t.0.clone()).collect();
                for used in flatten_use(&body) {
                    let path = used.path.clone();
                    if is_pub {
                        out.pub_uses.push(used);
                    }
                    if path
                        .first()
                        .is_some_and(|s| ["crate", "super", "self"].contains(&s.as_str()))
                    {
                        out.paths.push(PathRef { module: cur.clone(), path, line: *line });
                    }
                }
                i = end + 1;
                continue;
            }
            Tok::Ident(name) if toks.get(i + 1).map(|t| &t.0) == Some(&Tok::PathSep) => {
                let after_sep = i > 0 && toks[i - 1].0 == Tok::PathSep;
                let macro_crate = i > 0 && toks[i - 1].0 == Tok::Punct('$');
                if !after_sep && !macro_crate && ["crate", "super", "self"].contains(&name.as_str())
                {
                    {
                        let mut path = vec![name.clone()];
                        let mut k = i + 1;
                        while toks.get(k).map(|t| &t.0) == Some(&Tok::PathSep) {
                            match ident(k + 1) {
                                Some(s) => path.push(s.to_string()),
                                None => break,
                            }
                            k += 2;
                        }
                        out.paths.push(PathRef { module: cur.clone(), path, line: *line });
                        i = k;
                        continue;
                    }
                }
            }
            _ => {}
        }
        i += 1;
    }
    out
}

/// The module path of a file relative to `src/`: `lib.rs` is `[]`, `a.rs` and `a/mod.rs` are
/// `[a]`, `a/b.rs` is `[a, b]`.
pub(super) fn module_path(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = rel
        .components()
        .filter_map(|c| match c {
            Component::Normal(s) => Some(s.to_string_lossy().into_owned()),
            _ => None,
        })
        .collect();
    if let Some(last) = parts.pop() {
        let stem = last.strip_suffix(".rs").unwrap_or(&last).to_string();
        if stem != "mod" && !(parts.is_empty() && (stem == "lib" || stem == "main")) {
            parts.push(stem);
        }
    }
    parts
}

/// An edge of the module graph and the first place that makes it.
pub(super) type Evidence = BTreeMap<(String, String), String>;

/// The graph between the top-level modules of a crate given its source files (paths relative to
/// `src/`, texts), with for each edge the first `file:line path` that makes it.
pub(super) fn module_graph(files: &[(String, String)]) -> Evidence {
    let scans: Vec<(String, Vec<String>, FileScan)> = files
        .iter()
        .map(|(rel, text)| {
            let m = module_path(Path::new(rel));
            let s = scan(text, &m);
            (rel.clone(), m, s)
        })
        .collect();
    // Test code: `tests` modules anywhere, and modules declared under #[cfg(test)].
    let mut test_mods: Vec<Vec<String>> = Vec::new();
    for (_, m, s) in &scans {
        for (child, test) in &s.child_mods {
            if *test {
                let mut p = m.clone();
                p.push(child.clone());
                test_mods.push(p);
            }
        }
    }
    let is_test =
        |m: &[String]| m.iter().any(|s| s == "tests") || test_mods.iter().any(|t| m.starts_with(t));
    let root = scans.iter().find(|(_, m, _)| m.is_empty());
    let top: BTreeSet<String> = scans
        .iter()
        .filter_map(|(_, m, _)| m.first().cloned())
        .filter(|m| !is_test(std::slice::from_ref(m)))
        .collect();
    // Names the crate root re-exports from a top-level module.
    let mut reexports: BTreeMap<String, String> = BTreeMap::new();
    if let Some((_, _, s)) = root {
        for u in &s.pub_uses {
            let p: Vec<&String> =
                u.path.iter().skip_while(|s| *s == "crate" || *s == "self").collect();
            if let (Some(first), Some(last)) = (p.first(), p.last())
                && top.contains(*first)
                && p.len() > 1
                && last.as_str() != "*"
            {
                let name = u.alias.as_ref().unwrap_or(last);
                reexports.insert(name.clone(), (*first).clone());
            }
        }
    }
    let mut edges = Evidence::new();
    for (rel, m, s) in &scans {
        if m.is_empty() || is_test(m) {
            continue;
        }
        for r in &s.paths {
            let Some(abs) = absolute(&r.module, &r.path) else { continue };
            let Some(first) = abs.first() else { continue };
            let target = if top.contains(first) {
                first.clone()
            } else if let Some(t) = reexports.get(first) {
                t.clone()
            } else {
                continue; // defined in the crate root, or re-exported from another crate
            };
            if target != m[0] && !is_test(std::slice::from_ref(&target)) {
                edges
                    .entry((m[0].clone(), target))
                    .or_insert_with(|| format!("src/{rel}:{} `{}`", r.line, r.path.join("::")));
            }
        }
    }
    edges
}

/// `path` (starting with `crate`, `super` or `self`) made absolute from `module`.
fn absolute(module: &[String], path: &[String]) -> Option<Vec<String>> {
    match path.first()?.as_str() {
        "crate" => Some(path[1..].to_vec()),
        "self" => Some(module.iter().chain(&path[1..]).cloned().collect()),
        "super" => {
            let ups = path.iter().take_while(|s| *s == "super").count();
            let base = module.get(..module.len().checked_sub(ups)?)?;
            Some(base.iter().chain(&path[ups..]).cloned().collect())
        }
        _ => None,
    }
}

/// The cycles of `edges`: for each strongly connected component of two or more modules, a
/// shortest cycle through its first module, as `[a, b, .., a]`.
pub(super) fn cycles(edges: &Evidence) -> Vec<Vec<String>> {
    let mut succ: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for (a, b) in edges.keys() {
        succ.entry(a).or_default().push(b);
        succ.entry(b).or_default();
    }
    let reach = |from: &str| {
        let mut seen = BTreeSet::new();
        let mut todo = vec![from];
        while let Some(n) = todo.pop() {
            for &m in &succ[n] {
                if seen.insert(m) {
                    todo.push(m);
                }
            }
        }
        seen
    };
    let reachable: BTreeMap<&str, BTreeSet<&str>> = succ.keys().map(|&n| (n, reach(n))).collect();
    let mut done: BTreeSet<&str> = BTreeSet::new();
    let mut out = Vec::new();
    for &n in succ.keys() {
        if done.contains(n) || !reachable[n].contains(n) {
            continue;
        }
        let scc: BTreeSet<&str> =
            reachable[n].iter().copied().filter(|m| reachable[m].contains(n)).collect();
        done.extend(scc.iter().copied());
        // Breadth-first from n back to n inside the component.
        let mut prev: BTreeMap<&str, &str> = BTreeMap::new();
        let mut queue = VecDeque::from([n]);
        'bfs: while let Some(a) = queue.pop_front() {
            for &b in &succ[a] {
                if !scc.contains(b) {
                    continue;
                }
                if b == n {
                    let mut cycle = vec![n.to_string()];
                    let mut x = a;
                    while x != n {
                        cycle.push(x.to_string());
                        x = prev[x];
                    }
                    cycle.push(n.to_string());
                    cycle.reverse();
                    out.push(cycle);
                    break 'bfs;
                }
                if !prev.contains_key(b) {
                    prev.insert(b, a);
                    queue.push_back(b);
                }
            }
        }
    }
    out
}
