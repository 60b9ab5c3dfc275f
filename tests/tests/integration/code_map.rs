//! docs/ARCHITECTURE.md's code map stays true: every module of every crate of the workspace
//! (each `src/**/*.rs` file but the crate roots and the test-only modules) is named in its
//! crate's row, and every module a row names exists. The way `protocol_doc.rs` keeps the
//! protocol page true.
//!
//! A crate may have several rows (they are added up). A row's second cell lists modules as
//! backticked paths, with braces for a group (which names its parent module too):
//! `` `run::{driver, exchange}` ``, `` `sim::step::{join, sense}` ``, `` `bin/swarm-world` ``
//! for a binary. Not for: the prose of the page (no test reads it).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// The member directories of the workspace, from its `Cargo.toml`.
fn members(root: &Path) -> Vec<PathBuf> {
    let text = std::fs::read_to_string(root.join("Cargo.toml")).unwrap();
    let doc: toml::Table = text.parse().unwrap();
    doc["workspace"]["members"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| root.join(m.as_str().unwrap()))
        .collect()
}

fn package_name(dir: &Path) -> String {
    let doc: toml::Table = std::fs::read_to_string(dir.join("Cargo.toml"))
        .unwrap()
        .parse()
        .unwrap();
    doc["package"]["name"].as_str().unwrap().to_string()
}

