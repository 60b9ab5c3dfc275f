//! Bakes the source id (see `source_id.rs`) into `swarm`, for `swarm source-id`, and the
//! git commit it is built from (with whether the tree was dirty), for the provenance of
//! every summary.json and sweep.toml; and links `swarm` as a position-dependent
//! executable on Linux (see `link_without_pie`).
//! Not for: anything the command does.

include!("source_id.rs");

/// `git -C root args…`'s standard output, trimmed, if git ran and succeeded.
fn git(root: &std::path::Path, args: &[&str]) -> Option<String> {
    let out = std::process::Command::new("git")
        .arg("-C")
        .arg(root)
        .args(args)
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// `SWARM_GIT_COMMIT` (the commit, or "unknown") and `SWARM_GIT_DIRTY` ("true",
/// "false" or "unknown"), recomputed when HEAD moves (the sources are watched already).
fn emit_git(manifest_dir: &str) {
    let root = std::path::Path::new(manifest_dir).join("..");
    let commit = git(&root, &["rev-parse", "HEAD"]).filter(|c| !c.is_empty());
    let dirty = commit.as_ref().and_then(|_| {
        git(&root, &["status", "--porcelain", "--untracked-files=no"]).map(|s| !s.is_empty())
    });
    if let Some(dir) = git(&root, &["rev-parse", "--git-dir"]) {
        let dir = root.join(dir);
        println!("cargo:rerun-if-changed={}", dir.join("HEAD").display());
        if let Some(common) = git(&root, &["rev-parse", "--git-common-dir"]) {
            let common = root.join(common);
            println!(
                "cargo:rerun-if-changed={}",
                common.join("packed-refs").display()
            );
            if let Some(head_ref) = git(&root, &["symbolic-ref", "-q", "HEAD"]) {
                println!("cargo:rerun-if-changed={}", common.join(head_ref).display());
            }
        }
    }
    println!(
        "cargo:rustc-env=SWARM_GIT_COMMIT={}",
        commit.as_deref().unwrap_or("unknown")
    );
    let dirty = dirty.map_or("unknown", |d| if d { "true" } else { "false" });
    println!("cargo:rustc-env=SWARM_GIT_DIRTY={dirty}");
}

/// Links `swarm` with `-no-pie` on Linux: a run starts it once per agent, and as a
/// position-independent executable each start had the dynamic loader apply its 14 000
/// relative relocations and copy the 70 pages they touch (about 0.4 ms of the 4–5 ms
/// of an agent's start-up; docs/PERFORMANCE.md, "Start-up"). Position-dependent, the
/// linker resolves them once and the pages stay shared. Only this binary: proc macros
/// and the other crates' binaries are linked as before.
fn link_without_pie() {
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-link-arg-bin=swarm=-no-pie");
    }
}

fn main() {
    emit_source_id(env!("CARGO_MANIFEST_DIR"));
    emit_git(env!("CARGO_MANIFEST_DIR"));
    link_without_pie();
}
