// The source id of a build: a hash of every file that goes into the `swarm` executable
// (the .rs files and Cargo.toml of common/, agent/, world/, tools/, and Cargo.lock).
// Included by tools/build.rs, which bakes it into `swarm` (`swarm source-id`), and by
// tests/build.rs, which bakes it into the integration tests: a test run against a
// `target/release/swarm` built from other sources stops at once instead of testing it.
// Not for: versioning (that is the crate version); it only tells two builds apart.

/// The files hashed, relative to `root`, sorted; and the directories to watch.
fn source_files(root: &std::path::Path) -> (Vec<std::path::PathBuf>, Vec<std::path::PathBuf>) {
    fn walk(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
        let Ok(rd) = std::fs::read_dir(dir) else {
            return;
        };
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                if p.file_name().is_some_and(|n| n != "target" && n != "tests") {
                    walk(&p, out);
                }
            } else if p.extension().is_some_and(|x| x == "rs")
                || p.file_name().is_some_and(|n| n == "Cargo.toml")
            {
                out.push(p);
            }
        }
    }
    let dirs: Vec<std::path::PathBuf> = ["common", "agent", "world", "tools"]
        .iter()
        .map(|d| root.join(d))
        .collect();
    let mut files = vec![root.join("Cargo.toml"), root.join("Cargo.lock")];
    for d in &dirs {
        walk(d, &mut files);
    }
    files.sort();
    (files, dirs)
}

/// FNV-1a (64 bit) over each file's path below `root` and its bytes.
fn source_id(root: &std::path::Path) -> (String, Vec<std::path::PathBuf>) {
    let (files, dirs) = source_files(root);
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for f in &files {
        let rel = f.strip_prefix(root).unwrap_or(f);
        eat(rel.to_string_lossy().as_bytes());
        eat(&[0]);
        eat(&std::fs::read(f).unwrap_or_default());
        eat(&[0]);
    }
    let mut watch = dirs;
    watch.push(root.join("Cargo.toml"));
    watch.push(root.join("Cargo.lock"));
    (format!("{h:016x}"), watch)
}

/// The build script's work: the source id of the workspace at `manifest_dir/..` as the
/// compile-time variable `SWARM_SOURCE_ID`, recomputed when any source changes.
fn emit_source_id(manifest_dir: &str) {
    let root = std::path::Path::new(manifest_dir).join("..");
    let (id, watch) = source_id(&root);
    for p in watch {
        println!("cargo:rerun-if-changed={}", p.display());
    }
    println!("cargo:rustc-env=SWARM_SOURCE_ID={id}");
}