fn rs_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries {
        let p = e.unwrap().path();
        if p.is_dir() {
            rs_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// Whether `parent` declares `mod name;` under `#[cfg(test)]`.
fn declared_test_only(parent: &Path, name: &str) -> bool {
    let Ok(text) = std::fs::read_to_string(parent) else {
        return false;
    };
    let lines: Vec<&str> = text.lines().map(str::trim).collect();
    lines.iter().enumerate().any(|(i, l)| {
        let decl = l
            .trim_start_matches("pub ")
            .trim_start_matches("pub(crate) ")
            .trim_start_matches("pub(super) ");
        decl == format!("mod {name};") && i > 0 && lines[i - 1].starts_with("#[cfg(test)]")
    })
}

/// The file that declares the module in `file` (`a/b.rs` or `a/b/mod.rs` → `a.rs`,
/// `a/mod.rs`, or the crate root).
fn parent_file(src: &Path, file: &Path) -> PathBuf {
    let rel = file.strip_prefix(src).unwrap();
    let mut comps: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if comps.last().is_some_and(|l| l == "mod.rs") {
        comps.pop();
    } else {
        let l = comps.pop().unwrap();
        comps.push(l.trim_end_matches(".rs").to_string());
    }
    comps.pop();
    if comps.is_empty() {
        let lib = src.join("lib.rs");
        return if lib.exists() {
            lib
        } else {
            src.join("main.rs")
        };
    }
    let dir = src.join(comps.join("/"));
    let as_file = dir.with_extension("rs");
    if as_file.exists() {
        as_file
    } else {
        dir.join("mod.rs")
    }
}

/// Every module of the crate in `dir`, as it appears in the map (`run::exchange`,
/// `bin/swarm-world`, `main` for the binary beside a library), and apart the test-only
/// ones (which the map may name, but need not).
fn modules(dir: &Path) -> (BTreeSet<String>, BTreeSet<String>) {
    let src = dir.join("src");
    let mut files = Vec::new();
    rs_files(&src, &mut files);
    let (mut out, mut test_only) = (BTreeSet::new(), BTreeSet::new());
    for f in files {
        let rel = f.strip_prefix(&src).unwrap().to_string_lossy().into_owned();
        if rel == "lib.rs" {
            continue;
        }
        if rel == "main.rs" {
            if src.join("lib.rs").exists() {
                out.insert("main".to_string());
            }
            continue;
        }
        if let Some(bin) = rel.strip_prefix("bin/") {
            out.insert(format!("bin/{}", bin.trim_end_matches(".rs")));
            continue;
        }
        let path = rel.trim_end_matches(".rs").trim_end_matches("/mod");
        let name = path.rsplit('/').next().unwrap();
        if name == "tests" || declared_test_only(&parent_file(&src, &f), name) {
            test_only.insert(path.replace('/', "::"));
            continue;
        }
        out.insert(path.replace('/', "::"));
    }
    (out, test_only)
}

/// `a::{b, c::{d, e}}` → a::b, a::c::d, a::c::e; a plain path is itself.
fn expand(expr: &str) -> Vec<String> {
    let expr = expr.trim();
    let Some(open) = expr.find('{') else {
        return vec![expr.to_string()];
    };
    if !expr.ends_with('}') {
        // Not a group the map may use: reported as a name that is not a module.
        return vec![expr.to_string()];
    }
    let prefix = &expr[..open];
    let inner = &expr[open + 1..expr.len() - 1];
    // A group names its parent module too: `run::{a, b}` names `run`.
    let parent = prefix.trim_end_matches("::");
    let (mut parts, mut depth, mut start) = (Vec::new(), 0, 0);
    for (i, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&inner[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(&inner[start..]);
    let mut out: Vec<String> = parent
        .is_empty()
        .then(Vec::new)
        .unwrap_or_else(|| vec![parent.to_string()]);
    out.extend(
        parts
            .into_iter()
            .filter(|p| !p.trim().is_empty())
            .flat_map(|p| expand(p).into_iter().map(move |e| format!("{prefix}{e}"))),
    );
    out
}

/// The code map's rows: crate name → the modules its second cell names.
fn map_rows(page: &str) -> Vec<(String, BTreeSet<String>)> {
    let start = page
        .find("## Code map")
        .expect("docs/ARCHITECTURE.md has a ## Code map");
    let section = &page[start..];
    let end = section[3..].find("\n## ").map_or(section.len(), |e| e + 3);
    let mut rows = Vec::new();
    for line in section[..end].lines() {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        if cells.len() < 4 || !cells[1].starts_with("`swarm-") {
            continue;
        }
        let name = cells[1].split('`').nth(1).unwrap().to_string();
        let mut named = BTreeSet::new();
        for (i, span) in cells[2].split('`').enumerate() {
            if i % 2 == 1 {
                named.extend(expand(span));
            }
        }
        rows.push((name, named));
    }
    rows
}

#[test]
fn the_brace_groups_of_the_map_expand_to_module_paths() {
    assert_eq!(
        expand("run::{driver, sense::{port, room}, x}"),
        [
            "run",
            "run::driver",
            "run::sense",
            "run::sense::port",
            "run::sense::room",
            "run::x"
        ]
    );
    assert_eq!(expand(" config "), ["config"]);
    assert_eq!(expand("{a, b}"), ["a", "b"]);
    assert_eq!(expand("bin/swarm-world"), ["bin/swarm-world"]);
}

#[test]
fn every_module_of_every_crate_is_in_the_code_map_and_nothing_else_is() {
    let root = workspace();
    let page = std::fs::read_to_string(root.join("docs/ARCHITECTURE.md")).unwrap();
    let rows = map_rows(&page);
    let mut problems = Vec::new();
    for dir in members(&root) {
        let name = package_name(&dir);
        let mine: Vec<&BTreeSet<String>> = rows
            .iter()
            .filter(|(n, _)| *n == name)
            .map(|(_, m)| m)
            .collect();
        if mine.is_empty() {
            problems.push(format!("crate `{name}` has no row in the code map"));
            continue;
        }
        let named: BTreeSet<String> = mine.into_iter().flatten().cloned().collect();
        let named = &named;
        let (actual, test_only) = modules(&dir);
        for m in actual.difference(named) {
            problems.push(format!(
                "module `{m}` of `{name}` ({}) is missing from its code-map row",
                dir.strip_prefix(&root).unwrap().display()
            ));
        }
        for m in named
            .difference(&actual)
            .filter(|m| !test_only.contains(*m))
        {
            problems.push(format!(
                "the code-map row of `{name}` names `{m}`, which is not a module of it"
            ));
        }
    }
    for (name, _) in &rows {
        if !members(&root).iter().any(|d| package_name(d) == *name) {
            problems.push(format!(
                "the code map has a row for `{name}`, which is not a crate of the workspace"
            ));
        }
    }
    assert!(
        problems.is_empty(),
        "docs/ARCHITECTURE.md's code map is out of date:\n  {}",
        problems.join("\n  ")
    );
}
